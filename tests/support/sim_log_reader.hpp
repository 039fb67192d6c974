#pragma once
// Reading rotorlab-sim's --log CSV (docs/simulator.md) in tests, by column name rather than by
// position. Test support; throws on a malformed file.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "child_process.hpp"

namespace rotorlab::testing {

struct SimLogTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  /// The index of a column ("t_s", "y_el", "u_main", "x_z", …). @throws std::out_of_range.
  [[nodiscard]] size_t Column(const std::string& name) const {
    for (size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return i;
    }
    throw std::out_of_range("no column " + name + " in the simulator log");
  }
  [[nodiscard]] double At(size_t row, const std::string& name) const { return rows.at(row).at(Column(name)); }
};

inline SimLogTable ParseSimLog(const std::string& text) {
  SimLogTable t;
  std::istringstream lines(text);
  std::string line;
  if (!std::getline(lines, line)) return t;
  std::istringstream header(line);
  for (std::string c; std::getline(header, c, ',');) t.columns.push_back(c);
  while (std::getline(lines, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) row.push_back(std::stod(c));  // stod reads "nan"
    if (row.size() != t.columns.size()) throw std::runtime_error("simulator log: a row of " + std::to_string(row.size()) + " cells");
    t.rows.push_back(std::move(row));
  }
  return t;
}

inline SimLogTable ReadSimLog(const std::string& path) { return ParseSimLog(ChildProcess::ReadFile(path)); }

}  // namespace rotorlab::testing
