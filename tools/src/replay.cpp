// `rotorlab replay RECORDING --config DEPLOYMENT --controller NAME [--out DIR] [--json]`
// (docs/experiments.md "Replay"): a recorded run's measurements and references through another
// controller of the deployment, open loop, in the in-process engine (engine/inproc_run.hpp), a cycle
// per row; what it would have commanded beside what was commanded: DIR/replay.csv, DIR/replay.png
// and the largest difference per input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "rotorlab/common/number_text.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/engine/inproc_run.hpp"
#include "rotorlab/ident/recording.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::tools {

int RunReplayCommand(const ReplayOptions& options) {
  const config::Deployment d = config::LoadDeployment(options.config);
  const auto plant = plants::MakeDeploymentPlant(d);
  if (d.FindController(options.controller) == nullptr) {
    std::string known;
    for (const auto& c : d.controllers) known += (known.empty() ? "" : ", ") + c.name;
    std::fprintf(stderr, "rotorlab replay: the deployment %s has no controller '%s' (it has %s)\n", options.config.c_str(), options.controller.c_str(), known.c_str());
    return 2;
  }
  ident::Recording rec;
  try {
    rec = ident::ReadRecording(options.recording, plant->input_names(), plant->output_names());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorlab replay: %s\n", e.what());
    return 2;
  }
  const double period_s = 1.0 / d.executive.rate_hz;
  if (std::abs(rec.period_s - period_s) > 0.01 * period_s) {
    std::fprintf(stderr,
                 "rotorlab replay: %s has a row every %.6g s, the deployment's controllers run every %.6g s (executive.rate_hz = %g): a replay is a "
                 "cycle per row (record every cycle: telemetry.state_decimation = 1)\n",
                 options.recording.c_str(), rec.period_s, period_s, d.executive.rate_hz);
    return 2;
  }
  engine::ReplayInput in;
  in.t_s = rec.t_s;
  in.y = rec.y;
  in.r = rec.r;
  const size_t n_u = plant->num_inputs();
  std::vector<std::vector<double>> replayed(n_u);
  std::vector<uint8_t> safe;
  const engine::InprocOutcome outcome = engine::RunReplay(d, options.controller, in, [&](const daemon::TelemetryRecord& r, const char*) {
    for (size_t i = 0; i < n_u; ++i) replayed[i].push_back(r.u[i]);
    safe.push_back(r.safety == daemon::Safety::kOk ? 0 : 1);
  });
  const size_t rows = std::min(rec.samples(), safe.size());

  const std::string dir = options.out_dir.empty() ? (std::filesystem::path(options.recording).parent_path() / ("replay-" + options.controller)).string() : options.out_dir;
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir + "/replay.csv");
    out << "t_s";
    for (auto n : plant->output_names()) out << ",y_" << n;
    if (!rec.r.empty()) {
      for (auto n : plant->output_names()) out << ",r_" << n;
    }
    for (auto n : plant->input_names()) out << ",u_" << n;
    for (auto n : plant->input_names()) out << ",u_replay_" << n;
    out << ",replay_safe_output\n";
    for (size_t k = 0; k < rows; ++k) {
      out << ExactText(rec.t_s[k]);
      for (const auto& y : rec.y) out << "," << ExactText(y[k]);
      for (const auto& r : rec.r) out << "," << ExactText(r[k]);
      for (const auto& u : rec.u) out << "," << ExactText(u[k]);
      for (const auto& u : replayed) out << "," << ExactText(u[k]);
      out << "," << static_cast<int>(safe[k]) << "\n";
    }
  }
  // The largest difference per input, and the RMS.
  json::Writer w;
  w.BeginObject().Key("recording").String(options.recording).Key("controller").String(options.controller).Key("rows").Unsigned(rows);
  uint64_t safe_rows = 0;
  for (size_t k = 0; k < rows; ++k) safe_rows += safe[k];
  w.Key("safe_output_rows").Unsigned(safe_rows).Key("inputs").BeginObject();
  std::ostringstream text;
  for (size_t i = 0; i < n_u; ++i) {
    double worst = 0.0, at = rows > 0 ? rec.t_s[0] : 0.0, ss = 0.0;
    for (size_t k = 0; k < rows; ++k) {
      const double diff = replayed[i][k] - rec.u[i][k];
      ss += diff * diff;
      if (std::abs(diff) > worst) {
        worst = std::abs(diff);
        at = rec.t_s[k];
      }
    }
    const double rms = rows > 0 ? std::sqrt(ss / static_cast<double>(rows)) : 0.0;
    const std::string name(plant->input_names()[i]);
    w.Key(name).BeginObject().Key("max_abs_diff").Number(worst).Key("at_t_s").Number(at).Key("rms_diff").Number(rms).EndObject();
    text << "  u_" << name << ": largest difference " << worst << " at t = " << at << " s, RMS " << rms << "\n";
  }
  w.EndObject().Key("out").String(dir).EndObject();
  for (const auto& line : outcome.log) text << "  (the replayed controller) " << line << "\n";

  // Recorded against replayed, one panel per input.
  std::ostringstream gp;
  const std::string csv = GnuplotQuoted(dir + "/replay.csv");
  gp << "set datafile separator ','\nset grid\nset key below\nset xlabel 't [s]'\nset autoscale xfix\n"
     << "set terminal pngcairo size 1100," << 170 + 230 * n_u << " font 'sans,10' noenhanced\nset output '" << GnuplotQuoted(dir) << "/replay.png'\n"
     << "set multiplot layout " << n_u << ",1 title '" << GnuplotQuoted(options.recording) << " replayed through " << GnuplotQuoted(options.controller) << "'\n";
  const size_t first_u = 2 + plant->num_outputs() * (rec.r.empty() ? 1 : 2);
  for (size_t i = 0; i < n_u; ++i) {
    gp << "set ylabel 'u " << GnuplotQuoted(std::string(plant->input_names()[i])) << "'\nplot '" << csv << "' every ::1 using 1:" << first_u + i
       << " with lines linewidth 1.2 linecolor rgb '#7f7f7f' title 'recorded', '' every ::1 using 1:" << first_u + n_u + i
       << " with lines linewidth 1.2 linecolor rgb '#d62728' title '" << GnuplotQuoted(options.controller) << " (replayed)'\n";
  }
  gp << "unset multiplot\n";
  std::ofstream(dir + "/plot.gp") << gp.str();
  const bool plotted = options.plots && RunGnuplot(dir + "/plot.gp", dir);

  if (options.json) {
    std::printf("%s\n", w.str().c_str());
  } else {
    std::printf("%s: %zu rows through '%s' (%llu at the safe output); wrote %s/replay.csv%s\n%s", options.recording.c_str(), rows, options.controller.c_str(),
                static_cast<unsigned long long>(safe_rows), dir.c_str(), plotted ? ", replay.png" : "", text.str().c_str());
  }
  return 0;
}

}  // namespace rotorlab::tools
