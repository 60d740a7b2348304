"""SI inputs of `compression` (scenes/compression_units.h) and of `bench-lbm` (none, refused): a felt
given in SI runs the same dimensionless case as its groups given in lattice units, its SI figures follow
from the printed scales, and mixed or incomplete SI inputs are refused with a message naming the option.
The felt: d = 10 um fibres of E_f = 2 GPa and 1500 kg/m^3 in water (mu = 1e-3 Pa s, 1000 kg/m^3), a
preload of 400 kPa and an increment of 80 kPa (sigma_p/E_f = 2e-4 and sigma0/E_f = 4e-5, the scene's
defaults; rho_s/rho_f = 1.5). The dry stack of 2 layers only (-fluid none): the SI derivation, the
groups and the dry relaxations are all it needs to show that the inputs map. About 45 s in all (12 s
CPU) on the shared 2-core VM under load."""

import json
import math
import os

D, EF, MU, RHO_F, RHO_S, SIGMA_P, SIGMA0 = 1e-5, 2e9, 1e-3, 1000.0, 1500.0, 4e5, 8e4
DRY = ["-scene", "compression", "-fluid", "none", "-layers", "2", "-diameter_lu", "8", "-poisson_ratio", "0.3"]


def _summary(path):
    with open(os.path.join(path, "summary.json")) as f:
        return json.load(f)


def _felt(**drop):
    args = {"-fibre_diameter_m": D, "-youngs_modulus_pa": EF, "-fluid_viscosity_pa_s": MU,
            "-fluid_density_kg_m3": RHO_F, "-solid_density_kg_m3": RHO_S, "-preload_pa": SIGMA_P, "-load_pa": SIGMA0}
    out = []
    for k, v in args.items():
        if k not in drop.get("without", ()):
            out += [k, repr(v)]
    return out


def test_compression_si_felt_matches_its_groups(run_lbfe, tmp_path):
    lat = run_lbfe(*DRY, "-load", repr(SIGMA0 / EF), "-preload", repr(SIGMA_P / EF), "-density_ratio",
                   repr(RHO_S / RHO_F), "-output", "lattice")
    assert lat.returncode == 0, lat.stdout
    si = run_lbfe(*DRY, *_felt(), "-output", "si")
    assert si.returncode == 0, si.stdout
    a, b = _summary(tmp_path / "lattice"), _summary(tmp_path / "si")
    # The same dimensionless case: every figure of the lattice-unit run, to the solver's tolerance.
    for name, value in a["figures"].items():
        assert math.isclose(b["figures"][name], value, rel_tol=1e-6, abs_tol=1e-12), name
    g = b["derived"]["felt_groups"]
    assert math.isclose(g["load_over_ef"], 4e-5, rel_tol=1e-12)
    assert math.isclose(g["preload_over_ef"], 2e-4, rel_tol=1e-12)
    assert math.isclose(g["density_ratio"], 1.5, rel_tol=1e-12)
    # The scales: dx = d / d_lu, stresses by E_f / E_lu, time by (mu/E_f) / (mu_lu/E_lu).
    E_lu, mu_lu = b["derived"]["youngs_modulus_lu"], b["derived"]["viscosity"]
    units = b["derived"]["units"]
    assert math.isclose(units["dx_m"], D / 8, rel_tol=1e-12)
    assert math.isclose(units["dt_s"], (MU / EF) / (mu_lu / E_lu), rel_tol=1e-12)
    assert math.isclose(b["derived"]["felt"]["stress_unit_pa"], EF / E_lu, rel_tol=1e-12)
    # The group relaxed: rho_f E_f d^2 / mu^2 of the felt and of the run, both printed.
    felt = b["derived"]["felt"]
    assert math.isclose(felt["pi_felt"], RHO_F * EF * D**2 / MU**2, rel_tol=1e-12)
    assert math.isclose(felt["pi_lattice"], E_lu * 64 / mu_lu**2, rel_tol=1e-12)
    assert "relaxed: Pi = rho_f E_f d^2/mu^2" in si.stdout
    # SI figures from the dimensionless ones.
    assert math.isclose(b["figures"]["estatic_pa"], a["figures"]["estatic_over_ef"] * EF, rel_tol=1e-6)
    assert "estatic_pa" not in a["figures"]


def test_compression_si_mixed_or_incomplete_is_refused(assert_refused):
    cases = [
        ([*DRY, *_felt(), "-load", "4e-5"], "lattice-unit input -load given with physical (SI) inputs"),
        ([*DRY, *_felt(without=("-preload_pa",))], "needs -preload_pa"),
        ([*DRY, *_felt(without=("-youngs_modulus_pa",))], "needs -youngs_modulus_pa > 0 too"),
        ([*DRY, *_felt(), "-solid_density_kg_m3", "2e5"], "rho_s/rho_f = 200"),
        (["-scene", "bench-lbm", "-n", "8", "-steps", "1", "-blocks", "1", "-triad_mb", "1", "-fluid_viscosity_pa_s",
          "1e-3"], "it takes no SI inputs (-fluid_viscosity_pa_s given)"),
    ]
    assert_refused(cases)
