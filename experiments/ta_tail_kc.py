#!/usr/bin/env python3
"""The T-A tail's reaction coefficient k_c that makes its steady tail voltage at the Fig. 3.1
trim (elevation 0.5 rad) the thesis' 0.45 V (issue 21; experiments/fig3_1_lqg_ta_kc.toml): a
secant search on `rotorlab plant trim` of config/trms-ta-lqg.toml with nominal.k_c set.

  ta_tail_kc.py [--build B] [--target-v 0.45] [--check SCENARIO]

Prints {"k_c", "u_tail_v", "u_main_v", "nominal_u_tail_v"} (the last with the deployment's k_c); with --check, exits 1
unless SCENARIO's [plant.nominal] k_c and [controller.params] k_c are the fitted one to 1e-6.
"""
import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def trim(build, k_c):
    args = [os.path.join(build, "bin", "rotorlab"), "plant", "trim", "trms", "-c", os.path.join(HERE, "..", "config", "trms-ta-lqg.toml"),
            "--elevation", "0.5", "--json"]
    if k_c is not None:
        args += ["--set", f"nominal.k_c={k_c!r}"]
    return json.loads(subprocess.run(args, check=True, stdout=subprocess.PIPE, text=True).stdout)["u"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(HERE, "..", "build"))
    ap.add_argument("--target-v", type=float, default=0.45)
    ap.add_argument("--check", default=None)
    args = ap.parse_args()
    nominal = trim(args.build, None)
    k0, k1 = -0.2, 0.0
    f0, f1 = trim(args.build, k0)[1] - args.target_v, trim(args.build, k1)[1] - args.target_v
    for _ in range(30):
        if abs(f1) < 1e-12 or f1 == f0:
            break
        k0, k1, f0 = k1, k1 - f1 * (k1 - k0) / (f1 - f0), f1
        f1 = trim(args.build, k1)[1] - args.target_v
    u = trim(args.build, k1)
    if abs(u[1] - args.target_v) > 1e-9:
        raise SystemExit(f"ta_tail_kc.py: no k_c gives {args.target_v} V (last {k1}: {u[1]} V)")
    print(json.dumps({"k_c": k1, "u_tail_v": u[1], "u_main_v": u[0], "nominal_u_tail_v": nominal[1]}))
    if args.check:
        text = open(args.check).read()
        for table in ("plant.nominal", "controller.params"):
            m = re.search(r"^\[" + re.escape(table) + r"\][^\[]*?^k_c\s*=\s*([-0-9.eE+]+)", text, re.M | re.S)
            if not m or abs(float(m.group(1)) - k1) > 1e-6:
                print(f"ta_tail_kc.py: {args.check} [{table}] has k_c = {m.group(1) if m else '(none)'}, the fit is {k1:.9f}", file=sys.stderr)
                return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
