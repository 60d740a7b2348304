"""lbfe.study_microstructure: a reduced study end to end (2 porosities x 2 arrangements, dry moduli and
through-plane permeabilities at d = 4 lu) checked against the analytical modulus and the permeability
models, plus the driver's pieces (porosity refusal, skipping, power-law fit, job-array files).

Cost: the reduced study is 4 dry compressions (each two relaxations: the preload, then the increment) + 4
fibre-cells, 72 s wall on the shared 2-core VM under a load of ~10; the other tests are instant but the
permeability pair (~30 s), the modulus pair (75-150 s) and the element-size meshes (12-60 s)."""

import csv
import json
import math
import os

import numpy as np
import pytest

from lbfe import permeability_models as pm
from lbfe import stack_modulus as sm
from lbfe import study_microstructure as st

D = 4
POROSITIES = (0.6, 0.75)  # s = 8 and 13 nodes at d = 4: n = 0.6073 and 0.7583


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def reduced_study(lbfe_exe, tmp_path_factory):
    study = tmp_path_factory.mktemp("micro")
    argv = ["-dir", str(study), "-lbfe", lbfe_exe, "-diameter_lu", str(D), "-porosities",
            ",".join(map(str, POROSITIES)), "-flows", "through", "-layers", "4", "-timeout", "300"]
    assert st.main(argv) == 0
    return study, argv


def _by_point(study):
    rows = _rows(os.path.join(study, st.CSV_NAME))
    text = ("arrangement", "dry_status")
    return {(r["arrangement"], round(float(r["porosity"]), 3)):
            {k: (v if k in text else float(v)) for k, v in r.items()} for r in rows}


def test_reduced_study_writes_table_csv_and_plots(reduced_study):
    study, _ = reduced_study
    rows = _rows(os.path.join(study, st.CSV_NAME))
    assert len(rows) == 4
    table = open(os.path.join(study, st.TABLE_NAME)).read()
    assert "| inline | 0.607 |" in table and "| staggered | 0.758 |" in table
    assert "Inline over staggered" in table
    for name in ("permeability.png", "modulus.png", "permeability_modulus.png"):
        assert os.path.getsize(os.path.join(study, name)) > 5000
    # Each run's CPU seconds (the cost in CPU-hours): positive, at most the wall time's share.
    for r in rows:
        assert 0 < float(r["cpu_s"]) < 4 * sum(float(r[k]) for k in r if k.startswith("cost_") and r[k] != "nan")
    assert "CPU time of the 4 points" in table


def test_modulus_falls_with_porosity_as_the_analytical_one(reduced_study):
    # The tangent moduli about the scene's preload (sigma_p/E_f = 2e-4, increment 4e-5). Measured at
    # d = 4 lu: E(0.607)/E(0.758) = 1.99 inline, 2.59 staggered, against the analytical ratios of the
    # same increment 1.97 and 2.83 (+1 %, -8.5 %). (The secant moduli without preload gave 1.17 and 1.29
    # against 1.95 and 2.55: the contact law's onset gap and log-compliance dominated them.) Asserted:
    # within 15 % of the analytical ratio.
    p = _by_point(reduced_study[0])
    for arr in st.ARRANGEMENTS:
        lo, hi = p[(arr, 0.607)], p[(arr, 0.758)]
        sim = lo["estatic_over_ef"] / hi["estatic_over_ef"]
        ana = lo["analytical"] / hi["analytical"]
        assert abs(sim / ana - 1) < 0.15, (arr, sim, ana)


def test_modulus_above_the_analytical_one_at_this_coarse_mesh(reduced_study):
    # d = 4 lu with l_fea = 2 is two linear tetrahedra across a fibre: the FE stack is too stiff. Measured
    # E_static / analytical: 1.83-2.11 (d = 9: 1.5; d = 12: 1.36, docs/microstructure.md). Asserted: 1.3-2.5.
    for (arr, n), r in _by_point(reduced_study[0]).items():
        assert 1.3 < r["estatic_over_ef"] / r["analytical"] < 2.5, (arr, n, r["estatic_over_ef"], r["analytical"])


