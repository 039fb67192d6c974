#!/usr/bin/env bash
# ctest `system_lab_pc` (label system): rotorlab on a lab PC, proven on a booted systemd.
#
# A clean Debian 12 root (debootstrap minbase + systemd, cached between runs, copied fresh for each
# run) is booted as a container with systemd as its PID 1. Inside it, as a lab's admin would:
#   A. apt install of this build's package: the demo rig runs, READY after its first good cycle,
#      the RT thread SCHED_FIFO with its memory locked (read from /proc), cycles advancing;
#      hardening scores; kill -9 of rotorlabd, of the simulator and of RouDi, a stalled daemon
#      killed by the watchdog, reload, stop, the journal's priorities; a second rig (CE-150) beside
#      the TRMS, both controlled, one's crash not disturbing the other; a reboot; then
#      docs/tutorial.md, every command as written (rotorlab-dev from a local apt repository, a
#      student in rotorlab-operators, her controller built, checked, installed and swapped into
#      the running rig through the daemon's preflight).
#   B. apt purge leaves no file of the package.
#   C. the previous release's package (0.3.0, built from its commit and cached), a local edit of a
#      deployment, the upgrade to this one: the edit kept, each running rig restarted once; purge.
# Every figure is printed; any failure exits 1 with the reason. A machine that cannot boot the
# container fails too: this test never skips.
#
# Usage: lab_pc.sh BUILD_DIR SOURCE_DIR
# Environment: ROTORLAB_SYSTEM_CACHE (default /var/cache/rotorlab-system): the cached root, the
# previous package, the apt archives; ROTORLAB_SYSTEM_KEEP=1 keeps the container's root afterwards.
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
cache=${ROTORLAB_SYSTEM_CACHE:-/var/cache/rotorlab-system}
# The previous release: its package is built from this commit (the last one of 0.3.0).
prev_version=0.3.0
prev_commit=8858f7ce2e5afda9878036dc8f1cc8c279944d62
# The container shares the machine's network (apt inside reaches the mirror through it): its rigs
# use a DDS domain no other test uses.
domain=201
web_port=18431

