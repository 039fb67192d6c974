#include "rotorlab/ident/recording.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "rotorlab/common/csv_table.hpp"
#include "rotorlab/mcap/state_table.hpp"

namespace rotorlab::ident {
namespace {

// "y_az[rad]" → "y_az"; "t[s]" → "t".
std::string Bare(const std::string& column) {
  const auto bracket = column.find('[');
  return bracket == std::string::npos ? column : column.substr(0, bracket);
}

}  // namespace

Recording ReadRecording(const std::string& path, std::span<const std::string_view> inputs, std::span<const std::string_view> outputs) {
  std::string content;
  if (mcap::IsMcap(path)) {
    content = mcap::StateCsv(mcap::Read(path));  // its State table, as `rotorlab record` writes CSV
  } else {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read");
    std::stringstream text;
    text << in.rdbuf();
    content = text.str();
  }
  // The header without units, so that both formats are read by name.
  const auto eol = content.find('\n');
  if (eol == std::string::npos) throw std::runtime_error(path + ": no rows");
  std::string header;
  std::istringstream cols(content.substr(0, eol));
  for (std::string c; std::getline(cols, c, ',');) header += (header.empty() ? "" : ",") + Bare(c);
  const CsvTable table = ParseCsv(header + content.substr(eol), {});
  auto column = [&](const std::string& name) -> size_t {
    for (size_t i = 0; i < table.columns.size(); ++i) {
      if (table.columns[i] == name) return i;
    }
    std::string known;
    for (const auto& c : table.columns) known += (known.empty() ? "" : ", ") + c;
    throw std::runtime_error(path + ": no column " + name + " (it has " + known + "); is it a recording of this deployment's plant?");
  };
  const size_t t_col = [&] {
    for (const char* name : {"t_s", "t"}) {
      for (size_t i = 0; i < table.columns.size(); ++i) {
        if (table.columns[i] == name) return i;
      }
    }
    return column("t_s");
  }();
  Recording r;
  r.path = path;
  std::vector<size_t> u_cols, y_cols;
  for (auto name : inputs) u_cols.push_back(column("u_" + std::string(name)));
  for (auto name : outputs) y_cols.push_back(column("y_" + std::string(name)));
  r.u.assign(u_cols.size(), {});
  r.y.assign(y_cols.size(), {});
  std::vector<size_t> r_cols;
  for (auto name : outputs) {
    const auto it = std::find(table.columns.begin(), table.columns.end(), "r_" + std::string(name));
    if (it != table.columns.end()) r_cols.push_back(static_cast<size_t>(it - table.columns.begin()));
  }
  if (r_cols.size() != y_cols.size()) r_cols.clear();
  r.r.assign(r_cols.size(), {});
  for (const auto& row : table.rows) {
    r.t_s.push_back(row[t_col]);
    for (size_t i = 0; i < u_cols.size(); ++i) r.u[i].push_back(row[u_cols[i]]);
    for (size_t i = 0; i < y_cols.size(); ++i) r.y[i].push_back(row[y_cols[i]]);
    for (size_t i = 0; i < r_cols.size(); ++i) r.r[i].push_back(row[r_cols[i]]);
  }
  if (r.samples() < 100) throw std::runtime_error(path + ": " + std::to_string(r.samples()) + " rows; identification needs at least 100");
  r.period_s = (r.t_s.back() - r.t_s.front()) / static_cast<double>(r.samples() - 1);
  for (size_t k = 1; k < r.samples(); ++k) {
    const double step = r.t_s[k] - r.t_s[k - 1];
    if (std::abs(step - r.period_s) > 0.25 * r.period_s) {
      throw std::runtime_error(path + ": row " + std::to_string(k + 2) + " is " + std::to_string(step) + " s after the one before, the run's period is " +
                               std::to_string(r.period_s) + " s: samples are missing (record with telemetry.state_decimation = 1, or use an experiment's data.csv)");
    }
    for (const auto* series : {&r.u, &r.y}) {
      for (const auto& s : *series) {
        if (!std::isfinite(s[k])) throw std::runtime_error(path + ": row " + std::to_string(k + 2) + " has a value that is not a number");
      }
    }
  }
  return r;
}

}  // namespace rotorlab::ident
