#pragma once
// A minimal JSON writer for the CLI's --json outputs (a documented interface: see docs/cli.md).
// Not realtime-safe (builds a std::string). Numbers are printed with 17 significant digits so that
// a double round-trips; non-finite numbers become null, since JSON has no NaN.
// Why not nlohmann::json, which the project parses with: it prints the shortest text that reads
// back (0.1, not 0.10000000000000001), so every documented output would change its bytes, and it
// takes 1.6x the time for a State line (bench/json_writer, docs/performance.md "JSON"). New
// messages without such a history (the Foxglove protocol's, the MCAP command audit) use nlohmann.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rotorlab::json {

class Writer {
 public:
  Writer& BeginObject();
  Writer& EndObject();
  Writer& BeginArray();
  Writer& EndArray();
  Writer& Key(std::string_view key);
  Writer& String(std::string_view value);
  Writer& Number(double value);
  Writer& Integer(int64_t value);
  Writer& Unsigned(uint64_t value);
  Writer& Bool(bool value);
  Writer& Null();
  /// A value that is already JSON text (the caller vouches for it).
  Writer& Raw(std::string_view json);
  Writer& Numbers(std::span<const double> values);
  /// A row-major matrix as an array of rows.
  Writer& Matrix(std::span<const double> row_major, size_t rows, size_t cols);

  [[nodiscard]] const std::string& str() const noexcept { return out_; }

 private:
  void Separate();
  std::string out_;
  std::vector<bool> first_in_scope_;
  bool after_key_ = false;
};

/// JSON string escaping (quotes included).
std::string Quote(std::string_view s);

}  // namespace rotorlab::json
