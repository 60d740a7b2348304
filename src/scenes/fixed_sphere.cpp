// Scene `fixed-sphere`: the rigid limit of the coupling. An FE sphere, its whole surface clamped, in
// a periodic simple cubic cell, Stokes flow along x driven by a body force; the fluid sees the
// sphere only through the coupling (moving-wall links from the FE surface, l_fea = 2).
//   lbfe -scene fixed-sphere -solid_fraction 0.125 -diameter_lu 16
// Figure drag_coefficient K = G L^3 / (6 pi mu a U) (as sphere-array), reference Zick & Homsy (1982);
// with -compare_static the same cell with the lattice's own static sphere is run too, and
// drag_ratio_to_static (reference 1) compares the two.
#include <cmath>

#include "core/progress.h"
#include "coupling/fe_surface.h"
#include "coupling/solid_body.h"
#include "geometry/microstructure.h"
#include "lbm/cell_flow.h"
#include "lbm/references.h"
#include "lbm/steady.h"
#include "scenes/scene.h"
#include "scenes/sphere_cell_options.h"

namespace lbfe {
namespace {

class FixedSphereScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "fixed-sphere: clamped FE sphere in a periodic cell", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(ReadSphereCellOptions(opts, 4.0, &c_, &d_));
    PetscCall(opts.Real("-u_target", "superficial velocity the drive aims at (lattice units)", &u_target_, 0.0, 0.1,
                        true));
    PetscCall(opts.Bool("-compare_static", "also run the cell with the lattice's static sphere (sphere-array)",
                        &compare_static_));
    PetscCall(lbm::ReadFluidOptions(opts, &fluid_));
    PetscCall(lbm::ReadSteadyOptions(opts, &steady_));
    PetscCall(coupling::ReadCouplingOptions(opts, &coupling_));
    PetscCall(coupling::ReadPartitioner(opts, &partitioner_));
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    // 1. Cell as in sphere-array: side L a whole number of nodes, radius from c.
    double radius;
    PetscInt L;
    PetscCall(geom::SimpleCubicLatticeCell(ctx.comm, d_, c_, 2, &L, &radius));
    const double mu = fluid_.rho0 * fluid_.Viscosity();
    const double K_ref = lbm::SphereArrayDragZickHomsy(c_);
    const double G = 6.0 * M_PI * mu * radius * u_target_ * K_ref / std::pow((double)L, 3);
    ctx.summary.Derived("cell_side_lu", L);
    ctx.summary.Derived("radius_lu", radius);
    ctx.summary.Derived("viscosity_lu", fluid_.Viscosity());
    ctx.summary.Derived("gradient_lu", G);
    ctx.summary.Derived("reynolds", u_target_ * 2 * radius / fluid_.Viscosity());

