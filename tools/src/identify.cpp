// `rotorlab identify DATA... --config DEPLOYMENT --params NAME,...` (docs/identification.md): a
// thin shell around ident::Identify. It reads the recordings, prints the estimates, the fits and the
// residual tests (or --json), writes the identified values as a [<plant>.nominal] table (--out) and
// a plot of measured against simulated outputs (--plot).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "rotorlab/common/child_process.hpp"
#include "rotorlab/common/json.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/ident/estimator.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::tools {
namespace {

void WriteTest(json::Writer& w, const ident::CorrelationTest& t) {
  w.BeginObject().Key("max_abs").Number(t.max_abs).Key("bound").Number(t.bound).Key("outside").Unsigned(t.outside).Key("lags").Unsigned(t.r.size());
  w.Key("passed").Bool(t.passed).EndObject();
}

std::string Json(const ident::IdentifyResult& r) {
  json::Writer w;
  w.BeginObject().Key("parameters").BeginObject();
  for (const auto& p : r.parameters) {
    w.Key(p.name).BeginObject().Key("value").Number(p.value).Key("nominal").Number(p.nominal).Key("scale").Number(p.scale);
    w.Key("stderr").Number(p.stderr_value).Key("ci95").BeginArray().Number(p.ci95_lo).Number(p.ci95_hi).EndArray().Key("unit").String(p.unit).EndObject();
  }
  w.EndObject();
  auto fits = [&](const char* key, const std::vector<double>& values) {
    w.Key(key).BeginObject();
    for (size_t o = 0; o < values.size(); ++o) w.Key(r.outputs[o]).Number(values[o]);
    w.EndObject();
  };
  fits("fit_percent", r.fit_percent);
  fits("validation_fit_percent", r.validation_fit_percent);
  w.Key("residual_tests").BeginObject();
  for (size_t o = 0; o < r.tests.size(); ++o) {
    const auto& t = r.tests[o];
    w.Key(r.outputs[o]).BeginObject().Key("whiteness");
    WriteTest(w, t.whiteness);
    w.Key("ljung_box").BeginObject().Key("q").Number(t.ljung_box.q).Key("threshold").Number(t.ljung_box.threshold).Key("passed").Bool(t.ljung_box.passed).EndObject();
    w.Key("cross_correlation").BeginObject();
    for (size_t i = 0; i < t.cross.size(); ++i) {
      w.Key(r.inputs[i]);
      WriteTest(w, t.cross[i]);
    }
    w.EndObject().EndObject();
  }
  w.EndObject();
  w.Key("plant").String(r.plant).Key("segments").Unsigned(r.segments).Key("residuals").Unsigned(r.residuals);
  w.Key("residual_period_s").Number(r.residual_period_s).Key("iterations").Integer(r.iterations).Key("converged").Bool(r.converged);
  w.EndObject();
  return w.str();
}

void PrintTable(const ident::IdentifyResult& r) {
  std::printf("%s: %zu segments, %zu output errors (every %.3g s), %d iterations%s\n\n", r.plant.c_str(), r.segments, r.residuals, r.residual_period_s,
              r.iterations, r.converged ? "" : " (stopped before convergence)");
  std::printf("%-14s %13s %13s %8s %11s   %s\n", "parameter", "deployment", "estimate", "scale", "std. error", "95 % interval");
  for (const auto& p : r.parameters) {
    std::printf("%-14s %13.6g %13.6g %8.4f %11.3g   [%.6g, %.6g] %s\n", p.name.c_str(), p.nominal, p.value, p.scale, p.stderr_value, p.ci95_lo, p.ci95_hi,
                p.unit.c_str());
  }
  std::printf("\n%-8s %10s %12s   %-28s %s\n", "output", "fit [%]", "validation", "residual whiteness", "independence of the inputs");
  for (size_t o = 0; o < r.outputs.size(); ++o) {
    const auto& t = r.tests[o];
    char white[64], cross[160] = "";
    std::snprintf(white, sizeof white, "%s (max |r| %.3f, bound %.3f)", t.whiteness.passed && t.ljung_box.passed ? "white" : "NOT white", t.whiteness.max_abs,
                  t.whiteness.bound);
    for (size_t i = 0; i < t.cross.size(); ++i) {
      std::snprintf(cross + std::strlen(cross), sizeof cross - std::strlen(cross), "%s%s %s (%.3f)", i > 0 ? ", " : "", r.inputs[i].c_str(),
                    t.cross[i].passed ? "ok" : "CORRELATED", t.cross[i].max_abs);
    }
    char validation[32] = "-";
    if (!r.validation_fit_percent.empty()) std::snprintf(validation, sizeof validation, "%.2f", r.validation_fit_percent[o]);
    std::printf("%-8s %10.2f %12s   %-28s %s\n", r.outputs[o].c_str(), r.fit_percent[o], validation, white, cross);
  }
}

// [<plant>.nominal] with the estimates, each with its interval as a comment: a deployment includes
// it (`include = ["FILE"]`, docs/configuration.md).
void WriteToml(const std::string& path, const std::string& table, const ident::IdentifyResult& r, const std::vector<std::string>& data) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  out << "# Identified by `rotorlab identify` on " << when << " from";
  for (const auto& d : data) out << " " << d;
  out << "\n# (docs/identification.md). Fit:";
  for (size_t o = 0; o < r.outputs.size(); ++o) {
    char fit[32];
    std::snprintf(fit, sizeof fit, " %s %.2f %%", r.outputs[o].c_str(), r.fit_percent[o]);
    out << fit;
  }
  out << ".\n[" << table << ".nominal]\n";
  for (const auto& p : r.parameters) {
    char line[256];
    std::snprintf(line, sizeof line, "%s = %.10g  # ± %.3g (95 %%: %.6g … %.6g) %s; the deployment had %.6g\n", p.name.c_str(), p.value, p.stderr_value,
                  p.ci95_lo, p.ci95_hi, p.unit.c_str(), p.nominal);
    out << line;
  }
}