fail() { echo "FAIL: $*" >&2; exit 1; }
say() { echo "== $*"; }
now() { echo "$EPOCHREALTIME"; }
since() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$1" "$(now)"; }
# jq-like access on the host: json FIELD... reads one JSON document on stdin.
json() { python3 -c '
import json, sys
d = json.load(sys.stdin)
for k in sys.argv[1:]:
    d = d[int(k)] if isinstance(d, list) else d[k]
print(json.dumps(d) if isinstance(d, (dict, list)) else d)' "$@"; }

[ "$(id -u)" -eq 0 ] || fail "needs root (debootstrap and systemd-nspawn)"
for tool in debootstrap systemd-nspawn nsenter pgrep cpack dpkg-deb lintian python3 git; do
  command -v "$tool" > /dev/null || fail "$tool not found (scripts/install-deps.sh installs it)"
done

mkdir -p "$cache/apt-archives/partial"
work=$(mktemp -d /var/tmp/rotorlab-system-XXXXXX)
root="$work/root"
nspawn_pid=""
pid1=""

stop_container() {
  if [ -n "$nspawn_pid" ] && kill -0 "$nspawn_pid" 2> /dev/null; then
    [ -n "$pid1" ] && nsenter -t "$pid1" -a systemctl poweroff > /dev/null 2>&1 || true
    for _ in $(seq 200); do kill -0 "$nspawn_pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$nspawn_pid" 2> /dev/null || true
    wait "$nspawn_pid" 2> /dev/null || true
  fi
  nspawn_pid=""
  pid1=""
}
cleanup() {
  local rc=$?
  if [ $rc -ne 0 ] && [ -n "$pid1" ]; then
    echo "--- the container's failed units and the rotorlab journal (last 80 lines) ---"
    nsenter -t "$pid1" -a systemctl --failed --no-pager 2>&1 || true
    nsenter -t "$pid1" -a journalctl --no-pager -n 80 -u 'rotorlab*' -u iox-roudi 2>&1 || true
  fi
  stop_container
  if [ "${ROTORLAB_SYSTEM_KEEP:-0}" = 1 ]; then echo "kept: $work"; else rm -rf "$work"; fi
  exit $rc
}
trap cleanup EXIT

# ---- the packages -----------------------------------------------------------------------------
say "packages"
mkdir -p "$work/debs"
t=$(now)
(cd "$build" && cpack -G DEB -B "$work/cpack" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack"; }
deb=$(ls "$work/cpack"/rotorlab_*_amd64.deb)
version=$(dpkg-deb -f "$deb" Version)
cp "$deb" "$work/debs/"
cp "$work/cpack"/rotorlab-dev_*_amd64.deb "$work/debs/" || fail "cpack made no rotorlab-dev package"
deb_name=$(basename "$deb")
echo "this build: $deb_name ($(du -h "$deb" | cut -f1)), cpack $(since "$t") s"
[ "$version" != "$prev_version" ] || fail "this build's version $version is the previous release's"

prev_dir="$cache/prev-$prev_version"
prev_deb="$prev_dir/rotorlab_${prev_version}_amd64.deb"
if [ ! -f "$prev_deb" ]; then
  git -C "$src" cat-file -e "$prev_commit^{commit}" 2> /dev/null ||
    fail "the previous release's commit $prev_commit is not in $src (a shallow clone?): cannot build its package"
  t=$(now)
  rm -rf "$prev_dir.tmp" && mkdir -p "$prev_dir.tmp/src"
  git -C "$src" archive "$prev_commit" | tar -x -C "$prev_dir.tmp/src"
  {
    # Only what the package installs (0.3.0 cannot configure without its tests, so they are
    # configured, not built).
    cmake -S "$prev_dir.tmp/src" -B "$prev_dir.tmp/build" -G Ninja -DROTORLAB_BUILD_BENCH=OFF -DROTORLAB_WERROR=OFF -DCMAKE_SKIP_INSTALL_ALL_DEPENDENCY=ON &&
      cmake --build "$prev_dir.tmp/build" -j "$(nproc)" --target rotorlabd rotorlab-sim rotorlab-comedi rotorlab rotorlab_plugin_trms_pid \
        rotorlab_plugin_pid_c rotorlab_plugin_lqg rotorlab_plugin_quad_pid rotorlab_plugin_flc_t1 rotorlab_plugin_flc_it2 rotorlab_plugin_lmn_hinf &&
      (cd "$prev_dir.tmp/build" && cpack -G DEB -B "$prev_dir.tmp/out")
  } > "$prev_dir.tmp.log" 2>&1 || { tail -40 "$prev_dir.tmp.log"; fail "building the $prev_version package from $prev_commit"; }
  mkdir -p "$prev_dir"
  mv "$prev_dir.tmp/out/rotorlab_${prev_version}_amd64.deb" "$prev_deb"
  rm -rf "$prev_dir.tmp" "$prev_dir.tmp.log"
  echo "previous release: built $(basename "$prev_deb") from ${prev_commit:0:12} in $(since "$t") s (cached in $prev_dir)"
else
  echo "previous release: $(basename "$prev_deb") (cached in $prev_dir)"
fi
cp "$prev_deb" "$work/debs/"

# lintian: clean but for the tags docs/service.md justifies (each one there, with the reason).
allowed_tags="bogus-mail-host bogus-mail-host-in-debian-changelog no-copyright-file maintainer-script-calls-systemctl no-manual-page"
lintian --no-tag-display-limit "$deb" > "$work/lintian.txt" 2>&1 || true
unexpected=$(grep -E '^[EW]: ' "$work/lintian.txt" | awk '{print $3}' | sort -u | grep -vxF -f <(tr ' ' '\n' <<< "$allowed_tags" | sed '/^$/d') || true)
echo "lintian: $(grep -cE '^[EWI]: ' "$work/lintian.txt" || true) tags, kinds: $(grep -E '^[EWI]: ' "$work/lintian.txt" | awk '{print $3}' | sort -u | tr '\n' ' ')"
[ -z "$unexpected" ] || { cat "$work/lintian.txt"; fail "lintian tags not justified in docs/service.md: $unexpected"; }

# ---- the clean Debian 12 root ---------------------------------------------------------------------
say "root"
pristine="$cache/bookworm-minbase"
if [ ! -f "$pristine/.complete" ]; then
  # The mirror is the machine's own (its apt sources); it is read here, never written anywhere.
  mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2> /dev/null || true)
  [ -n "$mirror" ] || mirror=$(awk '$1 == "deb" && $0 ~ /bookworm/ {for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) {print $i; exit}}' /etc/apt/sources.list 2> /dev/null || true)
  [ -n "$mirror" ] || fail "no Debian mirror in this machine's apt sources"
  t=$(now)
  rm -rf "$pristine.tmp"
  debootstrap --variant=minbase --include=systemd,systemd-sysv,dbus bookworm "$pristine.tmp" "$mirror" > "$work/debootstrap.log" 2>&1 ||
    { tail -20 "$work/debootstrap.log"; fail "debootstrap"; }
  # Not a real machine: no host name, and the default target is multi-user.
  echo rotorlab-lab-pc > "$pristine.tmp/etc/hostname"
  touch "$pristine.tmp/.complete"
  rm -rf "$pristine" && mv "$pristine.tmp" "$pristine"
  echo "debootstrap minbase bookworm: $(since "$t") s, $(du -sh "$pristine" | cut -f1)"
fi
t=$(now)
cp -a "$pristine" "$root"
rm -f "$root/.complete"
echo "fresh root copied in $(since "$t") s"

# ---- booting it -----------------------------------------------------------------------------------
boots=0
inside() { nsenter -t "$pid1" -a "$@"; }
boot() {
  boots=$((boots + 1))
  local t0
  t0=$(now)
  systemd-nspawn -D "$root" --register=no --keep-unit --console=passive --capability=CAP_IPC_LOCK \
    --bind="$cache/apt-archives:/var/cache/apt/archives" --bind-ro="$work/debs:/srv/debs" -b > "$work/nspawn.$boots.log" 2>&1 &
  nspawn_pid=$!
  pid1=""
  for _ in $(seq 300); do
    pid1=$(pgrep -P "$nspawn_pid" -x systemd || true)
    [ -n "$pid1" ] && break
    kill -0 "$nspawn_pid" 2> /dev/null || { cat "$work/nspawn.$boots.log"; fail "systemd-nspawn exited while booting"; }
    sleep 0.1
  done
  [ -n "$pid1" ] || { cat "$work/nspawn.$boots.log"; fail "no systemd in the container after 30 s"; }
  local state
  # Until systemd's bus is up, systemctl cannot ask; then --wait waits for the boot to end.
  for _ in $(seq 600); do
    state=$(timeout 120 nsenter -t "$pid1" -a systemctl is-system-running --wait 2>&1 || true)
    case "$state" in *"Failed to connect"*) sleep 0.1 ;; *) break ;; esac
  done
  [ "$state" = running ] || { nsenter -t "$pid1" -a systemctl --failed --no-pager || true; fail "is-system-running: '$state', not running"; }
  echo "boot $boots: systemd PID 1 (host PID $pid1), is-system-running: $state after $(since "$t0") s"
}
unit_pid() { inside systemctl show -p MainPID --value "$1"; }
unit_prop() { inside systemctl show -p "$2" --value "$1"; }
status() { inside rotorlab status -c "/etc/rotorlab/$1.toml" --json --timeout 10; }
timing_reset() { inside rotorlab timing reset -c "/etc/rotorlab/$1.toml" --timeout 10 > /dev/null; }
# timing_window RIG SECONDS: the rig's Status SECONDS after a timing reset.
timing_window() { timing_reset "$1" && sleep "$2" && status "$1"; }
# wait_until SECONDS CMD...: poll CMD every 0.1 s until it succeeds.
wait_until() {
  local limit=$1
  shift
  local t0
  t0=$(now)
  while ! "$@" > /dev/null 2>&1; do
    python3 -c "import sys; sys.exit(0 if float(sys.argv[2]) - float(sys.argv[1]) < float(sys.argv[3]) else 1)" "$t0" "$(now)" "$limit" || return 1
    sleep 0.1
  done
}
active() { [ "$(inside systemctl is-active "$1" 2> /dev/null)" = active ]; }
new_pid() { local p; p=$(unit_pid "$1"); [ "$p" != 0 ] && [ "$p" != "$2" ] && active "$1"; }
# The rig is controlled: the daemon's Status says running and safety ok, and its cycle count and
# fresh samples advance.
controlled() {
  local a b
  a=$(status "$1") || return 1
  [ "$(json mode <<< "$a")" = running ] && [ "$(json safety <<< "$a")" = ok ] || return 1
  sleep 0.3
  b=$(status "$1") || return 1
  [ "$(json cycle <<< "$b")" -gt "$(json cycle <<< "$a")" ] && [ "$(json sensor_samples <<< "$b")" -gt "$(json sensor_samples <<< "$a")" ] &&
    [ "$(json safety <<< "$b")" = ok ]
}
# The RT thread of a unit, as the kernel sees it: policy, priority, CPUs; memory locked; caps.
rt_facts() {
  local unit=$1 pid tid
  pid=$(unit_pid "$unit")
  tid=$(inside sh -c "for t in /proc/$pid/task/*; do [ \"\$(cat \$t/comm)\" = rotorlab-rt ] && echo \${t##*/}; done; true")
  [ -n "$tid" ] || fail "$unit: no thread named rotorlab-rt in /proc/$pid/task"
  local stat tstatus pstatus
  stat=$(inside cat "/proc/$pid/task/$tid/stat")
  tstatus=$(inside cat "/proc/$pid/task/$tid/status")
  pstatus=$(inside cat "/proc/$pid/status")
  python3 - "$stat" "$tstatus" "$pstatus" "$(inside id -u rotorlab)" << 'EOF'
import sys
stat, tstatus, pstatus, rotorlab_uid = sys.argv[1:5]
fields = stat.rsplit(")", 1)[1].split()
# Fields 40 and 41 of /proc/PID/task/TID/stat (proc(5)); fields[0] is field 3.
rt_priority, policy = int(fields[37]), int(fields[38])
def kv(text):
    return {l.split(":", 1)[0]: l.split(":", 1)[1].strip() for l in text.splitlines() if ":" in l}
t, p = kv(tstatus), kv(pstatus)
names = {0: "SCHED_OTHER", 1: "SCHED_FIFO", 2: "SCHED_RR"}
print(f"policy={names.get(policy, policy)} priority={rt_priority} cpus={t['Cpus_allowed_list']} "
      f"uid={p['Uid'].split()[0]} rotorlab_uid={rotorlab_uid} vmlck_kib={p['VmLck'].split()[0]} vmrss_kib={p['VmRSS'].split()[0]} "
      f"capeff={p['CapEff']} capamb={p['CapAmb']}")
EOF
}
# check_rt UNIT PRIORITY CPU: SCHED_FIFO at PRIORITY on CPU, as user rotorlab, memory locked beyond
# the machine's RLIMIT_MEMLOCK (so through CAP_IPC_LOCK), with exactly CAP_SYS_NICE and CAP_IPC_LOCK.
check_rt() {
  local facts
  facts=$(rt_facts "$1")
  echo "$1 RT thread: $facts"
  python3 - "$facts" "$2" "$3" << 'EOF' || fail "$1: the RT thread did not get what its deployment asks"
import sys
f = dict(kv.split("=") for kv in sys.argv[1].split())
want_prio, want_cpu = sys.argv[2], sys.argv[3]
caps = (1 << 23) | (1 << 14)  # CAP_SYS_NICE, CAP_IPC_LOCK
problems = []
if f["policy"] != "SCHED_FIFO": problems.append("policy " + f["policy"])
if f["priority"] != want_prio: problems.append("priority " + f["priority"])
if f["cpus"] != want_cpu: problems.append("cpus " + f["cpus"])
if f["uid"] != f["rotorlab_uid"] or f["uid"] == "0": problems.append("uid " + f["uid"])
# Locked: at least 90 % of the resident set and more than the 8 MiB a plain user may lock.
if int(f["vmlck_kib"]) < 0.9 * int(f["vmrss_kib"]) or int(f["vmlck_kib"]) <= 8192: problems.append("VmLck " + f["vmlck_kib"] + " kB")
if int(f["capeff"], 16) != caps or int(f["capamb"], 16) != caps: problems.append("caps eff " + f["capeff"] + " amb " + f["capamb"])
if problems: print("  wrong: " + ", ".join(problems)); sys.exit(1)
EOF
}
# The rigs of this test talk on their own DDS domain: a lab's local edit of its deployments.
own_domain() { inside sed -i "s/^domain = 0$/domain = $domain/" "/etc/rotorlab/$1.toml"; }

