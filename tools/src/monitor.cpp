// `rotorlab monitor`: a live view of one rig's State (and Status), or N State samples as JSON lines.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>

#include "commands.hpp"
#include "rotorlab/common/signals.hpp"

namespace rotorlab::tools {
namespace {

struct Trace {
  double t;
  double y[2];
  double r[2];
};

// A text strip chart of the last `window_s` seconds of the first two outputs and references.
void DrawChart(const std::deque<Trace>& trace, double window_s, std::string& out) {
  constexpr int kRows = 14, kCols = 72;
  if (trace.empty()) return;
  double lo = 1e300, hi = -1e300;
  for (const auto& s : trace) {
    for (int i = 0; i < 2; ++i) {
      lo = std::min({lo, s.y[i], s.r[i]});
      hi = std::max({hi, s.y[i], s.r[i]});
    }
  }
  const double pad = std::max(0.05, 0.1 * (hi - lo));
  lo -= pad;
  hi += pad;
  std::vector<std::string> grid(kRows, std::string(kCols, ' '));
  const double t_end = trace.back().t;
  auto put = [&](double t, double v, char c, bool overwrite) {
    const int col = static_cast<int>((t - (t_end - window_s)) / window_s * (kCols - 1));
    const int row = static_cast<int>(std::lround((hi - v) / (hi - lo) * (kRows - 1)));
    if (col < 0 || col >= kCols || row < 0 || row >= kRows) return;
    char& cell = grid[row][col];
    if (overwrite || cell == ' ') cell = c;
  };
  for (const auto& s : trace) {
    put(s.t, s.r[0], '.', false);
    put(s.t, s.r[1], ':', false);
  }
  for (const auto& s : trace) {
    put(s.t, s.y[0], 'a', true);
    put(s.t, s.y[1], 'e', true);
  }
  char label[32];
  for (int row = 0; row < kRows; ++row) {
    const double v = hi - (hi - lo) * row / (kRows - 1);
    std::snprintf(label, sizeof label, "%7.3f |", v);
    out += label + grid[row] + "\n";
  }
  std::snprintf(label, sizeof label, "%7s +", "rad");
  out += label + std::string(kCols, '-') + "\n";
  char axis[256];
  std::snprintf(axis, sizeof axis, "         %-8.1f s%*s%8.1f s\n", t_end - window_s, kCols - 20, "", t_end);
  out += axis;
  out += "         a = azimuth, e = elevation, '.' / ':' = their references\n";
}

}  // namespace

int RunMonitor(const ConnectOptions& connect, const MonitorOptions& opts) {
  Connection c = Connect(connect);
  ipc::DdsReader state(*c.participant, &rotorlab_msg_State_desc, ipc::kStateTopic, ipc::TopicQos::kState);
  ipc::DdsReader status(*c.participant, &rotorlab_msg_Status_desc, ipc::kStatusTopic, ipc::TopicQos::kStatus);
  InstallTerminationHandler();

  const bool live = !opts.json && isatty(STDOUT_FILENO) != 0;
  const auto started = std::chrono::steady_clock::now();
  auto last_sample_at = started;
  auto last_draw = started - std::chrono::seconds(1);
  uint64_t printed = 0, received = 0, lost = 0, last_cycle = 0;
  uint64_t decimation = 0;
  StateSample latest;
  bool have_latest = false;
  std::string safety = "?", rt_summary, mode = "?";
  uint64_t overruns = 0;
  std::deque<Trace> trace;
  constexpr double kWindowS = 30.0;

  while (!TerminationRequested()) {
    const auto now = std::chrono::steady_clock::now();
    if (opts.seconds > 0 && now - started >= std::chrono::duration<double>(opts.seconds)) break;
    if (now - last_sample_at > std::chrono::duration<double>(connect.timeout_s)) {
      std::fprintf(stderr, "rotorlab monitor: %s\n",
                   NoAnswerMessage(received == 0 ? "State" : "further State", c, connect.timeout_s).c_str());
      return 2;
    }
    state.WaitForData(0.1);
    bool done = false;
    state.TakeEach<rotorlab_msg_State>([&](const rotorlab_msg_State& m) {
      if (done || (!c.rig_filter.empty() && c.rig_filter != m.rig)) return;
      StateSample s = Decode(m);
      if (received > 0 && s.cycle > last_cycle) {
        const uint64_t step = s.cycle - last_cycle;
        if (decimation == 0 || step < decimation) decimation = step;
        lost += step / decimation - 1;
      }
      last_cycle = s.cycle;
      ++received;
      last_sample_at = std::chrono::steady_clock::now();
      if (opts.json) {
        std::printf("%s\n", ToJson(s).c_str());
        ++printed;
        if (opts.count > 0 && printed >= static_cast<uint64_t>(opts.count)) done = true;
      } else if (opts.count > 0 && received >= static_cast<uint64_t>(opts.count)) {
        done = true;
      }
      if (s.y.size() >= 2 && s.r.size() >= 2) trace.push_back({s.t, {s.y[0], s.y[1]}, {s.r[0], s.r[1]}});
      latest = std::move(s);
      have_latest = true;
    });
    while (!trace.empty() && trace.front().t < trace.back().t - kWindowS) trace.pop_front();
    status.TakeEach<rotorlab_msg_Status>([&](const rotorlab_msg_Status& st) {
      if (!c.rig_filter.empty() && c.rig_filter != st.rig) return;
      safety = st.safety;
      rt_summary = st.rt;
      mode = st.mode;
      overruns = st.timing.overruns;
    });
    if (opts.json) {
      std::fflush(stdout);
      if (done) break;
      continue;
    }
    if (!have_latest || now - last_draw < std::chrono::milliseconds(live ? 100 : 1000)) {
      if (done) break;
      continue;
    }
    last_draw = now;
    const auto& s = latest;
    auto at = [](const std::vector<double>& v, size_t i) { return i < v.size() ? v[i] : NAN; };
    char line[512];
    if (live) {
      std::string screen = "\033[H\033[2J";
      std::snprintf(line, sizeof line, "rotorlab monitor  rig %s  controller %s  mode %s  safety %s\n", s.rig.c_str(), s.controller.c_str(),
                    mode.c_str(), safety.c_str());
      screen += line;
      std::snprintf(line, sizeof line, "t = %.2f s  cycle %llu  State received %llu, lost %llu  overruns %llu\n\n", s.t,
                    static_cast<unsigned long long>(s.cycle), static_cast<unsigned long long>(received), static_cast<unsigned long long>(lost),
                    static_cast<unsigned long long>(overruns));
      screen += line;
      screen += "              measured     reference    error\n";
      std::snprintf(line, sizeof line, "  azimuth    %+9.4f rad %+9.4f rad %+9.4f rad\n", at(s.y, 0), at(s.r, 0), at(s.r, 0) - at(s.y, 0));
      screen += line;
      std::snprintf(line, sizeof line, "  elevation  %+9.4f rad %+9.4f rad %+9.4f rad\n", at(s.y, 1), at(s.r, 1), at(s.r, 1) - at(s.y, 1));
      screen += line;
      std::snprintf(line, sizeof line, "  inputs     main %+7.4f   tail %+7.4f   (drive units, |u| <= 1)\n\n", at(s.u, 0), at(s.u, 1));
      screen += line;
      DrawChart(trace, kWindowS, screen);
      screen += "\n  RT: " + rt_summary + "\n  Ctrl-C to quit\n";
      std::fputs(screen.c_str(), stdout);
    } else {
      std::snprintf(line, sizeof line, "t=%8.2f s cycle=%llu az=%+.4f el=%+.4f r=(%+.3f, %+.3f) u=(%+.4f, %+.4f) %s safety=%s\n", s.t,
                    static_cast<unsigned long long>(s.cycle), at(s.y, 0), at(s.y, 1), at(s.r, 0), at(s.r, 1), at(s.u, 0), at(s.u, 1),
                    s.controller.c_str(), safety.c_str());
      std::fputs(line, stdout);
    }
    std::fflush(stdout);
    if (done) break;
  }
  if (!opts.json) {
    std::fprintf(stderr, "rotorlab monitor: %llu State samples received, %llu lost\n", static_cast<unsigned long long>(received),
                 static_cast<unsigned long long>(lost));
  }
  return 0;
}

}  // namespace rotorlab::tools
