#!/usr/bin/env python3
"""Results that stay true (docs/results.md "How the figures are kept"): rerun the shipped scenarios
and compare every figure with its committed expectation.

  results.py check  [--build B] [--out DIR] [--only a,b] [--jobs N]   rerun, compare, print a table;
                                                                      exit 1 listing every figure out of tolerance
  results.py update [--build B] [--out DIR] [--only a,b] [--jobs N]   rerun and write the expectations
                                                                      (values; a tolerance is kept once set)
  results.py list                                                     the expectations and their figure counts
  results.py audit                                                    every scenario has an expectation, every figure
                                                                      a value, a tolerance and a reason
  results.py doc [--check] [--doc FILE]                               rewrite every marked number of docs/results.md
                                                                      from the expectations; --check: exit 1 listing
                                                                      every one that differs, and unknown figures

A marked number in the page is `<!--=EXPR FORMAT-->NUMBER<!--.-->`: EXPR a Python expression over
f("scenario", "path") (one figure's expected value), e.g. f("fig3_1_lqg", "axes.el.settling_s"),
and fmax/fmin("scenario", "glob") (the largest or smallest of the figures whose paths match, e.g.
"steps.*.axes.az.sse"), or a ratio of two, FORMAT a format spec (".1f", ".3g"); "%.1f" multiplies by 100 first. The
comments do not show when the page is rendered.
--expected DIR reads (and writes) the expectations elsewhere than experiments/expected.

An expectation is experiments/expected/NAME.json, for experiments/NAME.toml:

  {"scenario": "NAME",
   "derived": {"el_dip_rad": {"kind": "min", "column": "y_true_el", "from_s": 0, "to_s": 5},
               "t_envelope_s": {"kind": "t_first_below", "column": "y_true_el", "value_from": "envelope.el.min"}},
   "figures": {"axes.el.settling_s": {"value": 13.1, "tolerance": 0.1, "why": "..."}, ...}}

Figures are the scenario's metrics.json (docs/experiments.md) flattened to dotted paths, and the
`derived` figures computed here from its data.csv (DERIVED_KINDS; a level kind's "value" may be
"value_from", a path in metrics.json such as "envelope.el.min"). An expectation with a "design"
({"config", "controller", "select": [globs]}) instead of a scenario keeps the numbers of
`rotorlab design CONFIG --controller NAME --json` that match the globs. Each figure's tolerance and its
reason come from its kind (tolerance_for) when it is first written; an edited tolerance is kept.
Needs `rotorlab experiment` (BUILD/bin/rotorlab) and an iox-roudi, or starts one per run.
"""
import argparse
import concurrent.futures
import csv
import fnmatch
import json
import math
import os
import re
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EXPECTED = os.path.join(HERE, "expected")  # --expected moves it

# metrics.json keys that are inputs of the run or bookkeeping, not results.
NOT_FIGURES = {"scenario", "title", "duration_s", "wall_s", "t_s", "until_s", "reference", "steady_from_s",
               "input", "channel", "value", "cycle", "envelope"}


def flatten(node, prefix=""):
    """metrics.json → {dotted path: number or string}, lists indexed by position."""
    out = {}
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, value in items:
        path = f"{prefix}{key}"
        if isinstance(value, (dict, list)):
            out.update(flatten(value, path + "."))
        elif str(key) in NOT_FIGURES and not (path.startswith("controllers.") and key == "t_s"):
            continue
        else:
            out[path] = value
    return out


def read_columns(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [row[i] for row in body] for i, name in enumerate(header)}


def window(columns, column, from_s, to_s):
    if column not in columns:
        raise SystemExit(f"results.py: data.csv has no column {column!r} (it has {', '.join(columns)})")
    t = [float(v) for v in columns["t_s"]]
    y = [float(v) for v in columns[column]]
    picked = [(ti, yi) for ti, yi in zip(t, y) if from_s <= ti <= to_s]
    if len(picked) < 2:
        raise SystemExit(f"results.py: {column} has fewer than two samples in [{from_s}, {to_s}] s")
    return [p[0] for p in picked], [p[1] for p in picked]


def mean_period(t, y):
    """The mean time between upward crossings of the window's mean [s]; 0 if fewer than two."""
    m = statistics.fmean(y)
    ups = [t[i] for i in range(1, len(y)) if y[i - 1] < m <= y[i]]
    return (ups[-1] - ups[0]) / (len(ups) - 1) if len(ups) >= 2 else 0.0


