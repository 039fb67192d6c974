# The in-process engine (`rotorlab experiment --engine inproc`): the simulator and rotorlabd's
# control loop in one process, without RouDi or DDS (docs/experiments.md).
rotorlab_library(engine SOURCES src/inproc_run.cpp
  PUBLIC_DEPS rotorlab::daemon rotorlab::config
  PRIVATE_DEPS rotorlab_sim_core rotorlab::plants rotorlab::rt)
