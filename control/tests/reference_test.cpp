// The `reference` tier: reruns control/tests/reference/riccati_reference.m in Octave (its control
// package) and holds every matrix it prints against rotorlab's answer to the same problem.
// Skipped only when Octave is not installed (scripts/install-deps.sh installs it; CI fails on a
// skip); an Octave that fails, e.g. without its control package, fails the test with its stderr.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "reference/problems.hpp"

TEST(OctaveReference, EveryMatrixAgrees) {
  if (std::system("command -v octave > /dev/null 2>&1") != 0) GTEST_SKIP() << "octave is not installed";
  const std::string err_path = ::testing::TempDir() + "octave_reference.err";
  const std::string cmd = "octave --no-gui --quiet --no-window-system " ROTORLAB_REFERENCE_SCRIPT " 2>" + err_path;
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) text.append(buf, n);
  const int rc = pclose(pipe);
  std::ostringstream err;
  err << std::ifstream(err_path).rdbuf();
  ASSERT_EQ(rc, 0) << "Octave failed (status " << rc << "): " << err.str();
  ASSERT_FALSE(text.empty()) << "Octave printed nothing; its stderr: " << err.str();

  const auto ours = rotorlab::control::reference::Compute();
  std::istringstream lines(text);
  std::string line;
  size_t compared = 0;
  while (std::getline(lines, line)) {
    const auto eq = line.find(" =");
    if (eq == std::string::npos) continue;
    const std::string name = line.substr(0, eq);
    std::istringstream values(line.substr(eq + 2));
    std::vector<double> octave;
    for (double v; values >> v;) octave.push_back(v);
    const auto it = ours.find(name);
    ASSERT_NE(it, ours.end()) << "Octave printed " << name << ", which rotorlab does not compute";
    ASSERT_EQ(static_cast<size_t>(it->second.size()), octave.size()) << name;
    for (size_t i = 0; i < octave.size(); ++i) {
      EXPECT_NEAR(it->second.data()[i], octave[i], 1e-8 * std::max(1.0, std::abs(octave[i]))) << name << "[" << i << "]";
    }
    ++compared;
  }
  EXPECT_EQ(compared, ours.size()) << text;
  std::printf("%zu matrices from Octave's control package agree with rotorlab's to 1e-8 (relative)\n", compared);
}
