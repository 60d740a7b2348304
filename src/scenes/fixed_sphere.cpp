// Scene `fixed-sphere`: the rigid limit of the coupling. An FE sphere, its whole surface clamped, in
// a periodic simple cubic cell, Stokes flow along x driven by a body force; the fluid sees the
// sphere only through the coupling (moving-wall links from the FE surface, l_fea = 2).
//   lbfe -scene fixed-sphere -solid_fraction 0.125 -diameter_lu 16
// Figure drag_coefficient K = G L^3 / (6 pi mu a U) (as sphere-array), reference Zick & Homsy (1982);
// with -compare_static the same cell with the lattice's own static sphere is run too, and
// drag_ratio_to_static (reference 1) compares the two.
// Inputs: lattice units (-u_target, tau), or SI: -diameter_m, -fluid_viscosity_pa_s,
// -fluid_density_kg_m3 and -velocity_m_s with the resolution -diameter_lu and -lbm_tau, from which
// dx, dt and the lattice velocity follow (printed, summary derived.units); the clamped FE sphere is
// placed in lattice units either way (its material does not enter). drag_force_per_sphere and
// permeability are in SI for SI inputs, in lattice units otherwise.
//   lbfe -scene fixed-sphere -diameter_lu 16 -diameter_m 1e-4 -fluid_viscosity_pa_s 1e-3 -velocity_m_s 1e-4
#include <cmath>

