#!/usr/bin/env bash
# rotorlabd against a peer framework and the floor (issue 20, docs/performance.md): back to back on
# the same CPU, SCHED_FIFO priority, period (1 ms) and load, for each load (the simulator alone, and
# with `stress-ng --cpu 1`) and each repeat:
#   1. cyclictest -p PRIO -a CPU -i 1000                          (the floor)
#   2. LinuxCNC's HAL (linuxcnc-uspace): a 1 ms servo thread running two `pid` functions, its
#      per-cycle jitter from LinuxCNC's own `latencybins` component (now − last − period at the
#      thread's first function), every cycle recorded by its `sampler`/`halsampler`, and its pid
#      functions' and thread's run times (rdtsc clocks, converted with the TSC's measured rate);
#   3. rotorlabd with `trms_pid` against rotorlab-sim (config/trms-sim.toml), its own histograms;
#   4. the sensor path: rotorlabd in sensor timing (woken by each sample), its sample age (the
#      simulator's publish to the executive's wake-up), against iceoryx's floor: half the round
#      trip of rotorlab-bench-pingpong (the same message types, one per period, same priority);
#   5. the telemetry path: State's age at a monitor (rotorlab-bench-state-latency) against
#      Cyclone's ddsperf ping/pong at State's rate, size and QoS (one way: half its RTT), on this
#      host's loopback and across a veth pair between two network namespaces (the remote-monitor
#      test's setup, tests/support/netns_rtps.sh): rotorlabd and the pong in one, the monitor and
#      the ping in the other; and on loopback with State at every cycle against ddsperf at 1 kHz.
# rotorlab-sim runs in real time throughout (the load a deployment has). Each run is S seconds.
#
# LinuxCNC 2.9.0~pre1 (Debian 12) goes real-time only if rtapi_app is setuid root, the kernel is
# PREEMPT_RT or LINUXCNC_FORCE_REALTIME is set, and setrlimit(RLIMIT_RTPRIO, unlimited) succeeds
# (uspace_common.h detect_realtime, uspace_rtapi_app.cc harden_rt). The last needs
# CAP_SYS_RESOURCE, which root here lacks (hard RLIMIT_RTPRIO 0), so rtapi_app falls back to
# "POSIX non-realtime". bench/peers/rlimit_shim.c (LD_PRELOAD) reports that one refusal as success;
# SCHED_FIFO itself is granted by CAP_SYS_NICE, and the run is refused unless rtapi_app prints
# "Using POSIX realtime" and its thread is SCHED_FIFO at PRIO on CPU.
#
# Wake-up latency is compared as each tool defines it, made comparable: cyclictest and rotorlabd
# measure how late each wake-up is against its absolute deadline; LinuxCNC's latencybins the change
# of that lateness from one cycle to the next (its deadlines advance by exactly one period,
# uspace Posix::wait), so the sum of its samples is the lateness up to a constant, which is taken
# so that the smallest lateness is 0: LinuxCNC's lateness above its own minimum, which nothing it
# records gives. The table shows cyclictest's above its minimum too (from its histogram), the row
# to read LinuxCNC's against (docs/performance.md).
#
# Prints one JSON line per run, then the table: per load, the median over repeats of each
# percentile, and the ratios rotorlabd / LinuxCNC and rotorlabd / cyclictest (median and range).
# The wake-up runs last S seconds (--seconds, 60 000 periods by default); the sensor and telemetry
# paths' runs P seconds each (--path-seconds: 20 000 samples, 2000 States at 100 Hz).
# Usage: bench/peers.sh [--build DIR] [--seconds S] [--path-seconds P] [--repeats N] [--cpu C] [--priority P]
set -euo pipefail
build=build seconds=60 path_seconds=20 repeats=5 cpu=1 prio=98
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --path-seconds) path_seconds=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    --priority) prio=$2; shift 2 ;;
    *) echo "usage: $0 [--build DIR] [--seconds S] [--path-seconds P] [--repeats N] [--cpu C] [--priority P]" >&2; exit 2 ;;
  esac
