#pragma once
// C++ helper for writing a controller plugin: derive from rotorlab::plugin::Controller and
// export it with ROTORLAB_EXPORT_CONTROLLER. The trampolines catch every exception at the ABI
// boundary and turn it into a status and a message (docs/architecture.md §3).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotorlab/common/signal_limits.hpp"
#include "rotorlab/plugin_api.h"

static_assert(RL_MAX_SIGNALS == rotorlab::kMaxSignals, "the ABI's signal width is common/signal_limits.hpp's");

namespace rotorlab::plugin {

/// Thrown by Configure() for a bad parameter; becomes RL_ERR_INVALID_PARAM.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Typed access to the configured parameters. Every key must be read, so that a typo in the
/// deployment file is refused (Finish()). Not realtime-safe.
///
/// A plugin declares each parameter once, in its schema (the rl_param_schema array it exports,
/// which `rotorlab params` shows): the one-argument accessors take the default, the range, the
/// unit and the choices from there, so the reader and the checks cannot drift from what users
/// are shown. The explicit forms remain for plugins without a schema.
/// The reserved parameter a model-based plugin declares (RL_PARAM_STRING, free text) to be given
/// the deployment's plant parameters by the host (docs/plugins.md, "The plant's parameters"): a
/// deployment cannot set it. The text is "plant=NAME;model=NAME;KEY=VALUE;...", every numeric
/// parameter of the rig's plant after its [<plant>.nominal], [<plant>.scale] and includes.
inline constexpr const char* kPlantParametersKey = "plant_parameters";

struct NamedValue {
  const char* name;
  double* value;
};

/// Sets each of `values` that `text` (kPlantParametersKey's) names, if its plant and model are
/// `plant` and `model` (the model a plugin designs on may be another one than the rig's: then it
/// keeps its own values). True if they matched. @throws ParamError for a malformed text.
inline bool ApplyPlantParameters(const std::string& text, const std::string& plant, const std::string& model, std::span<const NamedValue> values) {
  if (text.empty()) return false;
  std::string got_plant, got_model;
  std::vector<std::pair<std::string, double>> numbers;
  for (size_t start = 0; start <= text.size();) {
    const size_t semi = text.find(';', start);
    const std::string item = text.substr(start, semi == std::string::npos ? std::string::npos : semi - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw ParamError(std::string("parameter '") + kPlantParametersKey + "': malformed entry '" + item + "'");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "plant") {
      got_plant = value;
    } else if (key == "model") {
      got_model = value;
    } else {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !std::isfinite(v)) throw ParamError(std::string("parameter '") + kPlantParametersKey + "': '" + item + "' is not a number");
      numbers.emplace_back(key, v);
    }
    if (semi == std::string::npos) break;
    start = semi + 1;
  }
  if (got_plant != plant || got_model != model) return false;
  for (const NamedValue& nv : values) {
    for (const auto& [key, v] : numbers) {
      if (key == nv.name) *nv.value = v;
    }
  }
  return true;
}

class ParamSet {
 public:
  ParamSet(const rl_param* params, size_t count, std::span<const rl_param_schema> schema = {})
      : params_(params, count), used_(count, false), schema_(schema) {}

