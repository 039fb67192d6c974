# Sourced by the benchmarks that run the stack: a RouDi of their own unless one is running, its
# stop for their cleanup (one they did not start is left alone), and a timed run of rotorlabd.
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

# rotorlabd on a deployment for a measured window: started, 2 s for its start-up, `rotorlab timing
# reset`, SECONDS, then its Status (with the timing histograms) to OUT, stopped.
daemon_timing_run() {  # $1 = build dir, $2 = deployment, $3 = seconds, $4 = Status JSON out, $5 = its stderr
  "$1/bin/rotorlabd" --config "$2" > /dev/null 2> "${5:-/dev/null}" &
  local d=$!
  sleep 2
  "$1/bin/rotorlab" timing reset -c "$2" > /dev/null
  sleep "$3"
  "$1/bin/rotorlab" status -c "$2" --json > "$4"
  kill -TERM "$d"
  wait "$d" || true
}
