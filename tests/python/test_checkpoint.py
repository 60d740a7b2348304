"""Checkpoint, restart and stop signals (docs/checkpoint.md).

Bit-identical restarts of an LB scene (sphere-array) and the coupled LB + FE scenes (settling-sphere
at the default link tolerance, fibre-in-flow, fixed-sphere, moving-sphere), a 2-rank restart from a
1-rank checkpoint, SIGTERM / SIGUSR1 / SIGINT during a run, and the refusal of corrupt, incomplete or
mismatched checkpoints. About 60 s on the shared 2-core VM (compression: test_checkpoint_compression.py).
"""

import os
import signal
import subprocess

import h5py
import numpy as np
import pytest

from checkpoint_runs import INTERRUPTED, run_in, run_ok, start, summary, wait_for_progress

# 13^3 lattice, one sphere: ~0.3 s per 400 steps. The tolerance is never met, so the step limit decides.
SPHERE = ["-scene", "sphere-array", "-diameter_lu", "8", "-lbm_steady_window", "100", "-lbm_steady_tol", "1e-12"]
# 21^3 lattice and a 92-vertex FE sphere: ~2 s per 200 LB steps, at the default link tolerance
# (the kept crossings are checkpointed, so the same rank count continues bit for bit).
SETTLING = ["-scene", "settling-sphere", "-diameter_lu", "8", "-solid_fraction", "0.03"]
# Crossings re-evaluated every step: a restart on another rank count, whose crossings start exact
# at the restored surface, then continues what the uninterrupted run computes (docs/checkpoint.md).
SETTLING_EXACT = [*SETTLING, "-coupling_link_tolerance", "0"]


def _checkpoint(out):
    return h5py.File(os.path.join(out, "checkpoint", "checkpoint.h5"), "r")


def _fe_by_position(f, name):
    """An FE field's rows keyed by the reference vertex position (the row order is the partition's)."""
    ref = f["solid/reference"][...]
    val = f["solid/" + name][...]
    return {tuple(r): v for r, v in zip(ref, val)}


@pytest.fixture(scope="module")
def sphere_runs(tmp_path_factory, lbfe_exe):
    """sphere-array uninterrupted to step 400, and checkpointed at 151 (an odd step: the populations
    sit in the AA layout's other parity, some in the halo)."""
    base = tmp_path_factory.mktemp("sphere")
    full, half = str(base / "full"), str(base / "half")
    run_in(lbfe_exe, base, [*SPHERE, "-lbm_max_steps", 400, "-checkpoint_interval", 400, "-output", full])
    run_in(lbfe_exe, base, [*SPHERE, "-lbm_max_steps", 151, "-checkpoint_interval", 151, "-output", half])
    return full, half


def _settling_pair(tmp_path_factory, lbfe_exe, name, options):
    base = tmp_path_factory.mktemp(name)
    full, half = str(base / "full"), str(base / "half")
    run_in(lbfe_exe, base, [*options, "-steps", 200, "-checkpoint_interval", 200, "-output", full])
    run_in(lbfe_exe, base, [*options, "-steps", 100, "-checkpoint_interval", 100, "-output", half])
    return full, half


@pytest.fixture(scope="module")
def settling_runs(tmp_path_factory, lbfe_exe):
    """settling-sphere uninterrupted to LB step 200, and run to 100 with a checkpoint there (its
    averaging window is 76..100; a restart with -steps 200 moves it to 151..200)."""
    return _settling_pair(tmp_path_factory, lbfe_exe, "settling", SETTLING)


@pytest.fixture(scope="module")
def settling_exact_runs(tmp_path_factory, lbfe_exe):
    """The same with every crossing exact every step (-coupling_link_tolerance 0)."""
    return _settling_pair(tmp_path_factory, lbfe_exe, "settling_exact", SETTLING_EXACT)


