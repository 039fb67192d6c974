// Plots of a rotorlab CSV (an experiment's data.csv, or a `rotorlab record` file): a gnuplot
// script next to the PNGs (so that it can be re-run and tweaked), outputs.png with each output
// against its reference (and the true output, when the file has one) and inputs.png. The columns
// are found by their names: y_NAME, r_NAME, u_NAME, y_true_NAME, optionally with a unit, y_az[rad].
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rotorlab/common/child_process.hpp"

namespace rotorlab::tools {

std::string GnuplotQuoted(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out;
}

bool RunGnuplot(const std::string& script, const std::string& dir) {
  ChildProcess gnuplot({"gnuplot", script}, dir + "/plot.out", dir + "/plot.log");
  const int rc = gnuplot.WaitFor(120.0).value_or(-1);
  if (rc != 0) {
    std::fprintf(stderr, "rotorlab: gnuplot failed (exit %d; is gnuplot-nox installed? scripts/install-deps.sh installs it): %s\n", rc,
                 gnuplot.Stderr().c_str());
    return false;
  }
  return true;
}

namespace {

struct Column {
  std::string name, unit;
  size_t index;  // 1-based, for gnuplot
};

/// The channels of one prefix ("y_", "r_", "u_", "y_true_"), in file order.
std::vector<Column> Channels(const std::vector<std::string>& header, const std::string& prefix) {
  std::vector<Column> out;
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string& h = header[i];
    if (h.rfind(prefix, 0) != 0) continue;
    if (prefix == "y_" && h.rfind("y_true_", 0) == 0) continue;
    std::string rest = h.substr(prefix.size()), unit;
    const auto bracket = rest.find('[');
    if (bracket != std::string::npos) {
      unit = rest.substr(bracket + 1, rest.size() - bracket - 2);
      rest = rest.substr(0, bracket);
    }
    out.push_back({rest, unit, i + 1});
  }
  return out;
}

const Column* Find(const std::vector<Column>& list, const std::string& name) {
  for (const auto& c : list) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

}  // namespace

bool WritePlots(const std::string& csv, const std::string& dir, const std::string& title, const std::vector<std::pair<double, std::string>>& changes) {
  std::ifstream in(csv);
  std::string line;
  if (!in || !std::getline(in, line)) {
    std::fprintf(stderr, "rotorlab: cannot read %s\n", csv.c_str());
    return false;
  }
  std::vector<std::string> header;
  std::istringstream cells(line);
  for (std::string c; std::getline(cells, c, ',');) header.push_back(c);
  const auto ys = Channels(header, "y_"), rs = Channels(header, "r_"), us = Channels(header, "u_"), trues = Channels(header, "y_true_");
  if (ys.empty() || us.empty()) {
    std::fprintf(stderr, "rotorlab: %s has no y_* and u_* columns to plot\n", csv.c_str());
    return false;
  }
  std::ostringstream gp;
  gp << "# gnuplot " << dir << "/plot.gp  (written by rotorlab)\n"
     << "set datafile separator ','\nset grid\nset key top right\nset xlabel 't [s]'\nset autoscale xfix\n";
  for (const auto& [t, name] : changes) {
    gp << "set arrow from " << t << ", graph 0 to " << t << ", graph 1 nohead dashtype 3 linecolor rgb '#888888'\n"
       << "set label '" << GnuplotQuoted(name) << "' at " << t << ", graph 0.95 offset 0.5,0 font ',8' textcolor rgb '#666666'\n";
  }
  auto multiplot = [&](const char* file, const std::string& what, size_t rows) {
    gp << "set terminal pngcairo size 1100," << 170 + 230 * rows << " font 'sans,10'\n"
       << "set output '" << GnuplotQuoted(dir) << "/" << file << "'\n"
       << "set multiplot layout " << rows << ",1 title '" << GnuplotQuoted(title) << ": " << what << "'\n";
  };
  // `every ::1` skips the header. With a true output the measured one is drawn thin and grey under it.
  multiplot("outputs.png", "outputs and references", ys.size());
  for (const auto& y : ys) {
    const Column* r = Find(rs, y.name);
    const Column* truth = Find(trues, y.name);
    gp << "set ylabel '" << GnuplotQuoted(y.name) << (y.unit.empty() ? "" : " [" + y.unit + "]") << "'\n";
    if (truth != nullptr) {
      gp << "plot '" << GnuplotQuoted(csv) << "' every ::1 using 1:" << y.index << " with lines linewidth 0.5 linecolor rgb '#b0b0b0' title 'measured', \\\n"
         << "     '' every ::1 using 1:" << truth->index << " with lines linewidth 1.5 linecolor rgb '#1f77b4' title '" << GnuplotQuoted(y.name) << "'";
    } else {
      gp << "plot '" << GnuplotQuoted(csv) << "' every ::1 using 1:" << y.index << " with lines linewidth 1.5 linecolor rgb '#1f77b4' title '" << GnuplotQuoted(y.name) << "'";
    }
    if (r != nullptr) gp << ", \\\n     '' every ::1 using 1:" << r->index << " with lines dashtype 2 linewidth 1.5 linecolor rgb '#d62728' title 'reference'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  multiplot("inputs.png", us.front().unit.empty() ? std::string("inputs") : "inputs [" + us.front().unit + "]", us.size());
  for (const auto& u : us) {
    gp << "set ylabel '" << GnuplotQuoted(u.name) << "'\n"
       << "plot '" << GnuplotQuoted(csv) << "' every ::1 using 1:" << u.index << " with lines linewidth 1.2 title 'u " << GnuplotQuoted(u.name) << "'\n";
  }
  gp << "unset multiplot\n";
  const std::string script = dir + "/plot.gp";
  std::ofstream(script) << gp.str();
  return RunGnuplot(script, dir);
}

}  // namespace rotorlab::tools
