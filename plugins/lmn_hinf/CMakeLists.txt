# The LMN H∞ law and its synthesis as a static library (unit-tested in-process), the plugin as a
# thin shell.
rotorlab_plugin_law(lmn SOURCES lmn_law.cpp TESTS tests/lmn_test.cpp MALLOC_GUARD)
rotorlab_plugin(lmn_hinf SOURCES lmn_plugin.cpp DEPS rotorlab_lmn_law)