// Measured against simulated outputs, one panel per output, estimation and validation runs after
// one another on a common time axis of their own.
bool WritePlot(const std::string& png, const ident::IdentifyResult& r) {
  const std::string base = png.size() > 4 && png.substr(png.size() - 4) == ".png" ? png.substr(0, png.size() - 4) : png;
  const std::string data = base + ".dat", script = base + ".gp";
  std::ofstream d(data);
  for (const auto* runs : {&r.estimation, &r.validation}) {
    for (const auto& s : *runs) {
      d << "# " << s.path << (runs == &r.validation ? " (validation)" : " (estimation)") << "\n";
      for (size_t k = 0; k < s.t_s.size(); ++k) {
        d << s.t_s[k];
        for (size_t o = 0; o < s.measured.size(); ++o) d << ' ' << s.measured[o][k] << ' ' << s.simulated[o][k];
        d << '\n';
      }
      d << "\n\n";
    }
  }
  d.close();
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 1100," << 300 * r.outputs.size() + 60 << " font 'sans,10'\nset output '" << png << "'\n";
  gp << "set multiplot layout " << r.outputs.size() << ",1 title 'rotorlab identify: measured against simulated (each segment from its estimated state)'\n";
  gp << "set grid\nset key outside right\nset xlabel 't [s]'\n";
  const size_t blocks = r.estimation.size() + r.validation.size();
  for (size_t o = 0; o < r.outputs.size(); ++o) {
    char fit[96];
    std::snprintf(fit, sizeof fit, "%s: fit %.2f %%", r.outputs[o].c_str(), r.fit_percent[o]);
    gp << "set title '" << fit << "'\nplot ";
    for (size_t b = 0; b < blocks; ++b) {
      const bool val = b >= r.estimation.size();
      gp << (b > 0 ? ", " : "") << "'" << data << "' index " << b << " u 1:" << 2 + 2 * o << " w l lw 1 lc rgb '" << (val ? "#888888" : "#1f77b4") << "' t '"
         << (b == 0 ? "measured" : b == r.estimation.size() ? "measured (validation)" : "") << "', '" << data << "' index " << b << " u 1:" << 3 + 2 * o
         << " w l lw 1.5 lc rgb '" << (val ? "#2ca02c" : "#d62728") << "' t '" << (b == 0 ? "simulated" : b == r.estimation.size() ? "simulated (validation)" : "")
         << "'";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  gp.close();
  ChildProcess gnuplot({"gnuplot", script}, base + ".gnuplot.out", base + ".gnuplot.log");
  const int rc = gnuplot.WaitFor(120.0).value_or(-1);
  if (rc != 0) std::fprintf(stderr, "rotorlab identify: gnuplot failed (exit %d): %s\n", rc, gnuplot.Stderr().c_str());
  return rc == 0;
}

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at <= list.size()) {
    const size_t comma = list.find(',', at);
    const std::string item = list.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

}  // namespace

int RunIdentify(const IdentifyOptions& options) {
  config::Deployment deployment;
  std::vector<ident::Recording> estimation, validation;
  ident::EstimatorOptions est;
  try {
    deployment = config::LoadDeployment(options.config);
    const auto plant = plants::MakeDeploymentPlant(deployment);
    (void)ident::EstimableParameters(deployment);  // a plant without a model is refused before its files are read
    for (const auto* list : {&options.data, &options.validate}) {
      for (const auto& path : *list) {
        (list == &options.data ? estimation : validation).push_back(ident::ReadRecording(path, plant->input_names(), plant->output_names()));
      }
    }
    est.parameters = Split(options.params);
    est.segment_s = options.segment_s;
    est.scale_min = options.scale_min;
    est.scale_max = options.scale_max;
    est.progress = !options.json && !options.quiet;
    if (!(est.scale_min > 0.0 && est.scale_min < 1.0 && est.scale_max > 1.0)) {
      throw std::invalid_argument("--scale-bounds: expected LO,HI with 0 < LO < 1 < HI");
    }
  } catch (const std::exception& e) {  // a refused deployment (ConfigError), a plant without a model, a file, a bound
    std::fprintf(stderr, "rotorlab identify: %s\n", e.what());
    return 2;
  }
  ident::IdentifyResult result;
  try {
    result = ident::Identify(deployment, estimation, validation, est);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rotorlab identify: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorlab identify: %s\n", e.what());
    return 1;
  }
  if (options.json) {
    std::printf("%s\n", Json(result).c_str());
  } else {
    PrintTable(result);
  }
  if (!options.out.empty()) {
    WriteToml(options.out, deployment.plant.table, result, options.data);
    if (!options.json) std::printf("\nwrote %s: include it in a deployment (include = [\"%s\"])\n", options.out.c_str(), options.out.c_str());
  }
  if (!options.plot.empty() && !WritePlot(options.plot, result)) return 1;
  return 0;
}

}  // namespace rotorlab::tools
