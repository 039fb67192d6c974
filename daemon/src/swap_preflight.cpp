#include "rotorlab/daemon/swap_preflight.hpp"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rotorlab/common/number_text.hpp"
#include "rotorlab/common/child_process.hpp"
#include "rotorlab/preflight/process.hpp"

namespace rotorlab::daemon {
namespace {

std::string Values(const double* v, size_t n) {
  std::string out;
  for (size_t i = 0; i < n; ++i) out += (i > 0 ? "," : "") + ExactText(v[i]);
  return out;
}

// The report's failures as one line: "kind: detail; kind: detail".
std::string FailureLine(const nlohmann::json& report) {
  std::string line;
  for (const auto& f : report.value("failures", nlohmann::json::array())) {
    line += (line.empty() ? "" : "; ") + f.value("kind", std::string("?")) + ": " + f.value("detail", std::string());
  }
  return line;
}

// A scratch directory for the check's output, removed with it.
struct ScratchDir {
  std::string path;
  ScratchDir() {
    std::error_code ec;
    std::string templ = (std::filesystem::temp_directory_path(ec) / "rotorlab-preflight-XXXXXX").string();
    if (mkdtemp(templ.data()) != nullptr) path = templ;
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

std::string ParamsArgument(const std::vector<Setting>& params) {
  std::string out;
  for (const Setting& s : params) {
    out += (out.empty() ? "" : ",") + s.key + "=";
    if (const auto* d = std::get_if<double>(&s.value)) out += ExactText(*d);
    else if (const auto* b = std::get_if<bool>(&s.value)) out += *b ? "true" : "false";
    else if (const auto* t = std::get_if<std::string>(&s.value)) out += *t;
    else if (const auto* v = std::get_if<std::vector<double>>(&s.value)) out += "[" + Values(v->data(), v->size()) + "]";
  }
  return out;
}

namespace {

// The file's identity: a copy over it during the check (a rebuild) changes one of these.
struct FileStamp {
  int64_t mtime_ns = -1;
  int64_t size = -1;
  bool operator==(const FileStamp&) const = default;
};
FileStamp StampOf(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return {};
  return {static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec, static_cast<int64_t>(st.st_size)};
}

void Judge(const PreflightRequest& q, PreflightVerdict& verdict) {
  const ScratchDir scratch;
  if (scratch.path.empty()) {
    verdict.reason = "configure: no scratch directory for the preflight under " + std::filesystem::temp_directory_path().string();
    return;
  }
  std::vector<std::string> args{q.library, "--config", q.deployment_path, "--controller", q.controller, "--seconds", ExactText(q.seconds), "--json"};
  if (!q.params.empty()) args.insert(args.end(), {"--params", ParamsArgument(q.params)});
  if (q.from) {
    // Where the rig is: its last measured outputs, held at its current reference.
    verdict.from_rig = true;
    args.insert(args.end(), {"--from", Values(q.from->y, q.from->n_y), "--reference", Values(q.from->r, q.from->n_r)});
  }
  const std::string report_path = scratch.path + "/report.json", errors_path = scratch.path + "/errors.txt";
  try {
    const preflight::ProcessEnd end = preflight::RunProcess(args, report_path, errors_path, preflight::ProcessLimitS(q.seconds));
    if (end.kind == preflight::ProcessEnd::Kind::kCrash) {
      verdict.reason = "crash: " + end.detail;
    } else if (end.kind == preflight::ProcessEnd::Kind::kHang) {
      verdict.reason = "hang: " + end.detail;
    } else if (end.exit_code == 2) {
      verdict.reason = "configure: the preflight refused its arguments: " + ChildProcess::ReadFile(errors_path);
    } else {
      verdict.report_json = ChildProcess::ReadFile(report_path);
      const nlohmann::json report = nlohmann::json::parse(verdict.report_json);
      verdict.passed = end.exit_code == 0 && report.value("passed", false);
      if (!verdict.passed) verdict.reason = FailureLine(report);
      if (!verdict.passed && verdict.reason.empty()) verdict.reason = "the check failed without naming a failure (exit " + std::to_string(end.exit_code) + ")";
    }
  } catch (const std::exception& e) {  // the program is missing, or its report unreadable
    verdict.passed = false;
    verdict.reason = std::string("configure: the preflight could not run: ") + e.what();
  }
  while (!verdict.report_json.empty() && verdict.report_json.back() == '\n') verdict.report_json.pop_back();
}

}  // namespace

PreflightVerdict RunSwapPreflight(const PreflightRequest& q) {
  PreflightVerdict verdict;
  const auto start = std::chrono::steady_clock::now();
  const FileStamp before = StampOf(q.library);
  Judge(q, verdict);
  verdict.took_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (verdict.passed && !(StampOf(q.library) == before)) {
    verdict.passed = false;
    verdict.reason = "changed: " + q.library + " was replaced during its check; swap again to check the new file";
  }
  return verdict;
}

}  // namespace rotorlab::daemon
