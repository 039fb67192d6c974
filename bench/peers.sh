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
#   5. the telemetry path: State's age at a monitor on this host (rotorlab-bench-state-latency)
#      against Cyclone's ddsperf ping/pong at State's rate, size and QoS (one way: half its RTT).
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
# so that the smallest lateness is 0: an optimistic bound for LinuxCNC (by at most the true
# minimum, which cyclictest shows: a few µs).
#
# Prints one JSON line per run, then the table: per load, the median over repeats of each
# percentile, and the ratios rotorlabd / LinuxCNC and rotorlabd / cyclictest (median and range).
# Usage: bench/peers.sh [--build DIR] [--seconds S] [--repeats N] [--cpu C] [--priority P]
set -euo pipefail
build=build seconds=60 repeats=5 cpu=1 prio=98
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    --priority) prio=$2; shift 2 ;;
    *) echo "usage: $0 [--build DIR] [--seconds S] [--repeats N] [--cpu C] [--priority P]" >&2; exit 2 ;;
  esac
done
build=$(cd "$build" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
for tool in cyclictest halrun halsampler ddsperf stress-ng python3 cc; do
  command -v "$tool" > /dev/null || { echo "peers.sh: $tool not found (scripts/install-deps.sh --bench installs it)" >&2; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "peers.sh: needs root (SCHED_FIFO for all three)" >&2; exit 1; }
work=$(mktemp -d /tmp/rotorlab-bench-peers-XXXXXX)
chmod 755 "$work"
rig="bench-peers-$$"
domain=49
pids=()
source "$src/bench/stack.sh"
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  pkill -x rtapi_app 2> /dev/null || true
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

rotorlabd_run() { daemon_timing_run "$build" "${2:-$work/rig.toml}" "$seconds" "$1" "$work/daemon.err"; }  # $1 = output json, $2 = deployment

# The telemetry path: State's age at a monitor on this host (rotorlab-bench-state-latency: the take
# less the source timestamp, which rotorlabd sets to the RT thread's wake-up of the cycle), against
# Cyclone's own ddsperf ping/pong at State's rate (100 Hz), size and QoS (best effort), one way =
# half its round trip, both on the loopback configuration rotorlab uses.
dds_uri='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
telemetry_run() {  # $1 = output prefix
  "$build/bin/rotorlabd" --config "$work/rig.toml" > /dev/null 2> "$work/daemon.err" &
  local d=$!
  sleep 2
  "$build/bench/rotorlab-bench-state-latency" --rig "$rig" --domain "$domain" --seconds "$seconds" > "$1.state.json"
  kill -TERM "$d"
  wait "$d" || true
  CYCLONEDDS_URI=$dds_uri ddsperf -i $((domain + 1)) -u pong waitset > /dev/null 2>&1 &
  local pong=$!
  CYCLONEDDS_URI=$dds_uri ddsperf -i $((domain + 1)) -u -D "$seconds" ping 100Hz size 128 waitset > "$1.ddsperf.txt" 2>&1 || true
  kill "$pong" 2> /dev/null || true
  wait "$pong" 2> /dev/null || true
}

# iceoryx's own floor for the sensor path: the rig's message types bounced between two processes
# at the same priority, one sample per period, on their own iceoryx instance.
pingpong_run() {  # $1 = output json
  "$build/bench/rotorlab-bench-pingpong" --role pong --rig "$rig-pp" --priority "$prio" > /dev/null 2>&1 &
  local pong=$!
  sleep 0.5
  "$build/bench/rotorlab-bench-pingpong" --role ping --rig "$rig-pp" --priority "$prio" --period-us 1000 --count "$loops" > "$1"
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
    echo "load $load, run $r/$repeats: the sensor path, rotorlabd (sensor timing) and iceoryx ping-pong, $seconds s each" >&2
    rotorlabd_run "$prefix.sensor.json" "$work/sensor.toml"
    pingpong_run "$prefix.pingpong.json"
    echo "load $load, run $r/$repeats: the telemetry path, State's age and ddsperf, $seconds s each" >&2
    telemetry_run "$prefix.telemetry"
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
               "cyclictest_us": ct, "linuxcnc_us": lc_wake, "rotorlabd_us": rl["wake_latency_us"],
               "linuxcnc_pid_functions_us": lc_pid, "linuxcnc_thread_us": lc_thread,
               "rotorlabd_controller_us": rl["controller_time_us"], "rotorlabd_cycle_us": rl["cycle_time_us"],
               "rotorlabd_overruns": rl["overruns"]}
        age = json.load(open(p + ".sensor.json"))["timing"]["sample_age_us"]
        rtt = json.load(open(p + ".pingpong.json"))["rtt_us"]
        run["sensor_path_rotorlabd_us"] = age
        run["sensor_path_iceoryx_half_rtt_us"] = {k: rtt[k] / 2 for k in KEYS}
        run["sensor_path_rotorlabd_over_iceoryx"] = {k: round(age[k] / (rtt[k] / 2), 3) for k in KEYS}
        state = json.load(open(p + ".telemetry.state.json"))["age_us"]
        dp = ddsperf(p + ".telemetry.ddsperf.txt")
        run["telemetry_state_age_us"] = state
        run["telemetry_ddsperf_one_way_us"] = dp
        run["telemetry_rotorlabd_over_ddsperf"] = {k: round(state[k] / dp[k], 3) for k in ("p50", "p99", "max")}
        for peer, name in (("linuxcnc_us", "linuxcnc"), ("cyclictest_us", "cyclictest")):
            run[f"rotorlabd_over_{name}"] = {k: round(run["rotorlabd_us"][k] / run[peer][k], 3) if run[peer][k] > 0 else None for k in KEYS}
        runs[load].append(run)
        print(json.dumps(run))

print(f"\n{repeats} runs of {seconds} s per load, SCHED_FIFO {prio} on cpu {cpu}, 1 ms period; medians over the runs [us]")
for load in (0, 1):
    rs = runs[load]
    print(f"\nload: {rs[0]['load']}")
    print(f"{'':34} {'p50':>8} {'p99':>8} {'p99.9':>8} {'max':>9}")
    for key, label in (("cyclictest_us", "wake: cyclictest"), ("linuxcnc_us", "wake: LinuxCNC (bound)"), ("rotorlabd_us", "wake: rotorlabd"),
                       ("linuxcnc_pid_functions_us", "work: LinuxCNC 2 pid functions"), ("rotorlabd_controller_us", "work: rotorlabd controller"),
                       ("linuxcnc_thread_us", "work: LinuxCNC thread"), ("rotorlabd_cycle_us", "work: rotorlabd cycle"),
                       ("sensor_path_iceoryx_half_rtt_us", "sensor path: iceoryx half RTT"), ("sensor_path_rotorlabd_us", "sensor path: rotorlabd age")):
        print(f"{label:34} " + " ".join(f"{statistics.median(r[key][k] for r in rs):{9 if k == 'max' else 8}.1f}" for k in KEYS))
    def median_of(key, k):
        v = [r[key][k] for r in rs if k in r[key]]
        return f"{statistics.median(v):{9 if k == 'max' else 8}.1f}" if v else f"{'-':>{9 if k == 'max' else 8}}"
    for key, label in (("telemetry_ddsperf_one_way_us", "telemetry: ddsperf one way"), ("telemetry_state_age_us", "telemetry: rotorlabd State age")):
        print(f"{label:34} " + " ".join(median_of(key, k) for k in KEYS))
    ratios = {"rotorlabd_over_linuxcnc": "wake: rotorlabd / linuxcnc", "rotorlabd_over_cyclictest": "wake: rotorlabd / cyclictest",
              "sensor_path_rotorlabd_over_iceoryx": "sensor path: rotorlabd / iceoryx", "telemetry_rotorlabd_over_ddsperf": "telemetry: rotorlabd / ddsperf"}
    for field, label in ratios.items():
        cells = []
        for k in KEYS:
            v = [r[field][k] for r in rs if r[field].get(k) is not None]
            cells.append(f"{statistics.median(v):.2f} [{min(v):.2f}, {max(v):.2f}]" if v else "-")
        print(f"{label:34} " + "  ".join(cells))
    summary = {"load": rs[0]["load"], "runs": len(rs)}
    for name in ("linuxcnc", "cyclictest"):
        v = [r[f"rotorlabd_over_{name}"]["p999"] for r in rs]
        summary[f"p999_rotorlabd_over_{name}"] = {"median": statistics.median(v), "min": min(v), "max": max(v)}
    v = [r["sensor_path_rotorlabd_over_iceoryx"]["p50"] for r in rs]
    summary["p50_sensor_path_rotorlabd_over_iceoryx"] = {"median": statistics.median(v), "min": min(v), "max": max(v)}
    v = [r["telemetry_rotorlabd_over_ddsperf"]["p50"] for r in rs]
    summary["p50_telemetry_rotorlabd_over_ddsperf"] = {"median": statistics.median(v), "min": min(v), "max": max(v)}
    print(json.dumps(summary))
PY