boot
inside test -d /run/systemd/system || fail "no /run/systemd/system in the container"

# ---- A. install ------------------------------------------------------------------------------------
say "A. apt install ./$deb_name on the clean root"
inside apt-get update -q > "$work/apt-update.log" 2>&1 || { cat "$work/apt-update.log"; fail "apt-get update in the container"; }
t=$(now)
inside env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "/srv/debs/$deb_name" > "$work/apt-install.log" 2>&1 ||
  { tail -30 "$work/apt-install.log"; fail "apt install of $deb_name"; }
echo "apt install: $(since "$t") s, $(grep -c '^Setting up ' "$work/apt-install.log") packages set up, every dependency from Debian"
for u in iox-roudi.service rotorlab-sim@trms-sim.service rotorlabd@trms-sim.service; do
  wait_until 30 active "$u" || fail "$u is not active after the install ($(inside systemctl is-active "$u" || true))"
  [ "$(inside systemctl is-enabled "$u")" = enabled ] || fail "$u is not enabled"
done
echo "units active and enabled: iox-roudi, rotorlab-sim@trms-sim, rotorlabd@trms-sim"
plugins_dir=$(inside stat -c '%U:%G %a' /var/lib/rotorlab/plugins || true)
[ "$plugins_dir" = "root:rotorlab-operators 2775" ] || fail "/var/lib/rotorlab/plugins is '$plugins_dir', expected root:rotorlab-operators 2775"
echo "users' plugin directory: /var/lib/rotorlab/plugins, $plugins_dir"
# READY=1 came with the first good cycle: systemd's "Started" follows the daemon's "RT thread:"
# line (logged before its first cycle), and the "first good cycle" line is the same moment (two
# sources that journald orders only to within a millisecond or so; integration_service proves the
# exact order against a notify socket).
journal_ready=$(inside journalctl -u rotorlabd@trms-sim.service -o json --no-pager | python3 -c '
import json, sys
ready = started = rt = None
for line in sys.stdin:
    e = json.loads(line)
    msg = e.get("MESSAGE", "")
    if not isinstance(msg, str): continue
    ts = int(e["__MONOTONIC_TIMESTAMP"])
    if rt is None and msg.startswith("RT thread:"): rt = ts
    if ready is None and "first good cycle" in msg: ready = (ts, msg)
    if started is None and msg.startswith("Started ") and e.get("_PID") == "1": started = ts
if ready is None or started is None or rt is None: print("missing", rt, ready, started); sys.exit(1)
print(f"{ready[1]!r}; systemd logged it started {(started - rt) / 1000:.1f} ms after the RT setup and {(started - ready[0]) / 1000:+.1f} ms from that line")
sys.exit(0 if started > rt else 1)') || fail "READY=1 not after the RT loop started: $journal_ready"
echo "READY: $journal_ready"

own_domain trms-sim
inside systemctl restart rotorlabd@trms-sim.service
wait_until 30 controlled trms-sim || fail "rotorlabd@trms-sim: rig not controlled on domain $domain"
s1=$(status trms-sim)
sleep 1
s2=$(status trms-sim)
echo "rotorlab status: cycle $(json cycle <<< "$s1") -> $(json cycle <<< "$s2") in 1 s, safety $(json safety <<< "$s2"), rt: $(json rt <<< "$s2")"
[ "$(json cycle <<< "$s2")" -gt "$(json cycle <<< "$s1")" ] || fail "cycles do not advance"
check_rt rotorlabd@trms-sim.service 80 1

say "A. hardening (systemd-analyze security)"
for pair in rotorlabd@trms-sim.service:5.0 rotorlab-sim@trms-sim.service:3.0 iox-roudi.service:3.0; do
  u=${pair%%:*}
  limit=${pair##*:}
  score=$(inside systemd-analyze security --no-pager "$u" 2>&1 | sed -n 's/.*Overall exposure level for .*: \([0-9.]*\) .*/\1/p')
  [ -n "$score" ] || fail "no exposure level for $u"
  echo "$u: exposure $score (at most $limit)"
  python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) else 1)" "$score" "$limit" || fail "$u exposure $score > $limit"
