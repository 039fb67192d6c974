# The C example plugin: plain C99 against plugin_api.h, no C++ helper.
rotorlab_plugin(pid_c SOURCES pid_c.c DEPS m)
set_target_properties(rotorlab_plugin_pid_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