def decay_tau(t, y):
    """The time constant of an oscillation decaying about its final value (the mean of the window's
    last tenth) [s], from the first and last swing above it: (t_last − t_first) / ln(a_first /
    a_last), a swing's peak being its largest excursion; 0 without two swings that decay."""
    final = statistics.fmean(y[int(0.9 * len(y)):])
    swings, best = [], None
    for ti, v in zip(t, y):
        if v > final:
            if best is None or v - final > best[1]:
                best = (ti, v - final)
        elif best is not None:
            swings.append(best)
            best = None
    if len(swings) < 2 or not swings[0][1] > swings[-1][1] > 0:
        return 0.0
    return (swings[-1][0] - swings[0][0]) / math.log(swings[0][1] / swings[-1][1])


def first_time(t, y, test):
    """The first time the test holds (the window's end + 1 s if never: "not within the window")."""
    return next((ti for ti, yi in zip(t, y) if test(yi)), t[-1] + 1.0)


# Derived figures: each kind computed from one column's window (t, y) and its spec d (data.csv over
# [from_s, to_s]; the level kinds read d["value"], or d["value_from"], a path in the run's
# metrics.json such as "envelope.el.min": the envelope in effect, not a copy of its bound).
DERIVED_KINDS = {
    "min": lambda t, y, d: min(y),
    "max": lambda t, y, d: max(y),
    "t_of_min": lambda t, y, d: t[y.index(min(y))],
    "t_of_max": lambda t, y, d: t[y.index(max(y))],
    "mean": lambda t, y, d: statistics.fmean(y),
    "std": lambda t, y, d: statistics.pstdev(y),
    "range": lambda t, y, d: max(y) - min(y),
    "period": lambda t, y, d: mean_period(t, y),
    "variation": lambda t, y, d: sum(abs(y[i] - y[i - 1]) for i in range(1, len(y))),
    "decay_tau": lambda t, y, d: decay_tau(t, y),
    "t_first_below": lambda t, y, d: first_time(t, y, lambda v: v < float(d["value"])),
    "t_first_above": lambda t, y, d: first_time(t, y, lambda v: v > float(d["value"])),
}


LEVEL_KINDS = ("t_first_below", "t_first_above")


def metrics_value(metrics, path):
    node = metrics
    for key in path.split("."):
        if not isinstance(node, dict) or node.get(key) is None:
            raise SystemExit(f"results.py: metrics.json has no number at {path!r}")
        node = node[key]
    if not isinstance(node, (int, float)):
        raise SystemExit(f"results.py: metrics.json's {path!r} is not a number")
    return float(node)


def derived_figures(spec, data_csv, metrics):
    if not spec:
        return {}
    columns = read_columns(data_csv)
    out = {}
    for name, d in spec.items():
        kind = d.get("kind")
        if kind not in DERIVED_KINDS:
            raise SystemExit(f"results.py: derived {name!r}: kind {kind!r} is not one of {', '.join(DERIVED_KINDS)}")
        if "value_from" in d:
            d = dict(d, value=metrics_value(metrics, d["value_from"]))
        t, y = window(columns, d["column"], float(d.get("from_s", 0.0)), float(d.get("to_s", math.inf)))
        out[f"derived.{name}"] = DERIVED_KINDS[kind](t, y, d)
    return out


def tolerance_for(path, value, period_s, kind=None):
    """A new figure's tolerance and why, by its kind: the last key of its path, or for a derived
    figure the kind it was derived by (DERIVED_KINDS)."""
    key = path.rsplit(".", 1)[-1]
    v = abs(value) if isinstance(value, (int, float)) else 0.0
    if isinstance(value, str):
        return 0, "a name: exact"
    if kind == "design" and "settling" in path:
        return max(0.2, 0.01 * v), "a settling time of the design's linear step response (0.1 s grid): two samples or 1 %, whichever is larger"
    if kind == "design":
        return max(1e-9, 1e-3 * v), "a synthesis' number (γ by bisection to about 1e-4, Hamiltonian and norm solvers): 0.1 %"
    if key in ("cycles", "lost_samples"):
        return 0, "a count of cycles: exact (lockstep runs every cycle)"
    if key in ("rise_s", "settling_s", "t_s") or kind in ("t_of_min", "t_of_max", "period", "t_first_below", "t_first_above"):
        tol = max(2 * period_s, 0.01 * v)
        return tol, f"a time on the sample grid: two periods ({2 * period_s:g} s) or 1 %, whichever is larger"
    if key == "overshoot":
        return max(0.005, 0.02 * v), "a fraction of the step: half a percentage point or 2 %, whichever is larger"
    if key == "sse":
        return max(1e-4, 0.05 * v), "a steady error: 0.1 milli-units of the output or 5 %, whichever is larger"
    if key in ("saturated_fraction", "steady_saturated_fraction"):
        return 0.01, "a share of the cycles: one percentage point"
    if key in ("iae", "ise", "effort", "variation", "steady_median_abs_du", "steady_median_abs_du_pct") or kind == "variation":
        return max(1e-9, 0.02 * v), "an integral or sum over the run: 2 %"
    if kind == "std":
        return max(1e-6, 0.03 * v), "a standard deviation over a window: 3 %"
    return max(1e-3, 0.01 * v), "a value of a signal: 1 % or 0.001 units, whichever is larger"


