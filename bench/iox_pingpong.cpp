// rotorlab-bench-pingpong: the iceoryx reference for the lockstep benchmark. Two processes bounce
// the rig's own message types (SensorSample → ActuatorCommand) through RouDi's shared memory with
// the same WaitSet wake-ups lockstep uses, and nothing else: no plant, no controller, no logging.
// Its round trip is the floor under one lockstep period. Usage:
//   rotorlab-bench-pingpong --role pong --rig R &   rotorlab-bench-pingpong --role ping --rig R --count N
// ping prints {"round_trips", "rtt_us": {"p50", "p99", "p999", "max", "mean"}} on stdout. With
// --period-us P, ping sends one sample every P µs (absolute deadlines, as a driver publishes),
// so that each round trip starts from sleeping processes, as the rig's path does; without it,
// back to back.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <cstdio>
#include <numeric>
#include <vector>

#include "rotorlab/common/json.hpp"
#include "rotorlab/common/signals.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/ipc/iox_channels.hpp"
#include "rotorlab/rt/rt_setup.hpp"

using rotorlab::ipc::ActuatorCommand;
using rotorlab::ipc::SensorSample;

int main(int argc, char** argv) {
  CLI::App app{"iceoryx ping-pong with rotorlab's message types (benchmark reference)"};
  std::string role, rig;
  int count = 20000;
  int priority = 0;
  int period_us = 0;
  app.add_option("--role", role, "ping | pong")->required()->check(CLI::IsMember({"ping", "pong"}));
  app.add_option("--rig", rig, "iceoryx instance name")->required();
  app.add_option("--count", count, "round trips (ping)")->check(CLI::PositiveNumber);
  app.add_option("--priority", priority, "SCHED_FIFO priority (0: none)")->check(CLI::Range(0, 99));
  app.add_option("--period-us", period_us, "ping: one sample per period [us] (0: back to back)")->check(CLI::Range(0, 1000000));
  CLI11_PARSE(app, argc, argv);
  rotorlab::InstallTerminationHandler();
  rotorlab::rt::RtRequest request;
  request.priority = priority;
  request.lock_memory = false;
  (void)rotorlab::rt::ApplyRtRequest(request);

  rotorlab::ipc::InitIceoryxRuntime("bench-" + role, rig);
  if (role == "pong") {
    // The driver's side of lockstep, with the roles swapped: answer each sample with a command.
    rotorlab::ipc::IoxSubscriber<SensorSample> in(rig, "SensorSample");
    rotorlab::ipc::IoxPublisher<ActuatorCommand> out(rig, "ActuatorCommand");
    in.EnableWaiting();
    SensorSample s;
    while (!rotorlab::TerminationRequested()) {
      if (!in.WaitForData(100'000'000) || !in.TakeNewest(s)) continue;
      ActuatorCommand c;
      c.seq = s.seq;
      c.for_sample_seq = s.seq;
      c.n = 2;
      (void)out.Publish(c);
    }
    return 0;
  }
  rotorlab::ipc::IoxPublisher<SensorSample> out(rig, "SensorSample");
  rotorlab::ipc::IoxSubscriber<ActuatorCommand> in(rig, "ActuatorCommand");
  in.EnableWaiting();
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<size_t>(count));
  ActuatorCommand c;
  uint64_t seq = 0;
  const int64_t give_up_ns = rotorlab::MonotonicNowNs() + 120'000'000'000;
  int64_t next_ns = rotorlab::MonotonicNowNs();
  while (static_cast<int>(rtt_us.size()) < count && rotorlab::MonotonicNowNs() < give_up_ns && !rotorlab::TerminationRequested()) {
    if (period_us > 0) {
      next_ns += int64_t{period_us} * 1000;
      const timespec deadline{static_cast<time_t>(next_ns / 1'000'000'000), static_cast<long>(next_ns % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
      }
    }
    SensorSample s;
    s.seq = ++seq;
    s.n = 2;
    const int64_t t0 = rotorlab::MonotonicNowNs();
    (void)out.Publish(s);
    bool answered = false;
    while (!answered && in.WaitForData(1'000'000'000)) answered = in.TakeNewest(c) && c.for_sample_seq == seq;
    if (answered && seq > 100) rtt_us.push_back(1e-3 * static_cast<double>(rotorlab::MonotonicNowNs() - t0));  // after warm-up
  }
  if (rtt_us.empty()) {
    std::fprintf(stderr, "rotorlab-bench-pingpong: no answer from the pong side on rig '%s'\n", rig.c_str());
    return 2;
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  const double mean = std::accumulate(rtt_us.begin(), rtt_us.end(), 0.0) / static_cast<double>(rtt_us.size());
  rotorlab::json::Writer w;
  w.BeginObject().Key("round_trips").Unsigned(rtt_us.size()).Key("rtt_us").BeginObject();
  w.Key("p50").Number(rtt_us[rtt_us.size() / 2]).Key("p99").Number(rtt_us[rtt_us.size() * 99 / 100]);
  w.Key("p999").Number(rtt_us[rtt_us.size() * 999 / 1000]).Key("max").Number(rtt_us.back()).Key("mean").Number(mean);
  w.EndObject().EndObject();
  std::printf("%s\n", w.str().c_str());
  return 0;
}
