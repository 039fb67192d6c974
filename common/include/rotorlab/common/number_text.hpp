#pragma once
// A double as text that reads back as the same double: the bytes of printf's "%.17g" (the
// documented --json outputs, data.csv, runs.csv, record CSVs and the MCAP State table all print
// numbers so), through std::to_chars, without printf's format parsing and locale.
// Not realtime-safe (strings).

#include <string>

namespace rotorlab {

/// "0.10000000000000001", "1e-05", "nan", "-inf": as "%.17g".
std::string ExactText(double value);
/// The same, appended to `out`.
void AppendExactText(std::string& out, double value);

}  // namespace rotorlab
