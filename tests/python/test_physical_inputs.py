"""SI inputs against the lattice-unit inputs they map to (scenes/physical_inputs.h): the same case
given both ways gives the same dimensionless figures, the SI figures follow from the printed units,
and mixed or incomplete SI inputs are refused with a message naming the option. Water-like fluid
(mu = 1e-3 Pa s, rho = 1000 kg/m^3), tau = 1 (nu_lu = 1/6), dx = 1e-5 m, so dt = nu_lu dx^2 / nu =
1e-10 / 6e-6 s. About 32 s in all (the shared 2-core VM)."""

import json
import math
import os

MU, RHO, DX = 1e-3, 1000.0, 1e-5
NU_LU = 1.0 / 6.0
DT = NU_LU * DX**2 / (MU / RHO)


def _summary(path):
    with open(os.path.join(path, "summary.json")) as f:
        return json.load(f)


def _ok(result):
    assert result.returncode == 0, result.stdout


def _si_fluid():
    return ["-fluid_viscosity_pa_s", MU, "-fluid_density_kg_m3", RHO]


def test_sphere_array_si_velocity_and_gradient_match_lattice_units(run_lbfe, tmp_path):
    common = ["-scene", "sphere-array", "-diameter_lu", "8", "-solid_fraction", "0.125", "-lbm_tau", "1",
              "-lbm_collision", "trt"]
    _ok(run_lbfe(*common, "-u_target", "5e-4", "-output", "lattice"))
    lat = _summary(tmp_path / "lattice")
    d_built = 2 * lat["derived"]["radius_lu"]
    si_common = [*common, "-diameter_m", repr(d_built * DX), *_si_fluid()]
    _ok(run_lbfe(*si_common, "-velocity_m_s", repr(5e-4 * DX / DT), "-output", "velocity"))
    g_si = lat["derived"]["gradient_lu"] * RHO * DX / DT**2
    _ok(run_lbfe(*si_common, "-pressure_gradient_pa_m", repr(g_si), "-output", "gradient"))
    vel, grad = _summary(tmp_path / "velocity"), _summary(tmp_path / "gradient")
    for si in (vel, grad):
        units = si["derived"]["units"]
        assert math.isclose(units["dx_m"], DX, rel_tol=1e-12)
        assert math.isclose(units["dt_s"], DT, rel_tol=1e-12)
        assert math.isclose(si["derived"]["gradient_lu"], lat["derived"]["gradient_lu"], rel_tol=1e-9)
        f = si["figures"]
        assert math.isclose(f["drag_coefficient"], lat["figures"]["drag_coefficient"], rel_tol=1e-9)
        # The SI figures from SI quantities alone: F = 6 pi mu a U K and k = mu U / G.
        a, U = 0.5 * d_built * DX, f["superficial_velocity_m_s"]
        assert math.isclose(U, lat["figures"]["superficial_velocity"] * DX / DT, rel_tol=1e-9)
        assert math.isclose(f["drag_force_per_sphere_n"], 6 * math.pi * MU * a * U * f["drag_coefficient"],
                            rel_tol=1e-9)
        assert math.isclose(f["permeability_m2"], MU * U / g_si, rel_tol=1e-9)


def test_poiseuille_si_matches_lattice_units(run_lbfe, tmp_path):
    # n = 8 across a 80 um channel: dx = 1e-5 m. Centreline u_max = 0.01 lattice = 0.01 dx/dt.
    common = ["-scene", "poiseuille", "-n", "8", "-lbm_collision", "bgk", "-lbm_tau", "1"]
    _ok(run_lbfe(*common, "-u_max", "0.01", "-output", "lattice"))
    si_common = [*common, "-width_m", repr(8 * DX), *_si_fluid()]
    _ok(run_lbfe(*si_common, "-velocity_m_s", repr(0.01 * DX / DT), "-output", "velocity"))
    # The body force that drives it: G = 8 mu u_max / H^2 in SI.
    g_si = 8 * MU * 0.01 * DX / DT / (8 * DX) ** 2
    _ok(run_lbfe(*si_common, "-pressure_gradient_pa_m", repr(g_si), "-output", "gradient"))
    lat = _summary(tmp_path / "lattice")
    for name in ("velocity", "gradient"):
        si = _summary(tmp_path / name)
        assert math.isclose(si["derived"]["force_lu_n8"], lat["derived"]["force_lu_n8"], rel_tol=1e-9)
        assert math.isclose(si["figures"]["l2_error"], lat["figures"]["l2_error"], rel_tol=1e-6)
        assert math.isclose(si["derived"]["u_max_expected_m_s_n8"], 0.01 * DX / DT, rel_tol=1e-9)