done
build=$(cd "$build" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
for tool in cyclictest halrun halsampler ddsperf stress-ng python3 cc ip; do
  command -v "$tool" > /dev/null || { echo "peers.sh: $tool not found (scripts/install-deps.sh --bench installs it)" >&2; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "peers.sh: needs root (SCHED_FIFO for all three)" >&2; exit 1; }
work=$(mktemp -d /tmp/rotorlab-bench-peers-XXXXXX)
chmod 755 "$work"
rig="bench-peers-$$"
domain=49
pids=()
ns_rig=rl-bench-rig-$$ ns_lab=rl-bench-lab-$$
source "$src/bench/stack.sh"
source "$src/tests/support/veth_pair.sh"
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  pkill -x rtapi_app 2> /dev/null || true
  veth_pair_down "$ns_rig" "$ns_lab"
  roudi_stop
  rm -rf "$work"
}
trap cleanup EXIT
roudi_start "$work/roudi.log"
mkdir "$work/rtapi" && chown nobody "$work/rtapi"  # rtapi_app's socket, made as its fallback user
cc -O2 -shared -fPIC -o "$work/rlimit_shim.so" "$src/bench/peers/rlimit_shim.c" -ldl
cc -O2 -o "$work/tsc_hz" "$src/bench/peers/tsc_hz.c"
tsc_hz=$("$work/tsc_hz")
sed -e "s/^name = \"trms\" .*/name = \"$rig\"/" -e "s/^domain = 0/domain = $domain/" \
    -e "s/^priority = 80 .*/priority = $prio/" -e "s/^cpu = 1 .*/cpu = $cpu/" \
    -e "s/^status_period_ms = 500.0/status_period_ms = 200.0/" "$src/config/trms-sim.toml" > "$work/rig.toml"
# The sensor path's run: the executive woken by each sample (its sample age is then the path from
# the simulator's publish to the executive's wake-up, not a wait for the next timer cycle).
sed -e 's/^timing = "timer" .*/timing = "sensor"/' "$work/rig.toml" > "$work/sensor.toml"
grep -q '^timing = "sensor"' "$work/sensor.toml" || { echo "peers.sh: could not set the sensor timing" >&2; exit 1; }
grep -q "^priority = $prio" "$work/rig.toml" && grep -q "^cpu = $cpu" "$work/rig.toml" || { echo "peers.sh: could not set the rig's priority and CPU" >&2; exit 1; }
# The veth pair for the remote telemetry path (10.78.0.1 the rig's side, .2 the monitor's), and each
# side's Cyclone configuration: its interface, unicast discovery to the other side.
veth_pair_up "$ns_rig" "$ns_lab" "rlbr$$" "rlbl$$" 10.78.0 || { echo "peers.sh: cannot create network namespaces" >&2; exit 1; }
rig_uri=$(veth_cyclone_uri "rlbr$$" 10.78.0.2)
lab_uri=$(veth_cyclone_uri "rlbl$$" 10.78.0.1)
sed -e 's/^loopback = true .*/loopback = false/' "$work/rig.toml" > "$work/veth.toml"
# State at every cycle (1 kHz) on loopback, against ddsperf at 1 kHz: how much of the 100 Hz
# figures is the machine waking idle CPUs (docs/performance.md).
sed -e 's/^state_decimation = 10 .*/state_decimation = 1/' "$work/rig.toml" > "$work/rig-1khz.toml"
grep -q '^state_decimation = 1$' "$work/rig-1khz.toml" || { echo "peers.sh: could not set State to every cycle" >&2; exit 1; }
grep -q '^loopback = false' "$work/veth.toml" || { echo "peers.sh: could not switch the deployment off loopback DDS" >&2; exit 1; }

warmup=2000  # cycles dropped at the start of each run (rotorlabd: the 2 s before its timing reset)
loops=$((seconds * 1000))

