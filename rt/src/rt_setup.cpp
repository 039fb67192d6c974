#include "rotorlab/rt/rt_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

namespace rotorlab::rt {
namespace {

std::string ErrnoText(int err) { return std::string(std::strerror(err)); }

// SCHED_FIFO is refused with EPERM when the process sits in a cgroup (v1 cpu controller) with no
// RT budget, which is the default under systemd with CPUAccounting. Say so instead of just "EPERM".
std::string ExplainFifoRefusal(int err) {
  std::string text = ErrnoText(err);
  if (err != EPERM) return text;
  rlimit rl{};
  if (getrlimit(RLIMIT_RTPRIO, &rl) == 0 && rl.rlim_cur == 0 && geteuid() != 0) {
    return text + " (RLIMIT_RTPRIO is 0: set LimitRTPRIO= in the unit or run as root)";
  }
  std::ifstream cgroup("/proc/self/cgroup");
  std::string line;
  while (std::getline(cgroup, line)) {
    if (line.find("cpu") != std::string::npos && line.find(":/") != std::string::npos) {
      return text + " (the process is in cgroup '" + line +
             "', which may have no real-time budget: cpu.rt_runtime_us = 0)";
    }
  }
  return text;
}

void PrefaultStack(size_t bytes) noexcept {
  // Touch the stack pages now so the RT loop never page-faults on first use.
  auto* volatile probe = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (size_t i = 0; i < bytes; i += 4096) probe[i] = 0;
}

}  // namespace

std::string RtReport::Summary() const {
  std::string s;
  s += fifo ? "SCHED_FIFO " + std::to_string(priority) : "SCHED_OTHER (" + (fifo_error.empty() ? std::string("not requested") : fifo_error) + ")";
  s += pinned ? ", cpu " + std::to_string(cpu) : ", unpinned" + (affinity_error.empty() ? std::string() : " (" + affinity_error + ")");
  s += memory_locked ? ", memory locked" : ", memory not locked (" + mlock_error + ")";
  s += ", stack prefaulted " + std::to_string(prefaulted_stack_bytes / 1024) + " KiB";
  return s;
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
        report.fifo_error = ExplainFifoRefusal(err);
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
        report.affinity_error = ErrnoText(err);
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
      PrefaultStack(request.prefault_stack_bytes);
      report.prefaulted_stack_bytes = request.prefault_stack_bytes;
    }
  } catch (...) {
    // std::string may throw bad_alloc while formatting a report; the report stays partial.
  }
  return report;
}

}  // namespace rotorlab::rt
