#!/usr/bin/env python3
"""The thesis' identification of its quadrotor's rotors (§6.4, Fig. 6.4, Table 6.1), on a simulated
thrust stand (issue 22, docs/identification.md "The thesis' identification").

The stand (config/quad-stand.toml, `[quadrotor] model = "stand"`) steps one rotor's speed up and
down; the simulated rotor is the thesis' (Table 6.1's b and d, a 0.03 s motor lag) while the
deployment starts from rough guesses. From the same data.csv, two ways:

  the thesis' way   each plateau's mean speed, lift and torque (from 0.5 s after its step), then
                    least squares through the origin of lift against speed squared (b) and of
                    torque against speed squared (d), with a Student-t 95 % interval
  rotorlab identify b, d and the motor lag by output error (its own 95 % intervals), validated
                    on a second run of the stand with another noise seed

Then the stand under hidden truths: --seeds runs in which b, d and the lag are scaled by factors
drawn from the seed (uniform in [0.7, 1.3]) that neither method is told. And the flight: the
quadrotor's PID (config/quad-pid.toml, its mixing and hover feedforward take b and d from the rig)
climbs to 0.4 m on the thesis' rotors three times, its deployment carrying the stand's guesses, the
identified table (`include`), or Table 6.1.

  thrust_stand.py [--build B] [--out DIR] [--seeds N] [--jobs J] [--check] [--plot PNG]

--check exits 1 unless: both methods land within 1 % of Table 6.1 with Table 6.1 inside their
95 % intervals; under hidden truths each method's coverage of the truth is plausible for 95 %
intervals (a binomial test at 0.1 %: at least 15 of 20, 87 of 100) and every estimate is within 2 %
of the truth; and the flight on the identified rotors has an
altitude IAE within 10 % of the one on Table 6.1 while the one on the guesses does worse than both.
Prints tables and a JSON summary (also DIR/summary.json).
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import random
import subprocess
import sys

from studies import finish, run

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
STAND = os.path.join(ROOT, "config", "quad-stand.toml")
FLIGHT = os.path.join(ROOT, "config", "quad-pid.toml")
SCENARIO = os.path.join(HERE, "ident_quad_stand.toml")
TABLE_6_1 = {"b": 6.9e-6, "d": 9.3e-8}  # the thesis' values, the targets
MOTOR_TAU = 0.03                         # rotorlab's assumption (docs/models.md §3.5), the simulated rotor's lag
PARAMS = ("b", "d", "motor_tau")
SETTLE_S = 0.5                           # a plateau is averaged from this long after its step

FLY = """[experiment]
title = "Climb to 0.4 m, the deployment's rotors: {kind}"
config = "{deployment}"
controller = "pid"
duration_s = 15.0
seed = 3

[[reference]]
t = 0.0
value = [0.0, 0.0, 0.4, 0.0, 0.0, 0.0]

[noise]
sigma = [0.0, 0.0, 0.005, 0.002, 0.002, 0.002]

[plant.nominal]
b = {b!r}
d = {d!r}
"""


def student_t975(dof):
    """The 97.5 % quantile of Student's t with `dof` degrees of freedom (bisection on its CDF,
    integrated by Simpson's rule: no SciPy here)."""
    def pdf(x):
        return math.exp(math.lgamma((dof + 1) / 2) - math.lgamma(dof / 2)) / math.sqrt(dof * math.pi) * (1 + x * x / dof) ** (-(dof + 1) / 2)

    def cdf(x, n=2000):
        h = x / n
        return 0.5 + h / 3 * sum((1 if i in (0, n) else 4 if i % 2 else 2) * pdf(i * h) for i in range(n + 1))
    lo, hi = 0.0, 20.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if cdf(mid) < 0.975 else (lo, mid)
    return (lo + hi) / 2


def plateaus(data_csv):
    """Per plateau of the commanded speed: its mean measured speed, lift and torque, from SETTLE_S
    after its step to the next one."""
    rows = list(csv.DictReader(open(data_csv)))
    out, start = [], 0
    for k in range(1, len(rows) + 1):
        if k == len(rows) or rows[k]["u_w"] != rows[start]["u_w"]:
            t0 = float(rows[start]["t_s"])
            kept = [r for r in rows[start:k] if float(r["t_s"]) >= t0 + SETTLE_S]
            if kept:
                out.append({"command": float(rows[start]["u_w"]), "samples": len(kept),
                            **{o: sum(float(r[f"y_{o}"]) for r in kept) / len(kept) for o in ("speed", "lift", "torque")}})
            start = k
    return out