# The LinuxCNC run: its HAL file, run by halrun as root with a fallback user (rtapi_app refuses
# root without one) and the shim.
cat > "$work/servo.hal" << HAL
loadrt threads name1=servo period1=1000000
loadrt pid names=pid0,pid1
loadrt latencybins names=lat
loadrt sampler depth=16384 cfg=ssss
addf lat servo
addf pid0.do-pid-calcs servo
addf pid1.do-pid-calcs servo
addf sampler.0 servo
setp lat.nsbinsize 1000
setp pid0.Pgain 1.5
setp pid0.Igain 0.6
setp pid0.Dgain 1.5
setp pid1.Pgain 1.0
setp pid1.Igain 0.4
setp pid1.Dgain 1.5
setp pid0.enable 1
setp pid1.enable 1
net jitter lat.latency => sampler.0.pin.0
net t-pid0 pid0.do-pid-calcs.time => sampler.0.pin.1
net t-pid1 pid1.do-pid-calcs.time => sampler.0.pin.2
net t-servo servo.time => sampler.0.pin.3
start
loadusr -w halsampler -n $((loops + warmup)) $work/linuxcnc.txt
show pin sampler.0.overruns
stop
HAL
linuxcnc_run() {  # $1 = output prefix
  local out=$1
  rm -f "$work/linuxcnc.txt"
  (cd "$work" && env RTAPI_UID="$(id -u nobody)" RTAPI_FIFO_PATH="$work/rtapi/.rtapi_fifo" RTAPI_CPU_NUMBER="$cpu" LINUXCNC_FORCE_REALTIME=1 \
      LD_PRELOAD="$work/rlimit_shim.so" halrun -f "$work/servo.hal" > "$out.log" 2>&1 &
   wait) &
  local h=$!
  # Its RT thread, as the kernel sees it, once it runs.
  local facts=""
  for _ in $(seq 100); do
    for p in $(pgrep -x rtapi_app); do
      for t in /proc/"$p"/task/*; do
        [ "$(cat "$t/comm" 2> /dev/null)" = "rtapi_app:T#0" ] && facts="$(chrt -p "${t##*/}" | tr '\n' ' ')|$(taskset -pc "${t##*/}" | cut -d: -f2)"
      done
    done
    [ -n "$facts" ] && break
    sleep 0.1
  done
  wait "$h" || true
  grep -q "Using POSIX realtime" "$out.log" || { cat "$out.log" >&2; echo "peers.sh: LinuxCNC did not run real-time" >&2; exit 1; }
  case "$facts" in *"SCHED_FIFO"*"priority: $prio"*"| $cpu") ;; *) echo "peers.sh: LinuxCNC's thread: $facts (want SCHED_FIFO $prio on cpu $cpu)" >&2; exit 1 ;; esac
  [ "$(wc -l < "$work/linuxcnc.txt")" -eq $((loops + warmup)) ] || { echo "peers.sh: halsampler wrote $(wc -l < "$work/linuxcnc.txt") samples" >&2; exit 1; }
  mv "$work/linuxcnc.txt" "$out.txt"
}

rotorlabd_run() { daemon_timing_run "$build" "${2:-$work/rig.toml}" "${3:-$seconds}" "$1" "$work/daemon.err"; }  # $1 = output json, $2 = deployment, $3 = seconds