def test_poiseuille_si_refinement_keeps_the_physical_flow(run_lbfe, tmp_path):
    # n = 8, 16: dx halves, dt quarters, the lattice force falls 8-fold (G dt^2 / (rho dx)).
    _ok(run_lbfe("-scene", "poiseuille", "-n", "8", "-refinements", "2", "-lbm_collision", "bgk", "-lbm_tau", "1",
                 "-width_m", "1e-3", *_si_fluid(), "-pressure_gradient_pa_m", "1e-3", "-output", "ref"))
    d = _summary(tmp_path / "ref")["derived"]
    assert math.isclose(d["units_n16"]["dx_m"], 0.5 * d["units_n8"]["dx_m"], rel_tol=1e-12)
    assert math.isclose(d["units_n16"]["dt_s"], 0.25 * d["units_n8"]["dt_s"], rel_tol=1e-12)
    assert math.isclose(d["force_lu_n8"], 8 * d["force_lu_n16"], rel_tol=1e-9)
    assert math.isclose(d["u_max_expected_m_s_n8"], d["u_max_expected_m_s_n16"], rel_tol=1e-9)


def test_cylinder_array_and_lubrication_si_match_lattice_units(run_lbfe, tmp_path):
    # cylinder-array driven by a pressure gradient: F/L = (F/(mu U)) mu U and K = mu U / G in SI.
    common = ["-scene", "cylinder-array", "-diameter_lu", "8", "-lbm_tau", "1"]
    _ok(run_lbfe(*common, "-u_target", "5e-4", "-output", "cyl_lattice"))
    lat = _summary(tmp_path / "cyl_lattice")
    r = lat["derived"]["radius_lu"]
    g_si = lat["derived"]["gradient_lu"] * RHO * DX / DT**2
    _ok(run_lbfe(*common, "-diameter_m", repr(2 * r * DX), *_si_fluid(), "-pressure_gradient_pa_m", repr(g_si),
                 "-output", "cyl_si"))
    f = _summary(tmp_path / "cyl_si")["figures"]
    assert math.isclose(f["drag_per_length"], lat["figures"]["drag_per_length"], rel_tol=1e-9)
    U = f["superficial_velocity_m_s"]
    assert math.isclose(f["drag_per_length_n_m"], f["drag_per_length"] * MU * U, rel_tol=1e-9)
    assert math.isclose(f["permeability_m2"], MU * U / g_si, rel_tol=1e-9)
    # lubrication: the approach speed 0.001 lattice units; the force in N is F_lu rho dx^4 / dt^2.
    common = ["-scene", "lubrication", "-diameter_lu", "8", "-box_over_diameter", "2", "-height_over_diameter", "2",
              "-gap_over_radius", "0.5", "-lbm_tau", "1"]
    _ok(run_lbfe(*common, "-velocity_lu", "1e-3", "-output", "lub_lattice"))
    _ok(run_lbfe(*common, "-diameter_m", repr(8 * DX), *_si_fluid(), "-velocity_m_s", repr(1e-3 * DX / DT),
                 "-output", "lub_si"))
    a, b = _summary(tmp_path / "lub_lattice")["figures"], _summary(tmp_path / "lub_si")["figures"]
    assert math.isclose(b["force_ratio"], a["force_ratio"], rel_tol=1e-9)
    assert math.isclose(b["force_n"], a["force"] * RHO * DX**4 / DT**2, rel_tol=1e-9)


def test_settling_sphere_si_matches_lattice_units(run_lbfe, tmp_path):
    common = ["-scene", "settling-sphere", "-diameter_lu", "8", "-solid_fraction", "0.03", "-steps", "200",
              "-lbm_tau", "1"]
    _ok(run_lbfe(*common, "-density_ratio", "2", "-u_target", "1e-3", "-youngs_modulus", "10", "-output", "lattice"))
    lat = _summary(tmp_path / "lattice")
    stress = RHO * DX**2 / DT**2
    si = run_lbfe(*common, "-diameter_m", repr(2 * lat["derived"]["radius_lu"] * DX), *_si_fluid(),
                  "-solid_density_kg_m3", "2000", "-youngs_modulus_pa", repr(10 * stress), "-gravity_m_s2",
                  repr(lat["derived"]["gravity_lu"] * DX / DT**2), "-output", "si")
    _ok(si)
    assert "FE step: 1 LB steps" in si.stdout
    s = _summary(tmp_path / "si")
    assert math.isclose(s["derived"]["gravity_lu"], lat["derived"]["gravity_lu"], rel_tol=1e-9)
    assert math.isclose(s["figures"]["terminal_velocity"], lat["figures"]["terminal_velocity"], rel_tol=1e-7)
    assert math.isclose(s["figures"]["terminal_velocity_m_s"], lat["figures"]["terminal_velocity"] * DX / DT,
                        rel_tol=1e-7)
    assert math.isclose(s["derived"]["fe_time_step"]["dt_fe_s"], DT, rel_tol=1e-12)
    # -fe_time_step_s of two LB steps sets -coupling_lb_steps_per_fe 2; against an explicit 3 it is refused.
    si_args = [*common, "-diameter_m", repr(2 * lat["derived"]["radius_lu"] * DX), *_si_fluid(),
               "-solid_density_kg_m3", "2000", "-youngs_modulus_pa", repr(10 * stress), "-gravity_m_s2",
               repr(lat["derived"]["gravity_lu"] * DX / DT**2), "-fe_time_step_s", repr(2 * DT)]
    _ok(run_lbfe(*si_args, "-output", "k2"))
    fe = _summary(tmp_path / "k2")["derived"]["fe_time_step"]
    assert fe["lb_steps_per_fe"] == 2 and math.isclose(fe["dt_fe_s"], 2 * DT, rel_tol=1e-12)
    r = run_lbfe(*si_args, "-coupling_lb_steps_per_fe", "3", "-output", "k3")
    assert r.returncode != 0 and "is 2 LB steps but -coupling_lb_steps_per_fe is 3" in r.stdout


