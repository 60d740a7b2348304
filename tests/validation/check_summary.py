#!/usr/bin/env python3
"""Runs one lbfe scene and checks its summary.json figures (used by ctest's validation label).

Checks:
  NAME~rel:TOL     |figure - reference| <= TOL * |reference|, reference from summary.json
  NAME<VALUE       figure below VALUE          NAME>VALUE   figure above VALUE
  NAME=VALUE:TOL   |figure - VALUE| <= TOL
  fail:TEXT        the run must exit non-zero with TEXT in its output, its summary must say
                   "failed", and no written field file may contain NaN
"""

import argparse
import math
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python"))
from lbfe.summary import load_summary  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lbfe", required=True)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--mpiexec", default="mpiexec")
    ap.add_argument("--output", required=True)
    ap.add_argument("--checks", nargs="+", required=True)
    ap.add_argument("args", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    args = [x for x in a.args if x != "--"]

    shutil.rmtree(a.output, ignore_errors=True)
    cmd = [a.lbfe] + args + ["-output", a.output]
    if a.np > 1:
        cmd = [a.mpiexec, "--oversubscribe", "-n", str(a.np)] + cmd
    print("$", " ".join(cmd), flush=True)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(proc.stdout)

    expect_fail = [c for c in a.checks if c.startswith("fail:")]
    if expect_fail:
        text = expect_fail[0][5:]
        ok = True
        if proc.returncode == 0:
            print("FAIL: the run was expected to stop with an error but exited 0")
            ok = False
        if text not in proc.stdout:
            print(f"FAIL: expected '{text}' in the output")
            ok = False
        s = load_summary(a.output)
        if s.status != "failed":
            print(f"FAIL: summary status is '{s.status}', expected 'failed'")
            ok = False
        ok = check_no_nan(a.output) and ok
        print("PASS" if ok else "FAILED")
        return 0 if ok else 1

    if proc.returncode != 0:
        print(f"FAIL: lbfe exited {proc.returncode}")
        return 1
    s = load_summary(a.output)
    ok = True
    for c in a.checks:
        m = re.fullmatch(r"([\w.]+)(~rel:|<|>|=)([^:]+)(?::(.+))?", c)
        if not m:
            print(f"bad check '{c}'")
            return 2
        name, op, val, tol = m.groups()
        f = s.figure(name)
        if op == "~rel:":
            r = s.reference(name)
            err = abs(f - r) / abs(r)
            good = err <= float(val)
            print(f"{'ok ' if good else 'BAD'} {name} = {f:.6g}, reference {r:.6g}, rel. error {err:.3g} (tol {val})")
        elif op == "<":
            good = f < float(val)
            print(f"{'ok ' if good else 'BAD'} {name} = {f:.6g} < {val}")
        elif op == ">":
            good = f > float(val)
            print(f"{'ok ' if good else 'BAD'} {name} = {f:.6g} > {val}")
        else:
            good = abs(f - float(val)) <= float(tol)
            print(f"{'ok ' if good else 'BAD'} {name} = {f:.6g} = {val} +- {tol}")
        ok = ok and good and not math.isnan(f)
    print("PASS" if ok else "FAILED")
    return 0 if ok else 1


def check_no_nan(directory: str) -> bool:
    try:
        import h5py
        import numpy as np
    except ImportError:
        return True
    ok = True
    for root, _, files in os.walk(directory):
        for fn in files:
            if fn.endswith(".h5"):
                with h5py.File(os.path.join(root, fn), "r") as f:
                    def visit(name, obj):
                        nonlocal ok
                        if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f" and not np.all(np.isfinite(obj[()])):
                            print(f"FAIL: non-finite values in {fn}:{name}")
                            ok = False
                    f.visititems(visit)
    return ok


if __name__ == "__main__":
    sys.exit(main())
