#include "rotorlab/common/json.hpp"

#include "rotorlab/common/number_text.hpp"

#include <cmath>
#include <cstdio>

namespace rotorlab::json {

std::string Quote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('"');
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
  return out;
}

void Writer::Separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_in_scope_.empty()) {
    if (!first_in_scope_.back()) out_.push_back(',');
    first_in_scope_.back() = false;
  }
}

Writer& Writer::BeginObject() {
  Separate();
  out_.push_back('{');
  first_in_scope_.push_back(true);
  return *this;
}
Writer& Writer::EndObject() {
  out_.push_back('}');
  first_in_scope_.pop_back();
  return *this;
}
Writer& Writer::BeginArray() {
  Separate();
  out_.push_back('[');
  first_in_scope_.push_back(true);
  return *this;
}
Writer& Writer::EndArray() {
  out_.push_back(']');
  first_in_scope_.pop_back();
  return *this;
}
Writer& Writer::Key(std::string_view key) {
  Separate();
  out_ += Quote(key);
  out_.push_back(':');
  after_key_ = true;
  return *this;
}
Writer& Writer::String(std::string_view value) {
  Separate();
  out_ += Quote(value);
  return *this;
}
Writer& Writer::Number(double value) {
  Separate();
  if (!std::isfinite(value)) {
    out_ += "null";
    return *this;
  }
  AppendExactText(out_, value);
  return *this;
}
Writer& Writer::Integer(int64_t value) {
  Separate();
  out_ += std::to_string(value);
  return *this;
}
Writer& Writer::Unsigned(uint64_t value) {
  Separate();
  out_ += std::to_string(value);
  return *this;
}
Writer& Writer::Bool(bool value) {
  Separate();
  out_ += value ? "true" : "false";
  return *this;
}
Writer& Writer::Null() {
  Separate();
  out_ += "null";
  return *this;
}
Writer& Writer::Raw(std::string_view json) {
  Separate();
  out_ += json;
  return *this;
}
Writer& Writer::Numbers(std::span<const double> values) {
  BeginArray();
  for (double v : values) Number(v);
  return EndArray();
}
Writer& Writer::Matrix(std::span<const double> row_major, size_t rows, size_t cols) {
  BeginArray();
  for (size_t r = 0; r < rows; ++r) Numbers(row_major.subspan(r * cols, cols));
  return EndArray();
}

}  // namespace rotorlab::json