    // 2. The FE sphere in lattice units (dx = 1 m, dt = 1 s), element size l_fea, volume-matched to
    // the lattice's sphere, its whole surface clamped.
    std::unique_ptr<coupling::SolidBody> body;
    coupling::MeshPlacement place;
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      coupling::SolidBodySpec spec;
      spec.material = {1.0, 0.3, 1.0};
      spec.clamped_faces = {1001};
      spec.newmark.dt = (double)coupling_.lb_steps_per_fe;
      spec.partitioner = partitioner_;
      double ratio;
      PetscCall(coupling::BuildVolumeMatchedSphere(ctx.comm, ctx.Path("sphere.msh"), radius,
                                                   {0.5 * L, 0.5 * L, 0.5 * L}, coupling_.l_fea, spec, &body, &ratio));
      ctx.summary.Derived("mesh_volume_ratio", ratio);
    }
    // 3. Fluid, coupled to the sphere's surface.
    lbm::FluidParams p = fluid_;
    p.force = {G, 0, 0};
    const PetscInt n[3] = {L, L, L};
    const bool periodic[3] = {true, true, true};
    lbm::LatticeFluid lf;
    coupling::CoupledSolid coupled;
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      PetscCall(lf.Setup(ctx.comm, n, periodic, p));
      const double zero[3] = {0, 0, 0};
      PetscCall(lf.Initialise(p.rho0, zero));
      PetscCall(coupled.Setup(lf, {true, true, true}, body->surface, *body->integrator, place, coupling_, ctx.timers));
    }
    PetscCall(lf.WarnParameters(u_target_));
    // Fluid nodes: the lattice minus the nodes the coupling covered.
    PetscInt solid_nodes = coupled.Coupling().Lattice().OwnedSolidCount(), fluid_nodes;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &solid_nodes, 1, MPIU_INT, MPI_SUM, ctx.comm));
    fluid_nodes = L * L * L - solid_nodes;
    ctx.summary.Derived("fluid_nodes", fluid_nodes);
    ctx.summary.Derived("mean_surface_edge_lu", coupled.MeanEdgeLength());
    PetscCall(ctx.CheckOptionsUsed());

    // 4. To a steady superficial velocity.
    const PetscInt k = coupling_.lb_steps_per_fe;
    const PetscInt window = std::max<PetscInt>(1, steady_.window / k), max_steps = steady_.max_steps / k;
    Progress progress(ctx.comm, max_steps, 0.0, (double)L * L * L * k, "MLUPS", 1e-6, ctx.progress_interval);
    double previous = 0, U = 0, change = 1;
    bool converged = false;
    PetscInt steps = 0;
    for (PetscInt s = 1; s <= max_steps && !converged; ++s) {
      PetscCall(coupled.Step());
      PetscCall(progress.Update(s));
      steps = s;
      if (s % window) continue;
      double u[3];
      PetscCall(lf.MeanVelocity(u));
      U = u[0];
      PetscCheck(std::isfinite(U), ctx.comm, PETSC_ERR_FP, "superficial velocity is %g at step %" PetscInt_FMT, U, s);
      change = std::fabs(U - previous) / std::fabs(U);
      converged = change < steady_.tol;
      previous = U;
    }
    if (!converged)
      PetscCall(PetscPrintf(ctx.comm, "WARNING: not steady after %" PetscInt_FMT " steps (change %.3g); raise -lbm_max_steps\n",
                            steps * k, change));
    const double K = G * std::pow((double)L, 3) / (6.0 * M_PI * mu * radius * U);
    const coupling::Vec3 F = coupled.LastForce();
    ctx.summary.Figure("drag_coefficient", K);
    ctx.summary.Reference("drag_coefficient", K_ref);
    ctx.summary.Figure("drag_coefficient_links", F[0] / (6.0 * M_PI * mu * radius * U));
    ctx.summary.Figure("force_balance", F[0] / (G * (double)fluid_nodes));
    ctx.summary.Figure("superficial_velocity", U);
    ctx.summary.Figure("steps", (double)(steps * k));
    ctx.summary.Figure("converged", converged ? 1.0 : 0.0);
    ctx.summary.Derived("links", (long long)coupled.Coupling().Counters().links);

    // 5. The same cell with the lattice's static sphere (the sphere-array scene), same resolution.
    if (compare_static_) {
      std::unique_ptr<geom::Assembly> cell;
      PetscCall(geom::BuildSimpleCubicCell(ctx.comm, (double)L, c_, &cell));
      lbm::CellFlowSetup s;
      for (int d = 0; d < 3; ++d) s.n[d] = L;
      s.gradient = G;
      s.fluid = fluid_;
      s.steady = steady_;
      s.output_dir = ctx.output_dir;
      s.name = "static_sphere";
      s.expected_velocity = u_target_;
      s.progress_interval = ctx.progress_interval;
      lbm::CellFlowResult r;
      PetscCall(lbm::RunCellFlow(ctx.comm, ctx.timers, *cell, s, nullptr, &r));
      const double K_static = G * std::pow((double)L, 3) / (6.0 * M_PI * mu * radius * r.velocity);
      ctx.summary.Figure("drag_coefficient_static", K_static);
      ctx.summary.Figure("drag_ratio_to_static", K / K_static);
      ctx.summary.Reference("drag_ratio_to_static", 1.0);
    }
    PetscFunctionReturn(0);
  }

 private:
  double c_ = 0.125, d_ = 16.0, u_target_ = 5e-4;
  PetscBool compare_static_ = PETSC_FALSE;
  lbm::FluidParams fluid_;
  lbm::SteadyControl steady_;
  coupling::CouplingParameters coupling_;
  fem::Partitioner partitioner_ = fem::Partitioner::Metis;
};

}  // namespace

LBFE_REGISTER_SCENE(FixedSphereScene, "fixed-sphere",
                    "clamped FE sphere coupled to the lattice in a periodic cell: drag vs Zick & Homsy and sphere-array");

}  // namespace lbfe
