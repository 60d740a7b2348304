"""The lbfe command line: scene registry, help, option errors, options files, summary.json."""

import json
import os

from lbfe.summary import REQUIRED_KEYS, load_summary
from lbfe.report import format_report

# A cheap scene that every build has (the LBM Poiseuille channel at its coarsest).
QUICK = ["-scene", "poiseuille", "-n", "8"]


def test_unknown_scene_fails_and_lists_scenes(run_lbfe):
    p = run_lbfe("-scene", "nosuch")
    assert p.returncode != 0
    assert "unknown scene 'nosuch'" in p.stdout
    assert "poiseuille" in p.stdout


def test_no_scene_fails_with_list(run_lbfe):
    p = run_lbfe()
    assert p.returncode != 0
    assert "no -scene given" in p.stdout


def test_help_lists_scenes_and_common_options(run_lbfe):
    p = run_lbfe("-help")
    assert p.returncode == 0
    assert "poiseuille" in p.stdout
    for opt in ("-scene", "-output", "-output_interval"):
        assert opt in p.stdout


def test_scene_help_lists_scene_options_and_runs_nothing(run_lbfe, tmp_path):
    p = run_lbfe("-scene", "poiseuille", "-help")
    assert p.returncode == 0
    assert "-n <" in p.stdout and "-lbm_tau" in p.stdout
    assert not (tmp_path / "runs").exists()  # help writes no run output


def test_mistyped_option_fails_naming_it(run_lbfe, tmp_path):
    p = run_lbfe(*QUICK, "-nosuch_option", "1", "-output", tmp_path / "out")
    assert p.returncode != 0
    assert "-nosuch_option" in p.stdout
    assert "nothing used them" in p.stdout


def test_out_of_range_option_names_value_and_range(run_lbfe, tmp_path):
    p = run_lbfe("-scene", "poiseuille", "-lbm_tau", "0.3", "-output", tmp_path / "out")
    assert p.returncode != 0
    assert "-lbm_tau" in p.stdout and "out of range" in p.stdout


def test_summary_has_every_field_and_options_in_effect(run_lbfe, tmp_path):
    out = tmp_path / "out"
    p = run_lbfe(*QUICK, "-output", out)
    assert p.returncode == 0, p.stdout
    s = load_summary(str(out))
    for key in REQUIRED_KEYS:
        assert key in s.data
    assert s.status == "completed"
    assert s.scene == "poiseuille"
    assert s.options["n"] == 8
    assert "lbm_tau" in s.options  # a default, recorded although not given
    assert s.data["user_options"]["n"] == "8"
    assert s.data["mpi_ranks"] == 1
    assert s.data["petsc_version"].startswith("3.18")
    assert s.data["timings_s"]["wall"] > 0
    assert "l2_error" in s.figures
    # No temporary files are left next to the summary.
    assert not [f for f in os.listdir(out) if ".tmp" in f]
    assert "poiseuille" in format_report(str(out))


def test_options_file_reproduces_a_run(run_lbfe, tmp_path):
    opts = tmp_path / "run.opts"
    opts.write_text("-scene poiseuille\n-n 8\n")
    out_a, out_b = tmp_path / "a", tmp_path / "b"
    assert run_lbfe("-options_file", opts, "-output", out_a).returncode == 0
    assert run_lbfe(*QUICK, "-output", out_b).returncode == 0
    fa = json.loads((out_a / "summary.json").read_text())["figures"]
    fb = json.loads((out_b / "summary.json").read_text())["figures"]
    assert fa["l2_error"] == fb["l2_error"]


def test_default_output_directory_is_runs_out_scene(run_lbfe, tmp_path):
    p = run_lbfe(*QUICK)
    assert p.returncode == 0, p.stdout
    assert (tmp_path / "runs" / "out" / "poiseuille" / "summary.json").exists()


def test_output_naming_a_file_fails_on_two_ranks_without_hanging(run_lbfe, tmp_path):
    # Rank 0 finds the problem; before, rank 1 waited for it in a barrier forever.
    (tmp_path / "f").write_text("not a directory")
    p = run_lbfe(*QUICK, "-output", "f", np=2, timeout=60)
    assert p.returncode != 0
    assert "Cannot create output directory 'f'" in p.stdout
