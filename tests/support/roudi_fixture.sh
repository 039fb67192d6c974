#!/usr/bin/env bash
# ctest fixture: start an iox-roudi for the integration tests, or reuse one that already runs;
# stop it afterwards only if we started it. Usage: roudi_fixture.sh start|stop
set -u
state=${ROTORLAB_ROUDI_STATE:-/tmp/rotorlab-test-roudi}
case "${1:-}" in
  start)
    if pgrep -x iox-roudi >/dev/null; then
      echo reused > "$state.owner"
      echo "reusing the running iox-roudi (pid $(pgrep -x iox-roudi | head -1))"
      exit 0
    fi
    iox-roudi -l warning > "$state.log" 2>&1 &
    echo $! > "$state.pid"
    echo ours > "$state.owner"
    for _ in $(seq 200); do
      if [ -e /dev/shm/iceoryx_mgmt ] && kill -0 "$(cat "$state.pid")" 2>/dev/null; then
        echo "started iox-roudi (pid $(cat "$state.pid"))"
        exit 0
      fi
      sleep 0.05
    done
    echo "iox-roudi did not come up within 10 s:" >&2
    cat "$state.log" >&2
    exit 1
    ;;
  stop)
    if [ "$(cat "$state.owner" 2>/dev/null)" = ours ]; then
      pid=$(cat "$state.pid")
      kill -TERM "$pid" 2>/dev/null
      for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
      kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
      echo "stopped iox-roudi (pid $pid)"
    else
      echo "left the reused iox-roudi running"
    fi
    rm -f "$state.owner" "$state.pid"
    exit 0
    ;;
  *)
    echo "usage: $0 start|stop" >&2
    exit 2
    ;;
esac
