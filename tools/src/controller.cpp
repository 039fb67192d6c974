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
#include "rotorlab/common/child_process.hpp"
#include "rotorlab/common/json.hpp"
#include "scaffold.hpp"

namespace rotorlab::tools {
namespace {

std::string PreflightProgram() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "rotorlab-preflight" : (exe.parent_path() / "rotorlab-preflight").string();
}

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
  std::vector<std::string> args{PreflightProgram(), o.library, "--config", o.config, "--seconds", std::to_string(o.seconds)};
  if (!o.controller.empty()) args.insert(args.end(), {"--controller", o.controller});
  if (!o.params.empty()) args.insert(args.end(), {"--params", o.params});
  if (!o.reference.empty()) args.insert(args.end(), {"--reference", o.reference});
  if (!o.csv.empty()) args.insert(args.end(), {"--csv", o.csv});
  if (o.json) args.emplace_back("--json");
  std::fflush(stdout);
  // The closed loop runs faster than real time; the certificate adds some seconds per output.
  const double limit_s = 120.0 + 5.0 * o.seconds;
  ChildProcess check(args, "", "");  // its report goes straight to our stdout
  const std::optional<int> status = check.WaitFor(limit_s);  // the destructor kills one that is still running
  if (!status) {
    PrintProcessFailure(o.json, "hang", "the check did not finish within " + std::to_string(static_cast<int>(limit_s)) + " s");
    return 1;
  }
  if (*status == 127) throw std::runtime_error("cannot run " + args[0]);
  if (*status > 128) {  // rotorlab-preflight itself exits 0, 1 or 2: above 128 is a signal
    const int signal = *status - 128;
    PrintProcessFailure(o.json, "crash", "the plugin took the check process down (signal " + std::to_string(signal) + ", " + strsignal(signal) + ")");
    return 1;
  }
  return *status;
}

}  // namespace rotorlab::tools
