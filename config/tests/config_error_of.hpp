#pragma once
// Test support for the configuration tests: run something that must refuse its input and return
// the ConfigError it threw (a test failure, and an empty error, if it threw none).
#include <gtest/gtest.h>

#include <string>

#include "rotorlab/config/error.hpp"

namespace rotorlab::config::testing {

template <typename F>
ConfigError ConfigErrorOf(F&& f, const std::string& input) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << input;
  return ConfigError("", 0, "", "");
}

}  // namespace rotorlab::config::testing
