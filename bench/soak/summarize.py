#!/usr/bin/env python3
"""The soak run's summary: growth of RSS, fds and threads after warm-up, the daemon's counters,
the commands' outcomes. Writes summary.json and soak.png (gnuplot). Usage: summarize.py DIR ALIVE MIN"""
import csv, json, subprocess, sys
from pathlib import Path

out, alive, minutes = Path(sys.argv[1]), sys.argv[2] == "true", float(sys.argv[3])
rows = [r for r in csv.DictReader(open(out / "samples.csv")) if r["cycle"]]
num = lambda r, k: float(r[k]) if r[k] not in ("", None) else float("nan")
warm = [r for r in rows if num(r, "t_s") >= 60] or rows  # after the first minute: caches, pools, discovery settled
def growth(key):
    first, last = num(warm[0], key), num(warm[-1], key)
    return {"first": first, "last": last, "min": min(num(r, key) for r in warm), "max": max(num(r, key) for r in warm), "growth": last - first}
hours = max(1e-9, (num(warm[-1], "t_s") - num(warm[0], "t_s")) / 3600.0)
commands = {}
log = out / "commands.log"
if log.exists():
    for line in log.read_text().split("\n"):
        if line:
            outcome, verb = line.split()
            commands.setdefault(verb, {"ok": 0, "refused": 0})[outcome] += 1
last = rows[-1]
summary = {
    "minutes": minutes, "daemon_alive_at_end": alive, "samples": len(rows),
    "rss_kib": growth("rss_kib"), "rss_growth_kib_per_hour": growth("rss_kib")["growth"] / hours,
    "fds": growth("fds"), "threads": growth("threads"),
    "cycles": num(last, "cycle"), "overruns": num(last, "overruns"), "missed": num(last, "missed"),
    "stale_cycles": num(last, "stale_cycles"), "telemetry_dropped": num(last, "telemetry_dropped"),
    "swaps": num(last, "swaps"), "rollbacks": num(last, "rollbacks"),
    "safety_at_end": last["safety"], "safety_not_ok_samples": sum(1 for r in rows if r["safety"] != "ok"),
    "commands": commands,
    "events": sum(1 for _ in open(out / "events.jsonl")) if (out / "events.jsonl").exists() else 0,
    "web_messages": int((out / "ws.count").read_text()) if (out / "ws.count").exists() else None,
}
(out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
print(json.dumps(summary, indent=2))
script = f"""set terminal pngcairo size 1000,700
set output '{out}/soak.png'
set datafile separator ','
set multiplot layout 3,1 title 'rotorlab soak: {minutes:.0f} min at 1 kHz with monitors and commands'
set xlabel 'min'
set ylabel 'RSS [MiB]'
plot '{out}/samples.csv' every ::1 using ($1/60):($2/1024) with lines title 'rotorlabd RSS'
set ylabel 'count'
set yrange [0:*]
plot '{out}/samples.csv' every ::1 using ($1/60):3 with lines title 'fds', '' every ::1 using ($1/60):4 with lines title 'threads'
set autoscale y
set ylabel 'cycles'
plot '{out}/samples.csv' every ::1 using ($1/60):6 with lines title 'overruns', '' every ::1 using ($1/60):7 with lines title 'missed', '' every ::1 using ($1/60):8 with lines title 'stale'
unset multiplot
"""
subprocess.run(["gnuplot"], input=script.encode(), check=False)
