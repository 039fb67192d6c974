#pragma once
// Reading rotorlab-sim's --log CSV (docs/simulator.md) in tests, by column name
// (common/csv_table.hpp). Test support; throws on a malformed file.
#include "rotorlab/common/csv_table.hpp"

namespace rotorlab::testing {

using SimLogTable = rotorlab::CsvTable;
inline SimLogTable ParseSimLog(const std::string& text) { return rotorlab::ParseCsv(text); }
inline SimLogTable ReadSimLog(const std::string& path) { return rotorlab::ReadCsv(path); }

}  // namespace rotorlab::testing
