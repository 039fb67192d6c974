# The control law as a static library (unit-tested in-process), the plugin as a thin shell.
rotorlab_plugin_law(trms_pid SOURCES trms_pid_law.cpp TESTS tests/trms_pid_test.cpp)
rotorlab_plugin(trms_pid SOURCES trms_pid_plugin.cpp DEPS rotorlab_trms_pid_law)
