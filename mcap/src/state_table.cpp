#include "rotorlab/mcap/state_table.hpp"

#include "rotorlab/common/number_text.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

namespace rotorlab::mcap {
namespace {

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  size_t start = 0;
  while (!list.empty() && start <= list.size()) {
    size_t comma = list.find(',', start);
    if (comma == std::string::npos) comma = list.size();
    out.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

const nlohmann::json& Array(const nlohmann::json& m, const char* key, const std::string& topic) {
  if (!m.contains(key) || !m[key].is_array()) throw std::runtime_error(topic + ": a message without the array \"" + key + "\"");
  return m[key];
}

}  // namespace

std::string StateCsv(const File& file, const std::string& rig) {
  const Channel* state = nullptr;
  for (const auto& [id, ch] : file.channels) {
    const bool is_state = ch.topic.size() > 6 && ch.topic.compare(ch.topic.size() - 6, 6, "/state") == 0;
    if (is_state && (rig.empty() || ch.topic == "/" + rig + "/state")) {
      state = &ch;
      break;
    }
  }
  if (state == nullptr) throw std::runtime_error("no /" + (rig.empty() ? std::string("<rig>") : rig) + "/state channel in the recording");
  const std::string prefix = state->topic.substr(0, state->topic.size() - 6);
  const Channel* truth = FindChannel(file, prefix + "/true_output");
  auto meta = [&](const char* key) {
    const auto it = state->metadata.find(key);
    return it == state->metadata.end() ? std::vector<std::string>{} : Split(it->second);
  };
  const std::vector<std::string> outputs = meta("outputs"), inputs = meta("inputs");
  auto name = [](const std::vector<std::string>& names, size_t i) { return i < names.size() ? names[i] : std::to_string(i); };

  std::map<uint64_t, std::vector<double>> true_y;  // by cycle
  if (truth != nullptr) {
    for (const Message& m : file.messages) {
      if (m.channel_id != truth->id) continue;
      const auto j = nlohmann::json::parse(m.data, nullptr, false);
      if (j.is_discarded() || !j.contains("cycle")) throw std::runtime_error(truth->topic + ": a message that is not rotorlab's JSON");
      true_y[j["cycle"].get<uint64_t>()] = Array(j, "y", truth->topic).get<std::vector<double>>();
    }
  }
  std::string csv;
  bool header = false;
  for (const Message& m : file.messages) {
    if (m.channel_id != state->id) continue;
    const auto j = nlohmann::json::parse(m.data, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("t") || !j.contains("cycle")) throw std::runtime_error(state->topic + ": a message that is not a rotorlab State");
    const auto& y = Array(j, "y", state->topic);
    const auto& r = Array(j, "r", state->topic);
    const auto& u = Array(j, "u", state->topic);
    const uint64_t cycle = j["cycle"].get<uint64_t>();
    const auto t = true_y.find(cycle);
    if (!header) {
      csv += "t[s],cycle";
      for (size_t i = 0; i < y.size(); ++i) csv += ",y_" + name(outputs, i);
      for (size_t i = 0; i < r.size(); ++i) csv += ",r_" + name(outputs, i);
      for (size_t i = 0; i < u.size(); ++i) csv += ",u_" + name(inputs, i);
      csv += ",controller";
      if (!true_y.empty()) {
        for (size_t i = 0; i < y.size(); ++i) csv += ",y_true_" + name(outputs, i);
      }
      csv += "\n";
      header = true;
    }
    csv += ExactText(j["t"].get<double>()) + "," + std::to_string(cycle);
    for (const auto* a : {&y, &r, &u}) {
      for (const auto& v : *a) csv += "," + (v.is_number() ? ExactText(v.get<double>()) : std::string("nan"));
    }
    csv += "," + (j.contains("controller") && j["controller"].is_string() ? j["controller"].get<std::string>() : std::string());
    if (!true_y.empty()) {
      for (size_t i = 0; i < y.size(); ++i) csv += "," + (t != true_y.end() && i < t->second.size() ? ExactText(t->second[i]) : std::string("nan"));
    }
    csv += "\n";
  }
  if (!header) throw std::runtime_error(state->topic + ": no State messages in the recording");
  return csv;
}

}  // namespace rotorlab::mcap