def test_fibre_in_flow_si_matches_lattice_units(run_lbfe, tmp_path):
    # A 40 um fibre 120 um long (4 x 12 lattice units), E = 20 lattice stress units, 300 LB steps.
    common = ["-scene", "fibre-in-flow", "-diameter_lu", "4", "-steps", "300", "-lbm_tau", "1"]
    _ok(run_lbfe(*common, "-length_lu", "12", "-output", "lattice"))
    stress = RHO * DX**2 / DT**2
    si = run_lbfe(*common, "-diameter_m", repr(4 * DX), "-length_m", repr(12 * DX), *_si_fluid(), "-velocity_m_s",
                  repr(0.02 * DX / DT), "-solid_density_kg_m3", "2000", "-youngs_modulus_pa", repr(20 * stress),
                  "-output", "si")
    _ok(si)
    a, b = _summary(tmp_path / "lattice"), _summary(tmp_path / "si")
    assert math.isclose(b["figures"]["tip_deflection"], a["figures"]["tip_deflection"], rel_tol=1e-9)
    assert math.isclose(b["figures"]["tip_deflection_m"], a["figures"]["tip_deflection"] * DX, rel_tol=1e-9)
    assert math.isclose(b["figures"]["drag_n"], a["figures"]["drag"] * RHO * DX**4 / DT**2, rel_tol=1e-9)
    assert math.isclose(b["derived"]["fe_time_step"]["explicit_critical_dt_s"],
                        a["derived"]["fe_time_step"]["explicit_critical_dt_s"] * DT, rel_tol=1e-9)


def test_moving_sphere_si_matches_lattice_units(run_lbfe, tmp_path):
    common = ["-scene", "moving-sphere", "-diameter_lu", "8", "-settle_steps", "200", "-travel", "1", "-lbm_tau", "1"]
    _ok(run_lbfe(*common, "-velocity", "0.02,0,0", "-u_target", "5e-4", "-output", "lattice"))
    lat = _summary(tmp_path / "lattice")
    _ok(run_lbfe(*common, "-diameter_m", repr(2 * lat["derived"]["radius_lu"] * DX), *_si_fluid(), "-velocity_m_s",
                 repr(5e-4 * DX / DT), "-sphere_velocity_m_s", f"{0.02 * DX / DT!r},0,0", "-output", "si"))
    a, b = lat["figures"], _summary(tmp_path / "si")["figures"]
    assert math.isclose(b["drag_ratio_to_fixed"], a["drag_ratio_to_fixed"], rel_tol=1e-9)
    assert math.isclose(b["drag_force_n"], a["drag_force"] * RHO * DX**4 / DT**2, rel_tol=1e-9)


def test_si_inputs_mixed_incomplete_or_off_the_fe_step_are_refused(assert_refused):
    cases = [
        (["-scene", "sphere-array", "-diameter_lu", "8", "-diameter_m", "1e-4", *_si_fluid(), "-velocity_m_s",
          "1e-4", "-u_target", "1e-3"], "lattice-unit input -u_target given with physical (SI) inputs"),
        (["-scene", "cylinder-array", "-diameter_lu", "8", "-diameter_m", "1e-4", *_si_fluid()],
         "exactly one drive"),
        (["-scene", "poiseuille", "-n", "8", "-width_m", "1e-3"], "need -fluid_viscosity_pa_s too"),
        (["-scene", "lubrication", "-diameter_lu", "8", "-diameter_m", "1e-4", *_si_fluid(), "-velocity_m_s", "10"],
         "raise -lbm_tau or lower -diameter_lu"),
        (["-scene", "settling-sphere", "-diameter_lu", "8", "-diameter_m", "8e-5", *_si_fluid(),
          "-solid_density_kg_m3", "2000", "-youngs_modulus_pa", "3600", "-gravity_m_s2", "1e-3", "-fe_time_step_s",
          repr(2.5 * DT)], "must be a whole number of them"),
    ]
    assert_refused(cases)
