// Square array of cylinders in transverse flow: one cylinder along z in a periodic square cell,
// modelled as a periodic slab one node thick (the flow is two-dimensional), driven along x by a
// body force. Figures: drag_per_length F/(μU) (F = G L² per unit length, U superficial) and
// permeability K/a² = μU/(G a²), against Sangani & Acrivos (1982), interpolated.
//   lbfe -scene cylinder-array -solid_fraction 0.1 -diameter_lu 40 -lbm_collision trt
// Inputs: lattice units (-u_target, -lbm_tau), or SI (scenes/physical_inputs.h): -diameter_m,
// -fluid_viscosity_pa_s, -fluid_density_kg_m3 and -velocity_m_s or -pressure_gradient_pa_m, with
// -diameter_lu and -lbm_tau setting dx (the built diameter over diameter_m) and dt; the SI figures
// superficial_velocity_m_s, drag_per_length_n_m (F per unit length, N/m) and permeability_m2 are added.
#include <cmath>

#include "core/memory.h"
#include "core/options.h"
#include "geometry/lattice.h"
#include "geometry/microstructure.h"
#include "lbm/cell_flow.h"
#include "lbm/references.h"
#include "scenes/cell_flow_scene.h"
#include "scenes/physical_inputs.h"
#include "scenes/scene.h"

namespace lbfe {

class CylinderArrayScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "cylinder-array: transverse drag of a square cylinder array", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(opts.Real("-solid_fraction", "cylinder area fraction c (square array: c <= pi/4)", &c_, 0.0, M_PI / 4,
                        true, false));
    PetscCall(opts.Real("-diameter_lu", "cylinder diameter in lattice units (sets the cell side)", &d_, 2.0));
    PetscCall(opts.Int("-thickness", "slab thickness along the cylinder axis (nodes)", &thickness_, 1));
    PetscCall(ReadMatchLatticeFraction(opts, &match_));
    PetscCall(ReadCellFlowOptions(opts, kPhysical, &u_target_, &setup_, &si_));
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    // 1. Cell: the side L is the nearest whole number of nodes; the radius then follows from c.
    double side, radius;
    PetscCall(geom::SquareArraySide(ctx.comm, 0.5 * d_, c_, &side));
    PetscInt L;
    PetscCall(geom::WholeNodes(ctx.comm, side, 2, "-diameter_lu", &L));
    PetscCall(geom::SquareArrayRadius(ctx.comm, (double)L, c_, &radius));
    const PetscInt n[3] = {L, L, (PetscInt)thickness_};
    PetscCall(CheckMemoryFits(ctx.comm, LatticeBytes(n), "the lattice (-diameter_lu)",
                              "lower -diameter_lu or run on more nodes"));
    PetscCall(ctx.ReportAdjusted("diameter_lu", d_, 2 * radius,
                                 "the cell side is a whole number of nodes, the radius follows from -solid_fraction"));
    auto build = [&](double c, std::unique_ptr<geom::Assembly> *cell) {
      return geom::BuildSquareArrayCell(ctx.comm, (double)L, c, (double)thickness_, cell);
    };
    std::unique_ptr<geom::Assembly> cell;
    PetscCall(BuildCellAtFraction(ctx, c_, match_, setup_.fluid.boundary, build, "cylinder", &cell));

    // 2. Drive: G from the reference drag at the target velocity, F/(μU) = G L² / (μ U).
    const double mu = setup_.fluid.rho0 * setup_.fluid.Viscosity();
    const double drag_ref = lbm::CylinderArrayDragSanganiAcrivos(c_);
    PetscCall(DerivePhysicalUnits(ctx, kPhysical, si_, 2 * radius, setup_.fluid, &units_));
    if (si_.Given())
      PetscCall(PhysicalDrive(
          ctx, kPhysical, si_, units_, [&](double G) { return G * (double)L * L / (drag_ref * mu); }, 0.1, &u_target_));
    setup_.n[0] = setup_.n[1] = L;
    setup_.n[2] = thickness_;
    setup_.axis = 0;
    setup_.drive = lbm::Drive::BodyForce;
    setup_.gradient = drag_ref * mu * u_target_ / ((double)L * L);
    SetCellFlowRun(ctx, "cylinder_array", u_target_, &setup_);
    ctx.summary.Derived("cell_side_lu", L);
    ctx.summary.Derived("radius_lu", radius);
    ctx.summary.Derived("viscosity_lu", setup_.fluid.Viscosity());
    ctx.summary.Derived("gradient_lu", setup_.gradient);

    // 3. Steady flow.
    lbm::CellFlowResult r;
    PetscCall(lbm::RunCellFlow(
        ctx.comm, ctx.timers, *cell, setup_, [&] { return ctx.CheckOptionsUsed(); }, &r));
    // Stopped by a signal after a checkpoint: no figures from a flow that is not steady yet.
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    const double drag = setup_.gradient * (double)L * L / (mu * r.velocity);
    const double K = mu * r.velocity / setup_.gradient;
    ctx.summary.Derived("fluid_nodes", r.fluid_nodes);
    ctx.summary.Figure("solid_fraction_lattice", 1.0 - (double)r.fluid_nodes / ((double)L * L * thickness_));
    ctx.summary.Figure("drag_per_length", drag);
    ctx.summary.Reference("drag_per_length", drag_ref);
    ctx.summary.Figure("permeability", K / (radius * radius));
    ctx.summary.Reference("permeability", M_PI / (c_ * drag_ref));
    ReportCellFlow(ctx, r);
    if (si_.Given()) {
      ctx.summary.Figure("superficial_velocity_m_s", units_.Velocity(r.velocity));
      // Per unit length: force rho dx^4/dt^2 over the length dx.
      ctx.summary.Figure("drag_per_length_n_m", units_.Force(setup_.gradient * (double)L * L) / units_.dx);
      ctx.summary.Figure("permeability_m2", units_.Area(K));
    }
    PetscFunctionReturn(0);
  }

 private:
  inline static const PhysicalInputSpec kPhysical{
      "-diameter_m",
      "physical (SI) inputs: cylinder diameter, m (dx = diameter_m / the built diameter in lattice units)",
      "-diameter_lu",
      true,
      true,
      true,
      false,
      {"-u_target"},
      false,
      "superficial velocity the drive aims at, m/s (SI inputs; replaces -u_target)"};

  double c_ = 0.1, d_ = 40.0, u_target_ = 5e-4;
  PetscInt thickness_ = 1;
  PetscBool match_ = PETSC_TRUE;
  lbm::CellFlowSetup setup_;
  PhysicalInputs si_;
  LatticeUnits units_;  // dx = dt = rho = 1 for lattice-unit inputs
};

LBFE_REGISTER_SCENE(CylinderArrayScene, "cylinder-array",
                    "square cylinder array in transverse flow (periodic slab): drag vs Sangani & Acrivos");

}  // namespace lbfe
