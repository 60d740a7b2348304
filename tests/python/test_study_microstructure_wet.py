"""Issue 12 item 4, the saturated diameter pair: E_b/E_f within 5 % and K/d^2 within 3 % for fibres of
d = 6 and 12 lu on the same lattice, each column with the scene's own permeability pre-run.

Staggered, s = 2d (n = 0.6073), 4 layers, the scene's saturated defaults (rho_s/rho_f = 10,
-compressibility 0.1, ramp 0.3 H^2/c_v, run to 1.0 H^2/c_v), the FE mesh at four elements across both
fibres (-elements_across 4: 1.5 and 3 lu), the contact law in lattice units (the driver's -diameters), and
the demo's walls and dry relaxation: -lbm_boundary interpolated (the pre-run's unit cell and the moving
fibres) and -dry_relaxation explicit (the same rest states as the implicit one to all printed digits, and
E_b/E_f the same to four). Measured (docs/microstructure.md): E_b/E_f 0.03251 -> 0.03201 (-1.5 %),
pre-run K/d^2 0.02399 -> 0.02450 (+2.1 %), E_static/E_f 0.02881 -> 0.03004. With the lattice's default
halfway walls the pre-run K/d^2 at d = 6 is 20 % low (0.01933 -> 0.02438, +26 %) and E_b differs by
+10.6 %: both checks fail.

Cost: two saturated columns (8 631 FE dofs each, ~10 000 LB steps, two explicit dry relaxations),
22 + 28 s of CPU time; the test took 92 s of wall (32 + 59 s for the runs) on the shared 2-core VM under a
load of ~5, 366 s under a load of ~11."""

from lbfe import study_microstructure as st


def test_saturated_diameter_pair_with_the_scenes_own_prerun(lbfe_exe, tmp_path):
    study = tmp_path / "wetpair"
    argv = ["-dir", str(study), "-lbfe", lbfe_exe, "-diameters", "6,12", "-porosities", "0.6073",
            "-arrangements", "staggered", "-elements_across", "4", "-compression", "full", "-flows", "",
            "-compression_options", "-lbm_boundary interpolated -dry_relaxation explicit", "-timeout", "900",
            "-no-plots"]
    assert st.main(argv) == 0
    a = st.parser().parse_args(argv)
    runs = {r.name: r for r in st.plan_runs(a)}
    assert set(runs) == {"staggered_n0.607_d6_wet", "staggered_n0.607_d12_wet"}
    assert runs["staggered_n0.607_d12_wet"].options["contact_amplitude"] == "0.28125"  # the same A in lu
    (pair,) = st.diameter_pairs(st.collect(runs.values(), str(study), a))
    assert (pair["d1"], pair["d2"]) == (6, 12)
    assert abs(pair["diff_eb_over_ef"]) < 0.05, pair["diff_eb_over_ef"]
    assert abs(pair["diff_k_over_d2_wet"]) < 0.03, pair["diff_k_over_d2_wet"]
    table = open(study / st.TABLE_NAME).read()
    assert "K/d² pre-run" in table and "6 → 12" in table
