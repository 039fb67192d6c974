#!/usr/bin/env python3
"""Plots of what the controllers are made of (issue 21; docs/results.md): the fuzzy controllers'
membership functions and control surfaces, and the LMN's validity functions, from what the
configured plugins report (`rotorlab design`), drawn by gnuplot.

  design_plots.py [--build B] [--out DIR]     (default DIR: docs/results)

Writes flc-membership.png (the five terms of e and ė, `--report membership`: T1's triangles, IT2's
upper and lower MFs with the footprint δ between them), flc-surface-t1.png and flc-surface-it2.png (the normalized
output over (e, ė), `--surface`), flc-surface-difference.png (IT2 − T1) and lmn-validity.png
(Φ_i(ψ), `--report validity`).
"""
import argparse
import json
import os
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "config")


def design(build, config, controller, report=None):
    args = [os.path.join(build, "bin", "rotorlab"), "design", os.path.join(CONFIG, config), "--controller", controller, "--json"]
    if report:
        args += ["--report", report]
    return json.loads(subprocess.run(args, check=True, stdout=subprocess.PIPE, text=True).stdout)


def gnuplot(script):
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(HERE, "..", "build"))
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs", "results"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    t1 = design(args.build, "trms-t1.toml", "flc_t1")
    it2 = design(args.build, "trms-it2.toml", "flc_it2")
    surfaces = {"t1": design(args.build, "trms-t1.toml", "flc_t1", "surface")["surface"],
                "it2": design(args.build, "trms-it2.toml", "flc_it2", "surface")["surface"]}
    validity = design(args.build, "ce150-lmn.toml", "lmn_hinf", "validity")["validity"]
    mf = {"t1": design(args.build, "trms-t1.toml", "flc_t1", "membership")["membership"],
          "it2": design(args.build, "trms-it2.toml", "flc_it2", "membership")["membership"]}
    names = ["NL", "NS", "Z", "PS", "PL"]
    with tempfile.TemporaryDirectory() as tmp:
        # Membership functions on [−1, 1].
        # As the plugins fuzzify (`--report membership`): T1's triangles, IT2's upper and lower MFs.
        delta = it2["footprint"]
        if mf["t1"]["x"] != mf["it2"]["x"]:
            raise SystemExit("design_plots.py: the two membership reports are sampled differently")
        with open(os.path.join(tmp, "mf.dat"), "w") as f:
            for i, x in enumerate(mf["t1"]["x"]):
                row = [x] + [mf["t1"]["upper"][k][i] for k in range(5)]
                for k in range(5):
                    row += [mf["it2"]["upper"][k][i], mf["it2"]["lower"][k][i]]
                f.write(" ".join(f"{v:.6g}" for v in row) + "\n")
        plots_t1 = ", ".join(f"'{tmp}/mf.dat' u 1:{2 + i} w l lw 2 lc {i + 1} t '{n}'" for i, n in enumerate(names))
        plots_it2 = ", ".join(f"'{tmp}/mf.dat' u 1:{8 + 2 * i}:{7 + 2 * i} w filledcurves fs transparent solid 0.3 lc {i + 1} t '{n}'"
                              for i, n in enumerate(names))
        gnuplot(f"""set terminal pngcairo size 1100,420 font 'sans,10'
set output '{args.out}/flc-membership.png'
set multiplot layout 1,2 title 'Membership functions of e and de (normalized): Table 5.1 partition'
set xrange [-1:1]; set yrange [0:1.05]; set grid; set key outside bottom horizontal
set title 'T1: triangles, half-width {t1['half_width']:g}'
plot {plots_t1}
set title 'IT2: footprint between the upper (half-width {it2['half_width'] * (1 + delta):g}) and lower ({it2['half_width'] * (1 - delta):g}) MFs, delta = {delta:g}'
plot {plots_it2}
unset multiplot
""")
        # Control surfaces.
        for kind, s in surfaces.items():
            with open(os.path.join(tmp, f"surface-{kind}.dat"), "w") as f:
                for i, de in enumerate(s["de"]):
                    for j, e in enumerate(s["e"]):
                        f.write(f"{e:.6g} {de:.6g} {s['u'][i][j]:.6g}\n")
                    f.write("\n")
        with open(os.path.join(tmp, "surface-diff.dat"), "w") as f:
            a, b = surfaces["t1"], surfaces["it2"]
            for i, de in enumerate(a["de"]):
                for j, e in enumerate(a["e"]):
                    f.write(f"{e:.6g} {de:.6g} {b['u'][i][j] - a['u'][i][j]:.6g}\n")
                f.write("\n")
        for kind, title, data in (("t1", "T1 control surface (Mamdani, COA)", "surface-t1"),
                                  ("it2", "IT2 control surface (EKM, delta = %g)" % it2["footprint"], "surface-it2"),
                                  ("difference", "IT2 - T1", "surface-diff")):
            gnuplot(f"""set terminal pngcairo size 700,560 font 'sans,10'
set output '{args.out}/flc-surface-{kind}.png'
set title '{title}'
set xlabel 'e'; set ylabel 'de'; set zlabel 'u' rotate
set pm3d; set hidden3d; set view 60,35; set ticslevel 0
splot '{tmp}/{data}.dat' u 1:2:3 w pm3d notitle
""")
        # The LMN's validity functions.
        with open(os.path.join(tmp, "validity.dat"), "w") as f:
            for k, psi in enumerate(validity["elevation_rad"]):
                f.write(" ".join(f"{v:.6g}" for v in [psi] + [row[k] for row in validity["phi"]]) + "\n")
        plots = ", ".join(f"'{tmp}/validity.dat' u 1:{2 + i} w l lw 2 t 'model {i + 1} (psi* = {p:.3f} rad)'"
                          for i, p in enumerate(validity["operating_points"]))
        gnuplot(f"""set terminal pngcairo size 900,380 font 'sans,10'
set output '{args.out}/lmn-validity.png'
set title 'LMN validity functions Phi_i of the measured elevation (config/ce150-lmn.toml)'
set xlabel 'elevation psi [rad]'; set ylabel 'Phi'; set yrange [0:1.05]; set grid; set key outside right
plot {plots}
""")
    for name in ("flc-membership", "flc-surface-t1", "flc-surface-it2", "flc-surface-difference", "lmn-validity"):
        print(os.path.join(args.out, name + ".png"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
