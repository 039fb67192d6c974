# MCAP recordings (docs/monitoring.md): rotorlab's own writer and reader of the format, zstd and lz4
# from Debian's libzstd and liblz4, and the State table that plot, identify and replay read.
# Below tools and ident; above nothing of rotorlab.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
rotorlab_library(mcap SOURCES src/mcap.cpp src/state_table.cpp
  PRIVATE_DEPS rotorlab::common PkgConfig::ZSTD PkgConfig::LZ4 nlohmann_json::nlohmann_json)
rotorlab_unit_test(mcap_unit_tests SOURCES tests/mcap_test.cpp DEPS rotorlab::mcap)