done

say "A. lifecycle"
# kill -9 of the daemon: systemd restarts it, it takes the rig again.
old=$(unit_pid rotorlabd@trms-sim.service)
t=$(now)
inside systemctl kill -s KILL rotorlabd@trms-sim.service
wait_until 30 new_pid rotorlabd@trms-sim.service "$old" || fail "rotorlabd not restarted after kill -9"
restarted=$(since "$t")
wait_until 30 controlled trms-sim || fail "rig not controlled after the daemon's restart"
echo "kill -9 rotorlabd: restarted and READY (its first good cycle) after $restarted s; rotorlab status confirms the rig controlled after $(since "$t") s"

# kill -9 of the simulator: a new simulator is a new rig, so the daemon restarts with it (PartOf).
old_sim=$(unit_pid rotorlab-sim@trms-sim.service)
old=$(unit_pid rotorlabd@trms-sim.service)
t=$(now)
inside systemctl kill -s KILL rotorlab-sim@trms-sim.service
wait_until 30 new_pid rotorlab-sim@trms-sim.service "$old_sim" || fail "rotorlab-sim not restarted after kill -9"
sim_back=$(since "$t")
wait_until 30 new_pid rotorlabd@trms-sim.service "$old" || fail "rotorlabd not restarted with the simulator"
wait_until 30 controlled trms-sim || fail "rig not controlled after the simulator's restart"
sim_at=$(unit_prop rotorlab-sim@trms-sim.service ActiveEnterTimestampMonotonic)
daemon_at=$(unit_prop rotorlabd@trms-sim.service ActiveEnterTimestampMonotonic)
[ "$daemon_at" -ge "$sim_at" ] || fail "the daemon became active before the restarted simulator"
echo "kill -9 rotorlab-sim: simulator back after $sim_back s, daemon restarted after it (+$(((daemon_at - sim_at) / 1000)) ms), rig controlled after $(since "$t") s"