def test_sphere_array_restart_is_bit_identical(run_lbfe, tmp_path, sphere_runs):
    full, half = sphere_runs
    rest = str(tmp_path / "rest")
    p = run_ok(run_lbfe, *SPHERE, "-lbm_max_steps", 400, "-checkpoint_interval", 400, "-output", rest,
                "-restart", os.path.join(half, "checkpoint"))
    assert "restarting from" in p.stdout and "at step 151" in p.stdout
    with _checkpoint(full) as a, _checkpoint(rest) as b:
        assert a["lbfe"].attrs["step"] == b["lbfe"].attrs["step"] == 400
        assert np.array_equal(a["lattice/populations"][...], b["lattice/populations"][...])
    fa, fb = summary(full)["figures"], summary(rest)["figures"]
    assert fa == fb  # every figure to the last bit
    assert summary(rest)["extra"]["checkpoint"]["restart_step"] == 151


def test_settling_sphere_restart_is_bit_identical(run_lbfe, tmp_path, settling_runs):
    """At the default link tolerance: the kept crossings, their references and the link order go
    into the checkpoint (without them the figures differed by 6e-11, the populations by 1e-8)."""
    full, half = settling_runs
    rest = str(tmp_path / "rest")
    p = run_ok(run_lbfe, *SETTLING, "-steps", 200, "-checkpoint_interval", 200, "-output", rest,
                "-restart", os.path.join(half, "checkpoint"))
    assert "kept link crossings" not in p.stdout  # restored, not rebuilt
    with _checkpoint(full) as a, _checkpoint(rest) as b:
        for name in ("lattice/populations", "lattice/node_type", "solid/displacement", "solid/velocity",
                     "solid/acceleration", "coupling/state"):
            assert np.array_equal(a[name][...], b[name][...]), name
    assert summary(full)["figures"] == summary(rest)["figures"]


def test_two_ranks_continue_a_one_rank_checkpoint(run_lbfe, tmp_path, sphere_runs, settling_exact_runs):
    """LB: bit-identical (the kernel and the halo exchange do not depend on the decomposition). FE +
    coupling: the 2-rank sums and the parallel factorisation round differently, so the figures agree
    to 1e-10 relative and each vertex's displacement to 1e-12 of the settled distance."""
    sph_full, sph_half = sphere_runs
    sph_rest = str(tmp_path / "sr")
    p = run_ok(run_lbfe, *SPHERE, "-lbm_max_steps", 400, "-checkpoint_interval", 400, "-output", sph_rest,
                "-restart", os.path.join(sph_half, "checkpoint"), np=2)
    assert "written on 1 rank(s), now 2" in p.stdout
    with _checkpoint(sph_full) as a, _checkpoint(sph_rest) as b:
        assert np.array_equal(a["lattice/populations"][...], b["lattice/populations"][...])

    full, half = settling_exact_runs
    rest = str(tmp_path / "rest")
    p = run_ok(run_lbfe, *SETTLING_EXACT, "-steps", 200, "-checkpoint_interval", 200, "-output", rest,
                "-restart", os.path.join(half, "checkpoint"), np=2)
    assert "kept link crossings are from another rank count" in p.stdout
    fa, fb = summary(full)["figures"], summary(rest)["figures"]
    for name, value in fa.items():
        assert fb[name] == pytest.approx(value, rel=1e-10, abs=1e-14), name
    with _checkpoint(full) as a, _checkpoint(rest) as b:
        ua, ub = _fe_by_position(a, "displacement"), _fe_by_position(b, "displacement")
        assert ua.keys() == ub.keys()
        worst = max(np.abs(ua[k] - ub[k]).max() for k in ua)
        assert worst <= 1e-12 * fa["settled_distance_lu"]
        pa, pb = a["lattice/populations"][...], b["lattice/populations"][...]
        assert np.abs(pa - pb).max() < 1e-13


LONG = [*SPHERE[:2], "-diameter_lu", "16", *SPHERE[4:], "-lbm_max_steps", 1000000, "-progress_interval", 0.1]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_checkpoints_and_restart_completes(lbfe_exe, run_lbfe, tmp_path, sig):
    out = str(tmp_path / "out")
    proc = start(lbfe_exe, tmp_path, [*LONG, "-output", out])
    wait_for_progress(proc)
    proc.send_signal(sig)
    rest, _ = proc.communicate(timeout=60)
    assert proc.returncode == INTERRUPTED, rest
    assert "received: checkpoint at step" in rest
    s = summary(out)
    assert s["status"] == "interrupted"
    step = s["extra"]["checkpoint"]["last_step"]
    assert step > 0 and s["extra"]["checkpoint"]["signal"] == signal.Signals(sig).name
    with _checkpoint(out) as f:
        assert f["lbfe"].attrs["step"] == step and f["lattice"].attrs["steps"] == step
    # The restart runs the steps left to the (new) total and completes.
    p = run_ok(run_lbfe, *LONG[:-4], "-lbm_max_steps", step + 100, "-output", out,
                "-restart", os.path.join(out, "checkpoint"))
    assert f"at step {step}" in p.stdout
    s = summary(out)
    assert s["status"] == "completed" and s["figures"]["steps"] == step + 100


