#!/usr/bin/env python3
"""Identification against a hidden truth (issue 22, docs/identification.md).

The simulated TRMS runs with k_v and T_mr scaled by factors the estimator is not told (the
scenario's [plant.scale], which only the simulator sees), under its PID with a PRBS on both rotors
and 0.5 mrad of sensor noise, once per seed. `rotorlab identify` estimates both from each run,
starting from config/trms-sim.toml's values. Then an LQG is designed three ways (the deployment's
nominal model, the identified one through `include`, the truth) and each tracks the same steps on
the same simulated rig; their IAE is compared.

  ident_study.py [--build B] [--out DIR] [--seeds N] [--excite-s S] [--jobs J] [--check] [--plot PNG]

--check exits 1 unless: each truth is inside its own 95 % interval in at least 90 % of the seeds,
every estimate is within 3 % of the truth, the LQG designed on the identified model has an IAE
within 10 % of the one designed on the truth, and the one designed on the nominal model does worse
than both. Prints a table and a JSON summary (also DIR/summary.json).
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

from studies import finish, run

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
DEPLOYMENT = os.path.join(ROOT, "config", "trms-sim.toml")
TRUTH = {"k_v": 1.3, "T_mr": 0.8}  # the factors the estimator is not told

SCENARIO = """[experiment]
title = "Identification run {seed}: PRBS on both rotors under the PID (hidden truth)"
config = "{deployment}"
controller = "pid"
duration_s = {duration}
seed = {seed}

[[reference]]
t = 0.0
value = [0.0, 0.2]

[noise]
sigma = [0.0005, 0.0005]

[plant.scale]
{truth}

[[excitation]]
channel = "main"
signal = "prbs"
amplitude = 0.1
t = 10.0
duration_s = {excite}
band_hz = 1.0
seed = {seed_main}

[[excitation]]
channel = "tail"
signal = "prbs"
amplitude = 0.1
t = 10.0
duration_s = {excite}
band_hz = 1.0
seed = {seed_tail}
"""

TRACK = """[experiment]
title = "LQG designed on the {kind} model, tracking on the rig"
config = "{deployment}"
controller = "lqg"
duration_s = 40.0
seed = 5

[[reference]]
t = 0.0
value = [0.3, 0.3]

[[reference]]
t = 20.0
value = [-0.2, 0.1]

[noise]
sigma = [0.0005, 0.0005]

