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
void DrawChart(const std::deque<Trace>& trace, double window_s, const std::vector<std::string>& names, std::string& out) {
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
  std::snprintf(label, sizeof label, "%7s +", "");
  out += label + std::string(kCols, '-') + "\n";
  char axis[256];
  std::snprintf(axis, sizeof axis, "         %-8.1f s%*s%8.1f s\n", t_end - window_s, kCols - 20, "", t_end);
  out += axis;
  // append, not "y" + std::to_string(i): GCC 12 at -O3 warns about that operator+ (-Wrestrict, bug 105329).
  auto name = [&](size_t i) { return i < names.size() ? names[i] : std::string("y").append(std::to_string(i)); };
  out += "         a = " + name(0) + ", e = " + name(1) + ", '.' / ':' = their references\n";
}

}  // namespace

int RunMonitor(const ConnectOptions& connect, const MonitorOptions& opts) {
  Connection c = Connect(connect);
  ipc::DdsReader state(*c.participant, &rotorlab_msg_State_desc, ipc::kStateTopic, ipc::TopicQos::kState);
  RigWatch watch(c);
  InstallTerminationHandler();

  const bool live = !opts.json && isatty(STDOUT_FILENO) != 0;
  const auto started = std::chrono::steady_clock::now();
  auto last_sample_at = started;
  auto last_draw = started - std::chrono::seconds(1);
  uint64_t printed = 0, received = 0, lost = 0, last_cycle = 0;
  uint64_t decimation = 0;  // from Status when it says; else the smallest cycle step seen
  bool decimation_known = false;
  StateSample latest;
  bool have_latest = false;
  rotorlab_msg_Status st{};
  bool have_status = false;
  std::string lost_banner;  // non-empty while the rig is lost
  std::vector<std::string> y_names, u_names;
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
    for (const auto& change : watch.Poll([&](const rotorlab_msg_Status& m) {
           st = m;
           have_status = true;
           if (m.state_decimation > 0) {
             decimation = m.state_decimation;
             decimation_known = true;
           }
           y_names = SplitLabels(m.outputs);
           u_names = SplitLabels(m.inputs);
         })) {
      // Reported at once, on stderr, in every mode: a script following --json sees it too.
      if (change.kind == RigWatch::Change::kLost) {
        char text[256];
        std::snprintf(text, sizeof text, "rig '%s' LOST: %s (last Status %.2f s ago)", change.rig.c_str(), change.why.c_str(), change.silent_s);
        lost_banner = text;
        std::fprintf(stderr, "rotorlab monitor: %s\n", text);
      } else {
        lost_banner.clear();
        std::fprintf(stderr, "rotorlab monitor: rig '%s' is back\n", change.rig.c_str());
      }
    }
    bool done = false;
    state.TakeEach<rotorlab_msg_State>([&](const rotorlab_msg_State& m) {
      if (done || (!c.rig_filter.empty() && c.rig_filter != m.rig)) return;
      StateSample s = Decode(m);
      if (received > 0 && s.cycle > last_cycle) {
        const uint64_t step = s.cycle - last_cycle;
        if (!decimation_known && (decimation == 0 || step < decimation)) decimation = step;
        if (decimation > 0) lost += step / decimation - 1;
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
    auto name = [](const std::vector<std::string>& names, const char* prefix, size_t i) { return i < names.size() ? names[i] : prefix + std::to_string(i); };
    const std::string safety = have_status ? st.safety : "?";
    char line[512];
    if (live) {
      std::string screen = "\033[H\033[2J";
      if (!lost_banner.empty()) screen += "\033[1;31m  " + lost_banner + "\033[0m\n";
      std::snprintf(line, sizeof line, "rotorlab monitor  rig %s  controller %s  mode %s  safety %s\n", s.rig.c_str(), s.controller.c_str(),
                    have_status ? st.mode : "?", safety.c_str());
      screen += line;
      if (have_status) {
        std::snprintf(line, sizeof line, "params v%llu  swaps %llu (%llu rolled back)%s%s%s%s\n", static_cast<unsigned long long>(st.param_version),
                      static_cast<unsigned long long>(st.swaps), static_cast<unsigned long long>(st.rollbacks), st.candidate[0] ? "  in shadow: " : "",
                      st.candidate, st.fault[0] ? "  last fault: " : "", st.fault);
        screen += line;
      }
      std::snprintf(line, sizeof line, "t = %.2f s  cycle %llu  State received %llu, lost %llu\n\n", s.t, static_cast<unsigned long long>(s.cycle),
                    static_cast<unsigned long long>(received), static_cast<unsigned long long>(lost));
      screen += line;
      screen += "  output           measured     reference    error\n";
      for (size_t i = 0; i < s.y.size(); ++i) {
        std::snprintf(line, sizeof line, "  %-14s %+11.4f  %+11.4f  %+11.4f\n", name(y_names, "y", i).c_str(), at(s.y, i), at(s.r, i), at(s.r, i) - at(s.y, i));
        screen += line;
      }
      screen += "  input\n";
      for (size_t i = 0; i < s.u.size(); ++i) {
        std::snprintf(line, sizeof line, "  %-22s %+9.4f\n", name(u_names, "u", i).c_str(), at(s.u, i));
        screen += line;
      }
      screen += "\n";
      DrawChart(trace, kWindowS, y_names, screen);
      if (have_status) {
        std::snprintf(line, sizeof line,
                      "\n  timing [us]   wake p99 %.1f max %.1f   cycle p99 %.1f max %.1f   controller p99 %.1f\n"
                      "  overruns %llu  missed %llu  stale cycles %llu  telemetry dropped %llu  events %llu\n",
                      st.timing.wake_latency_us.p99, st.timing.wake_latency_us.max, st.timing.cycle_time_us.p99, st.timing.cycle_time_us.max,
                      st.timing.controller_time_us.p99, static_cast<unsigned long long>(st.timing.overruns),
                      static_cast<unsigned long long>(st.timing.missed), static_cast<unsigned long long>(st.stale_cycles),
                      static_cast<unsigned long long>(st.telemetry_dropped), static_cast<unsigned long long>(st.events));
        screen += line;
        screen += std::string("  RT: ") + st.rt + "\n";
      }
      screen += "  Ctrl-C to quit\n";
      std::fputs(screen.c_str(), stdout);
    } else {
      std::string text = "t=" + std::to_string(s.t) + " s cycle=" + std::to_string(s.cycle);
      for (size_t i = 0; i < s.y.size(); ++i) {
        std::snprintf(line, sizeof line, " %s=%+.4f(r %+.3f)", name(y_names, "y", i).c_str(), at(s.y, i), at(s.r, i));
        text += line;
      }
      for (size_t i = 0; i < s.u.size(); ++i) {
        std::snprintf(line, sizeof line, " %s=%+.4f", name(u_names, "u", i).c_str(), at(s.u, i));
        text += line;
      }
      text += " " + s.controller + " safety=" + safety + (lost_banner.empty() ? "" : " LOST") + "\n";
      std::fputs(text.c_str(), stdout);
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
