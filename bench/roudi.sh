# Sourced by the benchmarks that need iceoryx: a RouDi of their own unless one is running, and its
# stop for their cleanup (one they did not start is left alone).
started_roudi=""
roudi_start() {  # $1 = its log file
  pgrep -x iox-roudi > /dev/null && return 0
  iox-roudi -l warning > "${1:-/dev/null}" 2>&1 &
  started_roudi=$!
  for _ in $(seq 100); do [ -e /dev/shm/iceoryx_mgmt ] && break; sleep 0.05; done
}
roudi_stop() {
  if [ -n "$started_roudi" ]; then
    kill "$started_roudi" 2> /dev/null || true
    wait "$started_roudi" 2> /dev/null || true
    started_roudi=""
  fi
}