def test_signal_to_one_of_two_ranks_stops_both(lbfe_exe, tmp_path):
    """Slurm signals every task; here only one rank gets SIGUSR1, and the step-boundary agreement
    (one MPI_Allreduce) still stops both at the same step, with one checkpoint."""
    out = str(tmp_path / "out")
    proc = start(lbfe_exe, tmp_path, [*LONG, "-output", out], np=2)
    wait_for_progress(proc)
    ranks = subprocess.run(["pgrep", "-P", str(proc.pid)], stdout=subprocess.PIPE, text=True).stdout.split()
    assert len(ranks) == 2, ranks
    os.kill(int(ranks[1]), signal.SIGUSR1)
    rest, _ = proc.communicate(timeout=60)
    assert proc.returncode != 0  # mpiexec reports the ranks' exit status 3
    assert "SIGUSR1 received" in rest
    s = summary(out)
    assert s["status"] == "interrupted" and s["mpi_ranks"] == 2
    assert os.path.exists(os.path.join(out, "checkpoint", "checkpoint.h5"))


@pytest.fixture(scope="module")
def good_checkpoint(sphere_runs):
    """A complete sphere-array checkpoint (step 151), copied before each damage."""
    return os.path.join(sphere_runs[1], "checkpoint", "checkpoint.h5")


def _damaged(good, tmp_path, damage):
    import shutil

    d = tmp_path / "damaged"
    d.mkdir()
    path = str(d / "checkpoint.h5")
    shutil.copy(good, path)
    damage(path)
    return str(d)


