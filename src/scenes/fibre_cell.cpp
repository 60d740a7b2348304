// Periodic unit cell of an orthogonal fibre stack (docs/references.md, Micro-structures): layers of parallel cylinders
// of diameter d and in-layer spacing s, successive layers at 90° and touching, inline or staggered
// (src/geometry/microstructure.h). Steady Stokes flow through the layers (z) or in their plane (x),
// driven by a body force or a periodic pressure jump. Figures: porosity_exact (1 − πd/(4s)),
// porosity_lattice (fluid node fraction), permeability K/d² (K = μU/G), and K in m² when the
// physical fibre diameter is given.
//   lbfe -scene fibre-cell -arrangement staggered -porosity 0.6 -diameter_lu 16 -flow through -drive body
// Inputs: lattice units (-u_target, -lbm_tau), or SI (scenes/physical_inputs.h): -fibre_diameter_m,
// -fluid_viscosity_pa_s, -fluid_density_kg_m3 and -velocity_m_s (the superficial velocity the drive
// aims at) or -pressure_gradient_pa_m, with -diameter_lu and -lbm_tau setting dx and dt; the SI
// figures superficial_velocity_m_s and pressure_gradient_pa_m are added. -fibre_diameter_m alone
// only scales K to m^2 (K/d^2 does not depend on the fluid).
#include <cmath>

#include "core/options.h"
#include "geometry/lattice.h"
#include "geometry/microstructure.h"
#include "lbm/cell_flow.h"
#include "scenes/cell_flow_scene.h"
#include "scenes/physical_inputs.h"
#include "scenes/scene.h"

namespace lbfe {

class FibreCellScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "fibre-cell: permeability of an orthogonal fibre stack", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(opts.Choice("-arrangement", "layer arrangement", {"inline", "staggered"}, &arrangement_));
    PetscCall(opts.Real("-porosity", "target porosity 1 - pi d/(4 s) (the spacing s is rounded to whole nodes)",
                        &porosity_, 1.0 - M_PI / 4, 1.0, false, true));
    PetscCall(opts.Real("-diameter_lu", "fibre diameter in lattice units (2d inline / 4d staggered must be whole)", &d_,
                        2.0));
    PetscCall(opts.Choice("-flow", "flow through the layers (z), in their plane (x), or none (porosity only)",
                          {"through", "inplane", "none"}, &flow_));
    PetscCall(opts.Choice("-drive", "body force or periodic pressure jump", {"body", "pressure"}, &drive_));
    PetscCall(opts.Real("-fibre_diameter_m", "physical fibre diameter [m] (0: report K in lattice units only)",
                        &d_phys_, 0.0));
    PetscCall(ReadCellFlowOptions(opts, kPhysical, &u_target_, &setup_, &si_));
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    // 1. Geometry: spacing for the porosity, rounded to whole nodes (the cell is s × s × period d).
    const geom::Arrangement arr = arrangement_ == 0 ? geom::Arrangement::Inline : geom::Arrangement::Staggered;
    double s_exact;
    PetscCall(geom::StackSpacingForPorosity(ctx.comm, d_, porosity_, &s_exact));
    const double s = std::max(std::round(s_exact), std::ceil(d_));
    PetscInt s_nodes;
    PetscCall(geom::WholeNodes(ctx.comm, s, 1, "-diameter_lu", &s_nodes));
    const double height = geom::StackPeriodLayers(arr) * d_;
    PetscCheck(std::fabs(height - std::round(height)) < 1e-9, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
               "-diameter_lu %g gives a cell height %g (%d d) that is not a whole number of nodes; choose d with %d d "
               "integral",
               d_, height, geom::StackPeriodLayers(arr), geom::StackPeriodLayers(arr));
    std::unique_ptr<geom::Assembly> cell;
    PetscCall(geom::BuildStackUnitCell(ctx.comm, d_, s, arr, &cell));
    double porosity_lattice;
    PetscCall(geom::LatticePorosity(ctx.comm, *cell, &porosity_lattice));
    const double porosity_exact = geom::StackPorosity(d_, s);
    PetscCall(ctx.ReportAdjusted(
        "porosity", porosity_, porosity_exact,
        "the fibre spacing " + std::to_string(s_exact) + " is rounded to " + std::to_string((long)s) + " whole nodes"));
    ctx.summary.Derived("spacing_lu", s);
    ctx.summary.Derived("spacing_exact_lu", s_exact);
    ctx.summary.Derived("cell_lu", nlohmann::json::array({s, s, std::round(height)}));
    ctx.summary.Figure("porosity_exact", porosity_exact);
    ctx.summary.Figure("porosity_lattice", porosity_lattice);
    ctx.summary.Reference("porosity_lattice", porosity_exact);
    if (flow_ == 2) {
      PetscCall(ctx.CheckOptionsUsed());
      PetscFunctionReturn(0);
    }

