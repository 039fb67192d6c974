rotorlab_library(plants
  SOURCES src/trms.cpp src/trms_ta.cpp src/ce150.cpp src/quadrotor.cpp src/plant_settings.cpp src/plant_factory.cpp src/linearize.cpp
  PUBLIC_DEPS rotorlab::common rotorlab::control)
rotorlab_unit_test(plants_unit_tests
  SOURCES tests/trms_test.cpp tests/trms_ta_test.cpp tests/ce150_test.cpp tests/quadrotor_test.cpp tests/plant_factory_test.cpp
  DEPS rotorlab::plants)