def period_of(metrics):
    cycles = metrics.get("cycles", 0)
    return metrics["duration_s"] / (cycles - 1) if cycles > 1 else 0.001


def run_scenario(build, out, name):
    scenario = os.path.join(HERE, name + ".toml")
    if not os.path.exists(scenario):
        return name, None, f"no scenario experiments/{name}.toml"
    target = os.path.join(out, name)
    proc = subprocess.run([os.path.join(build, "bin", "rotorlab"), "experiment", scenario, "--out", target, "-q"],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if proc.returncode != 0:
        return name, None, f"rotorlab experiment exited {proc.returncode}: {proc.stdout.strip()[-2500:]} (logs in {target})"
    return name, target, None


def is_design(expectation):
    return "design" in expectation


def run_design(build, name, expectation):
    """A design expectation's figures: `rotorlab design CONFIG --controller NAME --json`, flattened,
    the paths that match its "select" globs (the synthesis' numbers, not its matrices)."""
    spec = expectation["design"]
    config = os.path.normpath(os.path.join(HERE, spec["config"]))
    proc = subprocess.run([os.path.join(build, "bin", "rotorlab"), "design", config, "--controller", spec["controller"], "--json"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        return None, f"rotorlab design exited {proc.returncode}: {proc.stderr.strip()[-400:]}"
    flat = flatten(json.loads(proc.stdout))
    return {p: v for p, v in flat.items() if any(fnmatch.fnmatchcase(p, g) for g in spec["select"])}, None


def figures_of(target, expectation):
    metrics = json.load(open(os.path.join(target, "metrics.json")))
    kept = {k: v for k, v in metrics.items() if k not in NOT_FIGURES}
    if len(kept.get("steps", [])) <= 1:
        kept.pop("steps", None)  # the one step is `axes`
    figures = flatten(kept)
    figures.update(derived_figures(expectation.get("derived"), os.path.join(target, "data.csv"), metrics))
    return metrics, figures


def load_expectation(name):
    path = os.path.join(EXPECTED, name + ".json")
    if not os.path.exists(path):
        return {"scenario": name, "figures": {}}
    with open(path) as f:
        return json.load(f)


def write_expectation(name, expectation):
    os.makedirs(EXPECTED, exist_ok=True)
    with open(os.path.join(EXPECTED, name + ".json"), "w") as f:
        json.dump(expectation, f, indent=1, sort_keys=False)
        f.write("\n")


def compare(expected, got):
    """[(path, expected value, got value, tolerance, ok)] over the expectation's figures."""
    rows = []
    for path, e in expected["figures"].items():
        g = got.get(path)
        if g is None:
            rows.append((path, e["value"], None, e["tolerance"], False))
        elif isinstance(e["value"], str) or isinstance(g, str):
            rows.append((path, e["value"], g, 0, e["value"] == g))
        else:
            ok = math.isfinite(g) and abs(g - e["value"]) <= e["tolerance"] + 1e-12 * abs(e["value"])
            rows.append((path, e["value"], g, e["tolerance"], ok))
    return rows


def fmt(v):
    if v is None:
        return "(missing)"
    if isinstance(v, str):
        return v
    return f"{v:.6g}"


def names_from(args):
    if args.only:
        names = [n.strip() for n in args.only.split(",") if n.strip()]
        unknown = [n for n in names if not os.path.exists(os.path.join(HERE, n + ".toml")) and n not in designs()]
        if unknown:
            raise SystemExit(f"results.py: no scenario {', '.join(unknown)} in experiments/")
        return names
    if args.command == "update":
        return sorted(f[:-5] for f in os.listdir(HERE) if f.endswith(".toml")) + designs()
    return sorted(f[:-5] for f in os.listdir(EXPECTED) if f.endswith(".json"))


def designs():
    """The design expectations (a "design" entry instead of a scenario): their names."""
    names = sorted(f[:-5] for f in os.listdir(EXPECTED) if f.endswith(".json")) if os.path.isdir(EXPECTED) else []
    return [n for n in names if is_design(load_expectation(n))]


DOC = os.path.join(HERE, "..", "docs", "results.md")
MARK = re.compile(r"<!--=(.+?) ([%+.,_0-9a-zA-Z]+)-->([^`\n<]*)<!--\.-->")


def render_marks(text):
    """(the page with every marked number rewritten, [(old, new, expression)] that changed, [errors])."""
    cache, changed, errors = {}, [], []

    def figures(name):
        if name not in cache:
            if not os.path.exists(os.path.join(EXPECTED, name + ".json")):
                raise KeyError(f"no expectation {name}")
            cache[name] = load_expectation(name)["figures"]
        return cache[name]

    def f(name, path):
        if path not in figures(name):
            raise KeyError(f"{name} has no figure {path}")
        return figures(name)[path]["value"]

    def matching(name, pattern):
        values = [v["value"] for path, v in figures(name).items() if fnmatch.fnmatchcase(path, pattern)]
        if not values:
            raise KeyError(f"{name} has no figure matching {pattern}")
        return values

    def fmax(name, pattern):
        return max(matching(name, pattern))

    def fmin(name, pattern):
        return min(matching(name, pattern))

    def one(m):
        expr, spec, old = m.group(1), m.group(2), m.group(3)
        try:
            value = eval(expr, {"__builtins__": {}, "abs": abs, "min": min, "max": max}, {"f": f, "fmax": fmax, "fmin": fmin})  # the page's own
            new = format(100 * value, spec[1:]) if spec.startswith("%") else format(value, spec)
        except Exception as e:  # noqa: BLE001 - reported with the expression
            errors.append(f"{expr} {spec}: {e}")
            return m.group(0)
        if new != old:
            changed.append((old, new, expr))
        return f"<!--={expr} {spec}-->{new}<!--.-->"

    return MARK.sub(one, text), changed, errors


def doc(path, check):
    text = open(path).read()
    new, changed, errors = render_marks(text)
    marks = len(MARK.findall(text))
    for e in errors:
        print(f"{path}: {e}")
    if check:
        for old, value, expr in changed:
            print(f"{path}: {expr}: the page says {old}, the expectation {value}")
        print(f"{marks} marked numbers; {len(changed)} differ from the expectations; {len(errors)} errors")
        return 1 if changed or errors else 0
    if new != text:
        open(path, "w").write(new)
    print(f"{marks} marked numbers; {len(changed)} rewritten; {len(errors)} errors")
    return 1 if errors else 0


def audit():
    """Every scenario has an expectation with figures; every figure a number, a tolerance ≥ 0 and a
    reason; every derived figure a known kind. Prints each problem; 1 if any."""
    problems = []
    scenarios = sorted(f[:-5] for f in os.listdir(HERE) if f.endswith(".toml"))
    expected = sorted(f[:-5] for f in os.listdir(EXPECTED) if f.endswith(".json")) if os.path.isdir(EXPECTED) else []
    problems += [f"{n}: no expectation (results.py update --only {n})" for n in scenarios if n not in expected]
    problems += [f"{n}: an expectation without a scenario" for n in expected if n not in scenarios and not is_design(load_expectation(n))]
    for n in expected:
        e = load_expectation(n)
        if is_design(e):
            d = e["design"]
            if not (isinstance(d.get("config"), str) and isinstance(d.get("controller"), str) and d.get("select")):
                problems.append(f"{n}: a design needs a config, a controller and select globs")
            elif not os.path.exists(os.path.normpath(os.path.join(HERE, d["config"]))):
                problems.append(f"{n}: no deployment {d['config']}")
        elif e.get("scenario") != n:
            problems.append(f"{n}: its \"scenario\" is {e.get('scenario')!r}")
        if not e.get("figures"):
            problems.append(f"{n}: no figures")
        for path, f in e.get("figures", {}).items():
            if not isinstance(f.get("value"), (int, float, str)) or isinstance(f.get("value"), bool):
                problems.append(f"{n} {path}: no value")
            if not isinstance(f.get("tolerance"), (int, float)) or f["tolerance"] < 0:
                problems.append(f"{n} {path}: no tolerance")
            if not f.get("why"):
                problems.append(f"{n} {path}: no reason for its tolerance")
        for name, d in e.get("derived", {}).items():
            if d.get("kind") not in DERIVED_KINDS or "column" not in d:
                problems.append(f"{n} derived {name}: needs a kind ({', '.join(DERIVED_KINDS)}) and a column")
            elif d["kind"] in LEVEL_KINDS and ("value" in d) == ("value_from" in d):
                problems.append(f"{n} derived {name}: a level kind needs a value or a value_from (a metrics.json path), one of them")
            elif f"derived.{name}" not in e.get("figures", {}):
                problems.append(f"{n} derived {name}: not in its figures (results.py update --only {n})")
    for p in problems:
        print(p)
    print(f"{len(expected)} expectations for {len(scenarios)} scenarios, {sum(len(load_expectation(n).get('figures', {})) for n in expected)} figures; {len(problems)} problems")
    return 1 if problems else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=("check", "update", "list", "audit", "doc"))
    ap.add_argument("--doc", default=DOC, help="the page with marked numbers (doc; default docs/results.md)")
    ap.add_argument("--expected", default=None, help="the expectations' directory (default experiments/expected)")
    ap.add_argument("--build", default=os.path.join(HERE, "..", "build"))
    ap.add_argument("--out", default=None, help="where the runs go (default BUILD/results)")
    ap.add_argument("--only", default="", help="comma-separated scenario names")
    ap.add_argument("--check", action="store_true", help="doc: compare only, exit 1 if any marked number differs")
    ap.add_argument("--jobs", type=int, default=1,
                    help="scenarios run side by side, each its own stack on the same DDS domain (each recorder is tagged with its run's rig, so no daemon takes another's for its own)")
    args = ap.parse_args()
    global EXPECTED
    if args.expected:
        EXPECTED = os.path.abspath(args.expected)
    if args.command == "audit":
        return audit()
    if args.command == "doc":
        return doc(args.doc, args.check)
    if args.command == "list":
        for name in names_from(args):
            e = load_expectation(name)
            print(f"{name:28} {len(e['figures']):4d} figures, {len(e.get('derived', {}))} derived")
        return 0
    build = os.path.abspath(args.build)
    out = os.path.abspath(args.out or os.path.join(build, "results"))
    names = names_from(args)
    if not names:
        raise SystemExit("results.py: no expectations in experiments/expected/ (results.py update writes them)")
    os.makedirs(out, exist_ok=True)
    failures, broken = [], []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        def run(name):
            expectation = load_expectation(name)
            if is_design(expectation):
                got, error = run_design(build, name, expectation)
                return name, expectation, None, got, error
            name, target, error = run_scenario(build, out, name)
            metrics, got = figures_of(target, expectation) if not error else (None, None)
            return name, expectation, metrics, got, error

        for done, (name, expectation, metrics, got, error) in enumerate(pool.map(run, names), 1):
            print(f"[{done}/{len(names)}] {name}", file=sys.stderr, flush=True)
            if error:
                broken.append((name, error))
                print(f"{name}: FAILED TO RUN: {error}")
                continue
            if args.command == "update":
                period = period_of(metrics) if metrics else 0.0
                old = expectation.get("figures", {})
                figures = {}
                for path, value in got.items():
                    if isinstance(value, float) and not math.isfinite(value):
                        continue
                    if path in old:
                        figures[path] = dict(old[path], value=value)
                    else:
                        kind = expectation.get("derived", {}).get(path[len("derived."):], {}).get("kind") if path.startswith("derived.") else None
                        kind = "design" if is_design(expectation) else kind
                        tol, why = tolerance_for(path, value, period, kind)
                        figures[path] = {"value": value, "tolerance": tol, "why": why}
                expectation["figures"] = figures
                write_expectation(name, expectation)
                print(f"{name}: {len(figures)} figures written")
                continue
            rows = compare(expectation, got)
            bad = [r for r in rows if not r[4]]
            print(f"{name}: {len(rows) - len(bad)}/{len(rows)} figures within tolerance")
            for path, e, g, tol, ok in rows:
                if not ok or os.environ.get("RESULTS_VERBOSE"):
                    print(f"  {'ok ' if ok else 'OUT'} {path:48} expected {fmt(e):>12} ± {fmt(tol):<10} got {fmt(g)}")
            failures += [(name, r) for r in bad]
    if args.command == "check":
        print(f"\n{len(names) - len(broken)} of {len(names)} scenarios ran; {len(failures)} figures out of tolerance")
        for name, (path, e, g, tol, _) in failures:
            print(f"  {name} {path}: expected {fmt(e)} ± {fmt(tol)}, got {fmt(g)}")
    for name, error in broken:
        print(f"  {name}: did not run: {error}")
    return 1 if failures or broken else 0


if __name__ == "__main__":
    sys.exit(main())