[plant.scale]
{truth}
"""


def truth_lines():
    return "\n".join(f"{k} = {v}" for k, v in TRUTH.items())


def one_seed(args, seed):
    d = os.path.join(args.out, f"seed{seed:03d}")
    os.makedirs(d, exist_ok=True)
    scenario = os.path.join(d, "scenario.toml")
    with open(scenario, "w") as f:
        f.write(SCENARIO.format(seed=seed, deployment=DEPLOYMENT, duration=10.0 + args.excite_s, excite=args.excite_s, truth=truth_lines(),
                                seed_main=2 * seed + 1, seed_tail=2 * seed + 2))
    rotorlab = os.path.join(args.build, "bin", "rotorlab")
    run([rotorlab, "experiment", scenario, "--out", os.path.join(d, "run"), "-q", "--no-plots"], f"seed {seed}: rotorlab experiment")
    out = run([rotorlab, "identify", os.path.join(d, "run", "data.csv"), "--config", DEPLOYMENT, "--params", ",".join(TRUTH), "--json", "-q"]
              + (["--out", os.path.join(args.out, "identified.toml")] if seed == 1 else []), f"seed {seed}: rotorlab identify")
    return seed, json.loads(out)


def iae(metrics_path):
    m = json.load(open(metrics_path))
    return sum(step["axes"][axis]["iae"] for step in m["steps"] for axis in ("az", "el"))


def lqg_comparison(args):
    """IAE of the LQG designed on the nominal, identified and true models, each on the same rig."""
    rotorlab = os.path.join(args.build, "bin", "rotorlab")
    base = open(DEPLOYMENT).read()
    with open(os.path.join(args.out, "truth.toml"), "w") as f:
        f.write("# The hidden truth as the deployment's values (for the LQG designed on it).\n[trms.nominal]\n")
        for name, factor in TRUTH.items():
            nominal = float(json.loads(run([rotorlab, "plant", "info", "trms", "--json"], "plant info"))["parameters"][name]["value"])
            f.write(f"{name} = {nominal * factor!r}\n")
    result = {}
    for kind in ("nominal", "identified", "truth"):
        deployment = DEPLOYMENT
        if kind != "nominal":
            deployment = os.path.join(args.out, f"{kind}-rig.toml")
            with open(deployment, "w") as f:
                # The shipped deployment, with the model's values included (its relative paths, if
                # any, would resolve here: trms-sim.toml has none).
                f.write(f'include = ["{kind}.toml"]\n' + base)
        scenario = os.path.join(args.out, f"track-{kind}.toml")
        with open(scenario, "w") as f:
            f.write(TRACK.format(kind=kind, deployment=deployment, truth=truth_lines()))
        run([rotorlab, "experiment", scenario, "--out", os.path.join(args.out, f"track-{kind}"), "-q"], f"tracking with the {kind} design")
        result[kind] = iae(os.path.join(args.out, f"track-{kind}", "metrics.json"))
    return result


def plot(path, seeds, estimates):
    """Each seed's estimate with its 95 % interval, per parameter, against the truth."""
    data = os.path.splitext(path)[0] + ".dat"
    with open(data, "w") as f:
        for name in TRUTH:
            for seed, r in zip(seeds, estimates):
                p = r["parameters"][name]
                f.write(f"{seed} {p['scale']} {p['ci95'][0] / p['nominal']} {p['ci95'][1] / p['nominal']}\n")
            f.write("\n\n")
    script = [f"set terminal pngcairo size 1100,{280 * len(TRUTH) + 60} font 'sans,10'", f"set output '{path}'",
              f"set multiplot layout {len(TRUTH)},1 title 'rotorlab identify against a hidden truth: estimate / deployment value, 95 % interval, per seed'",
              "set grid", "set xlabel 'seed'", "set key outside right"]
    for i, (name, factor) in enumerate(TRUTH.items()):
        script += [f"set title '{name}' noenhanced", f"set ylabel '{name} / deployment' noenhanced",
                   f"plot '{data}' index {i} u 1:2:3:4 w yerrorbars pt 7 ps 0.6 lc rgb '#1f77b4' t 'estimate, 95 %', {factor} w l lw 2 lc rgb '#d62728' t 'truth {factor}'"]
    script.append("unset multiplot")
    subprocess.run(["gnuplot"], input="\n".join(script) + "\n", text=True, check=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=None, help="default BUILD/ident_study")
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--excite-s", type=float, default=60.0, help="the PRBS' length per run [s]")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--plot", default=None, help="a PNG of every seed's estimates")
    args = ap.parse_args()
    args.build = os.path.abspath(args.build)
    args.out = os.path.abspath(args.out or os.path.join(args.build, "ident_study"))
    os.makedirs(args.out, exist_ok=True)

    seeds = list(range(1, args.seeds + 1))
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for done, (seed, r) in enumerate(pool.map(lambda s: one_seed(args, s), seeds), 1):
            results[seed] = r
            print(f"[{done}/{len(seeds)}] seed {seed}: " + ", ".join(f"{n} {r['parameters'][n]['scale']:.4f}" for n in TRUTH), file=sys.stderr, flush=True)
    estimates = [results[s] for s in seeds]
    summary = {"seeds": len(seeds), "excite_s": args.excite_s, "truth": TRUTH, "parameters": {}}
    failures = []
    print(f"\n{len(seeds)} seeds, {args.excite_s:g} s of PRBS each; truth {TRUTH}")
    print(f"{'parameter':10} {'truth':>6} {'mean estimate':>14} {'largest error':>14} {'mean stderr':>12} {'truth in 95 %':>14}")
    for name, factor in TRUTH.items():
        scales = [r["parameters"][name]["scale"] for r in estimates]
        inside = sum(1 for r in estimates if r["parameters"][name]["ci95"][0] <= factor * r["parameters"][name]["nominal"] <= r["parameters"][name]["ci95"][1])
        worst = max(abs(s / factor - 1.0) for s in scales)
        mean_se = sum(r["parameters"][name]["stderr"] / r["parameters"][name]["nominal"] for r in estimates) / len(estimates)
        summary["parameters"][name] = {"truth": factor, "mean_scale": sum(scales) / len(scales), "largest_error_pct": 100 * worst,
                                       "mean_stderr_scale": mean_se, "coverage_pct": 100.0 * inside / len(seeds)}
        print(f"{name:10} {factor:6.3f} {sum(scales) / len(scales):14.5f} {100 * worst:13.3f}% {mean_se:12.2e} {inside:6d}/{len(seeds)} ({100.0 * inside / len(seeds):.0f} %)")
        if inside < 0.9 * len(seeds):
            failures.append(f"{name}: the truth inside its 95 % interval in {inside} of {len(seeds)} seeds (< 90 %)")
        if worst > 0.03:
            failures.append(f"{name}: an estimate {100 * worst:.2f} % off the truth (> 3 %)")
    fits = {o: min(r["fit_percent"][o] for r in estimates) for o in estimates[0]["fit_percent"]}
    summary["lowest_fit_percent"] = fits
    print("lowest fit: " + ", ".join(f"{o} {v:.2f} %" for o, v in fits.items()))

    lqg = lqg_comparison(args)
    summary["lqg_iae"] = lqg
    ratio = lqg["identified"] / lqg["truth"]
    summary["lqg_identified_over_truth"] = ratio
    summary["lqg_nominal_over_truth"] = lqg["nominal"] / lqg["truth"]
    print(f"LQG tracking IAE on the rig: designed on the nominal model {lqg['nominal']:.4f}, on the identified one {lqg['identified']:.4f}, "
          f"on the truth {lqg['truth']:.4f} (identified / truth {ratio:.4f}, nominal / truth {lqg['nominal'] / lqg['truth']:.4f})")
    if abs(ratio - 1.0) > 0.10:
        failures.append(f"LQG: the identified design's IAE is {ratio:.3f} x the truth's (outside 10 %)")
    if not (lqg["nominal"] > lqg["truth"] and lqg["nominal"] > lqg["identified"]):
        failures.append("LQG: the nominal design does not do worse than the truth's and the identified one's")
    return finish(args.out, summary, failures, args.check, (lambda: plot(os.path.abspath(args.plot), seeds, estimates)) if args.plot else None)


if __name__ == "__main__":
    sys.exit(main())
