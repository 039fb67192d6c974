#include "rotorlab/stack/stack.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

namespace rotorlab::stack {

namespace {

// The processes that hold or wait for the lock on fd's file, from /proc/locks: "PID (COMMAND LINE) READ|WRITE, ...".
std::string LockHolders(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return "(unknown)";
  const std::string inode = ":" + std::to_string(st.st_ino);
  std::ifstream locks("/proc/locks");
  std::string line, out;
  while (std::getline(locks, line)) {
    std::istringstream in(line);
    std::string id, type, advisory, mode, pid, dev_inode;
    in >> id;
    const bool waiting = line.find("->") != std::string::npos;
    if (waiting) in >> type;  // "->" precedes the type of a waiter's line
    in >> type >> advisory >> mode >> pid >> dev_inode;
    if (dev_inode.size() < inode.size() || dev_inode.compare(dev_inode.size() - inode.size(), inode.size(), inode) != 0) continue;
    std::ifstream cmd_file("/proc/" + pid + "/cmdline");
    std::string cmd((std::istreambuf_iterator<char>(cmd_file)), std::istreambuf_iterator<char>());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.size() > 160) cmd = cmd.substr(0, 160) + "...";
    if (!out.empty()) out += ", ";
    out += pid + " (" + cmd + ") " + (waiting ? "waiting for " : "") + mode;
  }
  return out.empty() ? "no process" : out;
}

// Takes `operation` (LOCK_EX, LOCK_SH, LOCK_UN) on fd. A wait longer than 30 s is said on stderr,
// naming the processes that hold the lock, and again every 5 min: a wait is legitimate (a RouDi's
// owner waits for every experiment that uses it), but one that never ends must say on what.
void Lock(int fd, int operation, const char* what) {
  if (fd < 0) return;
  if (operation == LOCK_UN) {
    (void)flock(fd, LOCK_UN);
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  auto next_report = start + std::chrono::seconds(30);
  while (flock(fd, operation | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK && errno != EINTR) return;  // not a lock file we can use: go on unguarded
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_report) {
      std::fprintf(stderr, "rotorlab: waited %.0f s for %s (%s): held by %s\n", std::chrono::duration<double>(now - start).count(),
                   operation == LOCK_EX ? "an exclusive lock" : "a shared lock", what, LockHolders(fd).c_str());
      next_report = now + std::chrono::minutes(5);
    }
    usleep(20'000);
  }
}

}  // namespace

bool ProcessRunning(const std::string& comm) {
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return false;
  bool found = false;
  while (dirent* e = readdir(proc)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    std::ifstream in(std::string("/proc/") + e->d_name + "/comm");
    std::string name;
    if (std::getline(in, name) && name == comm) {
      found = true;
      break;
    }
  }
  closedir(proc);
  return found;
}

Stack::Stack(std::string bin_dir, std::string config, std::string log_dir, std::string tag, std::string stderr_suffix)
    : bin_dir_(std::move(bin_dir)), config_(std::move(config)), log_dir_(std::move(log_dir)), tag_(std::move(tag)), stderr_suffix_(std::move(stderr_suffix)) {}

Stack::~Stack() {
  (void)Stop(sim_, 5.0);
  (void)Stop(daemon_, 5.0);
  StopRoudi();
}

bool Stack::EnsureRoudi() {
  if (roudi_lock_ >= 0) return roudi_ == nullptr || roudi_->running();
  // Looked for, and started, under kRoudiStartLockPath: no RouDi is stopped between finding it and
  // holding kRoudiLockPath shared, which keeps it running for this stack.
  const int start_lock = ::open(kRoudiStartLockPath, O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
  Lock(start_lock, LOCK_EX, kRoudiStartLockPath);
  roudi_lock_ = ::open(kRoudiLockPath, O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
  if (!ProcessRunning("iox-roudi")) {
    const std::string log = log_dir_ + "/" + tag_ + "roudi.log";
    roudi_ = std::make_unique<ChildProcess>(std::vector<std::string>{"iox-roudi", "-l", "warning"}, log, log);
    // Until it has exec'ed, the child's name is ours: the next stack to look would not see it and
    // start another. Wait until a RouDi is visible (or ours has exited: then it is not ours).
    for (int i = 0; i < 500 && roudi_ != nullptr && !ProcessRunning("iox-roudi"); ++i) {
      if (!roudi_->running()) roudi_.reset();
      if (roudi_ != nullptr) usleep(10'000);
    }
  }
  Lock(roudi_lock_, LOCK_SH, kRoudiLockPath);
  if (start_lock >= 0) ::close(start_lock);
  return roudi_ == nullptr || roudi_->running();
}

std::unique_ptr<ChildProcess> Stack::Launch(const std::string& program, const std::vector<std::string>& args, const std::string& log,
                                           const std::string& name) const {
  std::vector<std::string> argv{Program(program), "--config", config_};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string prefix = log.empty() ? log_dir_ + "/" + tag_ + name : log;
  return std::make_unique<ChildProcess>(argv, prefix + ".out", prefix + stderr_suffix_);
}

ChildProcess& Stack::StartDaemon(const std::vector<std::string>& args, const std::string& log) {
  daemon_ = Launch("rotorlabd", args, log, "daemon");
  return *daemon_;
}

ChildProcess& Stack::StartSim(const std::vector<std::string>& args, const std::string& log) {
  sim_ = Launch("rotorlab-sim", args, log, "sim");
  return *sim_;
}

std::optional<int> Stack::Stop(std::unique_ptr<ChildProcess>& p, double timeout_s) {
  if (p == nullptr) return std::nullopt;
  if (p->running()) p->Signal(SIGTERM);
  return p->WaitFor(timeout_s);  // a process that did not exit is killed when p is destroyed
}

std::optional<int> Stack::StopDaemon(double timeout_s) { return Stop(daemon_, timeout_s); }
std::optional<int> Stack::StopSim(double timeout_s) { return Stop(sim_, timeout_s); }

void Stack::StopRoudi() {
  if (roudi_ != nullptr) {
    // No stack may find this RouDi from now on, and every one that uses it holds kRoudiLockPath
    // shared until it is done: wait for them, then stop it.
    // This stack's own hold goes first: holding it while waiting for the start lock could deadlock
    // with another stack that holds that and waits for the holds to go.
    Lock(roudi_lock_, LOCK_UN, kRoudiLockPath);
    const int start_lock = ::open(kRoudiStartLockPath, O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
    Lock(start_lock, LOCK_EX, kRoudiStartLockPath);
    Lock(roudi_lock_, LOCK_EX, kRoudiLockPath);
    roudi_->Signal(SIGTERM);
    (void)roudi_->WaitFor(5.0);
    roudi_.reset();
    if (start_lock >= 0) ::close(start_lock);
  }
  if (roudi_lock_ >= 0) ::close(roudi_lock_);  // releases this stack's hold
  roudi_lock_ = -1;
}

}  // namespace rotorlab::stack
