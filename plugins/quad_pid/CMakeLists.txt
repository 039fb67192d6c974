# The quadrotor PID law as a static library (unit-tested in-process), the plugin as a thin shell.
rotorlab_plugin_law(quad_pid SOURCES quad_pid_law.cpp TESTS tests/quad_pid_test.cpp)
rotorlab_plugin(quad_pid SOURCES quad_pid_plugin.cpp DEPS rotorlab_quad_pid_law)
