#!/usr/bin/env python3
"""The daemon's swap preflight, timed (docs/performance.md, docs/sdk.md): every shipped controller
swapped into a running rig (rotorlabd and rotorlab-sim in timer mode, on their own iceoryx and DDS
names) with `[swap] preflight = true`; the time is the daemon's own, from its reply
(`data.preflight.ms`: process start to report), against the simulated closed-loop time it covers
(the reference: real time, which a check running as fast as the rig would take). One JSON line per
controller, then the median ratio. A controller its preflight refuses is reported with the reason.

Usage: bench/swap_preflight.py [BUILD_DIR] [PREFLIGHT_S]
"""
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

BUILD = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build")
SECONDS = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0
SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(BUILD, "bin")
DEPLOYMENTS = ["trms-sim", "trms-lqg", "trms-t1", "trms-it2", "ce150-lmn", "quad-pid"]


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(toml_value(x) for x in v) + "]"


def variant(path, rig, domain, work, first, table):
    """The shipped deployment under its own rig name and DDS domain, preflight on for SECONDS, and
    a copy of the first controller (`again`): the first is measured by a swap to its copy when no
    other controller of the file passes (the quadrotor's thesis gains do not)."""
    text = open(path).read()
    text = re.sub(r'^name = "[^"]*"', f'name = "{rig}"', text, count=1, flags=re.M)
    text = re.sub(r"^domain = \d+", f"domain = {domain}", text, count=1, flags=re.M)
    text += f"\n[swap]\npreflight = true\npreflight_s = {SECONDS}\n"
    text += f'\n[controllers.again]\nplugin = "{table["plugin"]}"\n[controllers.again.params]\n'
    text += "".join(f"{k} = {toml_value(v)}\n" for k, v in table.get("params", {}).items())
    assert first != "again"
    out = os.path.join(work, rig + ".toml")
    open(out, "w").write(text)
    return out


def cli(*args, timeout=120):
    r = subprocess.run([os.path.join(BIN, "rotorlab"), *args], capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout, r.stderr


def wait_ready(config, deadline_s=30):
    end = time.time() + deadline_s
    while time.time() < end:
        rc, out, _ = cli("status", "-c", config, "--json", "--timeout", "2")
        if rc == 0 and json.loads(out).get("safety") == "ok":
            return True
        time.sleep(0.2)
    return False


def main():
    work = tempfile.mkdtemp(prefix="rotorlab-bench-swap-preflight-")
    roudi = None
    if subprocess.run(["pgrep", "-x", "iox-roudi"], capture_output=True).returncode != 0:
        roudi = subprocess.Popen(["iox-roudi", "-l", "warning"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if os.path.exists("/dev/shm/iceoryx_mgmt"):
                break
            time.sleep(0.05)
    ratios = []
    try:
        for i, name in enumerate(DEPLOYMENTS):
            source = os.path.join(SRC, "config", name + ".toml")
            d = tomllib.load(open(source, "rb"))
            rig = f"bench-pf-{i}-{os.getpid()}"
            first = d["rig"]["controller"]
            config = variant(source, rig, 60 + i, work, first, d["controllers"][first])
            log = open(os.path.join(work, rig + ".daemon.log"), "w")
            daemon = subprocess.Popen([os.path.join(BIN, "rotorlabd"), "--config", config], stdout=log, stderr=log)
            sim = subprocess.Popen([os.path.join(BIN, "rotorlab-sim"), "--config", config], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            try:
                if not wait_ready(config):
                    raise SystemExit(f"{name}: the rig did not become ready (log: {log.name})")
                active = first
                # Each other controller, then back to the first (or, if it is still active, to its
                # copy): every one is swapped to once.
                for target in [c for c in d["controllers"] if c != first] + [first]:
                    if target == active:
                        target = "again"
                    time.sleep(1.0)  # the rig settles under the controller it has
                    rc, out, err = cli("swap", target, "-c", config, "--json")
                    reply = json.loads(out) if out.strip() else {}
                    pf = reply.get("data", {}).get("preflight", {})
                    shown = first if target == "again" else target
                    row = {"deployment": name, "controller": shown, "plugin": d["controllers"][shown]["plugin"],
                           "passed": pf.get("passed"), "preflight_ms": round(pf.get("ms", float("nan")), 1),
                           "simulated_s": SECONDS, "from": pf.get("from")}
                    if pf.get("passed"):
                        active = target
                        row["faster_than_real_time"] = round(SECONDS * 1000.0 / pf["ms"], 1)
                        ratios.append(row["faster_than_real_time"])
                    else:
                        row["refused"] = reply.get("message", err.strip())
                    print(json.dumps(row), flush=True)
            finally:
                for p in (sim, daemon):
                    p.terminate()
                    try:
                        p.wait(10)
                    except subprocess.TimeoutExpired:
                        p.kill()
        if ratios:
            print(json.dumps({"median_faster_than_real_time": statistics.median(ratios), "min": min(ratios), "max": max(ratios),
                              "controllers": len(ratios), "simulated_s": SECONDS}))
    finally:
        if roudi:
            roudi.terminate()
            roudi.wait()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
