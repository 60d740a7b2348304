"""python/lbfe/summary.py: loading, required fields, figure/reference access, errors."""

import json

import pytest

from lbfe.summary import SummaryError, load_summary, REQUIRED_KEYS


def _write(tmp_path, data):
    p = tmp_path / "summary.json"
    p.write_text(json.dumps(data))
    return tmp_path


def _complete(**over):
    d = {k: {} for k in REQUIRED_KEYS}
    d.update(scene="x", status="completed", mpi_ranks=1, petsc_version="PETSc 3.18.5", lbfe_revision="r",
             started="now")
    d.update(over)
    return d


def test_relative_error_against_reference(tmp_path):
    s = load_summary(str(_write(tmp_path, _complete(figures={"k": 4.3}, references={"k": 4.292}))))
    assert s.relative_error("k") == pytest.approx(0.008 / 4.292)


def test_missing_field_is_reported(tmp_path):
    d = _complete()
    del d["figures"]
    with pytest.raises(SummaryError, match="figures"):
        load_summary(str(_write(tmp_path, d)))


def test_truncated_file_is_reported(tmp_path):
    (tmp_path / "summary.json").write_text('{"scene": "x", ')
    with pytest.raises(SummaryError, match="not valid JSON"):
        load_summary(str(tmp_path))


def test_unknown_figure_names_what_exists(tmp_path):
    s = load_summary(str(_write(tmp_path, _complete(figures={"drag": 1.0}))))
    with pytest.raises(SummaryError, match="drag"):
        s.figure("nosuch")


def test_null_figure_reads_as_nan(tmp_path):
    s = load_summary(str(_write(tmp_path, _complete(figures={"bad": None}))))
    assert s.figure("bad") != s.figure("bad")
