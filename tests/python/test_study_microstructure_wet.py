"""Issue 12 item 4, the saturated diameter pair: fibres of d = 6 and 12 lu on the same lattice, each
column with the scene's own permeability pre-run.

Staggered, s = 2d (n = 0.6073), 4 layers, the scene's saturated defaults (rho_s/rho_f = 10,
-compressibility 0.1, the fluid mass the walls change put back every step, ramp 0.3 H^2/c_v), run to
3 H^2/c_v so that the column is at rest, the FE mesh at four elements across both fibres
(-elements_across 4: 1.5 and 3 lu), the contact law in lattice units (the driver's -diameters), and the
demo's interpolated walls (the pre-run's unit cell and the moving fibres).

Measured: E_b/E_f +5.6 % from d = 6 to 12, E_static/E_f (the same columns dry) +4.3 %, the pre-run's
K/d^2 +2.1 %. So the issue's 5 % on E_b is not met at the contact law's sigma = 0.01 lu: the dry stacks
already differ by 4.3 %, because the law's lengths are fixed in lattice units (the dry pair at sigma =
0.002 lu is +2.4 %, tests/validation/microstructure.cmake). What the test asserts is the part the
coupled method owns: the saturated pair differs as its dry stacks do, within 2 % (measured 1.3 %), and
K/d^2 within the issue's 3 %. A d-dependent error in the fluid, the coupling or the fit fails it: with
the lattice's halfway walls the pre-run K/d^2 at d = 6 is 20 % low (+26 % between the pair), and
before the wall mass was put back the T = 1 pair was -1.5 % against the dry +4.3 % (a drift in the
fluid's mass stiffening the d = 6 column, docs/microstructure.md).

Cost: two saturated columns (8 631 FE dofs each) to 3 H^2/c_v, 71 s wall on the 2-core VM at load ~3."""

from lbfe import study_microstructure as st


def test_saturated_diameter_pair_with_the_scenes_own_prerun(lbfe_exe, tmp_path):
    study = tmp_path / "wetpair"
    argv = ["-dir", str(study), "-lbfe", lbfe_exe, "-diameters", "6,12", "-porosities", "0.6073",
            "-arrangements", "staggered", "-elements_across", "4", "-compression", "full", "-flows", "",
            "-compression_options", "-lbm_boundary interpolated -run_time 3", "-timeout", "900",
            "-no-plots"]
    assert st.main(argv) == 0
    a = st.parser().parse_args(argv)
    runs = {r.name: r for r in st.plan_runs(a)}
    assert set(runs) == {"staggered_n0.607_d6_wet", "staggered_n0.607_d12_wet"}
    assert runs["staggered_n0.607_d12_wet"].options["contact_amplitude"] == "0.28125"  # the same A in lu
    (pair,) = st.diameter_pairs(st.collect(runs.values(), str(study), a))
    assert (pair["d1"], pair["d2"]) == (6, 12)
    print({k: pair[k] for k in ("diff_eb_over_ef", "diff_estatic_over_ef", "diff_k_over_d2_wet")})
    # The fluid, the coupling and the fit add (almost) nothing that depends on d: the saturated pair
    # differs as its dry stacks do (the contact law's lengths, fixed in lattice units), within 2 %.
    assert abs(pair["diff_eb_over_ef"] - pair["diff_estatic_over_ef"]) < 0.02, pair
    assert abs(pair["diff_k_over_d2_wet"]) < 0.03, pair["diff_k_over_d2_wet"]
    table = open(study / st.TABLE_NAME).read()
    assert "K/d² pre-run" in table and "6 → 12" in table
