"""What the checkpoint tests (test_checkpoint.py, test_checkpoint_compression.py) share: a run's
summary.json, a run that must complete, a run in the background (to be signalled) and the wait for
its time loop to be under way."""

import json
import os
import subprocess
import time

import pytest

INTERRUPTED = 3  # lbfe's exit status after a stop signal and its checkpoint
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def summary(out):
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as fh:
        return json.load(fh)


def run_ok(run_lbfe, *args, np=1, timeout=300):
    """run_lbfe(*args) (conftest.py), which must succeed."""
    p = run_lbfe(*args, np=np, timeout=timeout)
    assert p.returncode == 0, p.stdout[-3000:]
    return p


def run_in(lbfe_exe, cwd, args, timeout=300):
    """lbfe with `args` in `cwd` (for module fixtures, which have no tmp_path), which must succeed."""
    p = subprocess.run([lbfe_exe, *map(str, args)], cwd=cwd, env=ENV, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=timeout)
    assert p.returncode == 0, p.stdout[-3000:]
    return p


def start(lbfe_exe, cwd, args, np=1):
    """lbfe started in the background, its output a text pipe."""
    cmd = [lbfe_exe, *map(str, args)]
    if np > 1:
        cmd = ["mpiexec", "--oversubscribe", "-n", str(np), *cmd]
    return subprocess.Popen(cmd, cwd=cwd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def wait_for_progress(proc, timeout=60):
    """Reads the output until a progress line shows the time loop running; the lines read."""
    seen = []
    deadline = time.time() + timeout
    while time.time() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        seen.append(line)
        if line.strip().startswith("step "):
            return seen
    proc.kill()
    pytest.fail("no progress line from lbfe:\n" + "".join(seen))
