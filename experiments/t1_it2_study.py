#!/usr/bin/env python3
"""T1 against IT2, fairly (issue 23, docs/results.md "T1 against IT2 under uncertainty").

The thesis' claim (Ch. 5): the interval type-2 FLC copes with uncertainty better than the type-1.
Here both are first tuned by the same procedure, then compared over the same 200 uncertain rigs
at each footprint delta, with a Mann-Whitney U test on their IAE and overshoot:

  1. tuning: for each controller, a grid of factors on its output scalings ku_el and ku_az (the
     same grid for both), TUNE_RUNS noise seeds per point on the nominal rig (`rotorlab campaign`);
     the point with the fewest failed runs wins, among those the smallest median IAE (az + el).
     IT2 is tuned at the deployment's footprint (0.2);
  2. uncertainty: each tuned controller over RUNS rigs with each of D, E, G, k_v, k_h, T_mr, T_tr
     drawn from U(0.8, 1.2) and the noise sigma from N(1, 0.1) x 2 mrad; the same seed, so the
     same RUNS rigs and noise seeds for both, and IT2 at each footprint of DELTAS;
  3. for each footprint and each of az/el IAE and overshoot: the medians, IT2 - T1, the
     probability that an IT2 run beats a T1 run, and the two-sided Mann-Whitney p (normal
     approximation with the tie correction and a continuity correction).

Writes OUT/summary.json and, with --plot, a PNG; prints a table. Usage:
  experiments/t1_it2_study.py --build BUILD --out DIR [--runs 200] [--tune-runs 10] [--workers 2] [--plot PNG]
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from studies import finish, run  # noqa: E402

GRID = [0.5, 0.71, 1.0, 1.41, 2.0]  # factors on ku_el and ku_az
DELTAS = [0.1, 0.2, 0.3, 0.5]       # IT2 footprints
BASE_DELTA = 0.2
PARAMS = ["D", "E", "G", "k_v", "k_h", "T_mr", "T_tr"]
METRICS = ["az.iae", "el.iae", "az.overshoot", "el.overshoot"]


def mann_whitney(a, b):
    """(U of a, two-sided p, P(a < b) + P(a = b)/2) by the normal approximation with ties."""
    n1, n2 = len(a), len(b)
    pooled = sorted([(x, 0) for x in a] + [(x, 1) for x in b])
    ranks = [0.0] * len(pooled)
    tie_term = 0.0
    i = 0
    while i < len(pooled):
        j = i
        while j + 1 < len(pooled) and pooled[j + 1][0] == pooled[i][0]:
            j += 1
        for k in range(i, j + 1):
            ranks[k] = (i + j) / 2 + 1
        t = j - i + 1
        tie_term += t ** 3 - t
        i = j + 1
    r1 = sum(r for r, (_, g) in zip(ranks, pooled) if g == 0)
    u1 = r1 - n1 * (n1 + 1) / 2
    n = n1 + n2
    mean = n1 * n2 / 2
    var = n1 * n2 / 12 * ((n + 1) - tie_term / (n * (n - 1)))
    z = 0.0 if var == 0 else (abs(u1 - mean) - 0.5) / math.sqrt(var)
    p = math.erfc(max(z, 0.0) / math.sqrt(2))
    # U of a counts the pairs where a is the larger: a < b is the rest.
    return u1, p, 1 - u1 / (n1 * n2)


def campaign(build, spec_text, out, workers):
    os.makedirs(out, exist_ok=True)
    spec = os.path.join(out, "spec.toml")
    with open(spec, "w") as f:
        f.write(spec_text)
    run([os.path.join(build, "bin", "rotorlab"), "campaign", spec, "--out", os.path.join(out, "c"), "--workers", str(workers), "--no-plots", "-q"],
        f"the campaign {spec}")
    with open(os.path.join(out, "c", "runs.csv")) as f:
        return list(csv.DictReader(f))


def base_scenario(kind, out, params):
    """The study's scenario of `kind` (t1, it2) with `params` in its [controller.params]."""
    with open(os.path.join(HERE, "campaigns", f"flc_{kind}_step.toml")) as f:
        text = f.read().replace('config = "../../config/', f'config = "{os.path.dirname(HERE)}/config/')
    path = os.path.join(out, f"flc_{kind}_tuned.toml")
    with open(path, "w") as f:
        f.write(text.rstrip("\n") + "\n" + "".join(f"{k} = {v!r}\n" for k, v in params.items()))
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", required=True)
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--tune-runs", type=int, default=10)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--plot")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    build = os.path.abspath(args.build)
    scenarios = os.path.join(HERE, "campaigns")

    # 1. The same tuning for both.
    tuned = {}
    for kind in ("t1", "it2"):
        rows = campaign(build, f'scenario = "{scenarios}/flc_{kind}_step.toml"\nruns = {args.tune_runs}\nseed = 11\n'
                               f'[grid."controller.ku_el"]\nvalues = {GRID}\n[grid."controller.ku_az"]\nvalues = {GRID}\n',
                        os.path.join(args.out, f"tune-{kind}"), args.workers)
        points = {}
        for r in rows:
            points.setdefault((float(r["controller.ku_el"]), float(r["controller.ku_az"])), []).append(r)
        # The fewest failed runs first, then the smallest median IAE.
        best = None
        for (f_el, f_az), rs in sorted(points.items()):
            key = (sum(int(r["failed"]) for r in rs), statistics.median(float(r["az.iae"]) + float(r["el.iae"]) for r in rs))
            if best is None or key < best[0]:
                best = (key, f_el, f_az)
        tuned[kind] = {"ku_el_factor": best[1], "ku_az_factor": best[2], "failed_of_tune_runs": best[0][0], "median_iae": best[0][1]}
        print(f"{kind}: tuned ku_el x{best[1]}, ku_az x{best[2]} ({best[0][0]} of {args.tune_runs} nominal runs failed, median IAE az + el {best[0][1]:.4f})",
              file=sys.stderr, flush=True)

    # The tuned scalings, as values: the deployment's times the factors.
    def deployment_ku(kind):
        with open(os.path.join(os.path.dirname(HERE), "config", f"trms-{kind}.toml"), "rb") as f:
            p = tomllib.load(f)["controllers"][f"flc_{kind}"]["params"]
        return {"ku_el": p["ku_el"], "ku_az": p["ku_az"]}
    vary = "".join(f'[vary."plant.{p}"]\nuniform = [0.8, 1.2]\n' for p in PARAMS) + '[vary."noise.sigma"]\nnormal = [1.0, 0.1]\n'
    results = {}
    for kind in ("t1", "it2"):
        base_ku = deployment_ku(kind)
        params = {"ku_el": base_ku["ku_el"] * tuned[kind]["ku_el_factor"], "ku_az": base_ku["ku_az"] * tuned[kind]["ku_az_factor"]}
        scenario = base_scenario(kind, args.out, params)
        grid = f'[grid."controller.footprint"]\nvalues = {[d / BASE_DELTA for d in DELTAS]}\n' if kind == "it2" else ""
        rows = campaign(build, f'scenario = "{scenario}"\nruns = {args.runs}\nseed = 21\n{vary}{grid}', os.path.join(args.out, f"uncertain-{kind}"), args.workers)
        results[kind] = rows
        print(f"{kind}: {len(rows)} uncertain runs, {sum(int(r['failed']) for r in rows)} failed", file=sys.stderr, flush=True)

    # 2. The comparison at each footprint, over the same rigs.
    t1 = results["t1"]
    summary = {"runs_per_point": args.runs, "tuning_grid": GRID, "tune_runs": args.tune_runs, "tuned": tuned, "deltas": DELTAS,
               "t1_failed": sum(int(r["failed"]) for r in t1), "points": []}
    failures = []
    for delta in DELTAS:
        it2 = [r for r in results["it2"] if abs(float(r["controller.footprint"]) * BASE_DELTA - delta) < 1e-9]
        point = {"delta": delta, "it2_failed": sum(int(r["failed"]) for r in it2), "metrics": {}}
        for m in METRICS:
            a = [float(r[m]) for r in it2]
            b = [float(r[m]) for r in t1]
            u, p, beats = mann_whitney(a, b)
            point["metrics"][m] = {"it2_median": statistics.median(a), "t1_median": statistics.median(b), "it2_minus_t1": statistics.median(a) - statistics.median(b),
                                   "p_it2_better": beats, "mann_whitney_u": u, "p": p}
        summary["points"].append(point)
    print(f"{'delta':>5}  {'metric':14} {'T1 median':>10} {'IT2 median':>10} {'IT2-T1':>9} {'P(IT2<T1)':>9} {'p':>9}")
    for point in summary["points"]:
        for m, s in point["metrics"].items():
            print(f"{point['delta']:5.2f}  {m:14} {s['t1_median']:10.4f} {s['it2_median']:10.4f} {s['it2_minus_t1']:+9.4f} {s['p_it2_better']:9.3f} {s['p']:9.2g}")

    def plot():
        data = os.path.join(args.out, "plot.dat")
        with open(data, "w") as f:
            for i, point in enumerate(summary["points"]):
                it2 = [r for r in results["it2"] if abs(float(r["controller.footprint"]) * BASE_DELTA - point["delta"]) < 1e-9]
                for r in it2:
                    f.write(f"{i + 1} {r['el.iae']} {r['az.iae']} {r['el.overshoot']} {r['az.overshoot']}\n")
            for r in t1:
                f.write(f"0 {r['el.iae']} {r['az.iae']} {r['el.overshoot']} {r['az.overshoot']}\n")
        labels = ", ".join([f"'T1' 0"] + [f"'IT2 d={d}' {i + 1}" for i, d in enumerate(DELTAS)])
        gp = [f"set terminal pngcairo size 1100,700 font 'sans,9' noenhanced", f"set output '{args.plot}'", "set style data boxplot",
              "set style boxplot outliers pointtype 7", "set pointsize 0.3", "unset key", f"set xtics ({labels})", "set grid ytics",
              f"set multiplot layout 2,2 title 'T1 and IT2 (tuned alike) over {args.runs} uncertain rigs (+-20 % parameters, noise)'"]
        for col, title in ((2, "el IAE"), (3, "az IAE"), (4, "el overshoot"), (5, "az overshoot")):
            gp += [f"set title '{title}'", f"set xrange [-0.6:{len(DELTAS) + 0.6}]",
                   f"plot for [g=0:{len(DELTAS)}] '{data}' using (g):((column(1) == g) ? column({col}) : 1/0) linecolor rgb (g == 0 ? '#7f7f7f' : '#1f77b4')"]
        gp.append("unset multiplot")
        script = os.path.join(args.out, "plot.gp")
        with open(script, "w") as f:
            f.write("\n".join(gp) + "\n")
        subprocess.run(["gnuplot", script], check=True)

    return finish(args.out, summary, failures, False, plot if args.plot else None)


if __name__ == "__main__":
    sys.exit(main())