    // 2. Drive: G from a rough permeability (Gebart's square-array K_perp with V_f = 1 − n) so that
    //    U lands near the target; K itself is measured.
    const double r = 0.5 * d_, vf = 1.0 - porosity_exact, vmax = M_PI / 4;
    const double k_guess =
        vf < vmax ? 16.0 / (9.0 * M_PI * std::sqrt(2.0)) * r * r * std::pow(std::sqrt(vmax / vf) - 1.0, 2.5) : 1e-3;
    const double mu = setup_.fluid.rho0 * setup_.fluid.Viscosity();
    si_.length = d_phys_;
    PetscCall(DerivePhysicalUnits(ctx, kPhysical, si_, d_, setup_.fluid, &units_));
    if (si_.Given())
      PetscCall(PhysicalDrive(
          ctx, kPhysical, si_, units_, [&](double G) { return G * std::max(k_guess, 1e-3) / mu; }, 0.1, &u_target_));
    setup_.n[0] = setup_.n[1] = (PetscInt)s;
    setup_.n[2] = (PetscInt)std::lround(height);
    setup_.axis = flow_ == 0 ? 2 : 0;
    setup_.drive = drive_ == 0 ? lbm::Drive::BodyForce : lbm::Drive::Pressure;
    setup_.gradient = mu * u_target_ / std::max(k_guess, 1e-3);
    SetCellFlowRun(ctx, "fibre_cell", u_target_, &setup_);
    ctx.summary.Derived("viscosity_lu", setup_.fluid.Viscosity());
    ctx.summary.Derived("gradient_lu", setup_.gradient);

    // 3. Steady flow; Darcy K = μ U / G.
    lbm::CellFlowResult res;
    PetscCall(lbm::RunCellFlow(
        ctx.comm, ctx.timers, *cell, setup_, [&] { return ctx.CheckOptionsUsed(); }, &res));
    // Stopped by a signal after a checkpoint: no figures from a flow that is not steady yet.
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    const double K = mu * res.velocity / setup_.gradient;
    ctx.summary.Figure("permeability", K / (d_ * d_));
    if (d_phys_ > 0) ctx.summary.Figure("permeability_m2", K / (d_ * d_) * d_phys_ * d_phys_);
    ReportCellFlow(ctx, res);
    if (si_.Given()) {
      ctx.summary.Figure("superficial_velocity_m_s", units_.Velocity(res.velocity));
      ctx.summary.Figure("pressure_gradient_pa_m", units_.ForceDensity(setup_.gradient));
    }
    PetscFunctionReturn(0);
  }

 private:
  inline static const PhysicalInputSpec kPhysical{
      "-fibre_diameter_m",
      "",
      "-diameter_lu",
      false,
      true,
      true,
      false,
      {"-u_target"},
      false,
      "superficial velocity the drive aims at, m/s (SI inputs; replaces -u_target)"};

  PetscInt arrangement_ = 1, flow_ = 0, drive_ = 0;
  double porosity_ = 0.6, d_ = 16.0, d_phys_ = 0.0, u_target_ = 5e-4;
  lbm::CellFlowSetup setup_;
  PhysicalInputs si_;
  LatticeUnits units_;  // dx = dt = rho = 1 for lattice-unit inputs
};

LBFE_REGISTER_SCENE(FibreCellScene, "fibre-cell",
                    "periodic cell of an orthogonal fibre stack: porosity and permeability");

}  // namespace lbfe