def through_origin(xs, ys):
    """y = c x by least squares: c, its standard error and a Student-t 95 % interval. The error is
    not the same at every point (the measured speed's noise enters as 2 w dw, so it grows with the
    speed, where the points also weigh most), so the standard error is the heteroscedasticity-
    consistent HC3 one (MacKinnon and White), not s / sqrt(sum x^2), which came out too narrow."""
    sxx = sum(x * x for x in xs)
    c = sum(x * y for x, y in zip(xs, ys)) / sxx
    dof = len(xs) - 1
    hc3 = sum((x * (y - c * x) / (1.0 - x * x / sxx)) ** 2 for x, y in zip(xs, ys)) / (sxx * sxx)
    se = math.sqrt(hc3)
    t = student_t975(dof)
    return {"value": c, "stderr": se, "ci95": [c - t * se, c + t * se], "points": len(xs)}


def thesis_way(data_csv):
    """b and d as the thesis found them: lift and torque against speed squared, plateau by plateau
    (the motor off, the balance's tare, counts as a point at the origin)."""
    p = plateaus(data_csv)
    w2 = [q["speed"] ** 2 for q in p]
    return {"b": through_origin(w2, [q["lift"] for q in p]), "d": through_origin(w2, [q["torque"] for q in p]), "plateaus": p}


def scenario_text(seed, truth):
    """The stand's scenario with another noise seed and the given truth (the simulator's only)."""
    text = open(SCENARIO).read().split("[plant.nominal]")[0]
    text = text.replace('config = "../config/quad-stand.toml"', f'config = "{STAND}"').replace("seed = 64", f"seed = {seed}")
    return text + "[plant.nominal]\n" + "".join(f"{k} = {v!r}\n" for k, v in truth.items())


def stand_run(args, name, seed, truth, extra=()):
    """One stand run, both methods; `extra` are more identify arguments."""
    d = os.path.join(args.out, name)
    os.makedirs(d, exist_ok=True)
    scenario = os.path.join(d, "scenario.toml")
    with open(scenario, "w") as f:
        f.write(scenario_text(seed, truth))
    rotorlab = os.path.join(args.build, "bin", "rotorlab")
    run([rotorlab, "experiment", scenario, "--out", os.path.join(d, "run"), "-q", "--no-plots"], f"{name}: rotorlab experiment")
    data = os.path.join(d, "run", "data.csv")
    tool = json.loads(run([rotorlab, "identify", data, "--config", STAND, "--params", ",".join(PARAMS), "--json", "-q", *extra], f"{name}: rotorlab identify"))
    return {"truth": truth, "thesis": thesis_way(data), "identify": tool, "data": data}


def hidden_truth(seed):
    rng = random.Random(1000 + seed)
    factors = {k: rng.uniform(0.7, 1.3) for k in PARAMS}
    nominal = {**TABLE_6_1, "motor_tau": MOTOR_TAU}
    return {k: nominal[k] * factors[k] for k in PARAMS}


def flight(args, guess, identified_toml):
    """The altitude IAE of the climb with the deployment's rotors the stand's guesses, the identified
    table, or Table 6.1, on the thesis' rotors."""
    rotorlab = os.path.join(args.build, "bin", "rotorlab")
    base = open(FLIGHT).read()
    guess_toml = os.path.join(args.out, "guess.toml")
    with open(guess_toml, "w") as f:
        f.write("[quadrotor.nominal]\n" + "".join(f"{k} = {guess[k]!r}\n" for k in PARAMS))
    result = {}
    for kind, include in (("guesses", guess_toml), ("identified", identified_toml), ("Table 6.1", None)):
        tag = kind.replace(" ", "").replace(".", "_")
        deployment = os.path.join(args.out, f"fly-{tag}.toml")
        with open(deployment, "w") as f:
            f.write((f'include = ["{include}"]\n' if include else "") + base)
        scenario = os.path.join(args.out, f"fly-{tag}-scenario.toml")
        with open(scenario, "w") as f:
            f.write(FLY.format(kind=kind, deployment=deployment, **TABLE_6_1))
        out = os.path.join(args.out, f"fly-{tag}")
        run([rotorlab, "experiment", scenario, "--out", out, "-q"], f"the climb with the {kind} rotors")
        m = json.load(open(os.path.join(out, "metrics.json")))
        z = m["steps"][0]["axes"]["z"]
        result[kind] = {"iae": z["iae"], "design": json.loads(
            run([rotorlab, "design", deployment, "--controller", "pid", "--json"], f"the PID's design with the {kind} rotors"))["vehicle"]}
    return result


