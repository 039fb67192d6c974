rotorlab_library(plants
  SOURCES src/trms.cpp src/trms_ta.cpp src/ce150.cpp src/quadrotor.cpp src/quadrotor_stand.cpp src/plant_settings.cpp src/plant_factory.cpp src/linearize.cpp src/linearized_plant.cpp src/fastest_motion.cpp
  PUBLIC_DEPS rotorlab::common rotorlab::control)
rotorlab_unit_test(plants_unit_tests
  SOURCES tests/trms_test.cpp tests/trms_ta_test.cpp tests/ce150_test.cpp tests/quadrotor_test.cpp tests/quadrotor_stand_test.cpp tests/plant_factory_test.cpp tests/speed_bound_test.cpp
  DEPS rotorlab::plants)
# The bridge to the deployment (deployment_plant.hpp): the envelope by default.
rotorlab_unit_test(deployment_plant_unit_tests SOURCES tests/deployment_plant_test.cpp DEPS rotorlab::plants rotorlab::config)
if(TARGET deployment_plant_unit_tests)
  target_compile_definitions(deployment_plant_unit_tests PRIVATE ROTORLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
