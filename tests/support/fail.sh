# Sourced by the test scripts that run experiments: fail MESSAGE prints it, then what the shared
# iox-roudi of the test fixture (roudi_fixture.sh) last warned of (a process it removed for not
# responding is the usual cause of a lockstep run that stalls), and exits 1.
fail() {
  echo "FAIL: $*" >&2
  local log=${ROTORLAB_ROUDI_STATE:-/tmp/rotorlab-test-roudi}.log
  if [ -s "$log" ]; then
    echo "--- the fixture's iox-roudi ($log), last lines:" >&2
    tail -15 "$log" >&2
  fi
  exit 1
}
