"""What the study scripts share (ident_study.py, thrust_stand.py): running a rotorlab command and
ending with a summary and a verdict."""
import json
import os
import subprocess
import sys


def run(cmd, what):
    """cmd's stdout; exits naming `what` (and the script) if it fails."""
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{os.path.basename(sys.argv[0])}: {what} failed (exit {proc.returncode}): {proc.stderr.strip()[-2500:]}")
    return proc.stdout


def finish(out_dir, summary, failures, check, plot=None):
    """Writes OUT/summary.json, prints it on one line, draws the plot if asked, and returns the exit
    code: 1 if `check` and some criterion failed (each printed as FAIL: ...), else 0."""
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary))
    if plot:
        plot()
    if check and failures:
        for msg in failures:
            print("FAIL: " + msg)
        return 1
    return 0