  /// The declared number `key`. @throws ParamError as Number below; std::logic_error if the
  /// schema has no number of that name (a bug of the plugin, found when it is first configured).
  double Number(const char* key) {
    const rl_param_schema& d = Declared(key, RL_PARAM_NUMBER);
    return Number(key, d.default_number, d.min, d.max, d.unit != nullptr ? d.unit : "");
  }
  /// The declared number `key` with a default that depends on other parameters.
  double Number(const char* key, double fallback) {
    const rl_param_schema& d = Declared(key, RL_PARAM_NUMBER);
    return Number(key, fallback, d.min, d.max, d.unit != nullptr ? d.unit : "");
  }
  /// The declared array `key` (its range from the schema), of length `count` (0: any ≥ 1).
  std::vector<double> Numbers(const char* key, const std::vector<double>& fallback, size_t count) {
    const rl_param_schema& d = Declared(key, RL_PARAM_NUMBERS);
    return Numbers(key, fallback, count, d.min, d.max);
  }
  /// The declared array `key` into `values`: their current contents are the default, their number
  /// the required length.
  template <size_t N>
  void Numbers(const char* key, std::array<double, N>& values) {
    const std::vector<double> v = Numbers(key, std::vector<double>(values.begin(), values.end()), N);
    std::copy(v.begin(), v.end(), values.begin());
  }
  /// The declared boolean `key`.
  bool Bool(const char* key) { return Bool(key, Declared(key, RL_PARAM_BOOL).default_number != 0.0); }
  /// The declared choice `key` ("a|b|c" in the schema), with its declared default or `fallback`.
  std::string String(const char* key) {
    const rl_param_schema& d = Declared(key, RL_PARAM_STRING);
    return String(key, d.default_text != nullptr ? d.default_text : "", Choices(d));
  }
  std::string String(const char* key, const std::string& fallback) { return String(key, fallback, Choices(Declared(key, RL_PARAM_STRING))); }

  /// @throws ParamError if present with the wrong type or outside [min, max].
  double Number(const char* key, double fallback, double min, double max, const char* unit = "") {
    const rl_param* p = Find(key);
    if (p == nullptr) return fallback;
    if (p->kind != RL_PARAM_NUMBER || !std::isfinite(p->number) || p->number < min || p->number > max) {
      throw ParamError(std::string("parameter '") + key + "': expected a number in [" + Fmt(min) + ", " + Fmt(max) + "]" +
                       (*unit ? std::string(" (") + unit + ")" : std::string()));
    }
    return p->number;
  }
  /// An array of numbers, each in [min, max], of length `count` (0: any length ≥ 1).
  /// @throws ParamError.
  std::vector<double> Numbers(const char* key, const std::vector<double>& fallback, size_t count, double min, double max) {
    const rl_param* p = Find(key);
    if (p == nullptr) return fallback;
    const std::string expected = std::string("parameter '") + key + "': expected an array of " + (count > 0 ? std::to_string(count) + " " : "") +
                                 "numbers in [" + Fmt(min) + ", " + Fmt(max) + "]";
    if (p->kind != RL_PARAM_NUMBERS || p->count == 0 || (count > 0 && p->count != count)) throw ParamError(expected);
    std::vector<double> out(p->numbers, p->numbers + p->count);
    for (double v : out) {
      if (!std::isfinite(v) || v < min || v > max) throw ParamError(expected);
    }
    return out;
  }
  bool Bool(const char* key, bool fallback) {
    const rl_param* p = Find(key);
    if (p == nullptr) return fallback;
    if (p->kind != RL_PARAM_BOOL) throw ParamError(std::string("parameter '") + key + "': expected true or false");
    return p->boolean != 0;
  }
  std::string String(const char* key, const std::string& fallback, const std::vector<std::string>& choices) {
    const rl_param* p = Find(key);
    if (p == nullptr) return fallback;
    if (p->kind != RL_PARAM_STRING || std::find(choices.begin(), choices.end(), p->text) == choices.end()) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
      throw ParamError(std::string("parameter '") + key + "': expected one of " + list);
    }
    return p->text;
  }
  /// The declared free-text string `key` (no choices in the schema), or its declared default.
  std::string Text(const char* key) {
    const rl_param_schema& d = Declared(key, RL_PARAM_STRING);
    const rl_param* p = Find(key);
    if (p == nullptr) return d.default_text != nullptr ? d.default_text : "";
    if (p->kind != RL_PARAM_STRING) throw ParamError(std::string("parameter '") + key + "': expected a string");
    return p->text;
  }
  /// @throws ParamError naming the first parameter no Number/Bool/String call asked for.
  void Finish() const {
    for (size_t i = 0; i < params_.size(); ++i) {
      if (!used_[i]) throw ParamError(std::string("unknown parameter '") + params_[i].key + "'");
    }
  }

 private:
  static std::string Fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  const rl_param_schema& Declared(const char* key, rl_param_kind kind) const {
    for (const auto& d : schema_) {
      if (std::strcmp(d.key, key) == 0 && d.kind == kind) return d;
    }
    throw std::logic_error(std::string("parameter '") + key + "' is read but not declared with that type in the plugin's schema");
  }
  static std::vector<std::string> Choices(const rl_param_schema& d) {
    std::vector<std::string> out;
    if (d.choices == nullptr) return out;
    std::string all = d.choices;
    for (size_t start = 0;;) {
      const size_t bar = all.find('|', start);
      out.push_back(all.substr(start, bar == std::string::npos ? std::string::npos : bar - start));
      if (bar == std::string::npos) break;
      start = bar + 1;
    }
    return out;
  }
  const rl_param* Find(const char* key) {
    for (size_t i = 0; i < params_.size(); ++i) {
      if (std::strcmp(params_[i].key, key) == 0) {
        used_[i] = true;
        return &params_[i];
      }
    }
    return nullptr;
  }
  std::span<const rl_param> params_;
  std::vector<bool> used_;
  std::span<const rl_param_schema> schema_;
};

