// RT setup: the refusal explanations (the cgroup trap) on a fake cgroup tree, and the report of
// what a request obtained.
#include "rotorlab/rt/rt_setup.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <cerrno>
#include <fstream>
#include <string>

using rotorlab::rt::ExplainFifoRefusal;

namespace {
std::string FakeCgroupRoot(const std::string& dir, const std::string& budget) {
  char templ[] = "/tmp/rotorlab-cgroup-XXXXXX";
  const std::string root = mkdtemp(templ);
  std::string path = root;
  for (const char* part : {"/cpu,cpuacct", "/system.slice", "/rotorlabd.service"}) {
    path += part;
    mkdir(path.c_str(), 0755);
  }
  (void)dir;
  std::ofstream(path + "/cpu.rt_runtime_us") << budget << "\n";
  return root;
}
}  // namespace

TEST(RtSetup, ExplainsTheRtprioLimit) {
  const std::string why = ExplainFifoRefusal(EPERM, 0, "", "/nonexistent");
  EXPECT_NE(why.find("RLIMIT_RTPRIO is 0"), std::string::npos) << why;
  EXPECT_NE(why.find("give the process CAP_SYS_NICE"), std::string::npos) << why;  // the remedy, as the unit does it
}

TEST(RtSetup, ExplainsACgroupWithoutRtBudget) {
  const std::string root = FakeCgroupRoot("", "0");
  const std::string cgroup = "12:memory:/system.slice\n4:cpu,cpuacct:/system.slice/rotorlabd.service\n0::/system.slice/rotorlabd.service\n";
  const std::string why = ExplainFifoRefusal(EPERM, 99, cgroup, root);
  EXPECT_NE(why.find("real-time budget is 0"), std::string::npos) << why;
  EXPECT_NE(why.find("/system.slice/rotorlabd.service"), std::string::npos) << why;
  // With a budget the cgroup is not blamed.
  const std::string funded = FakeCgroupRoot("", "950000");
  EXPECT_EQ(ExplainFifoRefusal(EPERM, 99, cgroup, funded).find("budget"), std::string::npos);
  // Other errors are just named.
  EXPECT_EQ(ExplainFifoRefusal(EINVAL, 99, cgroup, root), std::string(strerror(EINVAL)));
}

TEST(RtSetup, ReportsWhatItGotAndWhatWasRefused) {
  rotorlab::rt::RtRequest request;
  request.priority = 0;  // do not ask: this test must not change its own scheduling
  request.cpu = 4095;    // no such CPU
  request.lock_memory = false;
  request.prefault_heap_bytes = 1 << 20;
  const auto report = rotorlab::rt::ApplyRtRequest(request);
  EXPECT_FALSE(report.fifo);
  EXPECT_FALSE(report.pinned);
  EXPECT_NE(report.affinity_error.find("no such CPU"), std::string::npos) << report.affinity_error;
  EXPECT_EQ(report.prefaulted_heap_bytes, 1u << 20);
  const auto refusals = report.Refusals(request);
  ASSERT_EQ(refusals.size(), 1u);
  EXPECT_NE(refusals[0].find("CPU affinity 4095 refused"), std::string::npos);
  EXPECT_NE(report.Summary().find("heap prefaulted 1024 KiB"), std::string::npos) << report.Summary();
}
