"""python/lbfe/plot.py and consolidation.analyse_run on a synthetic `compression` run directory."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from lbfe import consolidation as c
from lbfe.plot import PNG_FILE, main, plot_compression
from lbfe.summary import REQUIRED_KEYS

H, SIGMA0, MU, POROSITY, RHO_S, RHO_F = 20.0, 1e-4, 0.1, 0.7, 1.0, 1.0
M_TRUE, K_TRUE, RAMP = 0.01, 1.0, 200.0


def make_run(tmp_path, drop_keys=(), drop_columns=(), m_static=M_TRUE):
    derived = {c.KEY_HEIGHT: H, c.KEY_SIGMA0: SIGMA0, c.KEY_VISCOSITY: MU, c.KEY_POROSITY: POROSITY,
               c.KEY_RHO_S: RHO_S, c.KEY_RHO_F: RHO_F, c.KEY_PERMEABILITY: K_TRUE, c.KEY_M_STATIC: m_static,
               c.KEY_RAMP: RAMP}
    for k in drop_keys:
        del derived[k]
    summary = {k: {} for k in REQUIRED_KEYS}
    summary.update(scene="compression", status="completed", mpi_ranks=1, petsc_version="PETSc", lbfe_revision="r",
                   started="now", derived=derived)
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    t = np.linspace(0.0, 8000.0, 161)
    u = c.prediction(t, SIGMA0, H, M_TRUE, K_TRUE, MU, POROSITY, RHO_S, RHO_F, t_ramp=RAMP)
    p = c.terzaghi_bottom_pressure(t, SIGMA0, H, K_TRUE * M_TRUE / MU, RAMP)
    cols = {c.COL_STEP: np.arange(t.size), c.COL_TIME: t, c.COL_TOP: -u, c.COL_PRESSURE: p,
            c.COL_FLUX: np.gradient(u, t)}
    for k in range(4):  # layer mean displacements: linear in depth at equilibrium
        cols[f"layer_{k}"] = -u * (1.0 - (k + 0.5) / 4)
    for k in drop_columns:
        del cols[k]
    with open(tmp_path / c.CSV_FILE, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(cols))
        w.writerows(np.column_stack(list(cols.values())).tolist())
    return tmp_path, u


def test_analyse_run_recovers_the_figures(tmp_path):
    d, u = make_run(tmp_path)
    r = c.analyse_run(str(d))
    f = r["figures"]
    assert f["eb"] == pytest.approx(M_TRUE, rel=1e-3)
    assert f["eavg"] == pytest.approx(SIGMA0 * H / u[-1], rel=1e-9)
    assert f["fit_rms_error"] < 1e-4
    assert f["prediction_rms_error"] < 1e-4
    assert f["consolidation_time"] == pytest.approx(H * H * MU / (K_TRUE * M_TRUE), rel=1e-3)
    assert c.layer_columns(r["columns"]) == [f"layer_{k}" for k in range(4)]
    saved = json.loads((d / c.RESULT_FILE).read_text())
    assert saved["figures"]["eb"] == pytest.approx(f["eb"])


def test_missing_optional_keys_skip_the_prediction_and_fit_k(tmp_path):
    d, _ = make_run(tmp_path, drop_keys=(c.KEY_PERMEABILITY, c.KEY_M_STATIC))
    r = c.analyse_run(str(d))
    assert r["figures"]["prediction_rms_error"] is None
    assert r["figures"]["eb"] == pytest.approx(M_TRUE, rel=1e-3)
    assert r["figures"]["k_fitted"] == pytest.approx(K_TRUE, rel=1e-3)
    assert any("prediction skipped" in n for n in r["notes"])


def test_plot_writes_png(tmp_path):
    d, _ = make_run(tmp_path, m_static=1.1 * M_TRUE)
    path = plot_compression(str(d))
    assert path.endswith(PNG_FILE)
    data = (d / PNG_FILE).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000


def test_missing_column_names_file_and_column(tmp_path, capsys):
    d, _ = make_run(tmp_path, drop_columns=(c.COL_PRESSURE,))
    assert main([str(d)]) == 1
    err = capsys.readouterr().err
    assert c.CSV_FILE in err and f"'{c.COL_PRESSURE}'" in err
    assert not (d / PNG_FILE).exists()


def test_consolidation_cli_json(tmp_path):
    d, _ = make_run(tmp_path)
    p = subprocess.run([sys.executable, "-m", "lbfe.consolidation", str(d), "--json"], capture_output=True,
                       text=True, env={"PYTHONPATH": c.__file__.rsplit("/lbfe/", 1)[0]}, timeout=60)
    assert p.returncode == 0, p.stderr
    figs = json.loads(p.stdout)["figures"]
    for k in ("eb", "eavg", "fit_rms_error", "prediction_rms_error", "consolidation_time"):
        assert k in figs