/// A prepared parameter set of a C++ plugin (see Controller::PrepareParams).
struct ParamBlock {
  virtual ~ParamBlock() = default;
};

/// Base class of a C++ controller plugin.
class Controller {
 public:
  explicit Controller(const rl_rig_info& rig) : rig_(rig) {}
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Non-RT. Read parameters, synthesize gains. @throws ParamError or std::exception.
  virtual void Configure(ParamSet& params) = 0;
  /// RT. Bumpless start. Must not allocate.
  virtual rl_status Activate(const rl_seed& seed) noexcept = 0;
  /// RT. One step. Must not allocate, block or log. Not declared noexcept, so that an exception a
  /// plugin lets escape becomes RL_ERR_INTERNAL (a controller_error fault) instead of std::terminate;
  /// an override may still be noexcept, and then a throw ends in abort, which the daemon's crash
  /// guard catches as a controller_crash.
  virtual rl_status Update(const rl_update_in& in, rl_update_out& out) = 0;
  /// Non-RT.
  virtual rl_status Deactivate() noexcept { return RL_OK; }
  /// Non-RT. Validate a complete parameter set and build what ApplyParams will swap in.
  /// Return nullptr if live parameters are not supported. @throws ParamError.
  virtual std::unique_ptr<ParamBlock> PrepareParams(ParamSet&) { return nullptr; }
  /// RT. Exchange the current parameters with the block's (so that applying it again rolls back)
  /// and restart bumplessly from the seed. Must not allocate.
  virtual void ApplyParams(ParamBlock&, const rl_seed&) noexcept {}
  /// Non-RT. A JSON report of what Configure synthesized ("design"), or "" for nothing.
  virtual std::string Describe(const std::string& /*what*/) const { return ""; }

  [[nodiscard]] const rl_rig_info& rig() const noexcept { return rig_; }

 private:
  rl_rig_info rig_;  // the pointers inside stay valid for the instance's life (owned by the host)
};