# kill -9 of RouDi: everything restarts in order (PartOf=iox-roudi.service).
old_roudi=$(unit_pid iox-roudi.service)
old_sim=$(unit_pid rotorlab-sim@trms-sim.service)
old=$(unit_pid rotorlabd@trms-sim.service)
t=$(now)
inside systemctl kill -s KILL iox-roudi.service
wait_until 30 new_pid iox-roudi.service "$old_roudi" || fail "RouDi not restarted after kill -9"
wait_until 30 new_pid rotorlab-sim@trms-sim.service "$old_sim" || fail "rotorlab-sim not restarted with RouDi"
wait_until 30 new_pid rotorlabd@trms-sim.service "$old" || fail "rotorlabd not restarted with RouDi"
wait_until 30 controlled trms-sim || fail "rig not controlled after RouDi's restart"
roudi_at=$(unit_prop iox-roudi.service ActiveEnterTimestampMonotonic)
sim_at=$(unit_prop rotorlab-sim@trms-sim.service ActiveEnterTimestampMonotonic)
daemon_at=$(unit_prop rotorlabd@trms-sim.service ActiveEnterTimestampMonotonic)
[ "$sim_at" -ge "$roudi_at" ] && [ "$daemon_at" -ge "$sim_at" ] || fail "restart order: roudi $roudi_at, sim $sim_at, daemon $daemon_at"
echo "kill -9 iox-roudi: RouDi, simulator, daemon restarted in that order (+$(((sim_at - roudi_at) / 1000)), +$(((daemon_at - sim_at) / 1000)) ms), rig controlled after $(since "$t") s"

# A stalled daemon (SIGSTOP: its RT loop and supervisor stand still) is killed by the watchdog.
old=$(unit_pid rotorlabd@trms-sim.service)
watchdog_usec=$(unit_prop rotorlabd@trms-sim.service WatchdogUSec)
t=$(now)
inside systemctl kill -s STOP rotorlabd@trms-sim.service
wait_until 30 new_pid rotorlabd@trms-sim.service "$old" || fail "stalled rotorlabd not restarted"
stalled=$(since "$t")
grep -q "Watchdog timeout" <<< "$(inside journalctl -u rotorlabd@trms-sim.service --no-pager -o cat)" || fail "no watchdog timeout in the journal"
wait_until 30 controlled trms-sim || fail "rig not controlled after the watchdog's restart"
echo "SIGSTOP rotorlabd (WatchdogSec $watchdog_usec): killed by the watchdog and restarted after $stalled s, rig controlled after $(since "$t") s"

# systemctl reload: parameters from the edited file, live, in the same process, with every cycle
# run on a fresh sample by the controller (stale 0, no rollback, no fault). Timer boundaries that
# the VM made the RT thread miss are printed for the reload's 3 s and for 3 s without one.
quiet=$(timing_window trms-sim 3)
pid_before_reload=$(unit_pid rotorlabd@trms-sim.service)
inside sed -i 's/^kp_el = 1.0$/kp_el = 1.2/' /etc/rotorlab/trms-sim.toml
before=$(status trms-sim)
version_before=$(json param_version <<< "$before")
timing_reset trms-sim
t=$(now)
inside systemctl reload rotorlabd@trms-sim.service
reloaded() { [ "$(status trms-sim | json param_version)" -gt "$version_before" ]; }
wait_until 10 reloaded || fail "systemctl reload: parameter version still $version_before"
applied=$(since "$t")
sleep 1
after=$(status trms-sim)
params=$(inside rotorlab params -c /etc/rotorlab/trms-sim.toml --json --timeout 10)
stale=$(($(json stale_cycles <<< "$after") - $(json stale_cycles <<< "$before")))
echo "systemctl reload: parameter version $version_before -> $(json param_version <<< "$after") within $applied s, $(grep -o '"kp_el":[0-9.]*' <<< "$params" | head -1), same process: $([ "$(unit_pid rotorlabd@trms-sim.service)" = "$pid_before_reload" ] && echo yes || echo no), stale cycles $stale, rollbacks $(json rollbacks <<< "$before") -> $(json rollbacks <<< "$after"), faults $(json faults <<< "$before") -> $(json faults <<< "$after"); timer boundaries missed: $(json timing missed <<< "$after") in the reload's window of $(json timing samples <<< "$after") cycles, $(json timing missed <<< "$quiet") in $(json timing samples <<< "$quiet") cycles without a reload"
[ "$(unit_pid rotorlabd@trms-sim.service)" = "$pid_before_reload" ] || fail "reload restarted the daemon"
[ "$stale" -eq 0 ] || fail "reload: $stale stale cycles"
[ "$(json rollbacks <<< "$after")" = "$(json rollbacks <<< "$before")" ] && [ "$(json faults <<< "$after")" = "$(json faults <<< "$before")" ] || fail "reload: a rollback or a fault"
[ "$(json safety <<< "$after")" = ok ] || fail "reload: safety $(json safety <<< "$after")"
grep -q '"kp_el":1.2' <<< "$params" || fail "reload: kp_el is not 1.2: $params"

# systemctl stop: the daemon leaves the rig at its safe output (the simulator holds it) and exits 0.
t=$(now)
inside systemctl stop rotorlabd@trms-sim.service
echo "systemctl stop rotorlabd@trms-sim: $(since "$t") s, Result=$(unit_prop rotorlabd@trms-sim.service Result), exit status $(unit_prop rotorlabd@trms-sim.service ExecMainStatus)"
[ "$(unit_prop rotorlabd@trms-sim.service Result)" = success ] && [ "$(unit_prop rotorlabd@trms-sim.service ExecMainStatus)" = 0 ] || fail "stop did not end cleanly"
sleep 0.3
grep -q "holding its final (safe) command" <<< "$(inside journalctl -u rotorlab-sim@trms-sim.service --no-pager -o cat -n 20)" || fail "the simulator did not get the final safe command"
echo "the simulator holds the daemon's final (safe) command"
inside systemctl start rotorlabd@trms-sim.service
wait_until 30 controlled trms-sim || fail "rig not controlled after start"

