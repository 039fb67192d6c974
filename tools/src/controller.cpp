// `rotorlab controller new` and `rotorlab controller check` (docs/sdk.md). The check runs in its
// own process, rotorlab-preflight (beside this program), whose malloc and lock definitions count
// what a plugin's update does and which a plugin may take down: this side reports that as a crash
// (or, past the time limit, a hang) in the format asked for.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "commands.hpp"
#include "rotorlab/preflight/process.hpp"
#include "rotorlab/common/json.hpp"
#include "scaffold.hpp"

namespace rotorlab::tools {
namespace {

void PrintProcessFailure(bool json, const std::string& kind, const std::string& detail) {
  if (json) {
    json::Writer w;
    w.BeginObject().Key("passed").Bool(false).Key("failures").BeginArray().BeginObject().Key("kind").String(kind).Key("detail").String(detail);
    w.EndObject().EndArray().EndObject();
    std::printf("%s\n", w.str().c_str());
  } else {
    std::printf("FAILED\n  %s: %s\n", kind.c_str(), detail.c_str());
  }
}

}  // namespace

int RunControllerNew(const ControllerNewOptions& o) {
  const ScaffoldLanguage language = o.lang == "c" ? ScaffoldLanguage::kC : ScaffoldLanguage::kCpp;
  const auto files = Scaffold(o.name, language, o.plant);
  const std::filesystem::path root = std::filesystem::path(o.dir.empty() ? "." : o.dir) / o.name;
  if (std::filesystem::exists(root)) throw std::invalid_argument(root.string() + " exists already: refusing to overwrite it");
  for (const ScaffoldFile& f : files) {
    const std::filesystem::path path = root / f.path;
    std::filesystem::create_directories(path.parent_path());
    std::ofstream out(path);
    out << f.content;
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }
  std::printf("created %s (%s, %s): %zu files\n", root.string().c_str(), o.lang.c_str(), o.plant.c_str(), files.size());
  std::printf("  cmake -S %s -B %s/build && cmake --build %s/build && ctest --test-dir %s/build\n", root.c_str(), root.c_str(), root.c_str(), root.c_str());
  return 0;
}

int RunControllerCheck(const ControllerCheckOptions& o) {
  std::vector<std::string> args{o.library, "--config", o.config, "--seconds", std::to_string(o.seconds)};
  if (!o.controller.empty()) args.insert(args.end(), {"--controller", o.controller});
  if (!o.params.empty()) args.insert(args.end(), {"--params", o.params});
  if (!o.reference.empty()) args.insert(args.end(), {"--reference", o.reference});
  if (!o.csv.empty()) args.insert(args.end(), {"--csv", o.csv});
  if (o.json) args.emplace_back("--json");
  std::fflush(stdout);
  const preflight::ProcessEnd end = preflight::RunProcess(args, "", "", preflight::ProcessLimitS(o.seconds));  // its report goes straight to our stdout
  switch (end.kind) {
    case preflight::ProcessEnd::Kind::kExited: return end.exit_code;
    case preflight::ProcessEnd::Kind::kCrash: PrintProcessFailure(o.json, "crash", end.detail); return 1;
    case preflight::ProcessEnd::Kind::kHang: PrintProcessFailure(o.json, "hang", end.detail); return 1;
  }
  return 1;
}

}  // namespace rotorlab::tools
