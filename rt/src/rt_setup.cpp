#include "rotorlab/rt/rt_setup.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace rotorlab::rt {
namespace {

std::string ErrnoText(int err) { return std::string(std::strerror(err)); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return in ? text.str() : std::string();
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

size_t KiB(size_t bytes) { return bytes / 1024; }

}  // namespace

std::string ExplainFifoRefusal(int err, long rtprio_limit, const std::string& proc_self_cgroup, const std::string& cgroup_root) {
  std::string text = ErrnoText(err);
  if (err != EPERM) return text;
  if (rtprio_limit == 0) return text + " (RLIMIT_RTPRIO is 0 and no CAP_SYS_NICE: give the process CAP_SYS_NICE, as the rotorlabd@ unit does with AmbientCapabilities=, or run as root)";
  // cgroup v1 lines read "N:cpu,cpuacct:/path"; v2 reads "0::/path".
  std::istringstream lines(proc_self_cgroup);
  std::string line;
  while (std::getline(lines, line)) {
    const auto first = line.find(':');
    const auto second = line.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    const std::string path = line.substr(second + 1);
    std::string file;
    if (controllers.empty()) {
      file = cgroup_root + path + "/cpu.rt_runtime_us";  // v2 with RT group scheduling
    } else if (("," + controllers + ",").find(",cpu,") != std::string::npos) {
      file = cgroup_root + "/" + controllers + path + "/cpu.rt_runtime_us";
      if (ReadFile(file).empty()) file = cgroup_root + "/cpu" + path + "/cpu.rt_runtime_us";
    } else {
      continue;
    }
    const std::string budget = Trim(ReadFile(file));
    if (budget == "0") {
      return text + " (the process sits in cgroup '" + path + "' whose real-time budget is 0 (" + file +
             " = 0): give the cgroup cpu.rt_runtime_us, or run the service in the root cpu cgroup)";
    }
  }
  return text;
}

std::string RtReport::Summary() const {
  std::string s;
  s += fifo ? "SCHED_FIFO " + std::to_string(priority) : "SCHED_OTHER (" + (fifo_error.empty() ? std::string("not requested") : fifo_error) + ")";
  s += pinned ? ", cpu " + std::to_string(cpu) : ", unpinned" + (affinity_error.empty() ? std::string() : " (" + affinity_error + ")");
  if (memory_locked) s += ", memory locked";
  else if (memory_partially_locked) s += ", stack and heap locked (mlockall refused: " + mlock_error + ")";
  else s += ", memory not locked (" + mlock_error + ")";
  s += ", stack prefaulted " + std::to_string(KiB(prefaulted_stack_bytes)) + " KiB";
  if (prefaulted_heap_bytes > 0) s += ", heap prefaulted " + std::to_string(KiB(prefaulted_heap_bytes)) + " KiB";
  return s;
}

std::vector<std::string> RtReport::Refusals(const RtRequest& request) const {
  std::vector<std::string> out;
  if (request.priority > 0 && !fifo) out.push_back("SCHED_FIFO " + std::to_string(request.priority) + " refused: " + fifo_error);
  if (request.cpu >= 0 && !pinned) out.push_back("CPU affinity " + std::to_string(request.cpu) + " refused: " + affinity_error);
  if (request.lock_memory && !memory_locked) {
    out.push_back("mlockall refused: " + mlock_error + (memory_partially_locked ? " (the prefaulted stack and heap are locked)" : ""));
  }
  return out;
}

RtReport ApplyRtRequest(const RtRequest& request) noexcept {
  RtReport report;
  try {
    if (request.priority > 0) {
      sched_param param{};
      param.sched_priority = request.priority;
      const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
      if (err == 0) {
        report.fifo = true;
        report.priority = request.priority;
      } else {
        rlimit rl{};
        const long limit = getrlimit(RLIMIT_RTPRIO, &rl) == 0 ? static_cast<long>(rl.rlim_cur) : -1;
        report.fifo_error = ExplainFifoRefusal(err, limit, ReadFile("/proc/self/cgroup"), "/sys/fs/cgroup");
      }
    }
    if (request.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(static_cast<size_t>(request.cpu), &set);
      const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
      if (err == 0) {
        report.pinned = true;
        report.cpu = request.cpu;
      } else {
        report.affinity_error = ErrnoText(err) + (err == EINVAL ? " (no such CPU online)" : "");
      }
    }
    if (request.lock_memory) {
      if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        report.memory_locked = true;
      } else {
        const int err = errno;
        rlimit rl{};
        getrlimit(RLIMIT_MEMLOCK, &rl);
        report.mlock_error = ErrnoText(err) + "; RLIMIT_MEMLOCK = " +
                             (rl.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : std::to_string(rl.rlim_cur / 1024) + " KiB");
      }
    } else {
      report.mlock_error = "not requested";
    }
    if (request.prefault_stack_bytes > 0) {
      // Touch the stack pages now so the RT loop never page-faults on first use; lock them if
      // mlockall could not.
      auto* volatile probe = static_cast<volatile unsigned char*>(__builtin_alloca(request.prefault_stack_bytes));
      for (size_t i = 0; i < request.prefault_stack_bytes; i += 4096) probe[i] = 0;
      report.prefaulted_stack_bytes = request.prefault_stack_bytes;
      if (request.lock_memory && !report.memory_locked) {
        report.memory_partially_locked = mlock(const_cast<unsigned char*>(probe), request.prefault_stack_bytes) == 0;
      }
    }
    if (request.prefault_heap_bytes > 0) {
      // Keep freed memory in the arena and serve large blocks from it too, then fault in a block
      // of the requested size: later allocations reuse these pages.
      mallopt(M_TRIM_THRESHOLD, -1);
      mallopt(M_MMAP_MAX, 0);
      auto* block = static_cast<unsigned char*>(std::malloc(request.prefault_heap_bytes));
      if (block != nullptr) {
        for (size_t i = 0; i < request.prefault_heap_bytes; i += 4096) block[i] = 1;
        if (request.lock_memory && !report.memory_locked) {
          report.memory_partially_locked = report.memory_partially_locked && mlock(block, request.prefault_heap_bytes) == 0;
        }
        std::free(block);
        report.prefaulted_heap_bytes = request.prefault_heap_bytes;
      }
    }
  } catch (...) {
    // std::string may throw bad_alloc while formatting a report; the report stays partial.
  }
  return report;
}

}  // namespace rotorlab::rt
