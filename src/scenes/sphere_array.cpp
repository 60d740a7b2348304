// Simple cubic array of spheres: one sphere in a periodic cube, Stokes flow along x driven by a
// body force. Figure: drag_coefficient K = F / (6π μ a U) with F = G L³ the drag per sphere and U
// the superficial velocity, against Zick & Homsy (1982), interpolated (src/lbm/references.h).
//   lbfe -scene sphere-array -solid_fraction 0.125 -diameter_lu 24 -lbm_collision trt
// Inputs: lattice units (-u_target, -lbm_tau), or SI (scenes/physical_inputs.h): -diameter_m,
// -fluid_viscosity_pa_s, -fluid_density_kg_m3 and -velocity_m_s or -pressure_gradient_pa_m, with
// -diameter_lu and -lbm_tau setting dx (the built diameter over diameter_m) and dt; the SI figures
// superficial_velocity_m_s, drag_force_per_sphere_n and permeability_m2 are added.
//   lbfe -scene sphere-array -diameter_lu 16 -diameter_m 1e-4 -fluid_viscosity_pa_s 1e-3 -velocity_m_s 1e-4
#include <cmath>

#include "core/memory.h"
#include "core/options.h"
#include "geometry/microstructure.h"
#include "lbm/cell_flow.h"
#include "lbm/references.h"
#include "scenes/cell_flow_scene.h"
#include "scenes/physical_inputs.h"
#include "scenes/scene.h"
#include "scenes/sphere_cell_options.h"

namespace lbfe {

class SphereArrayScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "sphere-array: drag of a simple cubic sphere array", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(ReadSphereCellOptions(opts, 2.0, &c_, &d_));
    PetscCall(ReadMatchLatticeFraction(opts, &match_));
    PetscCall(ReadCellFlowOptions(opts, kPhysical, &u_target_, &setup_, &si_));
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    // 1. Cell: the side L is the nearest whole number of nodes; the radius then follows from c.
    double radius;
    PetscInt L;
    PetscCall(geom::SimpleCubicLatticeCell(ctx.comm, d_, c_, 2, &L, &radius));
    // The lattice must fit before the geometry indexes its nodes and the fluid allocates them.
    const PetscInt n[3] = {L, L, L};
    PetscCall(CheckMemoryFits(ctx.comm, LatticeBytes(n), "the " + std::to_string(L) + "^3 lattice (-diameter_lu)",
                              "lower -diameter_lu or run on more nodes"));
    PetscCall(ctx.ReportAdjusted("diameter_lu", d_, 2 * radius,
                                 "the cell side is a whole number of nodes, the radius follows from -solid_fraction"));
    auto build = [&](double c, std::unique_ptr<geom::Assembly> *cell) {
      return geom::BuildSimpleCubicCell(ctx.comm, (double)L, c, cell);
    };
    std::unique_ptr<geom::Assembly> cell;
    PetscCall(BuildCellAtFraction(ctx, c_, match_, setup_.fluid.boundary, build, "sphere", &cell));

    // 2. Drive: G from the reference drag at the target velocity, F = 6π μ a U K = G L³ (with SI
    //    inputs the target comes from -velocity_m_s, or from -pressure_gradient_pa_m by the same law).
    const double mu = setup_.fluid.rho0 * setup_.fluid.Viscosity();
    const double K_ref = lbm::SphereArrayDragZickHomsy(c_);
    PetscCall(DerivePhysicalUnits(ctx, kPhysical, si_, 2 * radius, setup_.fluid, &units_));
    if (si_.Given())
      PetscCall(PhysicalDrive(
          ctx, kPhysical, si_, units_,
          [&](double G) { return G * std::pow((double)L, 3) / (6.0 * M_PI * mu * radius * K_ref); }, 0.1, &u_target_));
    for (int d = 0; d < 3; ++d) setup_.n[d] = L;
    setup_.axis = 0;
    setup_.drive = lbm::Drive::BodyForce;
    setup_.gradient = 6.0 * M_PI * mu * radius * u_target_ * K_ref / std::pow((double)L, 3);
    SetCellFlowRun(ctx, "sphere_array", u_target_, &setup_);
    ctx.summary.Derived("cell_side_lu", L);
    ctx.summary.Derived("radius_lu", radius);
    ctx.summary.Derived("viscosity_lu", setup_.fluid.Viscosity());
    ctx.summary.Derived("gradient_lu", setup_.gradient);
    ctx.summary.Derived("reynolds", u_target_ * 2 * radius / setup_.fluid.Viscosity());

    // 3. Steady flow, then K = G L³ / (6π μ a U).
    lbm::CellFlowResult r;
    PetscCall(lbm::RunCellFlow(
        ctx.comm, ctx.timers, *cell, setup_, [&] { return ctx.CheckOptionsUsed(); }, &r));
    // Stopped by a signal after a checkpoint: no figures from a flow that is not steady yet.
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    const double K = setup_.gradient * std::pow((double)L, 3) / (6.0 * M_PI * mu * radius * r.velocity);
    ctx.summary.Derived("fluid_nodes", r.fluid_nodes);
    ctx.summary.Figure("solid_fraction_lattice", 1.0 - (double)r.fluid_nodes / std::pow((double)L, 3));
    ctx.summary.Figure("drag_coefficient", K);
    ctx.summary.Reference("drag_coefficient", K_ref);
    ctx.summary.Figure("drag_coefficient_dilute_series", lbm::SphereArrayDragDilute(c_));
    ReportCellFlow(ctx, r);
    if (si_.Given()) {
      ctx.summary.Figure("superficial_velocity_m_s", units_.Velocity(r.velocity));
      ctx.summary.Figure("drag_force_per_sphere_n", units_.Force(setup_.gradient * std::pow((double)L, 3)));
      ctx.summary.Figure("permeability_m2", units_.Area(mu * r.velocity / setup_.gradient));
    }
    PetscFunctionReturn(0);
  }

 private:
  inline static const PhysicalInputSpec kPhysical{
      "-diameter_m",
      "physical (SI) inputs: sphere diameter, m (dx = diameter_m / the built diameter in lattice units)",
      "-diameter_lu",
      true,
      true,
      true,
      false,
      {"-u_target"},
      false,
      "superficial velocity the drive aims at, m/s (SI inputs; replaces -u_target)"};

  double c_ = 0.125, d_ = 24.0, u_target_ = 5e-4;
  PetscBool match_ = PETSC_TRUE;
  lbm::CellFlowSetup setup_;
  PhysicalInputs si_;
  LatticeUnits units_;  // dx = dt = rho = 1 for lattice-unit inputs
};

LBFE_REGISTER_SCENE(SphereArrayScene, "sphere-array", "one sphere in a periodic cube: drag vs Zick & Homsy");

}  // namespace lbfe