# The telemetry path: State's age at a monitor (rotorlab-bench-state-latency: the take less the
# source timestamp, which rotorlabd sets to the RT thread's push of that cycle's record), against
# Cyclone's own ddsperf ping/pong at State's rate (100 Hz), size and QoS (best effort), one way =
# half its round trip. On loopback (the configuration rotorlab uses) and across the veth.
dds_uri=$(veth_cyclone_uri lo 127.0.0.1 60)
telemetry_run() {  # $1 = output prefix, $2 = "loopback" | "loopback-1khz" | "veth"
  local rig_side=() lab_side=() deployment=$work/rig.toml loopback=true rate=100Hz
  [ "$2" = loopback-1khz ] && deployment=$work/rig-1khz.toml rate=1000Hz
  if [ "$2" = veth ]; then
    rig_side=(ip netns exec "$ns_rig" env "CYCLONEDDS_URI=$rig_uri")
    lab_side=(ip netns exec "$ns_lab" env "CYCLONEDDS_URI=$lab_uri")
    deployment=$work/veth.toml loopback=false
  else
    rig_side=(env "CYCLONEDDS_URI=$dds_uri") lab_side=(env "CYCLONEDDS_URI=$dds_uri")
  fi
  # `ip netns exec` and env exec the program: $! is rotorlabd itself.
  "${rig_side[@]}" "$build/bin/rotorlabd" --config "$deployment" > /dev/null 2> "$work/daemon.err" &
  local d=$!
  sleep 2
  "${lab_side[@]}" "$build/bench/rotorlab-bench-state-latency" --rig "$rig" --domain "$domain" --loopback "$loopback" --seconds "$path_seconds" > "$1.state.json"
  kill -TERM "$d"
  wait "$d" || true
  "${rig_side[@]}" ddsperf -i $((domain + 1)) -u pong waitset > /dev/null 2>&1 &
  local pong=$!
  "${lab_side[@]}" ddsperf -i $((domain + 1)) -u -D "$path_seconds" ping "$rate" size 128 waitset > "$1.ddsperf.txt" 2>&1 || true
  kill "$pong" 2> /dev/null || true
  wait "$pong" 2> /dev/null || true
}

# iceoryx's own floor for the sensor path: the rig's message types bounced between two processes
# at the same priority, one sample per period, on their own iceoryx instance.
pingpong_run() {  # $1 = output json
  "$build/bench/rotorlab-bench-pingpong" --role pong --rig "$rig-pp" --priority "$prio" > /dev/null 2>&1 &
  local pong=$!
  sleep 0.5
  "$build/bench/rotorlab-bench-pingpong" --role ping --rig "$rig-pp" --priority "$prio" --period-us 1000 --count $((path_seconds * 1000)) > "$1"
  kill -TERM "$pong"
  wait "$pong" || true
}

"$build/bin/rotorlab-sim" --config "$work/rig.toml" > /dev/null 2> "$work/sim.err" &
pids+=($!)
sleep 1
for load in 0 1; do
  stress=""
  if [ "$load" -gt 0 ]; then
    stress-ng --cpu "$load" --quiet > /dev/null 2>&1 &
    stress=$!
    sleep 1
  fi
  for r in $(seq "$repeats"); do
    prefix="$work/load$load.run$r"
    echo "load $load, run $r/$repeats: cyclictest, LinuxCNC, rotorlabd, $seconds s each" >&2
    cyclictest -m -p "$prio" -a "$cpu" -i 1000 -l "$loops" -h 20000 -q -t 1 > "$prefix.cyclictest.txt" 2>&1
    linuxcnc_run "$prefix.linuxcnc"
    rotorlabd_run "$prefix.rotorlabd.json"
    echo "load $load, run $r/$repeats: the sensor path, rotorlabd (sensor timing) and iceoryx ping-pong, $path_seconds s each" >&2
    rotorlabd_run "$prefix.sensor.json" "$work/sensor.toml" "$path_seconds"
    pingpong_run "$prefix.pingpong.json"
    echo "load $load, run $r/$repeats: the telemetry path, State's age and ddsperf, on loopback and across a veth, $path_seconds s each" >&2
    telemetry_run "$prefix.telemetry" loopback
    telemetry_run "$prefix.telemetry-1khz" loopback-1khz
    telemetry_run "$prefix.veth" veth
  done
  if [ -n "$stress" ]; then kill "$stress"; wait "$stress" 2> /dev/null || true; fi
done

python3 - "$work" "$repeats" "$warmup" "$tsc_hz" "$seconds" "$prio" "$cpu" "$src/bench" << 'PY'
import json, statistics, sys
sys.path.insert(0, sys.argv[8])
from cyclictest_hist import percentiles as cyclictest
work, repeats, warmup, tsc_hz, seconds, prio, cpu = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5], sys.argv[6], sys.argv[7]
KEYS = ("p50", "p99", "p999", "max")

