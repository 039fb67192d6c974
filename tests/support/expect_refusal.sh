# Sourced by the tests of a command's bad input. expect_refusal WHAT PATTERN COMMAND...: runs
# COMMAND and fails (with fail, which the sourcing script defines) unless it exits 2 with PATTERN
# in its stderr. Its output goes to $work/refusal.{out,err}.
expect_refusal() {
  local what=$1 pattern=$2
  shift 2
  set +e
  "$@" > "$work/refusal.out" 2> "$work/refusal.err"
  local rc=$?
  set -e
  [ $rc -eq 2 ] || { cat "$work/refusal.err"; fail "$what: exit $rc, expected 2"; }
  grep -q "$pattern" "$work/refusal.err" || { cat "$work/refusal.err"; fail "$what: the message does not say '$pattern'"; }
}
