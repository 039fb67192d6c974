#!/usr/bin/env bash
# The web ground station end to end (issue 9): rotorlabd and rotorlab-sim on a simulated TRMS,
# `rotorlab web` in front of them, and web/tests/e2e.mjs driving Debian's headless Chromium
# through it. Screenshots in BUILD_DIR/web-e2e/. Usage: web_e2e.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
bin=$build/bin
out=$build/web-e2e
work=$(mktemp -d /tmp/rotorlab-web.XXXXXX)
source "$src/tests/support/processes.sh"
[ -x /usr/bin/chromium ] || fail "Debian's chromium is not installed (scripts/install-deps.sh)"
[ -d "$src/web/node_modules/playwright-core" ] || fail "playwright-core missing: scripts/install-deps.sh runs npm ci in web/"

rig=web-$$
sed -e "s/name = \"trms\"/name = \"$rig\"/" -e "s/domain = 0/domain = 67/" "$src/config/trms-sim.toml" > "$work/rig.toml"
head -c 24 /dev/urandom | base64 | tr -d '/+=' > "$work/token"

start_rig "$work/rig.toml" rig
daemon=$daemon_pid
"$bin/rotorlab" web -c "$work/rig.toml" --port 0 --port-file "$work/port" --operator-token-file "$work/token" > "$work/web.out" 2> "$work/web.err" &
pids+=($!)
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
[ -s "$work/port" ] || fail "rotorlab web did not start"

node "$src/web/tests/e2e.mjs" --url "http://127.0.0.1:$(cat "$work/port")/" --token-file "$work/token" --out "$out" || fail "the browser test failed"
# The STOP button stopped the daemon cleanly.
for _ in $(seq 50); do kill -0 $daemon 2>/dev/null || break; sleep 0.1; done
kill -0 $daemon 2>/dev/null && fail "the daemon still runs after STOP"
wait $daemon || fail "the daemon exited with $? after STOP"
grep -q "stop from .*:web/127.0.0.1" "$work/rig-daemon.err" || fail "the daemon's log does not name the web client that stopped it"
echo "screenshots: $out"
