#include "rotorlab/common/number_text.hpp"

#include <charconv>

namespace rotorlab {

void AppendExactText(std::string& out, double value) {
  // std::to_chars with a precision prints what printf's %.17g prints (bench/json_writer: the State
  // line in a third of snprintf's time; common_unit_tests compares the bytes).
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 17).ptr;
  out.append(buf, static_cast<size_t>(end - buf));
}

std::string ExactText(double value) {
  std::string out;
  AppendExactText(out, value);
  return out;
}

}  // namespace rotorlab