def percentiles(values):
    s = sorted(values)
    n = len(s)
    pick = lambda q: s[min(n - 1, int(q * n))]
    return {"p50": pick(0.5), "p99": pick(0.99), "p999": pick(0.999), "max": s[-1], "samples": n}

def ddsperf(path):
    # Its ping prints one line a second: "... size 128 mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N"
    # (round trips). The run's one-way figures: the median of the seconds' medians and 99 %, the
    # largest max, halved.
    p50, p99, mx = [], [], []
    for line in open(path):
        f = line.split()
        if "50%" in f and "max" in f:
            value = lambda key: float(f[f.index(key) + 1].rstrip("us"))
            p50.append(value("50%")); p99.append(value("99%")); mx.append(value("max"))
    if not p50: raise SystemExit(f"peers.sh: no ddsperf statistics in {path}")
    return {"p50": statistics.median(p50) / 2, "p99": statistics.median(p99) / 2, "max": max(mx) / 2, "seconds": len(p50)}

def linuxcnc(path):
    rows = [list(map(int, line.split())) for line in open(path)][warmup:]
    lateness, acc = [], 0
    for row in rows:
        acc += row[0]
        lateness.append(acc)
    low = min(lateness)
    wake = percentiles([(x - low) / 1000.0 for x in lateness])
    to_us = 1e6 / tsc_hz
    pid = percentiles([(row[1] + row[2]) * to_us for row in rows])
    thread = percentiles([row[3] * to_us for row in rows])
    return wake, pid, thread

runs = {0: [], 1: []}
for load in (0, 1):
    for r in range(1, repeats + 1):
        p = f"{work}/load{load}.run{r}"
        ct = cyclictest(p + ".cyclictest.txt")
        lc_wake, lc_pid, lc_thread = linuxcnc(p + ".linuxcnc.txt")
        rl = json.load(open(p + ".rotorlabd.json"))["timing"]
        run = {"load": "sim" if load == 0 else "sim + stress-ng --cpu 1", "run": r,
               "cyclictest_us": ct, "cyclictest_above_min_us": {k: ct[k] - ct["min"] for k in KEYS},
               "linuxcnc_us": lc_wake, "rotorlabd_us": rl["wake_latency_us"],
               "linuxcnc_pid_functions_us": lc_pid, "linuxcnc_thread_us": lc_thread,
               "rotorlabd_controller_us": rl["controller_time_us"], "rotorlabd_cycle_us": rl["cycle_time_us"],
               "rotorlabd_overruns": rl["overruns"]}
        age = json.load(open(p + ".sensor.json"))["timing"]["sample_age_us"]
        rtt = json.load(open(p + ".pingpong.json"))["rtt_us"]
        run["sensor_path_rotorlabd_us"] = age
        run["sensor_path_iceoryx_half_rtt_us"] = {k: rtt[k] / 2 for k in KEYS}
        run["sensor_path_rotorlabd_over_iceoryx"] = {k: round(age[k] / (rtt[k] / 2), 3) for k in KEYS}
        for path, field in ((".telemetry", "telemetry"), (".telemetry-1khz", "telemetry_1khz"), (".veth", "veth_telemetry")):
            state = json.load(open(p + path + ".state.json"))["age_us"]
            dp = ddsperf(p + path + ".ddsperf.txt")
            run[f"{field}_state_age_us"] = state
            run[f"{field}_ddsperf_one_way_us"] = dp
            run[f"{field}_rotorlabd_over_ddsperf"] = {k: round(state[k] / dp[k], 3) for k in ("p50", "p99", "max")}
        for peer, name in (("linuxcnc_us", "linuxcnc"), ("cyclictest_us", "cyclictest")):
            run[f"rotorlabd_over_{name}"] = {k: round(run["rotorlabd_us"][k] / run[peer][k], 3) if run[peer][k] > 0 else None for k in KEYS}
        runs[load].append(run)
        print(json.dumps(run))

