rotorlab_library(plants SOURCES src/trms.cpp src/plant_factory.cpp PUBLIC_DEPS rotorlab::common rotorlab::control)
rotorlab_unit_test(plants_unit_tests SOURCES tests/trms_test.cpp DEPS rotorlab::plants)
