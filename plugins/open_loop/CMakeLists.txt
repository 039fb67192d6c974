# The plugin: a thin shell over the open-loop input schedule (laws/open_loop).
rotorlab_plugin(open_loop SOURCES open_loop_plugin.cpp DEPS rotorlab_open_loop_law)