def test_inline_stiffer_than_staggered_up_to_the_analytical_ratio(reduced_study):
    # Measured inline/staggered: 1.10 at n = 0.607 (analytical 1.145), 1.43 at n = 0.758 (analytical 1.645).
    # The bending the staggered stack adds grows with porosity; asserted: the simulated ratio exceeds 1
    # and lies within 0.8-1.05 of the analytical one, and the gap widens with porosity.
    p = _by_point(reduced_study[0])
    for n in (0.607, 0.758):
        sim = p[("inline", n)]["estatic_over_ef"] / p[("staggered", n)]["estatic_over_ef"]
        ana = p[("inline", n)]["analytical"] / p[("staggered", n)]["analytical"]
        assert sim > 1 and 0.8 * ana < sim < 1.05 * ana, (n, sim, ana)
    r = [p[("inline", n)]["estatic_over_ef"] / p[("staggered", n)]["estatic_over_ef"] for n in (0.607, 0.758)]
    assert r[1] > r[0]


def test_permeability_against_the_models(reduced_study):
    # Measured K/d^2 (interpolated bounce-back) over Tomadakis-Robertson's through-plane form: 2.6 / 2.4
    # inline, 2.3 / 1.3 staggered (n = 0.607 / 0.758): the stack's touching layers leave wider through-channels than a
    # random layered mat; inline ones run straight through. Asserted: within a factor 1-3.5 of T-R and
    # 1-4 of Gebart's square array, inline more permeable than staggered at the higher porosity.
    p = _by_point(reduced_study[0])
    for (arr, n), r in p.items():
        tr = float(pm.through_plane_models(r["porosity"])["tomadakis_robertson"])
        gb = float(pm.through_plane_models(r["porosity"])["gebart_square"])
        assert 1.0 < r["k_through"] / tr < 3.5, (arr, n, r["k_through"], tr)
        assert 1.0 < r["k_through"] / gb < 4.0, (arr, n, r["k_through"], gb)
    assert p[("inline", 0.758)]["k_through"] > 1.5 * p[("staggered", 0.758)]["k_through"]
    assert p[("inline", 0.758)]["k_through"] > p[("inline", 0.607)]["k_through"]


def test_second_call_skips_completed_runs(reduced_study, capsys):
    study, argv = reduced_study
    stamp = os.path.getmtime(os.path.join(study, "runs", "inline_n0.600_dry", "summary.json"))
    assert st.main(argv + ["-no-plots"]) == 0
    out = capsys.readouterr().out
    assert out.count("done, skipped") == 8
    assert os.path.getmtime(os.path.join(study, "runs", "inline_n0.600_dry", "summary.json")) == stamp


def test_impossible_porosity_is_refused_naming_a_diameter(capsys, tmp_path):
    # At d = 8 the spacing for n = 0.45 rounds to 11 nodes, n = 0.429 (compression refuses > 0.01).
    assert st.main(["-dir", str(tmp_path / "s"), "-diameter_lu", "8", "-porosities", "0.45,0.7", "-dry-run"]) == 2
    err = capsys.readouterr().err
    assert "0.45 (-> 0.4288)" in err and "use -diameter_lu 9" in err


