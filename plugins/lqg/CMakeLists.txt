# The LQG law and its synthesis as a static library (unit-tested in-process, and used by
# `rotorlab design`), the plugin as a thin shell.
rotorlab_plugin_law(lqg SOURCES lqg_law.cpp TESTS tests/lqg_test.cpp MALLOC_GUARD)
rotorlab_plugin(lqg SOURCES lqg_plugin.cpp DEPS rotorlab_lqg_law)
