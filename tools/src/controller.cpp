// `rotorlab controller new` and `rotorlab controller check` (docs/sdk.md). The check runs in its
// own process, rotorlab-preflight (beside this program), whose malloc and lock definitions count
// what a plugin's update does and which a plugin may take down: this side reports that as a crash
// (or, past the time limit, a hang) in the format asked for.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "commands.hpp"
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
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::fprintf(stderr, "rotorlab controller check: cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(2);
  }
  // The closed loop runs faster than real time; the certificate adds some seconds per output.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(120.0 + 5.0 * o.seconds);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      PrintProcessFailure(o.json, "hang", "the check did not finish within " + std::to_string(static_cast<int>(120.0 + 5.0 * o.seconds)) + " s");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFSIGNALED(status)) {
    PrintProcessFailure(o.json, "crash", std::string("the plugin took the check process down (signal ") + std::to_string(WTERMSIG(status)) + ", " +
                                             strsignal(WTERMSIG(status)) + ")");
    return 1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace rotorlab::tools
