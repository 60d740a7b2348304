// Scene `settling-sphere`: a free FE sphere settling under gravity in a periodic cube (a simple
// cubic array of settling spheres), everything in lattice units.
//   lbfe -scene settling-sphere -density_ratio 2 -solid_fraction 0.03 -diameter_lu 12
// The sphere carries its net weight W = (rho_s - rho_f) V g (an FE body force); the fluid carries
// -W spread over its nodes, so nothing accelerates the box as a whole (the mean pressure gradient of
// a periodic suspension). At the terminal state the sphere's velocity relative to the mean volume
// flux obeys W L^3 / N_fluid = 6 pi mu a U K(c) (the fixed-array balance, as in sphere-array, seen
// from the sphere's frame), with K(c) from Zick & Homsy, Hasimoto's series for dilute arrays.
// Figure terminal_velocity (lattice units), reference that U; Re = U d / nu is recorded.
// Inputs: lattice units (-density_ratio, -u_target, -youngs_modulus, -lbm_tau), or SI
// (scenes/physical_inputs.h): -diameter_m, -fluid_viscosity_pa_s, -fluid_density_kg_m3,
// -solid_density_kg_m3, -youngs_modulus_pa and -gravity_m_s2 with -diameter_lu and -lbm_tau setting
// dx and dt; the weight is then the physical one, and the terminal velocity it gives must stay below
// 0.05 in lattice units. -fe_time_step_s sets the FE step (a whole number of LB steps). The FE step
// is compared with the solid's explicit critical step either way (derived.fe_time_step); SI inputs
// add terminal_velocity_m_s and settled_distance_m.
//   lbfe -scene settling-sphere -diameter_lu 12 -solid_fraction 0.03 -diameter_m 1e-4 -fluid_viscosity_pa_s 1e-3
//        -solid_density_kg_m3 2000 -youngs_modulus_pa 1e3 -gravity_m_s2 1e-3
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/progress.h"
#include "coupling/coupling_state.h"
#include "coupling/fe_surface.h"
#include "coupling/solid_body.h"
#include "fem/integrator_state.h"
#include "geometry/microstructure.h"
#include "lbm/lattice_state.h"
#include "lbm/references.h"
#include "scenes/loop_fields.h"
#include "scenes/physical_inputs.h"
#include "scenes/scene.h"
#include "scenes/sphere_cell_options.h"

namespace lbfe {
namespace {

class SettlingSphereScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "settling-sphere: free FE sphere under gravity in a periodic cube",
                      &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(opts.Real("-density_ratio", "sphere over fluid density rho_s / rho_f (> 1 settles)", &ratio_, 1.0,
                        PETSC_MAX_REAL, true));
    PetscCall(ReadSphereCellOptions(opts, 4.0, &c_, &d_));
    PetscCall(opts.Real("-u_target", "terminal velocity the gravity is chosen for (lattice units)", &u_target_, 0.0,
                        0.05, true));
    PetscCall(opts.Int("-steps", "LB steps to run (terminal velocity averaged over the last quarter)", &steps_, 100));
    PetscCall(opts.Real("-youngs_modulus", "sphere Young's modulus (lattice units)", &E_, 0.0, PETSC_MAX_REAL, true));
    PetscCall(opts.Real("-newmark_gamma", "Newmark gamma (> 1/2 damps high frequencies; beta = (gamma+1/2)^2/4)",
                        &gamma_, 0.5, 1.0));
    PetscCall(lbm::ReadFluidOptions(opts, &fluid_));
    PetscCall(coupling::ReadCouplingOptions(opts, &coupling_));
    PetscCall(coupling::ReadPartitioner(opts, &partitioner_));
    PetscCall(ReadPhysicalInputs(opts, kPhysical, &si_));
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    ctx.checkpoint.Enable();  // the settling loop writes and reads checkpoints (Settle)
    // 1. Cell and the weight that gives the target terminal velocity.
    double radius;
    PetscInt L;
    PetscCall(geom::SimpleCubicLatticeCell(ctx.comm, d_, c_, 4, &L, &radius));
    const double mu = fluid_.rho0 * fluid_.Viscosity(), K = lbm::SphereArrayDragZickHomsy(c_);
    const double V = 4.0 / 3.0 * M_PI * radius * radius * radius, cells = (double)L * L * L;
    PetscCall(DerivePhysicalUnits(ctx, kPhysical, si_, 2 * radius, fluid_, &units_));
    if (si_.Given()) PetscCall(PhysicalSolid(ctx, radius, V, cells, mu, K));
    // W from the balance with the lattice's own fluid node count (estimated by the sphere volume).
    const double W = 6.0 * M_PI * mu * radius * u_target_ * K * (cells - V) / cells;
    const double g = W / ((ratio_ - 1.0) * fluid_.rho0 * V);
    ctx.summary.Derived("cell_side_lu", L);
    ctx.summary.Derived("radius_lu", radius);
    ctx.summary.Derived("gravity_lu", g);
    ctx.summary.Derived("net_weight_lu", W);
    ctx.summary.Derived("viscosity_lu", fluid_.Viscosity());