def plot(path, headline):
    """The thesis' Fig.-6.4 reading: lift and torque against speed squared, plateau by plateau, with
    both fits."""
    data = os.path.splitext(path)[0] + ".dat"
    with open(data, "w") as f:
        for q in headline["thesis"]["plateaus"]:
            f.write(f"{q['speed'] ** 2} {q['lift']} {q['torque']}\n")
    tb, td = headline["thesis"]["b"]["value"], headline["thesis"]["d"]["value"]
    ib, idd = headline["identify"]["parameters"]["b"]["value"], headline["identify"]["parameters"]["d"]["value"]
    script = ["set terminal pngcairo size 1100,820 font 'sans,10'", f"set output '{path}'",
              "set multiplot layout 2,2 title 'Thrust stand (thesis Fig. 6.4): plateau means against the speed squared, and what each fit leaves'",
              "set grid", "set xlabel 'speed^2 [rad^2/s^2]'", "set key top left",
              "set ylabel 'lift [N]'",
              f"plot '{data}' u 1:2 w p pt 7 lc rgb '#1f77b4' t 'plateaus', {tb}*x w l lw 2 lc rgb '#d62728' t sprintf('least squares: b = %.4g', {tb}), "
              f"{ib}*x w l dt 2 lw 2 lc rgb '#2ca02c' t sprintf('rotorlab identify: b = %.4g', {ib}), {TABLE_6_1['b']}*x w l dt 3 lc rgb 'black' t 'Table 6.1: 6.9e-6'",
              "set ylabel 'torque [N m]'",
              f"plot '{data}' u 1:3 w p pt 7 lc rgb '#1f77b4' t 'plateaus', {td}*x w l lw 2 lc rgb '#d62728' t sprintf('least squares: d = %.4g', {td}), "
              f"{idd}*x w l dt 2 lw 2 lc rgb '#2ca02c' t sprintf('rotorlab identify: d = %.4g', {idd}), {TABLE_6_1['d']}*x w l dt 3 lc rgb 'black' t 'Table 6.1: 9.3e-8'",
              "set key top left", "set ylabel 'lift - fit [mN]'",
              f"plot '{data}' u 1:(1e3*($2-{tb}*$1)) w p pt 7 lc rgb '#d62728' t 'least squares', '' u 1:(1e3*($2-{ib}*$1)) w p pt 6 lc rgb '#2ca02c' t 'rotorlab identify', "
              f"'' u 1:(1e3*($2-{TABLE_6_1['b']}*$1)) w p pt 1 lc rgb 'black' t 'Table 6.1'",
              "set ylabel 'torque - fit [mN m]'",
              f"plot '{data}' u 1:(1e3*($3-{td}*$1)) w p pt 7 lc rgb '#d62728' t 'least squares', '' u 1:(1e3*($3-{idd}*$1)) w p pt 6 lc rgb '#2ca02c' t 'rotorlab identify', "
              f"'' u 1:(1e3*($3-{TABLE_6_1['d']}*$1)) w p pt 1 lc rgb 'black' t 'Table 6.1'",
              "unset multiplot"]
    subprocess.run(["gnuplot"], input="\n".join(script) + "\n", text=True, check=True)


def inside(ci, value):
    return ci[0] <= value <= ci[1]


