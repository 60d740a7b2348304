#include "scenes/compression_units.h"

#include <cmath>
#include <sstream>

namespace lbfe::scenes {
namespace {

std::string Join(const std::vector<std::string> &names) {
  std::ostringstream s;
  for (std::size_t i = 0; i < names.size(); ++i) s << (i ? ", " : "") << names[i];
  return s.str();
}

PetscErrorCode ReadSI(OptionsBlock &opts, const char *name, const char *help, double *value, FeltInputs *in) {
  PetscFunctionBeginUser;
  PetscCall(opts.Real(name, help, value, 0.0));
  if (opts.WasSet(name)) in->si_given.push_back(name);
  PetscFunctionReturn(0);
}

// Every SI input given, none of the lattice-unit groups they replace.
PetscErrorCode CheckComplete(MPI_Comm comm, const FeltInputs &in) {
  PetscFunctionBeginUser;
  PetscCheck(in.lattice_given.empty(), comm, PETSC_ERR_ARG_INCOMP,
             "lattice-unit input %s given with physical (SI) inputs (%s), which replace it (sigma0/E_f = -load_pa / "
             "-youngs_modulus_pa, sigma_p/E_f = -preload_pa / -youngs_modulus_pa, rho_s/rho_f = -solid_density_kg_m3 / "
             "-fluid_density_kg_m3): drop one or the other",
             Join(in.lattice_given).c_str(), Join(in.si_given).c_str());
  const struct {
    const char *name;
    double value;
  } need[] = {{"-fibre_diameter_m", in.diameter},         {"-youngs_modulus_pa", in.modulus},
              {"-fluid_viscosity_pa_s", in.viscosity},    {"-fluid_density_kg_m3", in.fluid_density},
              {"-solid_density_kg_m3", in.fibre_density}, {"-load_pa", in.load}};
  for (const auto &n : need)
    PetscCheck(
        n.value > 0, comm, PETSC_ERR_ARG_WRONG,
        "compression with physical (SI) inputs (%s given) needs %s > 0 too: a felt is -fibre_diameter_m "
        "-youngs_modulus_pa -fluid_viscosity_pa_s -solid_density_kg_m3 -preload_pa -load_pa "
        "(-fluid_density_kg_m3 1000 unless given; with -poisson_ratio and the resolution -diameter_lu); or drop them "
        "all for the lattice-unit inputs",
        Join(in.si_given).c_str(), n.name);
  PetscCheck(in.preload_given, comm, PETSC_ERR_ARG_WRONG,
             "compression with physical (SI) inputs needs -preload_pa (the stress the dry felt carries before the load "
             "increment, Pa; 0: none)");
  PetscFunctionReturn(0);
}

// A derived group within the range the lattice-unit option allows.
PetscErrorCode CheckGroup(MPI_Comm comm, const char *group, double value, double hi, const char *options) {
  PetscFunctionBeginUser;
  PetscCheck(value <= hi, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "%s = %g from the physical inputs is above %g, the scene's limit: change %s", group, value, hi, options);
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode ReadFeltInputs(OptionsBlock &opts, FeltInputs *in) {
  PetscFunctionBeginUser;
  for (const char *name : {"-load", "-preload", "-density_ratio"})
    if (opts.WasSet(name)) in->lattice_given.push_back(name);
  PetscCall(ReadSI(opts, "-fibre_diameter_m",
                   "physical (SI) inputs, a felt: fibre diameter, m (resolved by -diameter_lu; replaces the "
                   "lattice-unit groups -load, -preload, -density_ratio)",
                   &in->diameter, in));
  PetscCall(
      ReadSI(opts, "-youngs_modulus_pa", "the felt's fibre Young's modulus E_f, Pa (SI inputs)", &in->modulus, in));
  PetscCall(
      ReadSI(opts, "-fluid_viscosity_pa_s", "its fluid's dynamic viscosity, Pa s (SI inputs)", &in->viscosity, in));
  PetscCall(ReadSI(opts, "-fluid_density_kg_m3", "its fluid's density, kg/m^3 (SI inputs; default water's)",
                   &in->fluid_density, in));
  PetscCall(ReadSI(opts, "-solid_density_kg_m3", "its fibres' density, kg/m^3 (SI inputs)", &in->fibre_density, in));
  PetscCall(ReadSI(opts, "-preload_pa",
                   "stress the dry felt carries at rest before the load increment, Pa (SI inputs; 0: none)",
                   &in->preload, in));
  in->preload_given = opts.WasSet("-preload_pa");
  PetscCall(ReadSI(opts, "-load_pa", "the load increment sigma0, Pa (SI inputs)", &in->load, in));
  PetscFunctionReturn(0);
}

PetscErrorCode DeriveFeltGroups(RunContext &ctx, const FeltInputs &in, FeltGroups *g) {
  PetscFunctionBeginUser;
  if (!in.Given()) PetscFunctionReturn(0);
  PetscCall(CheckComplete(ctx.comm, in));
  g->load = in.load / in.modulus;
  g->preload = in.preload / in.modulus;
  g->density_ratio = in.fibre_density / in.fluid_density;
  PetscCall(CheckGroup(ctx.comm, "sigma0/E_f", g->load, 0.1, "-load_pa or -youngs_modulus_pa"));
  PetscCall(CheckGroup(ctx.comm, "sigma_p/E_f", g->preload, 0.1, "-preload_pa or -youngs_modulus_pa"));
  PetscCall(CheckGroup(ctx.comm, "rho_s/rho_f", g->density_ratio, 100, "-solid_density_kg_m3 or -fluid_density_kg_m3"));
  ctx.summary.Derived(
      "felt_groups", {{"load_over_ef", g->load}, {"preload_over_ef", g->preload}, {"density_ratio", g->density_ratio}});
  PetscCall(
      PetscPrintf(ctx.comm,
                  "compression: physical inputs (a felt): d = %.6g m, E_f = %.6g Pa, mu = %.6g Pa s, rho_f = %.6g "
                  "kg/m^3, rho_s = %.6g kg/m^3, sigma_p = %.6g Pa, sigma0 = %.6g Pa\n"
                  "  derived groups the run keeps: sigma0/E_f = %.6g (-load), sigma_p/E_f = %.6g (-preload), "
                  "rho_s/rho_f = %.6g (-density_ratio)\n",
                  in.diameter, in.modulus, in.viscosity, in.fluid_density, in.fibre_density, in.preload, in.load,
                  g->load, g->preload, g->density_ratio));
  PetscFunctionReturn(0);
}

PetscErrorCode DeriveFeltScales(RunContext &ctx, const FeltInputs &in, double d_lu, double E_lu, double mu_lu,
                                double rho0, FeltScales *s) {
  PetscFunctionBeginUser;
  if (!in.Given()) PetscFunctionReturn(0);
  const double dx = in.diameter / d_lu;
  s->stress = in.modulus / E_lu;
  const double dt = (in.viscosity / in.modulus) / (mu_lu / E_lu);
  // The density unit the length, stress and time scales imply (not rho_f / rho0: see the header).
  s->units.dx = dx;
  s->units.dt = dt;
  s->units.rho = s->stress * dt * dt / (dx * dx);
  s->pi_felt = in.fluid_density * in.modulus * in.diameter * in.diameter / (in.viscosity * in.viscosity);
  s->pi_lattice = rho0 * E_lu * d_lu * d_lu / (mu_lu * mu_lu);
  s->dt_viscous = (mu_lu / rho0) * dx * dx / (in.viscosity / in.fluid_density);
  s->modulus_one_to_one = in.modulus * s->dt_viscous * s->dt_viscous / (in.fluid_density / rho0 * dx * dx);
  ctx.summary.Derived("units", s->units.ToJson());
  ctx.summary.Derived("felt", {{"stress_unit_pa", s->stress},
                               {"pi_felt", s->pi_felt},
                               {"pi_lattice", s->pi_lattice},
                               {"density_scale", s->units.rho * rho0 / in.fluid_density},
                               {"dt_viscous_s", s->dt_viscous},
                               {"youngs_modulus_one_to_one_lu", s->modulus_one_to_one}});
  PetscCall(PetscPrintf(
      ctx.comm,
      "  chosen by the scene: E_f = %.6g lattice units (-compressibility), mu = %.6g (-lbm_tau), d = %.6g spacings\n"
      "  so: dx = %.6g m, 1 lattice stress unit = E_f/E_lu = %.6g Pa, 1 LB step = (mu/E_f)/(mu_lu/E_lu) = %.6g s of "
      "the felt's consolidation\n"
      "  kept: porosity, sigma/E_f, rho_s/rho_f, Poisson ratio, time in units of mu/E_f; relaxed: Pi = rho_f E_f "
      "d^2/mu^2 = %.4g for the felt, %.4g in the run (its densities are scaled by %.3g, their ratio kept). One-to-one "
      "(a step of %.6g s, the fluid's own) would need E_f = %.4g lattice units, %.3g times the fluid's bulk modulus "
      "rho c_s^2: far from the incompressible, inertia-free consolidation the run resolves\n",
      E_lu, mu_lu, d_lu, dx, s->stress, dt, s->pi_felt, s->pi_lattice, s->pi_lattice / s->pi_felt, s->dt_viscous,
      s->modulus_one_to_one, s->modulus_one_to_one / (rho0 / 3.0)));
  PetscCall(s->units.Print(ctx.comm));
  PetscFunctionReturn(0);
}

PetscErrorCode ReportFeltRegime(RunContext &ctx, const FeltScales &scales, double viscous_lu, double consolidation_lu,
                                PetscInt layers) {
  PetscFunctionBeginUser;
  if (consolidation_lu <= 0) PetscFunctionReturn(0);
  const double run = viscous_lu / consolidation_lu, felt = run * scales.pi_felt / scales.pi_lattice;
  const double taller = std::sqrt(scales.pi_felt / scales.pi_lattice);
  ctx.summary.Figure("viscous_over_consolidation_time", run);
  ctx.summary.Figure("felt_viscous_over_consolidation_time", felt);
  PetscCall(PetscPrintf(ctx.comm,
                        "\n  viscous time rho d^2/mu over the consolidation time: %.3g in the run, %.3g for the felt",
                        run, felt));
  if (felt > 0.1)
    PetscCall(
        PetscPrintf(ctx.comm,
                    "\nNOTE: the felt's own column of %" PetscInt_FMT
                    " layers would consolidate before the flow in its pores is viscous (ratio %.3g), outside the "
                    "inertia-free regime the run resolves; the run's figures are those of a felt column %.3g times "
                    "taller (about %.0f layers: T grows as H^2), whose ratio is the run's",
                    layers, felt, taller, taller * (double)layers));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::scenes
