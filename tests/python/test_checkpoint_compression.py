"""Checkpoint and restart of the compression scene (docs/checkpoint.md).

The saturated run continues bit for bit on the same rank count: its time loop's state (the solid,
the fluid, the coupling's kept crossings, with -fe_integrator implicit the implicit contact's spring,
column.csv's rows) and the
pre-runs' results (K, E_static, the preloaded state's figures) are in the checkpoint, so a restart
does not run the dry relaxation or the permeability cell again. A stop signal during the saturated
run, or during its pre-runs, writes a checkpoint and ends the run `interrupted`; the restart
completes it. About 60 s on the shared 2-core VM (the two runs with pre-runs are most of it).
"""

import os
import signal

import h5py
import numpy as np
import pytest

from checkpoint_runs import INTERRUPTED, run_in, run_ok, start, summary, wait_for_progress

# Two layers, 46 FE steps of the saturated run (0.1 consolidation times).
COLUMN = ["-scene", "compression", "-layers", "2", "-run_time", "0.1"]
# The same column with the pre-runs' results given (no dry relaxation, no permeability cell), so
# that the saturated run starts within a second or two.
GIVEN = [*COLUMN, "-preload", "0", "-permeability", "0.053", "-static_modulus", "0.027"]
TIMING = {"fe_over_lb", "coupling_over_lb", "contact_over_lb"}  # wall-clock figures
STATE = ("lattice/populations", "solid/displacement", "solid/velocity", "solid/acceleration", "coupling/state")


def _physics(out):
    return {k: v for k, v in summary(out)["figures"].items() if k not in TIMING}


def _csv(out):
    with open(os.path.join(out, "column.csv"), encoding="utf-8") as fh:
        return fh.read()


@pytest.fixture(scope="module")
def column_run(tmp_path_factory, lbfe_exe):
    """The column with its pre-runs, uninterrupted, checkpointed every 20 FE steps: previous.h5 holds
    FE step 20, checkpoint.h5 step 40."""
    base = tmp_path_factory.mktemp("column")
    out = str(base / "full")
    run_in(lbfe_exe, base, [*COLUMN, "-checkpoint_interval", "20", "-output", out])
    return out


def test_compression_restart_is_bit_identical(run_lbfe, tmp_path, column_run):
    rest = str(tmp_path / "rest")
    p = run_ok(run_lbfe, *COLUMN, "-checkpoint_interval", "20", "-output", rest,
                "-restart", os.path.join(column_run, "checkpoint", "previous.h5"))
    assert "at step 20" in p.stdout
    # The pre-runs' results come from the checkpoint: neither runs again.
    assert "dry stack at rest" not in p.stdout and "permeability K/d^2" not in p.stdout
    assert "kept link crossings" not in p.stdout and "spring was written on another" not in p.stdout
    assert _csv(column_run) == _csv(rest)  # every row, to the last digit
    assert _physics(column_run) == _physics(rest)  # the fit and the pre-runs' figures too
    assert summary(rest)["derived"]["m_static"] == summary(column_run)["derived"]["m_static"]
    full_ck = os.path.join(column_run, "checkpoint", "checkpoint.h5")
    rest_ck = os.path.join(rest, "checkpoint", "checkpoint.h5")
    with h5py.File(full_ck, "r") as a, h5py.File(rest_ck, "r") as b:
        assert a["lbfe"].attrs["step"] == b["lbfe"].attrs["step"] == 40
        for name in STATE:
            assert np.array_equal(a[name][...], b[name][...]), name
        # The default explicit integrator's contact has no state of its own.
        assert summary(column_run)["derived"]["fe_integrator"] == "explicit"
        assert "contact" not in a


def test_implicit_contact_restart_is_bit_identical(run_lbfe, tmp_path):
    """-fe_integrator implicit checkpoints the implicit contact's spring and traces too: a restart
    from FE step 20 continues bit for bit (the pre-runs' values given, so both runs start at once)."""
    args = [*GIVEN, "-fe_integrator", "implicit", "-checkpoint_interval", "20"]
    full, rest = str(tmp_path / "full"), str(tmp_path / "rest")
    run_ok(run_lbfe, *args, "-output", full)
    run_ok(run_lbfe, *args, "-output", rest, "-restart", os.path.join(full, "checkpoint", "previous.h5"))
    assert _csv(full) == _csv(rest)
    with h5py.File(os.path.join(full, "checkpoint", "checkpoint.h5"), "r") as a, \
            h5py.File(os.path.join(rest, "checkpoint", "checkpoint.h5"), "r") as b:
        contact = ["contact/" + k for k in a["contact"]]
        assert "contact/traces" in contact
        for name in (*STATE, *contact):
            assert np.array_equal(a[name][...], b[name][...]), name


def test_compression_sigterm_checkpoints_and_restart_completes(lbfe_exe, run_lbfe, tmp_path):
    ref = str(tmp_path / "ref")
    run_ok(run_lbfe, *GIVEN, "-output", ref)
    out = str(tmp_path / "out")
    proc = start(lbfe_exe, tmp_path, [*GIVEN, "-progress_interval", "0.02", "-output", out])
    wait_for_progress(proc, timeout=120)
    proc.send_signal(signal.SIGTERM)
    rest, _ = proc.communicate(timeout=120)
    assert proc.returncode == INTERRUPTED, rest[-3000:]
    s = summary(out)
    assert s["status"] == "interrupted"
    step = s["extra"]["checkpoint"]["last_step"]
    assert 0 < step < 46
    assert "eb_over_ef" not in s["figures"]  # no analysis of a partial series
    with h5py.File(os.path.join(out, "checkpoint", "checkpoint.h5"), "r") as f:
        assert f["lbfe"].attrs["step"] == step and f["scene"].attrs["done"] == step
    p = run_ok(run_lbfe, *GIVEN, "-output", out, "-restart", os.path.join(out, "checkpoint"))
    assert f"at step {step}" in p.stdout
    assert summary(out)["status"] == "completed"
    assert _csv(out) == _csv(ref)
    assert _physics(out) == _physics(ref)


def test_compression_signal_during_the_preruns_keeps_their_results(lbfe_exe, run_lbfe, tmp_path, column_run):
    """The handlers are in from the start: a SIGTERM during the dry relaxation is taken at the
    saturated run's first step, whose checkpoint holds the pre-runs' results; the restart does not
    run them again and ends as the uninterrupted run does. About 20 s."""
    out = str(tmp_path / "out")
    proc = start(lbfe_exe, tmp_path, [*COLUMN, "-output", out])
    seen = []
    for line in proc.stdout:  # the first dry relaxation (under the preload) is done; the second runs
        seen.append(line)
        if "dry stack at rest" in line:
            break
    proc.send_signal(signal.SIGTERM)
    rest, _ = proc.communicate(timeout=180)
    assert proc.returncode == INTERRUPTED, "".join(seen) + rest[-3000:]
    s = summary(out)
    assert s["status"] == "interrupted" and s["extra"]["checkpoint"]["last_step"] == 1
    p = run_ok(run_lbfe, *COLUMN, "-output", out, "-restart", os.path.join(out, "checkpoint"))
    assert "at step 1" in p.stdout and "dry stack at rest" not in p.stdout
    assert summary(out)["status"] == "completed"
    assert _csv(out) == _csv(column_run)
    assert _physics(out) == _physics(column_run)
