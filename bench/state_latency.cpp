// rotorlab-bench-state-latency: how old each State sample is when a monitor takes it: the time of
// the take (CLOCK_REALTIME) less the sample's source timestamp, which rotorlabd sets to the RT
// thread's push of that cycle's record (so the ring, the telemetry thread and DDS are all in it). Same
// host (or a network namespace of it: one clock). bench/peers.sh. Usage:
//   rotorlab-bench-state-latency --rig R --domain D --seconds S
// prints {"samples", "age_us": {"p50", "p99", "p999", "max", "mean"}} on stdout.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "rotorlab/common/json.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/ipc/dds.hpp"

int main(int argc, char** argv) {
  CLI::App app{"the age of rotorlabd's State samples at a monitor (benchmark)"};
  std::string rig;
  int domain = 0;
  double seconds = 10.0;
  bool loopback = true;
  app.add_option("--rig", rig, "the rig whose State to take")->required();
  app.add_option("--domain", domain, "DDS domain")->required();
  app.add_option("--seconds", seconds, "how long to take samples")->check(CLI::PositiveNumber);
  app.add_option("--loopback", loopback, "DDS on loopback only (true) or every interface (false)");
  CLI11_PARSE(app, argc, argv);
  rotorlab::ipc::DdsParticipant participant(domain, loopback);
  rotorlab::ipc::DdsReader reader(participant, &rotorlab_msg_State_desc, rotorlab::ipc::kStateTopic, rotorlab::ipc::TopicQos::kState);
  std::vector<double> age_us;
  const int64_t end_ns = rotorlab::MonotonicNowNs() + static_cast<int64_t>(seconds * 1e9);
  while (rotorlab::MonotonicNowNs() < end_ns) {
    if (!reader.WaitForData(0.2)) continue;
    const int64_t now_ns = rotorlab::RealtimeNowNs();
    reader.TakeEachWithInfo<rotorlab_msg_State>([&](const rotorlab_msg_State& s, const dds_sample_info_t& info) {
      if (info.valid_data && rig == s.rig) age_us.push_back(1e-3 * static_cast<double>(now_ns - info.source_timestamp));
    });
  }
  if (age_us.empty()) {
    std::fprintf(stderr, "rotorlab-bench-state-latency: no State of rig '%s' on domain %d\n", rig.c_str(), domain);
    return 2;
  }
  std::sort(age_us.begin(), age_us.end());
  const size_t n = age_us.size();
  rotorlab::json::Writer w;
  w.BeginObject().Key("samples").Unsigned(n).Key("age_us").BeginObject();
  w.Key("p50").Number(age_us[n / 2]).Key("p99").Number(age_us[n * 99 / 100]).Key("p999").Number(age_us[n * 999 / 1000]);
  w.Key("max").Number(age_us.back()).Key("mean").Number(std::accumulate(age_us.begin(), age_us.end(), 0.0) / static_cast<double>(n));
  w.EndObject().EndObject();
  std::printf("%s\n", w.str().c_str());
  return 0;
}