#include "core/progress.h"
#include "core/units.h"
#include "coupling/coupled_solid.h"
#include "coupling/coupling_state.h"
#include "coupling/solid_body.h"
#include "fem/integrator_state.h"
#include "geometry/microstructure.h"
#include "lbm/cell_flow.h"
#include "lbm/lattice_state.h"
#include "lbm/references.h"
#include "lbm/steady.h"
#include "scenes/loop_fields.h"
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
    PetscCall(
        opts.Real("-u_target", "superficial velocity the drive aims at (lattice units)", &u_target_, 0.0, 0.1, true));
    PetscCall(opts.Bool("-compare_static", "also run the cell with the lattice's static sphere (sphere-array)",
                        &compare_static_));
    PetscCall(opts.Real("-diameter_m",
                        "physical inputs (SI; 0: lattice units): sphere diameter in m, resolved by -diameter_lu "
                        "(dx = diameter_m / diameter_lu); needs -fluid_viscosity_pa_s and -velocity_m_s",
                        &si_.diameter, 0.0));
    PetscCall(
        opts.Real("-fluid_viscosity_pa_s", "fluid dynamic viscosity, Pa s (with -diameter_m)", &si_.viscosity, 0.0));
    PetscCall(opts.Real("-fluid_density_kg_m3", "fluid density, kg/m^3 (with -diameter_m)", &si_.density, 0.0,
                        PETSC_MAX_REAL, true));
    PetscCall(opts.Real("-velocity_m_s",
                        "superficial velocity the drive aims at, m/s (with -diameter_m; replaces "
                        "-u_target)",
                        &si_.velocity, 0.0));
    PetscCall(lbm::ReadFluidOptions(opts, &fluid_));
    PetscCall(lbm::ReadSteadyOptions(opts, &steady_));
    PetscCall(coupling::ReadCouplingOptions(opts, &coupling_));
    PetscCall(coupling::ReadPartitioner(opts, &partitioner_));
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    PetscCall(DeriveCell(ctx));
    std::unique_ptr<coupling::SolidBody> body;
    PetscCall(BuildSphere(ctx, &body));
    lbm::LatticeFluid lf;
    coupling::CoupledSolid coupled;
    // Checkpointed: the (clamped) solid, the fluid, the coupling and the steady loop's state.
    fem::IntegratorCheckpoint solid_state(body->solid, *body->integrator);
    lbm::LatticeCheckpoint fluid_state(lf);
    coupling::CouplingCheckpoint coupling_state(coupled);
    CheckpointState loop_state = LoopCheckpoint([this](auto &f) { return LoopFields(f); });
    const std::vector<Checkpointable *> parts = {&solid_state, &fluid_state, &coupling_state, &loop_state};
    ctx.checkpoint.Enable();
    PetscCall(CoupleFluid(ctx, *body, &lf, &coupled, {&solid_state}, {&coupling_state, &fluid_state, &loop_state}));
    PetscCall(ctx.CheckOptionsUsed());
    double U;
    PetscCall(RunToSteady(ctx, lf, coupled, parts, &U));
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    if (compare_static_) PetscCall(CompareStatic(ctx, U));
    PetscFunctionReturn(0);
  }

 private:
  // SI inputs (-diameter_m > 0): dx = diameter / diameter_lu, dt = nu_lu dx^2 / nu (tau fixes nu_lu),
  // and u_target from the velocity; printed and recorded under derived.units.
  PetscErrorCode DeriveUnits(RunContext &ctx) {
    PetscFunctionBeginUser;
    if (si_.diameter == 0) {
      PetscCheck(si_.viscosity == 0 && si_.velocity == 0, ctx.comm, PETSC_ERR_ARG_INCOMP,
                 "-fluid_viscosity_pa_s and -velocity_m_s are physical inputs: give -diameter_m too (or drop them "
                 "and give -u_target in lattice units)");
      PetscFunctionReturn(0);
    }
    PetscCheck(si_.viscosity > 0 && si_.velocity > 0, ctx.comm, PETSC_ERR_ARG_WRONG,
               "-diameter_m %g m needs -fluid_viscosity_pa_s (> 0) and -velocity_m_s (> 0)", si_.diameter);
    units_ = LatticeUnits::FromViscosity(si_.diameter / d_, si_.viscosity / si_.density, fluid_.tau, si_.density);
    u_target_ = units_.ToLatticeVelocity(si_.velocity);
    PetscCheck(u_target_ <= 0.1, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
               "-velocity_m_s %g m/s is %g in lattice units (dx = %g m, dt = %g s), above 0.1 (Mach %.2g): raise "
               "-lbm_tau or lower -diameter_lu",
               si_.velocity, u_target_, units_.dx, units_.dt, u_target_ / std::sqrt(lbm::kCs2));
    ctx.summary.Derived("units", units_.ToJson());
    ctx.summary.Derived("u_target_lu", u_target_);
    PetscCall(units_.Print(ctx.comm));
    PetscCall(PetscPrintf(ctx.comm, "  superficial velocity %g m/s = %g lattice units\n", si_.velocity, u_target_));
    PetscFunctionReturn(0);
  }

  // 1. Cell as in sphere-array: side L a whole number of nodes, radius from c; the drive G that
  // gives u_target at the Zick & Homsy drag.
  PetscErrorCode DeriveCell(RunContext &ctx) {
    PetscFunctionBeginUser;
    PetscCall(DeriveUnits(ctx));
    PetscCall(geom::SimpleCubicLatticeCell(ctx.comm, d_, c_, 2, &L_, &radius_));
    mu_ = fluid_.rho0 * fluid_.Viscosity();
    K_ref_ = lbm::SphereArrayDragZickHomsy(c_);
    G_ = 6.0 * M_PI * mu_ * radius_ * u_target_ * K_ref_ / std::pow((double)L_, 3);
    ctx.summary.Derived("cell_side_lu", L_);
    ctx.summary.Derived("radius_lu", radius_);
    ctx.summary.Derived("viscosity_lu", fluid_.Viscosity());
    ctx.summary.Derived("gradient_lu", G_);
    ctx.summary.Derived("reynolds", u_target_ * 2 * radius_ / fluid_.Viscosity());
    PetscFunctionReturn(0);
  }

  // 2. The FE sphere in lattice units (dx = 1 m, dt = 1 s), element size l_fea, volume-matched to
  // the lattice's sphere, its whole surface clamped.
  PetscErrorCode BuildSphere(RunContext &ctx, std::unique_ptr<coupling::SolidBody> *body) {
    PetscFunctionBeginUser;
    ScopedTimer t(ctx.timers, Module::Setup);
    coupling::SolidBodySpec spec;
    spec.material = {1.0, 0.3, 1.0};
    spec.clamped_faces = {1001};
    spec.newmark.dt = (double)coupling_.lb_steps_per_fe;
    spec.partitioner = partitioner_;
    double ratio;
    PetscCall(coupling::BuildVolumeMatchedSphere(ctx.comm, ctx.Path("sphere.msh"), radius_,
                                                 {0.5 * L_, 0.5 * L_, 0.5 * L_}, coupling_.l_fea, spec, body, &ratio));
    ctx.summary.Derived("mesh_volume_ratio", ratio);
    PetscFunctionReturn(0);
  }

  // 3. Fluid, coupled to the sphere's surface; the fluid nodes are the lattice minus those covered.
  // A restart restores `before` (the solid) before the coupling starts from its surface, `after`
  // (coupling, populations, loop) once it has.
  PetscErrorCode CoupleFluid(RunContext &ctx, coupling::SolidBody &body, lbm::LatticeFluid *lf,
                             coupling::CoupledSolid *coupled, const std::vector<Checkpointable *> &before,
                             const std::vector<Checkpointable *> &after) {
    PetscFunctionBeginUser;
    lbm::FluidParams p = fluid_;
    p.force = {G_, 0, 0};
    const PetscInt n[3] = {L_, L_, L_};
    const bool periodic[3] = {true, true, true};
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      PetscCall(lf->Setup(ctx.comm, n, periodic, p));
      const double zero[3] = {0, 0, 0};
      PetscCall(lf->Initialise(p.rho0, zero));
      if (ctx.checkpoint.Restarting()) {
        PetscCall(ctx.checkpoint.Restore(before));
        PetscCall(body.surface.Update(*body.integrator));
      }
      PetscCall(coupled->Setup(*lf, {true, true, true}, body.surface, *body.integrator, coupling::MeshPlacement{},
                               coupling_, ctx.timers));
      if (ctx.checkpoint.Restarting()) PetscCall(ctx.checkpoint.Restore(after));
    }
    PetscCall(lf->WarnParameters(u_target_));
    PetscInt solid_nodes = coupled->Coupling().Lattice().OwnedSolidCount();
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &solid_nodes, 1, MPIU_INT, MPI_SUM, ctx.comm));
    fluid_nodes_ = L_ * L_ * L_ - solid_nodes;
    ctx.summary.Derived("fluid_nodes", fluid_nodes_);
    ctx.summary.Derived("mean_surface_edge_lu", coupled->MeanEdgeLength());
    PetscFunctionReturn(0);
  }

  // 4. To a steady superficial velocity *U; the drag figures.
  PetscErrorCode RunToSteady(RunContext &ctx, lbm::LatticeFluid &lf, coupling::CoupledSolid &coupled,
                             const std::vector<Checkpointable *> &parts, double *U) {
    PetscFunctionBeginUser;
    const PetscInt k = coupling_.lb_steps_per_fe;
    const PetscInt window = std::max<PetscInt>(1, steady_.window / k), max_steps = steady_.max_steps / k;
    Progress progress(ctx.comm, max_steps, 0.0, (double)L_ * L_ * L_ * k, "MLUPS", 1e-6, ctx.progress_interval);
    Loop &st = loop_;
    PetscCall(ctx.checkpoint.Begin());
    for (PetscInt s = st.steps + 1; s <= max_steps && !st.converged; ++s) {
      PetscCall(coupled.Step());
      PetscCall(progress.Update(s));
      st.steps = s;
      if (s % window == 0) {
        double u[3];
        PetscCall(lf.MeanVelocity(u));
        st.U = u[0];
        PetscCheck(std::isfinite(st.U), ctx.comm, PETSC_ERR_FP, "superficial velocity is %g at step %" PetscInt_FMT,
                   st.U, s);
        st.change = std::fabs(st.U - st.previous) / std::fabs(st.U);
        st.converged = st.change < steady_.tol;
        st.previous = st.U;
      }
      bool stop;
      PetscCall(ctx.checkpoint.AtStep(s, parts, &stop));
      if (stop) PetscFunctionReturn(0);
    }
    *U = st.U;
    const PetscInt steps = st.steps;
    const bool converged = st.converged;
    const double change = st.change;
    if (!converged)
      PetscCall(PetscPrintf(ctx.comm,
                            "WARNING: not steady after %" PetscInt_FMT " steps (change %.3g); raise -lbm_max_steps\n",
                            steps * k, change));
    const double K = G_ * std::pow((double)L_, 3) / (6.0 * M_PI * mu_ * radius_ * *U);
    const coupling::Vec3 F = coupled.LastForce();
    ctx.summary.Figure("drag_coefficient", K);
    ctx.summary.Reference("drag_coefficient", K_ref_);
    ctx.summary.Figure("drag_coefficient_links", F[0] / (6.0 * M_PI * mu_ * radius_ * *U));
    ctx.summary.Figure("force_balance", F[0] / (G_ * (double)fluid_nodes_));
    ctx.summary.Figure("superficial_velocity", *U);
    ctx.summary.Figure("steps", (double)(steps * k));
    ctx.summary.Figure("converged", converged ? 1.0 : 0.0);
    // Dimensional results: the drag on one sphere G L^3 and the permeability mu U / G (SI when the
    // inputs were, else lattice units: dx = dt = rho = 1).
    ctx.summary.Figure("drag_force_per_sphere", units_.Force(G_ * std::pow((double)L_, 3)));
    ctx.summary.Figure("permeability", units_.Area(mu_ * *U / G_));
    ctx.summary.Derived("links", (long long)coupled.Coupling().Counters().links);
    PetscFunctionReturn(0);
  }

  // 5. The same cell with the lattice's static sphere (the sphere-array scene), same resolution.
  PetscErrorCode CompareStatic(RunContext &ctx, double U) {
    PetscFunctionBeginUser;
    std::unique_ptr<geom::Assembly> cell;
    PetscCall(geom::BuildSimpleCubicCell(ctx.comm, (double)L_, c_, &cell));
    lbm::CellFlowSetup s;
    for (int d = 0; d < 3; ++d) s.n[d] = L_;
    s.gradient = G_;
    s.fluid = fluid_;
    s.steady = steady_;
    s.output_dir = ctx.output_dir;
    s.name = "static_sphere";
    s.expected_velocity = u_target_;
    s.progress_interval = ctx.progress_interval;
    lbm::CellFlowResult r;
    PetscCall(lbm::RunCellFlow(ctx.comm, ctx.timers, *cell, s, nullptr, &r));
    const double K = G_ * std::pow((double)L_, 3) / (6.0 * M_PI * mu_ * radius_ * U);
    const double K_static = G_ * std::pow((double)L_, 3) / (6.0 * M_PI * mu_ * radius_ * r.velocity);
    ctx.summary.Figure("drag_coefficient_static", K_static);
    ctx.summary.Figure("drag_ratio_to_static", K / K_static);
    ctx.summary.Reference("drag_ratio_to_static", 1.0);
    PetscFunctionReturn(0);
  }

  // The steady loop's state (checkpointed): FE steps done, the monitor's last values.
  struct Loop {
    PetscInt steps = 0;
    double previous = 0, change = 1, U = 0;
    bool converged = false;
  };
  template <class Fields>
  PetscErrorCode LoopFields(Fields &f) {
    PetscFunctionBeginUser;
    PetscCall(f.Int("steps", &loop_.steps));
    PetscCall(f.Real("previous", &loop_.previous));
    PetscCall(f.Real("change", &loop_.change));
    PetscCall(f.Real("velocity", &loop_.U));
    PetscCall(f.Bool("converged", &loop_.converged));
    PetscFunctionReturn(0);
  }

  Loop loop_;
  double c_ = 0.125, d_ = 16.0, u_target_ = 5e-4;
  PetscBool compare_static_ = PETSC_FALSE;
  lbm::FluidParams fluid_;
  lbm::SteadyControl steady_;
  coupling::CouplingParameters coupling_;
  fem::Partitioner partitioner_ = fem::Partitioner::Metis;
  struct PhysicalInputs {
    double diameter = 0, viscosity = 0, density = 1000, velocity = 0;  // m, Pa s, kg/m^3, m/s
  } si_;
  LatticeUnits units_;  // dx = dt = rho = 1 for lattice-unit inputs
  // Derived by DeriveCell and CoupleFluid.
  PetscInt L_ = 0, fluid_nodes_ = 0;
  double radius_ = 0, mu_ = 0, K_ref_ = 0, G_ = 0;
};

}  // namespace

LBFE_REGISTER_SCENE(
    FixedSphereScene, "fixed-sphere",
    "clamped FE sphere coupled to the lattice in a periodic cell: drag vs Zick & Homsy and sphere-array");

}  // namespace lbfe
