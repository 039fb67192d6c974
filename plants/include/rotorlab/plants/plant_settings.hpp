#pragma once
// Reading a plant's table of a deployment ([trms], [ce150], [quadrotor]) into its parameter
// struct: options by name, then nominal-value overrides, then uncertainty scales (issue 3: "nominal
// values plus a per-parameter scale"). Not realtime-safe: configuration time only.
// @throws SettingError naming the key ("nominal.k_v") and its line.

#include <array>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rotorlab/common/setting.hpp"

namespace rotorlab::plants {

/// A named numeric parameter of a plant, bound to its storage in a parameter struct.
struct NumberRef {
  std::string_view name;
  std::string_view unit;
  double* value;
  double min = -std::numeric_limits<double>::infinity();  ///< refused below this after nominal and scale
};

/// One numeric parameter of a model's parameter struct P as a constant table holds it: the name
/// ([<plant>.nominal], `rotorlab identify`), the unit and the member. A model whose equations are
/// templated on the scalar type reads its numbers through such a table (ValuesOf).
template <class P>
struct ParamField {
  std::string_view name;
  std::string_view unit;
  double P::*member;
};

/// The table's values in `p`, as T (double for the simulator, a Ceres Jet for the estimator), in
/// the table's order. Realtime-safe.
template <typename T, class P, size_t N>
std::array<T, N> ValuesOf(const std::array<ParamField<P>, N>& fields, const P& p) noexcept {
  std::array<T, N> values;
  for (size_t i = 0; i < N; ++i) values[i] = T(p.*fields[i].member);
  return values;
}

/// Typed access to the options of a plant table; Finish() refuses options nobody read.
class OptionReader {
 public:
  explicit OptionReader(const PlantSettings& settings) : settings_(settings) {}
  bool Bool(std::string_view key, bool fallback);
  double Number(std::string_view key, double fallback, double min, double max);
  /// [lo, hi] with min <= lo < hi <= max (a mechanical stop's range).
  std::pair<double, double> Interval(std::string_view key, std::pair<double, double> fallback, double min, double max);
  /// A number that must be one of `allowed`; `expected` says what they mean in the refusal.
  double NumberIn(std::string_view key, double fallback, std::initializer_list<double> allowed, const char* expected);
  std::string String(std::string_view key, std::string fallback, std::initializer_list<std::string_view> choices);
  /// @throws SettingError for the first option that was not read, listing the known ones.
  void Finish() const;

 private:
  const Setting* Find(std::string_view key);
  const PlantSettings& settings_;
  std::vector<std::string> read_;
};

/// Applies [<plant>.nominal] (replace a value) then [<plant>.scale] (multiply it, > 0) to the
/// parameters. Unknown names are refused with the list of known ones.
void ApplyParameterSettings(const PlantSettings& settings, std::span<const NumberRef> parameters);

}  // namespace rotorlab::plants