print(f"\n{repeats} runs of {seconds} s per load, SCHED_FIFO {prio} on cpu {cpu}, 1 ms period; medians over the runs [us]")
for load in (0, 1):
    rs = runs[load]
    print(f"\nload: {rs[0]['load']}")
    print(f"{'':40} {'p50':>8} {'p99':>8} {'p99.9':>8} {'max':>9}")
    for key, label in (("cyclictest_us", "wake: cyclictest"), ("cyclictest_above_min_us", "wake: cyclictest above its min"),
                       ("linuxcnc_us", "wake: LinuxCNC above its min"), ("rotorlabd_us", "wake: rotorlabd"),
                       ("linuxcnc_pid_functions_us", "work: LinuxCNC 2 pid functions"), ("rotorlabd_controller_us", "work: rotorlabd controller"),
                       ("linuxcnc_thread_us", "work: LinuxCNC thread"), ("rotorlabd_cycle_us", "work: rotorlabd cycle"),
                       ("sensor_path_iceoryx_half_rtt_us", "sensor path: iceoryx half RTT"), ("sensor_path_rotorlabd_us", "sensor path: rotorlabd age")):
        print(f"{label:40} " + " ".join(f"{statistics.median(r[key][k] for r in rs):{9 if k == 'max' else 8}.1f}" for k in KEYS))
    def median_of(key, k):
        v = [r[key][k] for r in rs if k in r[key]]
        return f"{statistics.median(v):{9 if k == 'max' else 8}.1f}" if v else f"{'-':>{9 if k == 'max' else 8}}"
    for key, label in (("telemetry_ddsperf_one_way_us", "telemetry lo: ddsperf one way"), ("telemetry_state_age_us", "telemetry lo: rotorlabd State age"),
                       ("telemetry_1khz_ddsperf_one_way_us", "telemetry lo 1 kHz: ddsperf one way"), ("telemetry_1khz_state_age_us", "telemetry lo 1 kHz: rotorlabd State"),
                       ("veth_telemetry_ddsperf_one_way_us", "telemetry veth: ddsperf one way"), ("veth_telemetry_state_age_us", "telemetry veth: rotorlabd State age")):
        print(f"{label:40} " + " ".join(median_of(key, k) for k in KEYS))
    ratios = {"rotorlabd_over_linuxcnc": "wake: rotorlabd / linuxcnc", "rotorlabd_over_cyclictest": "wake: rotorlabd / cyclictest",
              "sensor_path_rotorlabd_over_iceoryx": "sensor path: rotorlabd / iceoryx", "telemetry_rotorlabd_over_ddsperf": "telemetry lo: rotorlabd / ddsperf",
              "telemetry_1khz_rotorlabd_over_ddsperf": "telemetry lo 1 kHz: rotorlabd / ddsperf",
              "veth_telemetry_rotorlabd_over_ddsperf": "telemetry veth: rotorlabd / ddsperf"}
    for field, label in ratios.items():
        cells = []
        for k in KEYS:
            v = [r[field][k] for r in rs if r[field].get(k) is not None]
            cells.append(f"{statistics.median(v):.2f} [{min(v):.2f}, {max(v):.2f}]" if v else "-")
        print(f"{label:40} " + "  ".join(cells))
    summary = {"load": rs[0]["load"], "runs": len(rs)}
    for name in ("linuxcnc", "cyclictest"):
        v = [r[f"rotorlabd_over_{name}"]["p999"] for r in rs]
        summary[f"p999_rotorlabd_over_{name}"] = {"median": statistics.median(v), "min": min(v), "max": max(v)}
    v = [r["sensor_path_rotorlabd_over_iceoryx"]["p50"] for r in rs]
    summary["p50_sensor_path_rotorlabd_over_iceoryx"] = {"median": statistics.median(v), "min": min(v), "max": max(v)}
    for field in ("telemetry", "telemetry_1khz", "veth_telemetry"):
        v = [r[f"{field}_rotorlabd_over_ddsperf"]["p50"] for r in rs]
        summary[f"p50_{field}_rotorlabd_over_ddsperf"] = {"median": statistics.median(v), "min": min(v), "max": max(v)}
    print(json.dumps(summary))
PY