def test_dry_run_prints_every_command(capsys, tmp_path):
    assert st.main(["-dir", str(tmp_path / "s"), "-lbfe", "/x/lbfe", "-dry-run", "-np", "2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 * 6 * 3  # arrangements x porosities x (through, inplane, dry)
    assert all(l.startswith("mpiexec --oversubscribe -n 2 /x/lbfe ") for l in lines)
    assert sum("-fluid none" in l for l in lines) == 12


def test_diameter_pair_keeps_the_contact_amplitude_in_lattice_units():
    # A is sigma0 s^2/l^2 times -contact_amplitude: doubling d and s at the same porosity quarters it.
    assert st.contact_amplitude_for(0.6073, 16, 8) == pytest.approx(0.125)
    a = st.parser().parse_args(["-diameters", "8,16", "-porosities", "0.6073", "-arrangements", "staggered"])
    runs = {r.name: r for r in st.plan_runs(a)}
    assert runs["staggered_n0.607_d8_dry"].options["contact_amplitude"] == "0.5"
    assert runs["staggered_n0.607_d16_dry"].options["contact_amplitude"] == "0.125"


def test_sparse_points_get_a_smaller_stress_that_keeps_the_strain_small():
    # -strain_target (default 0.06): the staggered n = 0.85 stack at d = 9 would strain 0.185 analytically
    # (0.102 simulated: refused by compression's small-strain limit 0.05) under the study's 2.4e-4 E_f; its
    # preload and increment are scaled down together, to the analytical strain 0.06, their ratio kept.
    a = st.parser().parse_args(["-porosities", "0.77,0.85", "-flows", ""])
    dry = {r.name: r.options for r in st.plan_runs(a)}
    assert (dry["staggered_n0.770_dry"]["preload"], dry["staggered_n0.770_dry"]["load"]) == ("0.0002", "4e-05")
    p, l = (float(dry["staggered_n0.850_dry"][k]) for k in ("preload", "load"))
    assert p / l == pytest.approx(5.0) and 5e-5 < p < 6e-5
    d_over_s = 9 / st.spacing_for(0.85, 9)
    assert float(sm.strain("staggered", d_over_s, 0.3, p + l)) == pytest.approx(0.06, rel=2e-3)
    assert float(dry["inline_n0.850_dry"]["preload"]) == pytest.approx(2e-4, rel=0.03)  # 0.0608 -> 0.06
    # The table's analytical value is that of the point's own increment; -strain_target 0 keeps the study's.
    row = [r for r in st.collect([st.Run("x", "dry", "staggered", 0.85, {})], "/nonexistent", a)][0]
    assert row["preload"] == p and row["analytical"] == pytest.approx(
        float(sm.increment_modulus("staggered", d_over_s, 0.3, p, l)))
    a0 = st.parser().parse_args(["-porosities", "0.85", "-flows", "", "-strain_target", "0"])
    assert {r.options["preload"] for r in st.plan_runs(a0)} == {"0.0002"}


def test_power_law_leaves_out_a_point_at_a_lower_stress():
    # A tangent modulus depends on the preload (Hertz): a point scaled down by -strain_target is not fitted.
    n = np.array([0.5, 0.6, 0.7, 0.85])
    rows = [{"arrangement": "staggered", "porosity": x, "preload": p, "estatic_over_ef": 0.2 * (1 - x) ** 2}
            for x, p in zip(n, (2e-4, 2e-4, 2e-4, 5.6e-5))]
    rows[-1]["estatic_over_ef"] *= 0.1  # far off the law: fitted, it would pull m up
    m, _, k = st.power_laws(rows)["staggered"]
    assert m == pytest.approx(2.0, rel=1e-9) and k == pytest.approx(0.2, rel=1e-9)
    assert [r["porosity"] for r in st.at_study_stress(rows)] == [0.5, 0.6, 0.7]


def test_power_law_fit_recovers_exponent():
    n = np.linspace(0.45, 0.85, 6)
    m, dm, k = st.fit_power_law(n, 0.3 * (1 - n) ** 4.2)
    assert m == pytest.approx(4.2, rel=1e-10) and k == pytest.approx(0.3, rel=1e-10) and dm < 1e-8
    rng = np.random.default_rng(1)
    e = 0.3 * (1 - n) ** 4.2 * np.exp(rng.normal(0, 0.05, n.size))
    m, dm, _ = st.fit_power_law(n, e)
    assert abs(m - 4.2) < 4 * dm and 0.01 < dm < 0.5
    assert math.isnan(st.fit_power_law(n[:2], e[:2])[0])


def test_analytical_column_matches_stack_modulus():
    # The driver's analytical value uses the whole-node spacing, as the scenes do.
    s = st.spacing_for(0.7, 9)
    assert s == 24 and st.rounded_porosity(0.7, 9) == pytest.approx(1 - math.pi * 9 / 96)
    assert sm.modulus("staggered", 9 / s, 0.3, 2e-4, "secant") > 0


def test_diameter_pair_permeability_within_three_percent(lbfe_exe, tmp_path):
    # Issue 12 item 4, the permeability half: fibres of d = 6 and 12 lu on the same lattice at s = 2d
    # (n = 0.6073 exactly for both), interpolated bounce-back. Measured: K/d^2 through 0.02399 -> 0.02450
    # (+2.1 %), in-plane 0.01886 -> 0.01899 (+0.7 %); with halfway bounce-back the through-plane pair
    # differs by 26 % (the staircase porosity at d = 6 is 0.556), and d = 4 -> 8 by -15 % even
    # interpolated (d = 8 and 12 agree to 1 %). Cost: ~30 s wall on the loaded VM.
    # The modulus half: the next test.
    argv = ["-dir", str(tmp_path / "pair"), "-lbfe", lbfe_exe, "-diameters", "6,12", "-porosities", "0.6073",
            "-arrangements", "staggered", "-compression", "none", "-timeout", "300", "-no-plots"]
    assert st.main(argv) == 0
    a = st.parser().parse_args(argv)
    (pair,) = st.diameter_pairs(st.collect(st.plan_runs(a), str(tmp_path / "pair"), a))
    assert (pair["d1"], pair["d2"]) == (6, 12)
    assert abs(pair["diff_k_through"]) < 0.03, pair["diff_k_through"]
    assert abs(pair["diff_k_inplane"]) < 0.03, pair["diff_k_inplane"]
    table = open(tmp_path / "pair" / st.TABLE_NAME).read()
    assert "## Diameter independence" in table and "6 → 12" in table


def test_diameter_pair_modulus_within_five_percent_at_equal_elements_across(lbfe_exe, tmp_path):
    # Issue 12 item 4, the modulus half: staggered, s = 2d (n = 0.6073), d = 6 and 12 lu, the contact law
    # in lattice (physical) units (s_c = 0.05 lu, sigma = 0.002 lu, the same amplitude A), the same preload
    # and increment, the FE mesh at three elements across both fibres (-elements_across 3: 2 and 4 lu) and
    # the contact probes a quarter element apart (0.5 and 1 lu). Measured: E_static/E_f 0.04191 -> 0.04290
    # (+2.4 %). With the scene's sigma = 0.01 lu the pair differs by +9.8 % (0.03424 -> 0.03761): the
    # penalty's tangent compliance (sigma/d) ln(1 + sigma0/sigma_p), a fixed length, is half as large a
    # strain at 2d; at the scene's fixed l_fea = 2 lu (3 and 6 elements across) by -26.7 %, the mesh
    # (docs/microstructure.md). So this pair checks that a contact law in physical units whose decay length
    # is small against the crossings' approach keeps the tangent modulus independent of the diameter, and
    # fails if the law's fixed lengths come to dominate. Cost: 75-150 s wall on the loaded VM (two dry
    # columns of 3 672 dofs, two relaxations each).
    argv = ["-dir", str(tmp_path / "pair"), "-lbfe", lbfe_exe, "-diameters", "6,12", "-elements_across", "3",
            "-contact_sigma_lu", "0.002", "-porosities", "0.6073", "-arrangements", "staggered", "-flows", "",
            "-timeout", "600", "-no-plots"]
    assert st.main(argv) == 0
    a = st.parser().parse_args(argv)
    runs = {r.name: r for r in st.plan_runs(a)}
    assert runs["staggered_n0.607_d12_dry"].options["elements_across"] == "3"
    assert "coupling_l_fea" not in runs["staggered_n0.607_d12_dry"].options
    assert runs["staggered_n0.607_d12_dry"].options["contact_sigma"] == "0.0005"  # 0.002 lu at h = 4
    (pair,) = st.diameter_pairs(st.collect(runs.values(), str(tmp_path / "pair"), a))
    assert abs(pair["diff_estatic_over_ef"]) < 0.05, pair["diff_estatic_over_ef"]


def _mesh_only(run_lbfe, tmp_path, name, *args):
    """compression -fluid none with no preload and E_static given: it meshes the column and stops (~2 s)."""
    out = tmp_path / name
    p = run_lbfe("-scene", "compression", "-fluid", "none", "-preload", "0", "-static_modulus", "0.02",
                 "-output", out, *args, timeout=120)
    assert p.returncode == 0, p.stdout
    with open(out / "summary.json") as f:
        return json.load(f)["derived"]


def test_elements_across_sets_the_mesh_and_the_probes(run_lbfe, tmp_path):
    # The scene's -elements_across N: element size d/N, contact probes a quarter of it apart. The default
    # is N = d / (-coupling_l_fea 2), so -elements_across 4 at d = 8 is the same mesh (the demo unchanged).
    # More elements: the dofs grow between N^2 (the surface's nodes) and N^3 (the volume's); measured
    # 10 854 -> 26 076 for N = 4 -> 6 at d = 8 (x 2.40; N^2 gives 2.25, N^3 3.38). The same N at 2d
    # (s doubled too: n = 0.7 gives s = 21 and 42) is the same mesh scaled by 2: 26 076 dofs again. Cost:
    # four meshings, 10-20 s each on the loaded VM (the gmsh subprocess; ~1 s CPU each).
    default = _mesh_only(run_lbfe, tmp_path, "default")
    assert (default["elements_across"], default["element_size_lu"]) == (4, 2)
    assert default["contact_probe_spacing_lu"] == pytest.approx(0.5)
    four = _mesh_only(run_lbfe, tmp_path, "n4", "-elements_across", "4")
    assert four["fe_dofs"] == default["fe_dofs"]
    six = _mesh_only(run_lbfe, tmp_path, "n6", "-elements_across", "6")
    assert six["element_size_lu"] == pytest.approx(8 / 6)
    assert six["contact_probe_spacing_lu"] == pytest.approx(8 / 24)
    assert 1.5 ** 2 < six["fe_dofs"] / default["fe_dofs"] < 1.5 ** 3
    double = _mesh_only(run_lbfe, tmp_path, "d16n6", "-diameter_lu", "16", "-elements_across", "6")
    assert double["spacing_lu"] == 2 * six["spacing_lu"]
    assert abs(double["fe_dofs"] / six["fe_dofs"] - 1) < 0.02


def test_submit_writes_one_job_array_of_the_runs_not_done(tmp_path, capsys):
    exe = tmp_path / "lbfe"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    study = tmp_path / "s"
    argv = ["-dir", str(study), "-lbfe", str(exe), "-diameter_lu", "4", "-porosities", "0.6", "-arrangements",
            "inline", "-submit", "slurm", "-write-only", "-time", "00:30:00"]
    assert st.main(argv) == 0
    assert "(not submitted): 3 runs" in capsys.readouterr().out
    script = (study / "runs" / "microstructure.sbatch").read_text()
    assert "#SBATCH --time=00:30:00" in script and "inline_n0.600_dry" in script
    opts = (study / "runs" / "inline_n0.600_dry.opts").read_text().split()
    assert opts[:2] == ["-scene", "compression"] and "-fluid" in opts and "none" in opts


def _completed_dry(study, run, estatic):
    """A dry run's summary.json as compression writes it (status, user options, the E_static figure)."""
    run_dir = os.path.join(study, "runs", run.name)
    os.makedirs(run_dir)
    with open(os.path.join(run_dir, "summary.json"), "w") as f:
        json.dump({"status": "completed", "user_options": dict(run.options),
                   "figures": {"estatic_over_ef": estatic}}, f)


def test_wet_modulus_ratio_sets_each_columns_compressibility(tmp_path, capsys):
    # The scene's beam estimate (ChooseStiffness): its summary's stack_modulus_estimate_over_ef was 0.036834
    # for the staggered n = 0.693 column at d = 9 lu; inline d/(2s).
    assert st.scene_stack_estimate("staggered", 0.69, 9) == pytest.approx(0.036834, rel=1e-4)
    assert st.scene_stack_estimate("inline", 0.45, 9) == pytest.approx(0.5 * 9 / 13)
    argv = ["-dir", str(tmp_path / "wet"), "-flows", "", "-compression", "full", "-porosities", "0.45,0.85",
            "-arrangements", "staggered", "-dry_study", str(tmp_path / "dry"),
            "-wet_options_staggered", "-lbm_boundary interpolated"]
    estatic = {0.45: 0.0494746, 0.85: 0.00214335}  # the d = 9 dry study's
    a = st.parser().parse_args(argv + ["-wet_modulus_ratio", "0.045"])
    for r in st.plan_runs(a):
        _completed_dry(str(tmp_path / "dry"), st.dry_counterpart(r, a), estatic[r.porosity])
    runs = {r.porosity: r.options for r in st.with_static_modulus(st.plan_runs(a), [str(tmp_path / "dry")], a)}
    for n, opts in runs.items():
        # M/(rho c_s^2) = compressibility E_static/estimate: the ratio asked for, to the 3 digits given.
        m = float(opts["compressibility"]) * estatic[n] / st.scene_stack_estimate("staggered", n, 9)
        assert m == pytest.approx(0.045, rel=2e-3) and opts["static_modulus"] == st._fmt(estatic[n])
    # At the scene's default 0.1 the sparse column's M would be 0.117 of the bulk modulus (refused, >= 0.1).
    assert 0.1 * estatic[0.85] / st.scene_stack_estimate("staggered", 0.85, 9) > 0.1
    # The cap (the scene's largest -compressibility), an explicit one kept, and none without the option.
    assert st.compressibility_for("inline", 0.45, 9, 0.0506, 0.045) == 0.3
    a_own = st.parser().parse_args(argv[:-1] + ["-compressibility 0.2 -lbm_boundary interpolated",
                                                "-wet_modulus_ratio", "0.045"])
    assert {r.options["compressibility"] for r in st.with_static_modulus(
        st.plan_runs(a_own), [str(tmp_path / "dry")], a_own)} == {"0.2"}
    # -dry-run prints the saturated runs as they would run.
    assert st.main(argv + ["-wet_modulus_ratio", "0.045", "-dry-run"]) == 0
    out = capsys.readouterr().out
    assert "-static_modulus 0.0494746" in out and f"-compressibility {runs[0.45]['compressibility']}" in out
    a0 = st.parser().parse_args(argv)
    assert all("compressibility" not in r.options for r in st.with_static_modulus(
        st.plan_runs(a0), [str(tmp_path / "dry")], a0))
