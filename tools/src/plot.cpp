// The plots of an experiment: a gnuplot script next to the data (so that it can be re-run and
// tweaked) and its two PNGs.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "rotorlab/common/child_process.hpp"

namespace rotorlab::tools {
namespace {

std::string Escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out;
}

}  // namespace

bool WritePlots(const std::string& csv, const std::string& dir, const std::string& title, const plants::Plant& plant,
                const std::vector<std::pair<double, std::string>>& changes) {
  const size_t n_y = plant.num_outputs(), n_u = plant.num_inputs();
  std::ostringstream gp;
  gp << "# gnuplot " << dir << "/plot.gp  (written by rotorlab experiment)\n"
     << "set datafile separator ','\nset grid\nset key top right\nset xlabel 't [s]'\nset autoscale xfix\n";
  for (const auto& [t, name] : changes) {
    gp << "set arrow from " << t << ", graph 0 to " << t << ", graph 1 nohead dashtype 3 linecolor rgb '#888888'\n"
       << "set label '" << Escaped(name) << "' at " << t << ", graph 0.95 offset 0.5,0 font ',8' textcolor rgb '#666666'\n";
  }
  auto multiplot = [&](const char* file, const char* what, size_t rows) {
    gp << "set terminal pngcairo size 1100," << 170 + 230 * rows << " font 'sans,10'\n"
       << "set output '" << Escaped(dir) << "/" << file << "'\n"
       << "set multiplot layout " << rows << ",1 title '" << Escaped(title) << ": " << what << "'\n";
  };
  // data.csv columns: 1 t_s, 2 cycle, then y_*, r_*, u_*, controller, y_true_* (every ::1 skips
  // the header). The measured output is drawn thin and grey under the true one: noise shows.
  const size_t true_col = 3 + 2 * n_y + n_u + 1;
  multiplot("outputs.png", "outputs and references", n_y);
  for (size_t i = 0; i < n_y; ++i) {
    const std::string name(plant.output_names()[i]);
    gp << "set ylabel '" << name << "'\n"
       << "plot '" << Escaped(csv) << "' every ::1 using 1:" << 3 + i << " with lines linewidth 0.5 linecolor rgb '#b0b0b0' title 'measured', \\\n"
       << "     '' every ::1 using 1:" << true_col + i << " with lines linewidth 1.5 linecolor rgb '#1f77b4' title '" << name << "', \\\n"
       << "     '' every ::1 using 1:" << 3 + n_y + i << " with lines dashtype 2 linewidth 1.5 linecolor rgb '#d62728' title 'reference'\n";
  }
  gp << "unset multiplot\n";
  multiplot("inputs.png", std::string("inputs [" + std::string(plant.input_unit()) + "]").c_str(), n_u);
  for (size_t j = 0; j < n_u; ++j) {
    const std::string name(plant.input_names()[j]);
    gp << "set ylabel '" << name << "'\n"
       << "plot '" << Escaped(csv) << "' every ::1 using 1:" << 3 + 2 * n_y + j << " with lines linewidth 1.2 title 'u " << name << "'\n";
  }
  gp << "unset multiplot\n";
  const std::string script = dir + "/plot.gp";
  std::ofstream(script) << gp.str();
  ChildProcess gnuplot({"gnuplot", script}, dir + "/plot.out", dir + "/plot.log");
  const int rc = gnuplot.WaitFor(120.0).value_or(-1);
  if (rc != 0) {
    std::fprintf(stderr, "rotorlab: gnuplot failed (exit %d; is gnuplot-nox installed? scripts/install-deps.sh installs it): %s\n", rc,
                 gnuplot.Stderr().c_str());
    return false;
  }
  return true;
}

}  // namespace rotorlab::tools
