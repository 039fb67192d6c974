# systemd units (docs/service.md), installed under <prefix>/lib/systemd/system, and the dedicated
# user through systemd-sysusers. The units are configured at install time, so that
# `cmake --install BUILD --prefix P` gives units whose paths are under P (the tests verify such a
# staged install with systemd-analyze).
find_program(IOX_ROUDI iox-roudi REQUIRED)
foreach(unit iox-roudi.service rotorlab-sim@.service rotorlab-comedi@.service rotorlabd@.service)
  install(CODE "
    set(IOX_ROUDI \"${IOX_ROUDI}\")
    set(ROTORLAB_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(ROTORLAB_SYSCONFDIR \"/etc/rotorlab\")
    else()
      set(ROTORLAB_SYSCONFDIR \"\${CMAKE_INSTALL_PREFIX}/etc/rotorlab\")
    endif()
    set(ROTORLAB_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
    set(dest \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/${unit}\")
    configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/${unit}.in\" \"\${dest}\" @ONLY)
    message(STATUS \"Installing: \${dest}\")
  ")
endforeach()
install(FILES rotorlab.sysusers.conf DESTINATION lib/sysusers.d RENAME rotorlab.conf)

# The example deployments go where the units look for them: /etc/rotorlab for the prefix /usr
# (the Debian package), <prefix>/etc/rotorlab otherwise; decided at install time like the units.
file(GLOB example_configs ${PROJECT_SOURCE_DIR}/config/*.toml)
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(confdir \"/etc/rotorlab\")
  else()
    set(confdir \"\${CMAKE_INSTALL_PREFIX}/etc/rotorlab\")
  endif()
  file(INSTALL ${example_configs} DESTINATION \"\${confdir}\")  # file(INSTALL) adds DESTDIR itself
")
install(FILES 60-rotorlab-comedi.rules DESTINATION lib/udev/rules.d)
