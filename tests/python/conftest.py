import json
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))


def _find_exe():
    exe = os.environ.get("LBFE_EXE")
    if exe:
        return exe
    for cand in (os.path.join(ROOT, "build", "lbfe"), shutil.which("lbfe")):
        if cand and os.path.exists(cand):
            return cand
    return None


@pytest.fixture(scope="session")
def lbfe_exe():
    exe = _find_exe()
    if exe is None:
        pytest.fail("lbfe executable not found: build it (runs/test.sh) or set LBFE_EXE")
    return exe


@pytest.fixture
def run_lbfe(lbfe_exe, tmp_path):
    """Runs lbfe with the given arguments in tmp_path; returns the CompletedProcess."""

    def run(*args, np=1, timeout=300):
        cmd = [lbfe_exe, *map(str, args)]
        if np > 1:
            cmd = ["mpiexec", "--oversubscribe", "-n", str(np), *cmd]
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        return subprocess.run(cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, timeout=timeout)

    return run


@pytest.fixture
def assert_refused(run_lbfe, tmp_path):
    """Checks runs that must be refused: for each (args, text) the run exits non-zero, and both its
    output and its summary.json (status failed, error) carry `text`."""

    def check(cases, timeout=120):
        for i, (args, text) in enumerate(cases):
            r = run_lbfe(*args, "-output", f"bad{i}", timeout=timeout)
            assert r.returncode != 0, args
            assert text in r.stdout, r.stdout
            with open(os.path.join(tmp_path, f"bad{i}", "summary.json"), encoding="utf-8") as fh:
                s = json.load(fh)
            assert s["status"] == "failed" and text in s["error"], s.get("error")

    return check