    // 2. The free sphere: density rho_s, body force (rho_s - rho_f) g along -z.
    std::unique_ptr<coupling::SolidBody> body;
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      coupling::SolidBodySpec spec;
      spec.material = {E_, 0.3, ratio_ * fluid_.rho0};
      spec.newmark.dt = (double)coupling_.lb_steps_per_fe;
      // gamma > 1/2 damps the unresolved high-frequency modes of a stiff sphere, whose velocity noise
      // would otherwise feed the explicit coupling (docs/references.md, Solid); beta = (gamma + 1/2)^2 / 4.
      spec.newmark.gamma = gamma_;
      spec.newmark.beta = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
      spec.body_force = {0, 0, -(ratio_ - 1.0) * fluid_.rho0 * g};
      spec.partitioner = partitioner_;
      double vr;
      PetscCall(coupling::BuildVolumeMatchedSphere(ctx.comm, ctx.Path("sphere.msh"), radius,
                                                   {0.5 * L, 0.5 * L, 0.5 * L}, coupling_.l_fea, spec, &body, &vr));
      ctx.summary.Derived("mesh_volume_ratio", vr);
    }
    PetscCall(ReportFeTimeStep(ctx, units_, body->solid, coupling_.lb_steps_per_fe, si_.Given()));

    // 3. Fluid with the opposite body force, coupled to the sphere.
    lbm::LatticeFluid lf;
    coupling::CoupledSolid coupled;
    const PetscInt n[3] = {L, L, L};
    const bool periodic[3] = {true, true, true};
    // A restart puts the solid where the checkpoint left it before the coupling starts from its
    // surface (covering the nodes inside it), then the fluid's populations over that.
    fem::IntegratorCheckpoint solid_state(body->solid, *body->integrator);
    lbm::LatticeCheckpoint fluid_state(lf);
    coupling::CouplingCheckpoint coupling_state(coupled);
    CheckpointState loop_state = LoopCheckpoint([this](auto &f) { return LoopFields(f); });
    const std::vector<Checkpointable *> parts = {&solid_state, &fluid_state, &coupling_state, &loop_state};
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      PetscCall(lf.Setup(ctx.comm, n, periodic, fluid_));
      const double zero[3] = {0, 0, 0};
      PetscCall(lf.Initialise(fluid_.rho0, zero));
      if (ctx.checkpoint.Restarting()) {
        PetscCall(ctx.checkpoint.Restore({&solid_state, &loop_state}));
        PetscCall(body->surface.Update(*body->integrator));
      }
      PetscCall(coupled.Setup(lf, {true, true, true}, body->surface, *body->integrator, coupling::MeshPlacement{},
                              coupling_, ctx.timers));
      if (ctx.checkpoint.Restarting()) {
        PetscCall(ctx.checkpoint.Restore({&coupling_state, &fluid_state}));
      } else {
        PetscInt solid = coupled.Coupling().Lattice().OwnedSolidCount();
        PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &solid, 1, MPIU_INT, MPI_SUM, ctx.comm));
        loop_.fluid_nodes = L * L * L - solid;  // at the start position, kept by restarts
      }
      lf.SetForce({0, 0, W / (double)loop_.fluid_nodes});
    }
    const PetscInt fluid_nodes = loop_.fluid_nodes;
    const double U_ref = W * cells / (double)fluid_nodes / (6.0 * M_PI * mu * radius * K);
    PetscCall(lf.WarnParameters(u_target_));
    PetscCall(ctx.CheckOptionsUsed());

    // 4. Settle; terminal velocity relative to the mean volume flux, averaged over the last quarter.
    PetscCall(Settle(ctx, lf, coupled, *body, cells, parts));
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    double sum = 0;
    for (double v : loop_.series) sum += v;
    const double U = sum / (double)loop_.series.size();
    const double travel = loop_.travel;
    ctx.summary.Figure("terminal_velocity", U);
    ctx.summary.Reference("terminal_velocity", U_ref);
    ctx.summary.Figure("reynolds", U * 2 * radius / fluid_.Viscosity());
    ctx.summary.Figure("settled_distance_lu", -travel);
    ctx.summary.Derived("fluid_nodes", fluid_nodes);
    ctx.summary.Derived("links", (long long)coupled.Coupling().Counters().links);
    if (si_.Given()) {
      ctx.summary.Figure("terminal_velocity_m_s", units_.Velocity(U));
      ctx.summary.Figure("settled_distance_m", units_.Length(-travel));
    }
    PetscFunctionReturn(0);
  }

 private:
  inline static const PhysicalInputSpec kPhysical{
      "-diameter_m",
      "physical (SI) inputs: sphere diameter, m (dx = diameter_m / the built diameter in lattice units)",
      "-diameter_lu",
      true,
      false,
      false,
      true,
      {"-density_ratio", "-u_target", "-youngs_modulus"},
      true};

  // SI inputs: the density ratio, the lattice modulus, the FE step and the terminal velocity the
  // physical weight W = (rho_s - rho_f) V g gives by the balance of Run's step 1 (u_target_).
  PetscErrorCode PhysicalSolid(RunContext &ctx, double radius, double V, double cells, double mu, double K) {
    PetscFunctionBeginUser;
    ratio_ = si_.solid_density / si_.density;
    PetscCheck(ratio_ > 1.0, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
               "-solid_density_kg_m3 %g is not above the fluid's %g kg/m^3: the sphere would not settle",
               si_.solid_density, si_.density);
    E_ = units_.ToLatticeStress(si_.youngs_modulus);
    const double g = units_.ToLatticeAcceleration(si_.gravity);
    const double W = (ratio_ - 1.0) * fluid_.rho0 * V * g;
    const double u = W * cells / (cells - V) / (6.0 * M_PI * mu * radius * K);
    ctx.summary.Derived("density_ratio", ratio_);
    PetscCall(ReportLatticeValue(ctx, "youngs_modulus", si_.youngs_modulus, "Pa", E_));
    PetscCall(ReportLatticeValue(ctx, "gravity", si_.gravity, "m/s^2", g));
    PetscCall(LatticeVelocity(ctx, kPhysical, units_, "the terminal velocity -gravity_m_s2 is expected to give",
                              units_.Velocity(u), 0.05, &u_target_));
    PetscCall(ReportLatticeValue(ctx, "expected_terminal_velocity", units_.Velocity(u), "m/s", u_target_));
    PetscCall(MatchFeTimeStep(ctx, si_, units_, &coupling_.lb_steps_per_fe));
    PetscFunctionReturn(0);
  }

  // The time loop's state (checkpointed): FE steps done, the travel, the fluid node count of the
  // start position (it sets the fluid's body force) and the sampled relative velocities of the
  // FE steps first, first + 1, ... (the averaging window; a restart with another -steps moves it).
  struct Loop {
    PetscInt done = 0, fluid_nodes = 0, first = 0;
    double travel = 0;
    std::vector<double> series;
  };

  PetscErrorCode Settle(RunContext &ctx, lbm::LatticeFluid &lf, coupling::CoupledSolid &coupled,
                        coupling::SolidBody &body, double cells, const std::vector<Checkpointable *> &parts) {
    PetscFunctionBeginUser;
    const PetscInt k = coupling_.lb_steps_per_fe, nfe = steps_ / k, from = nfe - nfe / 4;
    PetscCall(MoveWindow(ctx.comm, from + 1));
    Progress progress(ctx.comm, nfe, 0.0, cells * k, "MLUPS", 1e-6, ctx.progress_interval);
    PetscCall(ctx.checkpoint.Begin());
    for (PetscInt s = loop_.done + 1; s <= nfe; ++s) {
      PetscCall(coupled.Step());
      PetscCall(progress.Update(s));
      PetscReal vs[3];
      PetscCall(body.MeanVelocity(vs));
      loop_.travel += vs[2] * k;
      loop_.done = s;
      if (s > from) {
        double uf[3];
        PetscCall(lf.MeanVelocity(uf));  // superficial: sum over fluid nodes / all nodes
        const double flux = uf[2] + vs[2] * (1.0 - (double)loop_.fluid_nodes / cells);
        PetscCheck(std::isfinite(vs[2]) && std::isfinite(flux), ctx.comm, PETSC_ERR_FP,
                   "sphere velocity %g, mean flux %g at step %" PetscInt_FMT, (double)vs[2], flux, s * k);
        loop_.series.push_back(-(vs[2] - flux));
      }
      bool stop;
      PetscCall(ctx.checkpoint.AtStep(s, parts, &stop));
      if (stop) break;
    }
    PetscFunctionReturn(0);
  }

  // The window starts at FE step `first`: a restart with a larger -steps drops the samples before
  // it; one with a smaller -steps has none before the checkpoint's window (warned).
  PetscErrorCode MoveWindow(MPI_Comm comm, PetscInt first) {
    PetscFunctionBeginUser;
    if (loop_.series.empty() || first == loop_.first) {
      loop_.first = first;
      PetscFunctionReturn(0);
    }
    if (first > loop_.first) {
      const std::size_t drop = std::min(loop_.series.size(), (std::size_t)(first - loop_.first));
      loop_.series.erase(loop_.series.begin(), loop_.series.begin() + (std::ptrdiff_t)drop);
      loop_.first = first;
    } else {
      PetscCall(PetscPrintf(comm,
                            "WARNING: the checkpoint sampled the terminal velocity from FE step %" PetscInt_FMT
                            " on; with this -steps the window would start at %" PetscInt_FMT
                            ": terminal_velocity averages the shorter window.\n",
                            loop_.first, first));
    }
    PetscFunctionReturn(0);
  }

  template <class Fields>
  PetscErrorCode LoopFields(Fields &f) {
    PetscFunctionBeginUser;
    PetscCall(f.Int("done", &loop_.done));
    PetscCall(f.Int("fluid_nodes", &loop_.fluid_nodes));
    PetscCall(f.Int("first", &loop_.first));
    PetscCall(f.Real("travel", &loop_.travel));
    PetscCall(f.Array("series", &loop_.series));
    PetscFunctionReturn(0);
  }

  Loop loop_;
  double ratio_ = 2.0, c_ = 0.03, d_ = 12.0, u_target_ = 1e-3, E_ = 10.0, gamma_ = 0.6;
  PetscInt steps_ = 6000;
  lbm::FluidParams fluid_;
  coupling::CouplingParameters coupling_;
  fem::Partitioner partitioner_ = fem::Partitioner::Metis;
  PhysicalInputs si_;
  LatticeUnits units_;  // dx = dt = rho = 1 for lattice-unit inputs
};

}  // namespace

LBFE_REGISTER_SCENE(SettlingSphereScene, "settling-sphere",
                    "free FE sphere settling under gravity in a periodic cube: terminal velocity vs Stokes-Hasimoto");

}  // namespace lbfe
