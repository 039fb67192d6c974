// The fuzzy plugins on the real stack (issue 7): `rotorlab design --surface` prints the documented
// surface, antisymmetric as Table 5.1 implies, for both types; and config/trms-it2.toml in
// lockstep (rotorlab-sim and rotorlabd over iceoryx) raises the beam from rest to (0.5, 0.5).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "child_process.hpp"
#include "lockstep_stack.hpp"
#include "sim_log_reader.hpp"
#include "rotorlab/config/variant.hpp"

using rotorlab::testing::ChildProcess;

namespace {
constexpr int kDomain = 54;
const std::string kBin = ROTORLAB_BIN_DIR;

// The numbers of a JSON array of arrays that starts at `from` in `text`.
std::vector<std::vector<double>> Rows(const std::string& text, size_t from) {
  std::vector<std::vector<double>> rows;
  const char* p = text.c_str() + from;
  int depth = 0;
  do {
    if (*p == '[') {
      if (++depth == 2) rows.emplace_back();
      ++p;
    } else if (*p == ']') {
      --depth;
      ++p;
    } else if (*p == ',' || *p == ' ') {
      ++p;
    } else {
      char* end = nullptr;
      rows.back().push_back(std::strtod(p, &end));
      p = end;
    }
  } while (depth > 0 && *p != '\0');
  return rows;
}
}  // namespace

TEST(FlcStack, SurfaceIsTheDocumentedAntisymmetricGrid) {
  const std::string dir = rotorlab::testing::MakeScratchDir("flc-surface");
  for (const char* controller : {"flc_t1", "flc_it2"}) {
    const auto [rc, out] = rotorlab::testing::RunCapture({kBin + "/rotorlab", "design", std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-it2.toml",
                                                          "--controller", controller, "--surface", "--json"},
                                                         dir + "/" + controller, 30.0);
    ASSERT_EQ(rc, 0) << ChildProcess::ReadFile(dir + "/" + controller + ".err");
    ASSERT_EQ(out.rfind("{\"surface\":{\"e\":[", 0), 0U) << out;
    const auto de_at = out.find("\"de\":["), u_at = out.find("\"u\":[[");
    ASSERT_NE(de_at, std::string::npos);
    ASSERT_NE(u_at, std::string::npos);
    const auto u = Rows(out, u_at + 4);
    ASSERT_EQ(u.size(), 21U) << controller;
    for (size_t i = 0; i < 21; ++i) {
      ASSERT_EQ(u[i].size(), 21U);
      for (size_t j = 0; j < 21; ++j) ASSERT_NEAR(u[i][j], -u[20 - i][20 - j], 1e-12) << controller << " at de " << i << ", e " << j;
      if (i > 0) {
        EXPECT_GE(u[i][10], u[i - 1][10] - 1e-12) << "output grows with de at e = 0";
      }
    }
    EXPECT_NEAR(u[10][10], 0.0, 1e-12);
    EXPECT_GT(u[10][15], 0.2) << "e = 0.5, de = 0 gives a positive output (e = r − y, D20)";
  }
}

// `--report membership`: the input MFs the law fuzzifies with, sampled at 401 points of [−1, 1].
// Table 5.1's triangles at half the spacing are a partition of unity (type 1); the IT2's lower MFs
// lie under its upper ones, and both peak at 1 at the centers.
TEST(FlcStack, MembershipReportIsTheLawsPartition) {
  const std::string dir = rotorlab::testing::MakeScratchDir("flc-membership");
  for (const char* controller : {"flc_t1", "flc_it2"}) {
    const auto [rc, out] = rotorlab::testing::RunCapture({kBin + "/rotorlab", "design", std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-it2.toml",
                                                          "--controller", controller, "--report", "membership", "--json"},
                                                         dir + "/" + controller, 30.0);
    ASSERT_EQ(rc, 0) << ChildProcess::ReadFile(dir + "/" + controller + ".err");
    ASSERT_EQ(out.rfind("{\"membership\":{\"terms\":[\"NL\",\"NS\",\"Z\",\"PS\",\"PL\"],\"x\":[", 0), 0U) << out.substr(0, 200);
    const auto lower = Rows(out, out.find("\"lower\":[[") + 8), upper = Rows(out, out.find("\"upper\":[[") + 8);
    ASSERT_EQ(lower.size(), 5U);
    ASSERT_EQ(upper.size(), 5U);
    const bool type2 = std::string(controller) == "flc_it2";
    for (size_t i = 0; i < 401; ++i) {
      double sum = 0;
      for (size_t k = 0; k < 5; ++k) {
        ASSERT_EQ(lower[k].size(), 401U);
        ASSERT_LE(lower[k][i], upper[k][i] + 1e-15) << controller << " term " << k << " at " << i;
        if (!type2) {
          EXPECT_EQ(lower[k][i], upper[k][i]);
        }
        sum += upper[k][i];
      }
      if (!type2) {
        EXPECT_NEAR(sum, 1.0, 1e-12) << "T1 triangles: a partition of unity, at sample " << i;
      }
    }
    for (size_t k = 0; k < 5; ++k) {
      EXPECT_NEAR(upper[k][100 * k], 1.0, 1e-12) << controller << ": term " << k << " peaks at its center";
      EXPECT_NEAR(lower[k][100 * k], 1.0, 1e-12);
    }
    if (type2) {
      EXPECT_LT(lower[2][150], upper[2][150] - 0.1) << "a footprint of uncertainty between the center and the next";
    }
  }
}

TEST(FlcStack, It2RaisesTheBeamInLockstep) {
  const std::string dir = rotorlab::testing::MakeScratchDir("flc-stack");
  const std::string config = rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-it2.toml", dir + "/rig.toml",
                                                             {{"rig.name", "\"it-flc-" + std::to_string(getpid()) + "\""},
                                                              {"dds.domain", std::to_string(kDomain)},
                                                              {"executive.timing", "\"lockstep\""},
                                                              {"sim.mode", "\"lockstep\""}, {"sim.rate_hz", "100.0"}});
  const auto log = rotorlab::testing::ReadSimLog(rotorlab::testing::RunLockstep(config, dir, "flc", 60.0).log_path);
  ASSERT_FALSE(log.rows.empty());
  const size_t last = log.rows.size() - 1;
  double settle_az = 0;
  for (size_t k = 0; k < log.rows.size(); ++k) {
    if (std::abs(log.At(k, "x_az") - 0.5) > 0.025) settle_az = log.At(k, "t_s");
  }
  std::printf("IT2 FLC on the stack to (0.5, 0.5) from rest: az within 0.025 rad after %.1f s; at 60 s az %.3f el %.3f, u (%.3f, %.3f)\n",
              settle_az, log.At(last, "x_az"), log.At(last, "x_el"), log.At(last, "u_main"), log.At(last, "u_tail"));
  EXPECT_NEAR(log.At(last, "x_az"), 0.5, 0.05);
  EXPECT_NEAR(log.At(last, "x_el"), 0.5, 0.1);
}
