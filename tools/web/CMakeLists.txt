rotorlab_library(web SOURCES src/websocket.cpp src/server.cpp PRIVATE_DEPS OpenSSL::Crypto)
rotorlab_unit_test(web_unit_tests SOURCES tests/websocket_test.cpp tests/server_test.cpp DEPS rotorlab::web)
