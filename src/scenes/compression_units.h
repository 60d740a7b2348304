// SI inputs of the `compression` scene: a physical felt (docs/compression.md, "Physical inputs").
// The scene runs on dimensionless groups and picks the lattice stiffness itself; given a felt's
// fibre diameter, E_f, fibre and fluid densities, fluid viscosity and the preload and load in Pa, it
// derives the groups it runs on (sigma0/E_f, sigma_p/E_f, rho_s/rho_f), and once it has chosen E_f in
// lattice units, the scales that map its results onto the felt:
//   length  dx = d / d_lu,
//   stress  E_f / E_lu (every stress and modulus scales with the fibres' modulus),
//   time    dt = (mu/E_f) / (mu_lu/E_lu): the inertia-free consolidation has mu/E_f as its time
//           unit (T = H^2 mu / (K E_b) with H/d, K/d^2 and E_b/E_f all kept),
// so that viscosity (stress x time) maps one-to-one too. Three base scales cannot also match the
// density: the group relaxed is Pi = rho_f E_f d^2 / mu^2 (inertia against the viscous and elastic
// stresses; the felt's ~1e8, the lattice's ~1e3), i.e. both densities are scaled by
// Pi_lu / Pi_felt with their ratio kept. The fluid's bulk modulus is the lattice's (rho c_s^2, kept
// well above the stack's modulus by -compressibility), not water's.
#pragma once

#include <string>
#include <vector>

#include "core/options.h"
#include "core/units.h"
#include "scenes/scene.h"

namespace lbfe::scenes {

struct FeltInputs {
  double diameter = 0;                               // -fibre_diameter_m, m
  double modulus = 0;                                // -youngs_modulus_pa, E_f, Pa
  double viscosity = 0;                              // -fluid_viscosity_pa_s, Pa s
  double fluid_density = 1000;                       // -fluid_density_kg_m3, kg/m^3
  double fibre_density = 0;                          // -solid_density_kg_m3, kg/m^3
  double preload = 0;                                // -preload_pa, Pa
  bool preload_given = false;                        // (0 is a value: no preload)
  double load = 0;                                   // -load_pa, the increment, Pa
  std::vector<std::string> si_given, lattice_given;  // the options of each kind given

  bool Given() const { return !si_given.empty(); }
};

// The dimensionless groups the scene runs on.
struct FeltGroups {
  double load = 0, preload = 0, density_ratio = 0;  // sigma0/E_f, sigma_p/E_f, rho_s/rho_f
};

// What maps the run onto the felt, once the scene has chosen E_f in lattice units.
struct FeltScales {
  LatticeUnits units;             // dx, dt (the consolidation's time per LB step), rho (implied, scaled)
  double stress = 0;              // Pa per lattice stress unit, E_f / E_lu
  double pi_felt = 0;             // rho_f E_f d^2 / mu^2 of the felt
  double pi_lattice = 0;          // the same of the run
  double dt_viscous = 0;          // s: the LB step of a fluid taken one-to-one (nu_lu dx^2 / nu)
  double modulus_one_to_one = 0;  // E_f in lattice units at dt_viscous (what one-to-one would need)
};

// Reads the SI options (after the scene's -load, -preload, -density_ratio, in the same block).
PetscErrorCode ReadFeltInputs(OptionsBlock &opts, FeltInputs *in);

// With SI inputs: refuses a mix with -load, -preload or -density_ratio, and incomplete or
// out-of-range inputs, and returns the groups; prints them. Call from Run (summary.json records a
// refusal).
PetscErrorCode DeriveFeltGroups(RunContext &ctx, const FeltInputs &in, FeltGroups *groups);

// After the scene chose E_lu (lattice units) for fibres of d_lu spacings in a fluid of lattice
// viscosity mu_lu and density rho0: the scales, printed and recorded (derived.units, derived.felt).
PetscErrorCode DeriveFeltScales(RunContext &ctx, const FeltInputs &in, double d_lu, double E_lu, double mu_lu,
                                double rho0, FeltScales *scales);

// After the saturated run: the viscous time over a fibre (rho d^2/mu; `viscous_lu` in LB steps)
// over the consolidation time T (`consolidation_lu`), the run's and the felt's (the run's times
// Pi_felt/Pi_lu), as figures viscous_over_consolidation_time and felt_viscous_over_consolidation_time;
// a note when the felt's is not small: its own column of `layers` consolidates before its pores'
// flow is viscous, and the run stands for a felt column sqrt(Pi_felt/Pi_lu) times taller (T ~ H^2).
PetscErrorCode ReportFeltRegime(RunContext &ctx, const FeltScales &scales, double viscous_lu, double consolidation_lu,
                                PetscInt layers);

}  // namespace lbfe::scenes
