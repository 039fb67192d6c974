#include "sim_log_queue.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <thread>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "rotorlab/config/deployment.hpp"

namespace {

rotorlab::config::Deployment Config() {
  return rotorlab::config::ParseDeployment("[rig]\nname = \"t\"\ncontroller = \"c\"\n[controllers.c]\nplugin = \"x\"\n[sim]\nseed = 3\n", "t.toml");
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string TempPath(const std::string& tag) { return "/tmp/rotorlab-simlog-" + tag + "-" + std::to_string(getpid()) + ".csv"; }

// Runs the simulator for `rows` periods, logging each through `queued` (if any) and a SimLog
// written directly, the reference.
template <typename Log>
void LogPeriods(int rows, Log& queued, rotorlab::sim::SimLog& direct) {
  rotorlab::sim::Simulator sim(Config());
  const std::array<double, 2> u{0.3, -0.1};
  sim.ApplyCommand(u, 0);
  std::array<double, 2> y{};
  for (int k = 0; k < rows; ++k) {
    sim.Advance();
    const bool lost = sim.Sense(y).lost;
    queued.Row(sim, static_cast<uint64_t>(k + 1), lost, y);
    direct.Row(sim, static_cast<uint64_t>(k + 1), lost, y);
  }
}

}  // namespace

TEST(QueuedSimLog, WritesTheSameBytesAsTheDirectLogAndWaitsWhenFull) {
  const std::string queued_path = TempPath("wait"), direct_path = TempPath("wait-direct");
  const int rows = 3 * static_cast<int>(rotorlab::sim::QueuedSimLog::kCapacity);  // more than the ring: the producer must wait
  {
    rotorlab::sim::Simulator plant_of(Config());
    rotorlab::sim::QueuedSimLog queued(queued_path, plant_of.plant(), rotorlab::sim::QueuedSimLog::WhenFull::kWait);
    rotorlab::sim::SimLog direct(direct_path, plant_of.plant());
    LogPeriods(rows, queued, direct);
    EXPECT_EQ(queued.dropped(), 0U);
  }
  const std::string got = Slurp(queued_path), want = Slurp(direct_path);
  EXPECT_EQ(std::count(got.begin(), got.end(), '\n'), rows + 1);
  EXPECT_EQ(got, want);
  std::remove(queued_path.c_str());
  std::remove(direct_path.c_str());
}

TEST(QueuedSimLog, DropsAndCountsWhatAStalledWriterCouldNotTake) {
  // The log is a FIFO whose reader does not read until every row has been pushed: the writer
  // blocks in write(2) as on a stalled disk, the ring fills, and the producer must drop, not wait.
  const std::string fifo = TempPath("drop"), direct_path = TempPath("drop-direct");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const int reader_fd = open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // so that the writer's open does not block
  ASSERT_GE(reader_fd, 0);
  std::atomic<bool> pushed{false};
  std::string got_text;
  std::thread reader([&] {
    while (!pushed) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    (void)fcntl(reader_fd, F_SETFL, 0);  // blocking reads from now, until the writer closes
    char chunk[65536];
    for (ssize_t n; (n = read(reader_fd, chunk, sizeof chunk)) != 0;) {
      if (n > 0) got_text.append(chunk, static_cast<size_t>(n));
      else if (errno != EINTR) break;
    }
  });
  const int rows = 4 * static_cast<int>(rotorlab::sim::QueuedSimLog::kCapacity);
  uint64_t dropped = 0;
  {
    rotorlab::sim::Simulator plant_of(Config());
    rotorlab::sim::QueuedSimLog queued(fifo, plant_of.plant(), rotorlab::sim::QueuedSimLog::WhenFull::kDrop);
    rotorlab::sim::SimLog direct(direct_path, plant_of.plant());
    LogPeriods(rows, queued, direct);
    dropped = queued.dropped();
    pushed = true;
  }
  reader.join();
  close(reader_fd);
  // Every row written is the direct log's row of the same seq; written + dropped = all.
  const auto seq_of = [](const std::string& line) {
    const auto a = line.find(',') + 1;
    return line.substr(a, line.find(',', a) - a);
  };
  std::map<std::string, std::string> want_by_seq;
  std::istringstream want(Slurp(direct_path)), got(got_text);
  std::string line, header, got_header;
  std::getline(want, header);
  while (std::getline(want, line)) want_by_seq[seq_of(line)] = line;
  std::getline(got, got_header);
  EXPECT_EQ(got_header, header);
  uint64_t written = 0;
  while (std::getline(got, line)) {
    ASSERT_EQ(line, want_by_seq[seq_of(line)]) << "row " << written;
    ++written;
  }
  std::printf("[ figure ] %d rows pushed while the log's reader stalled: %llu written, %llu dropped\n", rows, static_cast<unsigned long long>(written),
              static_cast<unsigned long long>(dropped));
  EXPECT_GT(dropped, 0U) << "the stalled writer must have made the producer drop";
  EXPECT_EQ(written + dropped, static_cast<uint64_t>(rows));
  std::remove(fifo.c_str());
  std::remove(direct_path.c_str());
}

TEST(QueuedSimLog, AnEmptyPathLogsNothing) {
  rotorlab::sim::Simulator sim(Config());
  rotorlab::sim::QueuedSimLog log("", sim.plant(), rotorlab::sim::QueuedSimLog::WhenFull::kDrop);
  std::array<double, 2> y{};
  log.Row(sim, 1, false, y);
  EXPECT_EQ(log.dropped(), 0U);
}
