#pragma once
// Reading the project's CSV files (rotorlab-sim --log, rotorlab experiment's data.csv) by column
// name rather than by position. Not realtime-safe; throws on a malformed file.
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rotorlab {

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< every cell as a number (NaN if it is text)
  std::vector<std::vector<std::string>> text;  ///< per row, the cells of the columns named as text

  /// The index of a column ("t_s", "y_el", "u_main", "x_z", …). @throws std::out_of_range.
  [[nodiscard]] size_t Column(const std::string& name) const {
    for (size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return i;
    }
    throw std::out_of_range("no column " + name + " in the CSV file");
  }
  [[nodiscard]] double At(size_t row, const std::string& name) const { return rows.at(row).at(Column(name)); }
};

/// `text_columns`: columns kept as strings in `text` (e.g. "controller"), in that order.
inline CsvTable ParseCsv(const std::string& content, const std::vector<std::string>& text_columns = {}) {
  CsvTable t;
  std::istringstream lines(content);
  std::string line;
  if (!std::getline(lines, line)) return t;
  std::istringstream header(line);
  for (std::string c; std::getline(header, c, ',');) t.columns.push_back(c);
  std::vector<size_t> text_index;
  for (const auto& name : text_columns) text_index.push_back(t.Column(name));
  while (std::getline(lines, line)) {
    std::vector<double> row;
    std::vector<std::string> labels(text_index.size());
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) {
      for (size_t k = 0; k < text_index.size(); ++k) {
        if (text_index[k] == row.size()) labels[k] = c;
      }
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);  // reads "nan"
      row.push_back(end != c.c_str() && *end == '\0' ? v : std::numeric_limits<double>::quiet_NaN());
    }
    if (row.size() != t.columns.size()) throw std::runtime_error("CSV: a row of " + std::to_string(row.size()) + " cells under " + std::to_string(t.columns.size()) + " columns");
    t.rows.push_back(std::move(row));
    if (!text_index.empty()) t.text.push_back(std::move(labels));
  }
  return t;
}

inline CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& text_columns = {}) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream s;
  s << in.rdbuf();
  return ParseCsv(s.str(), text_columns);
}

}  // namespace rotorlab
