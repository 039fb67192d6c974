rotorlab_library(web SOURCES src/routing.cpp src/server.cpp src/foxglove.cpp PRIVATE_DEPS Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
rotorlab_unit_test(web_unit_tests SOURCES tests/routing_test.cpp tests/server_test.cpp tests/foxglove_test.cpp DEPS rotorlab::web)
# Beast speaks std::string_view (not boost::string_view) to the rest of the code.
target_compile_definitions(rotorlab_web PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