def coverage_plausible(covered, n, p=0.95, alpha=0.001):
    """Is `covered` of `n` intervals holding the truth plausible for 95 % intervals? False when
    P(X <= covered) < alpha for X ~ Binomial(n, p): intervals too narrow, as s / sqrt(sum x^2) was
    here (19 of 20 is as likely as 20 of 20 from honest intervals, and 15 of 20 still happens)."""
    return sum(math.comb(n, k) * p ** k * (1 - p) ** (n - k) for k in range(covered + 1)) >= alpha


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=None, help="default BUILD/thrust_stand")
    ap.add_argument("--seeds", type=int, default=20, help="stand runs under hidden truths")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--plot", default=None, help="a PNG of the plateaus and the fits")
    args = ap.parse_args()
    args.build = os.path.abspath(args.build)
    args.out = os.path.abspath(args.out or os.path.join(args.build, "thrust_stand"))
    os.makedirs(args.out, exist_ok=True)
    failures = []
    thesis_truth = {**TABLE_6_1, "motor_tau": MOTOR_TAU}

    # The thesis' rotor: estimation on seed 64 (the scenario's), validation on seed 65.
    validation = stand_run(args, "validation", 65, thesis_truth)
    identified_toml = os.path.join(args.out, "rotors.toml")
    head = stand_run(args, "stand", 64, thesis_truth, ["--validate", validation["data"], "--out", identified_toml])
    guess = {k: head["identify"]["parameters"][k]["nominal"] for k in PARAMS}
    summary = {"table_6_1": TABLE_6_1, "motor_tau_truth": MOTOR_TAU, "guess": guess, "headline": {}}
    print(f"The thesis' rotor on the stand ({len(head['thesis']['plateaus'])} plateaus; the deployment's start: "
          + ", ".join(f"{k} = {v:.4g}" for k, v in guess.items()) + ")")
    print(f"{'':10} {'Table 6.1':>10} {'thesis way':>12} {'95 % interval':>28} {'identify':>12} {'95 % interval':>28}")
    for k in PARAMS:
        truth = thesis_truth[k]
        tool = head["identify"]["parameters"][k]
        row = {"truth": truth, "identify": {"value": tool["value"], "stderr": tool["stderr"], "ci95": tool["ci95"]}}
        line = f"{k:10} {truth:10.4g} "
        if k in head["thesis"]:
            t = head["thesis"][k]
            row["thesis"] = {"value": t["value"], "stderr": t["stderr"], "ci95": t["ci95"]}
            line += f"{t['value']:12.6g} [{t['ci95'][0]:.6g}, {t['ci95'][1]:.6g}] "
            if abs(t["value"] / truth - 1) > 0.01 or not inside(t["ci95"], truth):
                failures.append(f"the thesis' way: {k} = {t['value']:.6g}, Table 6.1 {truth:.4g}, interval {t['ci95']}")
        else:
            line += f"{'(none)':>12} {'':28} "
        line += f"{tool['value']:12.6g} [{tool['ci95'][0]:.6g}, {tool['ci95'][1]:.6g}]"
        print(line)
        summary["headline"][k] = row
        if abs(tool["value"] / truth - 1) > 0.01 or not inside(tool["ci95"], truth):
            failures.append(f"rotorlab identify: {k} = {tool['value']:.6g}, truth {truth:.4g}, interval {tool['ci95']}")
    summary["headline"]["fit_percent"] = head["identify"]["fit_percent"]
    summary["headline"]["validation_fit_percent"] = head["identify"]["validation_fit_percent"]
    print("fit: " + ", ".join(f"{o} {v:.2f} %" for o, v in head["identify"]["fit_percent"].items()) + "; validation: "
          + ", ".join(f"{o} {v:.2f} %" for o, v in head["identify"]["validation_fit_percent"].items()))

    # Hidden truths.
    seeds = list(range(1, args.seeds + 1))
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        runs = list(pool.map(lambda s: stand_run(args, f"seed{s:03d}", 100 + s, hidden_truth(s)), seeds))
    summary["hidden"] = {"seeds": len(seeds), "factors": "uniform [0.7, 1.3] per parameter and seed", "methods": {}}
    print(f"\n{len(seeds)} stand runs under hidden truths (b, d and the lag scaled by factors in [0.7, 1.3])")
    print(f"{'method':10} {'param':10} {'largest error':>14} {'truth in 95 %':>14}")
    for method in ("thesis", "identify"):
        for k in PARAMS:
            if method == "thesis" and k == "motor_tau":
                continue
            est = [(r["thesis"][k] if method == "thesis" else r["identify"]["parameters"][k]) for r in runs]
            worst = max(abs(e["value"] / r["truth"][k] - 1) for e, r in zip(est, runs))
            covered = sum(1 for e, r in zip(est, runs) if inside(e["ci95"], r["truth"][k]))
            summary["hidden"]["methods"].setdefault(method, {})[k] = {"largest_error_pct": 100 * worst, "coverage_pct": 100.0 * covered / len(runs)}
            print(f"{method:10} {k:10} {100 * worst:13.3f}% {covered:6d}/{len(runs)} ({100.0 * covered / len(runs):.0f} %)")
            if not coverage_plausible(covered, len(runs)):
                failures.append(f"hidden truths, {method}: {k} inside its 95 % interval in only {covered} of {len(runs)} "
                                "(P < 0.1 % for honest 95 % intervals)")
            if worst > 0.02:
                failures.append(f"hidden truths, {method}: {k} {100 * worst:.2f} % off the truth (> 2 %)")

    # The flight on the thesis' rotors with the deployment's three beliefs about them.
    fly = flight(args, guess, identified_toml)
    summary["flight"] = fly
    print("\nThe climb to 0.4 m on the thesis' rotors, the PID's mixing and feedforward from the deployment's rotors:")
    for kind, r in fly.items():
        print(f"  {kind:10} b = {r['design']['b']:.5g}, d = {r['design']['d']:.5g}: altitude IAE {r['iae']:.4f}")
    ratio = fly["identified"]["iae"] / fly["Table 6.1"]["iae"]
    summary["flight_identified_over_table"] = ratio
    if abs(ratio - 1) > 0.10:
        failures.append(f"the flight on the identified rotors: IAE {ratio:.3f} x Table 6.1's (outside 10 %)")
    if not (fly["guesses"]["iae"] > fly["identified"]["iae"] and fly["guesses"]["iae"] > fly["Table 6.1"]["iae"]):
        failures.append("the flight on the guesses does not do worse than on the identified rotors and on Table 6.1's")

    return finish(args.out, summary, failures, args.check, (lambda: plot(os.path.abspath(args.plot), head)) if args.plot else None)


if __name__ == "__main__":
    sys.exit(main())