# The journal keeps the daemon's levels: -p warning shows warnings (the stale samples of the
# simulator's kill) and nothing below.
warnings=$(inside journalctl -u rotorlabd@trms-sim.service -p warning -o json --no-pager | python3 -c '
import json, sys
n = bad = 0
for line in sys.stdin:
    e = json.loads(line)
    if e.get("SYSLOG_IDENTIFIER") != "rotorlabd": continue
    n += 1
    bad += int(e["PRIORITY"]) > 4
print(n, bad)')
infos=$(inside journalctl -u rotorlabd@trms-sim.service -p info -o json --no-pager | python3 -c '
import json, sys
print(sum(1 for l in sys.stdin if json.loads(l).get("SYSLOG_IDENTIFIER") == "rotorlabd" and int(json.loads(l)["PRIORITY"]) == 6))')
echo "journal: rotorlabd lines at warning or worse: ${warnings% *} (below warning among them: ${warnings#* }), at info: $infos"
[ "${warnings% *}" -gt 0 ] && [ "${warnings#* }" -eq 0 ] && [ "$infos" -gt 0 ] || fail "the journal does not keep the daemon's priorities"

say "A. two rigs on one PC: the TRMS and the CE-150 under one RouDi"
own_domain ce150-lmn
inside systemctl enable --now rotorlab-sim@ce150-lmn.service rotorlabd@ce150-lmn.service > /dev/null 2>&1
wait_until 60 controlled ce150-lmn || fail "the CE-150 rig is not controlled"
wait_until 30 controlled trms-sim || fail "the TRMS rig is not controlled beside the CE-150"
check_rt rotorlabd@ce150-lmn.service 70 0
check_rt rotorlabd@trms-sim.service 80 1
[ "$(unit_pid iox-roudi.service)" != 0 ] && [ "$(inside systemctl list-units --plain --no-legend 'iox-roudi*' | wc -l)" -eq 1 ] || fail "not one RouDi"
list=$(inside rotorlab list --domain "$domain" --loopback --json --timeout 10)
echo "rotorlab list: $list"
for rig in trms ce150; do grep -q "\"rig\":\"$rig\"" <<< "$list" || fail "rotorlab list does not show $rig"; done
# The web ground station shows both rigs: a WebSocket client reads a status message of each.
inside systemd-run --unit=rotorlab-web-test --property=User=rotorlab /usr/bin/rotorlab web --domain "$domain" --loopback --port "$web_port" > /dev/null
web_rigs=$(python3 "$src/tests/system/ws_rigs.py" 127.0.0.1 "$web_port" 20) || fail "the web station: $web_rigs"
echo "rotorlab web: status messages for rigs $web_rigs"
for rig in trms ce150; do grep -qw "$rig" <<< "$web_rigs" || fail "the web station does not show $rig"; done
inside systemctl stop rotorlab-web-test.service

# kill -9 of the TRMS daemon does not disturb the CE-150: its wake latency p99.9 over 5 s
# during the crash and restart against 5 s before, and its safety, cycles and samples.
quiet=$(timing_window ce150-lmn 5)
old=$(unit_pid rotorlabd@trms-sim.service)
timing_reset ce150-lmn
faults_before=$(json faults <<< "$quiet")
t=$(now)
inside systemctl kill -s KILL rotorlabd@trms-sim.service
wait_until 30 new_pid rotorlabd@trms-sim.service "$old" || fail "the TRMS daemon not restarted"
sleep 2
crash=$(status ce150-lmn)
p_quiet=$(json timing wake_latency_us p999 <<< "$quiet")
p_crash=$(json timing wake_latency_us p999 <<< "$crash")
echo "CE-150 while the TRMS daemon was killed and restarted ($(since "$t") s): wake latency p99.9 $p_crash us against $p_quiet us before: ratio $(python3 -c "import sys; print(f'{float(sys.argv[1]) / float(sys.argv[2]):.2f}')" "$p_crash" "$p_quiet"); samples $(json timing samples <<< "$crash"), stale cycles $(json stale_cycles <<< "$crash"), safety $(json safety <<< "$crash"), faults $(json faults <<< "$crash")"
[ "$(json safety <<< "$crash")" = ok ] && [ "$(json faults <<< "$crash")" = "$faults_before" ] && [ "$(json latched_fault <<< "$crash")" = "" ] ||
  fail "the CE-150 was disturbed by the TRMS daemon's crash"
[ "$(json stale_cycles <<< "$crash")" = "$(json stale_cycles <<< "$quiet")" ] || fail "the CE-150 ran stale cycles during the other rig's crash"
wait_until 30 controlled trms-sim || fail "the TRMS rig is not controlled after its daemon's restart"

say "A. the Comedi driver's unit and udev rule (no DAQ card here)"
inside test -f /usr/lib/udev/rules.d/60-rotorlab-comedi.rules || fail "no udev rule"
inside grep -q 'GROUP="iocard"' /usr/lib/udev/rules.d/60-rotorlab-comedi.rules || fail "udev rule without the iocard group"
grep -qw iocard <<< "$(inside id -nG rotorlab)" || fail "rotorlab is not in the iocard group"
inside systemd-analyze verify --man=no rotorlab-comedi@trms-comedi.service > "$work/verify-comedi.txt" 2>&1 || { cat "$work/verify-comedi.txt"; fail "systemd-analyze verify rotorlab-comedi@trms-comedi"; }
[ ! -s "$work/verify-comedi.txt" ] || { cat "$work/verify-comedi.txt"; fail "systemd-analyze verify warns about rotorlab-comedi@"; }
inside systemctl start rotorlab-comedi@trms-comedi.service || true
wait_until 10 sh -c "[ \"\$(nsenter -t $pid1 -a systemctl is-active rotorlab-comedi@trms-comedi.service)\" != activating ]" || true
# journald may take a moment to store what the exited driver wrote: wait for its first line.
comedi_journal() { inside journalctl -u rotorlab-comedi@trms-comedi.service -t rotorlab-comedi --no-pager -o cat | head -3 | tr '\n' ' ' || true; }
wait_until 10 sh -c "[ -n \"\$(nsenter -t $pid1 -a journalctl -u rotorlab-comedi@trms-comedi.service -t rotorlab-comedi --no-pager -o cat 2> /dev/null | head -1)\" ]" || true
comedi_msg=$(comedi_journal)
inside systemctl stop rotorlab-comedi@trms-comedi.service || true
inside systemctl reset-failed rotorlab-comedi@trms-comedi.service 2> /dev/null || true
echo "rotorlab-comedi@trms-comedi: udev rule installed (group iocard, rotorlab a member), unit verified; without a card: ${comedi_msg:-no message}"
[ -n "$comedi_msg" ] || fail "the Comedi driver said nothing without its card"

say "A. reboot"
for u in iox-roudi.service rotorlab-sim@trms-sim.service rotorlabd@trms-sim.service rotorlab-sim@ce150-lmn.service rotorlabd@ce150-lmn.service; do
  [ "$(inside systemctl is-enabled "$u")" = enabled ] || fail "$u not enabled before the reboot"
done
t=$(now)
inside systemctl reboot || true
set +e
wait "$nspawn_pid"
rc=$?
set -e
nspawn_pid=""
pid1=""
[ "$rc" -eq 133 ] || [ "$rc" -eq 0 ] || { cat "$work/nspawn.$boots.log"; fail "systemd-nspawn exited $rc on the reboot"; }
boot
for u in iox-roudi.service rotorlab-sim@trms-sim.service rotorlabd@trms-sim.service rotorlab-sim@ce150-lmn.service rotorlabd@ce150-lmn.service; do
  wait_until 60 active "$u" || fail "$u not active after the reboot"
done
wait_until 30 controlled trms-sim || fail "TRMS not controlled after the reboot"
wait_until 30 controlled ce150-lmn || fail "CE-150 not controlled after the reboot"
order=""
for rig in trms-sim ce150-lmn; do
  r=$(unit_prop iox-roudi.service ActiveEnterTimestampMonotonic)
  s=$(unit_prop "rotorlab-sim@$rig.service" ActiveEnterTimestampMonotonic)
  d=$(unit_prop "rotorlabd@$rig.service" ActiveEnterTimestampMonotonic)
  [ "$r" -le "$s" ] && [ "$s" -le "$d" ] || fail "$rig after the reboot: roudi $r, sim $s, daemon $d (us since boot)"
  order="$order $rig: sim +$(((s - r) / 1000)) ms, daemon ready +$(((d - r) / 1000)) ms;"
done
echo "reboot: every enabled unit up unattended after $(since "$t") s, in dependency order (after RouDi):$order"
check_rt rotorlabd@trms-sim.service 80 1

say "A. the tutorial (docs/tutorial.md): every command as written, a student's controller into the running rig"
# This build's packages as a lab's own apt repository, which the tutorial's apt-get reads.
(cd "$work/debs" && dpkg-scanpackages --multiversion . > Packages 2> /dev/null) || fail "dpkg-scanpackages"
inside sh -c 'echo "deb [trusted=yes] file:/srv/debs ./" > /etc/apt/sources.list.d/rotorlab-local.list'
inside apt-get update -q > "$work/apt-update2.log" 2>&1 || { cat "$work/apt-update2.log"; fail "apt-get update with the local repository"; }
inside useradd -m -s /bin/bash alice
# The console blocks' commands: "# " as root, "$ " as alice (a login shell, in her home).
python3 - "$src/docs/tutorial.md" > "$work/tutorial.cmds" << 'PY'
import sys
block = False
for line in open(sys.argv[1]):
    line = line.rstrip("\n")
    if line.startswith("```"):
        block = line == "```console"
        continue
    if block and line.startswith("# "):
        print("root\t" + line[2:])
    elif block and line.startswith("$ "):
        print("alice\t" + line[2:])
PY
[ "$(wc -l < "$work/tutorial.cmds")" -ge 10 ] || fail "docs/tutorial.md: only $(wc -l < "$work/tutorial.cmds") commands found"
n=0
while IFS=$'\t' read -r who cmd; do
  n=$((n + 1))
  t=$(now)
  if [ "$who" = root ]; then
    prompt="#"
    inside env DEBIAN_FRONTEND=noninteractive bash -c "$cmd" > "$work/tutorial.$n.log" 2>&1 < /dev/null || { tail -30 "$work/tutorial.$n.log"; fail "tutorial command $n (# $cmd)"; }
    if [ "$cmd" = "systemctl restart rotorlabd@trms-sim" ]; then
      wait_until 30 controlled trms-sim || fail "the rig not controlled after the tutorial's restart"
    fi
  else
    prompt="\$"
    inside runuser -l alice -c "$cmd" > "$work/tutorial.$n.log" 2>&1 < /dev/null || { tail -30 "$work/tutorial.$n.log"; fail "tutorial command $n (\$ $cmd)"; }
  fi
  echo "tutorial $n: $prompt $cmd ($(since "$t") s)"
done < "$work/tutorial.cmds"
# Status is published every 0.5 s: the last swap shows in the next one.
drives_my_pid() { [ "$(json controller <<< "$(status trms-sim)")" = my_pid ]; }
wait_until 10 drives_my_pid || true
s=$(status trms-sim)
echo "after the tutorial: controller $(json controller <<< "$s"), safety $(json safety <<< "$s"), swaps $(json swaps <<< "$s"), rollbacks $(json rollbacks <<< "$s"), faults $(json faults <<< "$s")"
[ "$(json controller <<< "$s")" = my_pid ] && [ "$(json safety <<< "$s")" = ok ] && [ "$(json rollbacks <<< "$s")" = 0 ] && [ "$(json faults <<< "$s")" = 0 ] ||
  fail "the tutorial did not leave my_pid driving the rig without a rollback or a fault"
# The preflight ran inside the hardened service, as user rotorlab: once per swap to my_pid.
preflights=$(inside journalctl -u rotorlabd@trms-sim.service --no-pager -o cat | grep -c "'my_pid' (/var/lib/rotorlab/plugins/librotorlab_my_pid.so) passed its preflight" || true)
[ "$preflights" -eq 2 ] || { inside journalctl -u rotorlabd@trms-sim.service --no-pager -n 40 -o cat; fail "expected 2 passed preflights of my_pid in the daemon's journal, found $preflights"; }
echo "the daemon's journal: $(inside journalctl -u rotorlabd@trms-sim.service --no-pager -o cat | grep "'my_pid'.*preflight" | tail -1)"
check_rt rotorlabd@trms-sim.service 80 1
inside rm /etc/apt/sources.list.d/rotorlab-local.list

# ---- B. purge -------------------------------------------------------------------------------------
say "B. apt purge"
inside dpkg-query -L rotorlab > "$work/files.txt"
inside env DEBIAN_FRONTEND=noninteractive apt-get purge -y -q rotorlab > "$work/purge.log" 2>&1 || { cat "$work/purge.log"; fail "apt purge"; }
left=$(inside sh -c 'while read -r f; do [ -e "$f" ] && [ ! -d "$f" ] && echo "$f"; done; true' < "$work/files.txt")
left="$left$(inside sh -c 'ls -d /etc/rotorlab /var/lib/rotorlab /etc/systemd/system/*.wants/rotorlab* /etc/systemd/system/*.wants/iox-roudi.service 2>/dev/null; true')"
running=$(inside sh -c 'for p in /proc/[0-9]*; do [ "$(stat -c %U $p 2>/dev/null)" = rotorlab ] && cat $p/comm; done; true')
echo "apt purge: $(wc -l < "$work/files.txt") paths were the package's; left: ${left:-none}; processes of rotorlab: ${running:-none}"
[ -z "$left" ] && [ -z "$running" ] || fail "purge left files or processes"

# ---- C. upgrade from the previous release ----------------------------------------------------------
say "C. upgrade from $prev_version, a local edit kept"
inside env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "/srv/debs/$(basename "$prev_deb")" > "$work/apt-prev.log" 2>&1 ||
  { tail -30 "$work/apt-prev.log"; fail "apt install of the $prev_version package"; }
[ "$(inside dpkg-query -W -f '${Version}' rotorlab)" = "$prev_version" ] || fail "not $prev_version installed"
# A lab's local edit of its deployment (a conffile), and a second rig of its own.
own_domain trms-sim
own_domain ce150-lmn
inside sed -i 's/^reference = \[0.2, 0.3\] .*$/reference = [0.25, 0.3]       # edited by the lab/' /etc/rotorlab/trms-sim.toml
inside grep -q 'edited by the lab' /etc/rotorlab/trms-sim.toml || fail "the local edit did not apply"
inside systemctl restart rotorlabd@trms-sim.service
inside systemctl enable --now rotorlab-sim@ce150-lmn.service rotorlabd@ce150-lmn.service > /dev/null 2>&1
wait_until 60 controlled trms-sim || fail "$prev_version: TRMS not controlled"
wait_until 60 controlled ce150-lmn || fail "$prev_version: CE-150 not controlled"
cursor=$(inside journalctl -n 0 --show-cursor --no-pager | sed -n 's/^-- cursor: //p')
declare -A inv
rig_units="rotorlab-sim@trms-sim.service rotorlabd@trms-sim.service rotorlab-sim@ce150-lmn.service rotorlabd@ce150-lmn.service"
for u in $rig_units; do inv[$u]=$(unit_prop "$u" InvocationID); done
t=$(now)
inside env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends -o Dpkg::Options::=--force-confold "/srv/debs/$deb_name" > "$work/apt-upgrade.log" 2>&1 ||
  { tail -30 "$work/apt-upgrade.log"; fail "apt upgrade to $version"; }
[ "$(inside dpkg-query -W -f '${Version}' rotorlab)" = "$version" ] || fail "not $version after the upgrade"
wait_until 60 controlled trms-sim || fail "TRMS not controlled after the upgrade"
wait_until 60 controlled ce150-lmn || fail "CE-150 not controlled after the upgrade"
upgrade_s=$(since "$t")
inside grep -q 'edited by the lab' /etc/rotorlab/trms-sim.toml || fail "the upgrade lost the local edit"
inside test -f /etc/rotorlab/trms-sim.toml.dpkg-dist || fail "no trms-sim.toml.dpkg-dist beside the kept edit"
starts=""
for u in $rig_units; do
  [ "$(unit_prop "$u" InvocationID)" != "${inv[$u]}" ] || fail "$u was not restarted by the upgrade"
  # Each start of a unit is one "Started" line of PID 1 since the cursor.
  n=$(inside journalctl --after-cursor="$cursor" -u "$u" -o json --no-pager | python3 -c '
import json, sys
print(sum(1 for l in sys.stdin if json.loads(l).get("_PID") == "1" and str(json.loads(l).get("MESSAGE", "")).startswith("Started ")))')
  starts="$starts $u:$n"
  [ "$n" -eq 1 ] || fail "$u started $n times during the upgrade"
done
echo "upgrade $prev_version -> $version in $upgrade_s s: local edit kept (new file as trms-sim.toml.dpkg-dist); starts:$starts"
check_rt rotorlabd@trms-sim.service 80 1
inside env DEBIAN_FRONTEND=noninteractive apt-get purge -y -q rotorlab > "$work/purge2.log" 2>&1 || { cat "$work/purge2.log"; fail "apt purge after the upgrade"; }
left=$(inside sh -c 'ls -d /etc/rotorlab /var/lib/rotorlab /usr/bin/rotorlabd /usr/lib/rotorlab 2>/dev/null; true')
echo "apt purge after the upgrade: left: ${left:-none}"
[ -z "$left" ] || fail "purge after the upgrade left $left"

say "system_lab_pc: all checks passed"
