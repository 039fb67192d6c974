#pragma once
// The `rotorlab` verbs. Each returns the process exit code: 0 ok, 2 no answer from the rig.

#include "dds_client.hpp"

namespace rotorlab::tools {

struct MonitorOptions {
  int count = 0;         ///< stop after N State samples (0: until Ctrl-C)
  bool json = false;     ///< JSON lines instead of the live view
  double seconds = 0.0;  ///< stop after this long (0: no limit)
};

int RunMonitor(const ConnectOptions& connect, const MonitorOptions& options);
int RunStatus(const ConnectOptions& connect, bool json);

}  // namespace rotorlab::tools