def _truncate(path):
    size = os.path.getsize(path)
    with open(path, "r+b") as fh:
        fh.truncate(size // 2)


def _drop_dataset(path):
    with h5py.File(path, "r+") as f:
        del f["lattice/populations"]


def _flip_value(path):
    with h5py.File(path, "r+") as f:
        d = f["lattice/populations"]
        v = d[3, 4, 5, 6]
        d[3, 4, 5, 6] = v * (1 + 1e-15) + 1e-17


def _unmark(path):
    with h5py.File(path, "r+") as f:
        del f["lbfe"].attrs["complete"]


@pytest.mark.parametrize("damage,message", [
    (_truncate, "is not a readable HDF5 file (truncated or corrupt)"),
    (_drop_dataset, "lacks the dataset /lattice/populations"),
    (_flip_value, "/lattice/populations does not match its checksum"),
    (_unmark, "is incomplete (no completion mark"),
])
def test_damaged_checkpoint_is_refused(run_lbfe, tmp_path, good_checkpoint, damage, message):
    d = _damaged(good_checkpoint, tmp_path, damage)
    out = str(tmp_path / "out")
    p = run_lbfe(*SPHERE, "-lbm_max_steps", 200, "-output", out, "-restart", d)
    assert p.returncode != 0
    assert message in p.stdout
    s = summary(out)
    assert s["status"] == "failed" and message in s["error"]


@pytest.mark.parametrize("args,message", [
    (["-lbm_tau", "0.8"], "was written with other options (-lbm_tau 1.0 there, 0.8 here)"),
    (["-diameter_lu", "10"], "-diameter_lu 8.0 there, 10.0 here"),
])
def test_checkpoint_of_other_options_is_refused(run_lbfe, tmp_path, good_checkpoint, args, message):
    out = str(tmp_path / "out")
    sphere = [a for a in SPHERE]
    if args[0] == "-diameter_lu":
        sphere[sphere.index("-diameter_lu") + 1] = args[1]
        args = []
    p = run_lbfe(*sphere, *args, "-lbm_max_steps", 200, "-output", out, "-restart", os.path.dirname(good_checkpoint))
    assert p.returncode != 0
    assert message in p.stdout, p.stdout[-2000:]


def test_checkpoint_of_another_scene_is_refused(run_lbfe, tmp_path, good_checkpoint):
    out = str(tmp_path / "out")
    p = run_lbfe(*SETTLING, "-steps", 100, "-output", out, "-restart", os.path.dirname(good_checkpoint))
    assert p.returncode != 0
    assert "is of scene sphere-array, this run is settling-sphere" in p.stdout


def test_missing_checkpoint_is_refused(run_lbfe, tmp_path):
    out = str(tmp_path / "out")
    p = run_lbfe(*SPHERE, "-lbm_max_steps", 200, "-output", out, "-restart", str(tmp_path / "nothing"))
    assert p.returncode != 0
    assert "does not exist" in p.stdout


def test_previous_checkpoint_kept_until_the_new_one_is_complete(run_lbfe, tmp_path):
    out = str(tmp_path / "out")
    run_ok(run_lbfe, *SPHERE, "-lbm_max_steps", 300, "-checkpoint_interval", 100, "-output", out)
    ck = os.path.join(out, "checkpoint")
    assert sorted(os.listdir(ck)) == ["checkpoint.h5", "previous.h5"]  # no tmp/ left behind
    with h5py.File(os.path.join(ck, "checkpoint.h5"), "r") as a, h5py.File(os.path.join(ck, "previous.h5"), "r") as b:
        assert a["lbfe"].attrs["step"] == 300 and b["lbfe"].attrs["step"] == 200


def test_scene_without_checkpoints_refuses_restart(run_lbfe, tmp_path, good_checkpoint):
    """A -restart the scene would ignore must not silently run from the start."""
    out = str(tmp_path / "out")
    p = run_lbfe("-scene", "poiseuille", "-n", "8", "-output", out, "-restart", os.path.dirname(good_checkpoint))
    assert p.returncode != 0
    assert "Scene poiseuille does not write or read checkpoints yet" in p.stdout


# The other coupled scenes, each run through with checkpoints and restarted from the one before the
# last (previous.h5): fibre-in-flow inside its averaging window, fixed-sphere inside its steady loop,
# moving-sphere in its moving and in its fixed cell. About 10 s in all.
COUPLED = {
    "fibre-in-flow": (["-scene", "fibre-in-flow", "-steps", "120"], 50, 50),
    "fixed-sphere": (["-scene", "fixed-sphere", "-diameter_lu", "8", "-lbm_max_steps", "120",
                      "-lbm_steady_tol", "1e-14"], 50, 50),
    "moving-sphere-moving-cell": (["-scene", "moving-sphere", "-diameter_lu", "8", "-settle_steps", "40",
                                   "-travel", "1"], 70, 70),
    "moving-sphere-fixed-cell": (["-scene", "moving-sphere", "-diameter_lu", "8", "-settle_steps", "40",
                                  "-travel", "1"], 30, 150),
}


@pytest.mark.parametrize("name", sorted(COUPLED))
def test_coupled_scene_restart_is_bit_identical(run_lbfe, tmp_path, name):
    args, interval, step = COUPLED[name]
    full, rest = str(tmp_path / "full"), str(tmp_path / "rest")
    run_ok(run_lbfe, *args, "-checkpoint_interval", interval, "-output", full)
    p = run_ok(run_lbfe, *args, "-checkpoint_interval", interval, "-output", rest,
                "-restart", os.path.join(full, "checkpoint", "previous.h5"))
    assert f"at step {step}" in p.stdout and "kept link crossings" not in p.stdout
    timing = [k for k in summary(full)["figures"] if k.startswith("time_") or k.endswith("_over_lb")]
    fa = {k: v for k, v in summary(full)["figures"].items() if k not in timing}
    fb = {k: v for k, v in summary(rest)["figures"].items() if k not in timing}
    assert fa == fb
    with _checkpoint(full) as a, _checkpoint(rest) as b:
        assert a["lbfe"].attrs["step"] == b["lbfe"].attrs["step"]
        for name in ("lattice/populations", "coupling/state", "solid/displacement", "solid/velocity"):
            if name in a:
                assert np.array_equal(a[name][...], b[name][...]), name