namespace detail {
inline void WriteError(char* err, size_t len, const char* text) noexcept {
  if (err != nullptr && len > 0) {
    std::snprintf(err, len, "%s", text);
  }
}

/// The schema a plugin type exports (ROTORLAB_EXPORT_CONTROLLER specialises it); none by default.
template <typename T>
struct SchemaOf {
  static std::span<const rl_param_schema> get() noexcept { return {}; }
};

template <typename T>
struct Trampolines {
  static rl_instance* Create(const rl_rig_info* rig, char* err, size_t len) noexcept {
    try {
      return reinterpret_cast<rl_instance*>(new T(*rig));
    } catch (const std::exception& e) {
      WriteError(err, len, e.what());
    } catch (...) {
      WriteError(err, len, "unknown exception in create");
    }
    return nullptr;
  }
  static rl_status Configure(rl_instance* self, const rl_param* params, size_t n, char* err, size_t len) noexcept {
    try {
      ParamSet set(params, n, SchemaOf<T>::get());
      reinterpret_cast<T*>(self)->Configure(set);
      set.Finish();
      return RL_OK;
    } catch (const ParamError& e) {
      WriteError(err, len, e.what());
      return RL_ERR_INVALID_PARAM;
    } catch (const std::exception& e) {
      WriteError(err, len, e.what());
    } catch (...) {
      WriteError(err, len, "unknown exception in configure");
    }
    return RL_ERR_INTERNAL;
  }
  static rl_status Activate(rl_instance* self, const rl_seed* seed) noexcept { return reinterpret_cast<T*>(self)->Activate(*seed); }
  static rl_status Update(rl_instance* self, const rl_update_in* in, rl_update_out* out) noexcept {
    try {
      return reinterpret_cast<T*>(self)->Update(*in, *out);
    } catch (...) {  // zero cost until thrown; nothing may cross the C ABI
      return RL_ERR_INTERNAL;
    }
  }
  static rl_status Deactivate(rl_instance* self) noexcept { return reinterpret_cast<T*>(self)->Deactivate(); }
  static void Destroy(rl_instance* self) noexcept { delete reinterpret_cast<T*>(self); }
  static rl_param_block* Prepare(rl_instance* self, const rl_param* params, size_t n, char* err, size_t len) noexcept {
    try {
      ParamSet set(params, n, SchemaOf<T>::get());
      std::unique_ptr<ParamBlock> block = reinterpret_cast<T*>(self)->PrepareParams(set);
      if (!block) {
        WriteError(err, len, "this controller does not take live parameters");
        return nullptr;
      }
      set.Finish();
      return reinterpret_cast<rl_param_block*>(block.release());
    } catch (const std::exception& e) {
      WriteError(err, len, e.what());
    } catch (...) {
      WriteError(err, len, "unknown exception in prepare_params");
    }
    return nullptr;
  }
  static void Apply(rl_instance* self, rl_param_block* block, const rl_seed* seed) noexcept {
    reinterpret_cast<T*>(self)->ApplyParams(*reinterpret_cast<ParamBlock*>(block), *seed);
  }
  static void Release(rl_instance*, rl_param_block* block) noexcept { delete reinterpret_cast<ParamBlock*>(block); }
  static size_t Describe(rl_instance* self, const char* what, char* buf, size_t len) noexcept {
    try {
      const std::string report = reinterpret_cast<T*>(self)->Describe(what != nullptr ? what : "design");
      if (buf != nullptr && len > 0) std::snprintf(buf, len, "%s", report.c_str());
      return report.empty() ? 0 : report.size() + 1;
    } catch (...) {
      return 0;
    }
  }
};
}  // namespace detail

}  // namespace rotorlab::plugin

/// Export a Controller subclass as this shared library's plugin entry point, with its parameter
/// schema (an array of rl_param_schema; `schema_array` may be a static array in the plugin): the
/// one declaration of its parameters, which its ParamSet reads by (see ParamSet).
#define ROTORLAB_EXPORT_CONTROLLER(Type, name_str, version_str, ny, nr, nu, schema_array)                        \
  template <>                                                                                                    \
  struct rotorlab::plugin::detail::SchemaOf<Type> {                                                             \
    static std::span<const rl_param_schema> get() noexcept { return {schema_array}; }                          \
  };                                                                                                             \
  extern "C" __attribute__((visibility("default"))) const rl_plugin* rotorlab_plugin_entry(void) {              \
    using T = ::rotorlab::plugin::detail::Trampolines<Type>;                                                     \
    static const rl_plugin table{RL_PLUGIN_ABI_VERSION, sizeof(rl_plugin), name_str, version_str, ny, nr, nu,    \
                                 schema_array, sizeof(schema_array) / sizeof(schema_array[0]), &T::Create,       \
                                 &T::Configure, &T::Activate, &T::Update, &T::Deactivate, &T::Destroy,           \
                                 &T::Prepare, &T::Apply, &T::Release, &T::Describe};                              \
    return &table;                                                                                               \
  }
