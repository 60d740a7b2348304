"""-coupling_impulse_release crossing (coupling/impulse_release.h) across a restart: the shares still
held when a checkpoint is written are part of the coupling's state, so a run restarted inside the
moving cell, while every node crossed in the last 50 steps is still being paid out, ends with the
same figures bit for bit, and the release's momentum balance holds. About 4 s on the shared 2-core VM."""

import json
import os

import h5py
import numpy as np

ARGS = ["-scene", "moving-sphere", "-diameter_lu", "8", "-settle_steps", "40", "-travel", "1",
        "-coupling_impulse_release", "crossing", "-checkpoint_interval", "70"]


def _summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def test_impulse_release_restart_is_bit_identical(run_lbfe, tmp_path):
    full, rest = str(tmp_path / "full"), str(tmp_path / "rest")
    p = run_lbfe(*ARGS, "-output", full)
    assert p.returncode == 0, p.stdout
    p = run_lbfe(*ARGS, "-output", rest, "-restart", os.path.join(full, "checkpoint", "previous.h5"))
    assert p.returncode == 0, p.stdout
    assert "at step 70" in p.stdout and "kept link crossings" not in p.stdout
    fa, fb = _summary(full)["figures"], _summary(rest)["figures"]
    timing = [k for k in fa if k.startswith("time_") or k.endswith("_over_lb")]
    assert {k: v for k, v in fa.items() if k not in timing} == {k: v for k, v in fb.items() if k not in timing}
    assert fa["impulse_release_error"] < 1e-12
    with h5py.File(os.path.join(full, "checkpoint", "checkpoint.h5"), "r") as a, \
            h5py.File(os.path.join(rest, "checkpoint", "checkpoint.h5"), "r") as b:
        for name in ("lattice/populations", "coupling/state"):
            assert np.array_equal(a[name][...], b[name][...]), name
