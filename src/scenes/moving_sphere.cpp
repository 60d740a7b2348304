// Scene `moving-sphere`: the Galilean check of the coupling. A rigid triangulated sphere (edge about
// l_fea) moves at a constant prescribed velocity V through a periodic cube whose fluid, started at
// V, is driven by the body force of a fixed-sphere cell; the same cell is then run with the sphere
// held still. Relative to the sphere the two flows are the same Stokes problem, so the drag
// coefficients K = G L^3 / (6 pi mu a U_rel), U_rel the mean volume flux relative to the sphere,
// must agree (the moving run crosses lattice nodes: cover/uncover, moving-wall links).
//   lbfe -scene moving-sphere -velocity 0.02,0,0 -diameter_lu 12
// Figure drag_ratio_to_fixed (reference 1); drag_coefficient (moving) with reference Zick & Homsy.
// The drag force itself (links plus covered and uncovered nodes, per step, averaged over the same
// steps) gives force_ratio_to_fixed (reference 1), and its RMS fluctuation about that mean over the
// moving run, relative to the mean, force_rms_fluctuation (link_force_rms_fluctuation: the links'
// part alone, without the momentum of the nodes the sphere covers and uncovers). With
// -coupling_impulse_release crossing (coupling/impulse_release.h) that momentum reaches the sphere
// over each node's crossing time instead: force_ratio_to_unreleased is the mean drag over the mean
// of links + impulses paid at once (the same run's), impulse_release_error the momentum the release
// has not accounted for, |deposited - released - pending| over the impulses' summed magnitude.
// Inputs: lattice units (-u_target, -velocity, -lbm_tau), or SI (scenes/physical_inputs.h):
// -diameter_m (dx = diameter_m / the built diameter), -fluid_viscosity_pa_s, -fluid_density_kg_m3,
// -velocity_m_s (the relative superficial velocity) and -sphere_velocity_m_s vx,vy,vz; SI inputs add
// drag_force_n and drag_force_fixed_n.
#include <cmath>
#include <vector>

#include "core/progress.h"
#include "coupling/coupling_state.h"
#include "coupling/lattice_coupling.h"
#include "coupling/synthetic_surfaces.h"
#include "geometry/microstructure.h"
#include "lbm/lattice_state.h"
#include "lbm/references.h"
#include "scenes/physical_inputs.h"
#include "scenes/scene.h"
#include "scenes/sphere_cell_options.h"

namespace lbfe {
namespace {

class MovingSphereScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "moving-sphere: prescribed sphere motion vs the fixed sphere", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(ReadSphereCellOptions(opts, 4.0, &c_, &d_));
    PetscCall(opts.Real("-u_target", "relative superficial velocity the drive aims at (lattice units)", &u_target_, 0.0,
                        0.1, true));
    std::vector<PetscReal> v(velocity_.begin(), velocity_.end());
    PetscCall(opts.RealArray("-velocity", "sphere velocity vx,vy,vz (lattice units per step)", &v));
    PetscCheck(v.size() == 3, ctx.comm, PETSC_ERR_ARG_SIZ, "-velocity needs 3 components vx,vy,vz, got %zu", v.size());
    std::copy(v.begin(), v.end(), velocity_.begin());
    PetscCall(opts.Real("-travel", "lattice spacings the sphere travels while the drag is averaged", &travel_, 0.0,
                        PETSC_MAX_REAL, true));
    PetscCall(opts.Int("-settle_steps", "steps before averaging (transient of the relative flow)", &settle_, 0));
    PetscCall(lbm::ReadFluidOptions(opts, &fluid_));
    PetscCall(coupling::ReadCouplingOptions(opts, &coupling_));
    PetscCall(ReadPhysicalInputs(opts, kPhysical, &si_));
    PetscCall(opts.RealArray("-sphere_velocity_m_s", "sphere velocity vx,vy,vz, m/s (SI inputs; replaces -velocity)",
                             &sphere_velocity_si_));
    if (opts.WasSet("-sphere_velocity_m_s")) si_.si_given.push_back("-sphere_velocity_m_s");
    PetscCall(opts.End());
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    PetscFunctionBeginUser;
    double radius;
    PetscCall(geom::SimpleCubicLatticeCell(ctx.comm, d_, c_, 4, &L_, &radius));
    radius_ = radius;
    mu_ = fluid_.rho0 * fluid_.Viscosity();
    const double K_ref = lbm::SphereArrayDragZickHomsy(c_);
    PetscCall(DerivePhysicalUnits(ctx, kPhysical, si_, 2 * radius, fluid_, &units_));
    if (si_.Given()) PetscCall(PhysicalVelocities(ctx));
    G_ = 6.0 * M_PI * mu_ * radius * u_target_ * K_ref / std::pow((double)L_, 3);
    const double speed =
        std::sqrt(velocity_[0] * velocity_[0] + velocity_[1] * velocity_[1] + velocity_[2] * velocity_[2]);
    ctx.summary.Derived("cell_side_lu", L_);
    ctx.summary.Derived("radius_lu", radius);
    ctx.summary.Derived("gradient_lu", G_);
    ctx.summary.Derived("sphere_speed_lu", speed);
    // Averaging over a whole number of travelled spacings (the staircase repeats).
    const PetscInt average = speed > 0 ? (PetscInt)std::lround(travel_ / speed) : 1000;
    CellResult moving, fixed;
    // Checkpointed: which cell runs, the moving cell's result once it is done, the running cell's
    // step, sums and series; its fluid and coupling (RunCell).
    CheckpointState loop_state([this](CheckpointWriter &w) { return SaveLoop(w); },
                               [this](CheckpointReader &r) { return LoadLoop(r); });
    ctx.checkpoint.Enable();
    if (ctx.checkpoint.Restarting()) PetscCall(ctx.checkpoint.Restore({&loop_state}));
    PetscCall(ctx.CheckOptionsUsed());
    PetscCall(ctx.checkpoint.Begin());
    if (loop_.cell == 0) PetscCall(RunCell(ctx, 0, velocity_, settle_, average, loop_state, &loop_.moving));
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    moving = loop_.moving;
    PetscCall(RunCell(ctx, 1, {0, 0, 0}, settle_, average, loop_state, &fixed));
    if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
    ctx.summary.Figure("drag_coefficient", moving.K);
    ctx.summary.Reference("drag_coefficient", K_ref);
    ctx.summary.Figure("drag_coefficient_fixed", fixed.K);
    ctx.summary.Figure("drag_ratio_to_fixed", moving.K / fixed.K);
    ctx.summary.Reference("drag_ratio_to_fixed", 1.0);
    ctx.summary.Figure("drag_force", moving.force);
    ctx.summary.Figure("drag_force_fixed", fixed.force);
    ctx.summary.Figure("force_ratio_to_fixed", moving.force / fixed.force);
    ctx.summary.Reference("force_ratio_to_fixed", 1.0);
    ctx.summary.Figure("force_rms_fluctuation", moving.force_rms / std::fabs(moving.force));
    ctx.summary.Figure("force_rms_fluctuation_fixed", fixed.force_rms / std::fabs(fixed.force));
    // The links' part alone (without the covered and uncovered nodes' momentum), relative to its mean.
    ctx.summary.Figure("link_force_rms_fluctuation", moving.link_force_rms / std::fabs(moving.link_force));
    ctx.summary.Figure("fluid_mass_change", moving.mass_change);
    ctx.summary.Figure("force_ratio_to_unreleased", moving.force / moving.unreleased_force);
    ctx.summary.Figure("impulse_release_error", moving.release_error);
    if (si_.Given()) {
      ctx.summary.Figure("drag_force_n", units_.Force(moving.force));
      ctx.summary.Figure("drag_force_fixed_n", units_.Force(fixed.force));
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
      false,
      false,
      {"-u_target", "-velocity"},
      false,
      "relative superficial velocity the drive aims at, m/s (SI inputs; replaces -u_target)"};

  // SI inputs: the relative superficial velocity (u_target) and the sphere's velocity in lattice units.
  PetscErrorCode PhysicalVelocities(RunContext &ctx) {
    PetscFunctionBeginUser;
    PetscCall(PhysicalDrive(
        ctx, kPhysical, si_, units_, [](double) { return 0.0; }, 0.1, &u_target_));
    PetscCheck(sphere_velocity_si_.size() == 3, ctx.comm, PETSC_ERR_ARG_SIZ,
               "-sphere_velocity_m_s needs 3 components vx,vy,vz (SI inputs), got %zu", sphere_velocity_si_.size());
    const double speed =
        std::sqrt(sphere_velocity_si_[0] * sphere_velocity_si_[0] + sphere_velocity_si_[1] * sphere_velocity_si_[1] +
                  sphere_velocity_si_[2] * sphere_velocity_si_[2]);
    double speed_lu;
    PetscCall(LatticeVelocity(ctx, kPhysical, units_, "-sphere_velocity_m_s", speed, 0.1, &speed_lu));
    for (int a = 0; a < 3; ++a) velocity_[a] = units_.ToLatticeVelocity(sphere_velocity_si_[a]);
    PetscCall(ReportLatticeValue(ctx, "sphere_speed", speed, "m/s", speed_lu));
    PetscFunctionReturn(0);
  }

  struct CellResult {
    double K = 0;                               // drag coefficient from the relative flux
    double force = 0;                           // mean drag force along x per step (links + covered/uncovered nodes)
    double force_rms = 0;                       // RMS of the per-step drag about that mean
    double link_force = 0, link_force_rms = 0;  // the same for the links' part alone
    double mass_change = 0;                     // relative change of the fluid mass over the run
    double unreleased_force = 0;                // mean of links + the nodes' impulses paid at once
    double release_error = 0;                   // |deposited - released - pending| / sum |deposit|
  };
  // One cell run: sphere moving at V (fluid started at V), body force G along x; K from the
  // relative volume flux and the drag force averaged over `average` steps after `settle` steps.
  // The state of the two-cell loop (checkpointed): the cell running (0 moving, 1 fixed), its step,
  // sums and series, its starting fluid mass, and the moving cell's result once it is done.
  struct Loop {
    PetscInt cell = 0, step = 0;
    double sum = 0, mass0 = 0;
    std::vector<double> drag, links;
    coupling::Vec3 impulse{0, 0, 0};
    // With the impulse release: the last Move's deposit (x), the sum of links + deposits paid at
    // once over the averaged steps, and of the deposits' magnitudes.
    double deposit = 0, unreleased_sum = 0, deposit_magnitude = 0;
    CellResult moving;
  };
  PetscErrorCode SaveLoop(CheckpointWriter &w) const {
    const CellResult &m = loop_.moving;
    PetscFunctionBeginUser;
    PetscCall(w.Int("scene", "cell", loop_.cell));
    PetscCall(w.Int("scene", "step", loop_.step));
    PetscCall(w.Real("scene", "sum", loop_.sum));
    PetscCall(w.Real("scene", "mass0", loop_.mass0));
    PetscCall(w.Array("scene", "drag", loop_.drag));
    PetscCall(w.Array("scene", "links", loop_.links));
    PetscCall(w.Array("scene", "impulse", {loop_.impulse[0], loop_.impulse[1], loop_.impulse[2]}));
    PetscCall(w.Array("scene", "moving",
                      {m.K, m.force, m.force_rms, m.link_force, m.link_force_rms, m.mass_change, m.unreleased_force,
                       m.release_error}));
    PetscCall(w.Array("scene", "release", {loop_.deposit, loop_.unreleased_sum, loop_.deposit_magnitude}));
    PetscFunctionReturn(0);
  }
  PetscErrorCode LoadLoop(CheckpointReader &r) {
    std::int64_t cell, step;
    std::vector<double> impulse, m, release;
    PetscFunctionBeginUser;
    PetscCall(r.Int("scene", "cell", &cell));
    PetscCall(r.Int("scene", "step", &step));
    PetscCall(r.Real("scene", "sum", &loop_.sum));
    PetscCall(r.Real("scene", "mass0", &loop_.mass0));
    PetscCall(r.Array("scene", "drag", &loop_.drag));
    PetscCall(r.Array("scene", "links", &loop_.links));
    PetscCall(r.Array("scene", "impulse", &impulse));
    PetscCall(r.Array("scene", "moving", &m));
    PetscCall(r.Array("scene", "release", &release));
    PetscCheck(impulse.size() == 3 && m.size() == 8 && release.size() == 3, r.Comm(), PETSC_ERR_FILE_UNEXPECTED,
               "checkpoint %s: /scene/impulse, /scene/moving or /scene/release has the wrong size; restart from "
               "previous.h5",
               r.Path().c_str());
    loop_.cell = (PetscInt)cell;
    loop_.step = (PetscInt)step;
    loop_.impulse = {impulse[0], impulse[1], impulse[2]};
    loop_.moving = {m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7]};
    loop_.deposit = release[0], loop_.unreleased_sum = release[1], loop_.deposit_magnitude = release[2];
    PetscFunctionReturn(0);
  }

  PetscErrorCode RunCell(RunContext &ctx, PetscInt cell, const coupling::Vec3 &V, PetscInt settle, PetscInt average,
                         Checkpointable &loop_state, CellResult *out) {
    PetscMPIInt rank, size;
    PetscFunctionBeginUser;
    PetscCallMPI(MPI_Comm_rank(ctx.comm, &rank));
    PetscCallMPI(MPI_Comm_size(ctx.comm, &size));
    // The sphere: an icosphere whose edges are about l_fea (edge ~ 1.05 a / 2^levels), scaled so
    // that its volume is the sphere's. Each rank holds every size-th triangle.
    int levels = 0;
    while (1.05 * radius_ / std::pow(2.0, levels) > coupling_.l_fea && levels < 8) ++levels;
    coupling::TriangleSurface sphere;
    const double centre = 0.5 * L_;
    coupling::AppendIcosphere({centre, centre, centre}, radius_, levels, 0, &sphere);
    double volume = 0;
    for (const auto &t : sphere.tri) {
      const auto &a = sphere.x[t[0]], &b = sphere.x[t[1]], &c = sphere.x[t[2]];
      volume += ((a[0] - centre) * ((b[1] - centre) * (c[2] - centre) - (b[2] - centre) * (c[1] - centre)) -
                 (a[1] - centre) * ((b[0] - centre) * (c[2] - centre) - (b[2] - centre) * (c[0] - centre)) +
                 (a[2] - centre) * ((b[0] - centre) * (c[1] - centre) - (b[1] - centre) * (c[0] - centre))) /
                6.0;
    }
    const double scale = std::cbrt(4.0 / 3.0 * M_PI * radius_ * radius_ * radius_ / volume);
    for (auto &x : sphere.x)
      for (int a = 0; a < 3; ++a) x[a] = centre + (x[a] - centre) * scale;
    auto mine = [&](PetscInt step) {
      return coupling::RigidSourceSurface(sphere, {step * V[0], step * V[1], step * V[2]}, V, rank, size);
    };
    lbm::FluidParams p = fluid_;
    p.force = {G_, 0, 0};
    const PetscInt n[3] = {L_, L_, L_};
    const bool periodic[3] = {true, true, true};
    lbm::LatticeFluid lf;
    coupling::LatticeCoupling coupling;
    // A restart inside this cell starts the coupling at the checkpoint's position, then puts its
    // kept state and the populations back.
    const bool resume = loop_.cell == cell && loop_.step > 0;
    lbm::LatticeCheckpoint fluid_state(lf);
    coupling::CouplingCheckpoint coupling_state(coupling, [&] { return mine(loop_.step); });
    const std::vector<Checkpointable *> parts = {&fluid_state, &coupling_state, &loop_state};
    if (!resume) loop_ = Loop{cell, 0, 0.0, 0.0, {}, {}, {0, 0, 0}, 0.0, 0.0, 0.0, loop_.moving};
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      PetscCall(lf.Setup(ctx.comm, n, periodic, p));
      PetscCall(lf.Initialise(p.rho0, V.data()));
      PetscCall(coupling.Setup(lf, {true, true, true}, coupling_));
      PetscCall(coupling.Start(mine(loop_.step)));
      if (resume) PetscCall(ctx.checkpoint.Restore({&coupling_state, &fluid_state}));
    }
    PetscCall(lf.WarnParameters(std::max(u_target_, std::sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2]))));
    double mass1;
    if (!resume) PetscCall(lf.FluidMass(&loop_.mass0));
    const PetscInt total = settle + average;
    Progress progress(ctx.comm, total, 0.0, (double)L_ * L_ * L_, "MLUPS", 1e-6, ctx.progress_interval);
    double &sum = loop_.sum, mass0 = loop_.mass0;
    std::vector<double> &drag = loop_.drag, &links = loop_.links;
    coupling::Vec3 &impulse = loop_.impulse;
    const double cells = (double)L_ * L_ * L_;
    for (PetscInt s = loop_.step + 1; s <= total; ++s) {
      {
        ScopedTimer t(ctx.timers, Module::LBM);
        PetscCall(lf.Step());
      }
      ScopedTimer t(ctx.timers, Module::Coupling);
      const double released0 = coupling.Release().Released()[0];
      PetscCall(coupling.CollectLinkForces());
      coupling::Vec3 F;
      PetscCall(coupling.TotalForce(&F));  // this step's links and the last Move's nodes (or their share)
      std::vector<PetscInt> ids;
      std::vector<coupling::Vec3> f;
      PetscCall(coupling.ReturnForces(&ids, &f));  // a prescribed motion: the forces are not used
      const double deposited0 = coupling.Release().Deposited()[0];
      PetscCall(coupling.Move(mine(s)));
      // This step's released share and this Move's deposit (x; zero without the release).
      double shares[2] = {coupling.Release().Released()[0] - released0, coupling.Release().Deposited()[0] - deposited0};
      if (coupling.Release().Enabled())
        PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, shares, 2, MPI_DOUBLE, MPI_SUM, ctx.comm));
      if (s > settle) {
        drag.push_back(F[0]);
        links.push_back(F[0] - impulse[0] - shares[0]);
        loop_.unreleased_sum += F[0] - shares[0] + loop_.deposit;
        loop_.deposit_magnitude += std::fabs(shares[1]);
      }
      loop_.deposit = shares[1];
      PetscCall(coupling.TotalForce(&impulse));  // the covered and uncovered nodes' part, for the next step
      PetscCall(progress.Update(s));
      loop_.step = s;
      bool stop = false;
      if (s > settle) {
        // Mean volume flux relative to the sphere: fluid nodes carry u, solid nodes move with V.
        PetscInt solid = coupling.Lattice().OwnedSolidCount();
        PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &solid, 1, MPIU_INT, MPI_SUM, ctx.comm));
        double u[3];
        PetscCall(lf.MeanVelocity(u));
        const double flux = u[0] + V[0] * (double)solid / cells;
        PetscCheck(std::isfinite(flux), ctx.comm, PETSC_ERR_FP, "mean flux is %g at step %" PetscInt_FMT, flux, s);
        sum += flux - V[0];
      }
      PetscCall(ctx.checkpoint.AtStep(cell * total + s, parts, &stop));
      if (stop) PetscFunctionReturn(0);
    }
    const double U = sum / (double)average;
    PetscCall(lf.FluidMass(&mass1));
    out->mass_change = (mass1 - mass0) / mass0;
    out->K = G_ * cells / (6.0 * M_PI * mu_ * radius_ * U);
    auto mean_rms = [](const std::vector<double> &x, double *mean, double *rms) {
      double m = 0, var = 0;
      for (double f : x) m += f / (double)x.size();
      for (double f : x) var += (f - m) * (f - m) / (double)x.size();
      *mean = m;
      *rms = std::sqrt(var);
    };
    mean_rms(drag, &out->force, &out->force_rms);
    mean_rms(links, &out->link_force, &out->link_force_rms);
    out->unreleased_force = loop_.unreleased_sum / (double)average;
    PetscCall(ReleaseError(ctx, coupling.Release(), loop_.deposit_magnitude, &out->release_error));
    PetscFunctionReturn(0);
  }

  // |deposited - released - pending| (x, all ranks, since the cell's start) over `magnitude`.
  static PetscErrorCode ReleaseError(RunContext &ctx, const coupling::ImpulseRelease &release, double magnitude,
                                     double *error) {
    PetscFunctionBeginUser;
    double r = release.Deposited()[0] - release.Released()[0] - release.Pending()[0];
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &r, 1, MPI_DOUBLE, MPI_SUM, ctx.comm));
    *error = magnitude > 0 ? std::fabs(r) / magnitude : 0.0;
    PetscFunctionReturn(0);
  }

  Loop loop_;
  double c_ = 0.125, d_ = 12.0, u_target_ = 5e-4, travel_ = 2.0;
  coupling::Vec3 velocity_{0.02, 0.0, 0.0};
  PetscInt settle_ = 2000, L_ = 0;
  double radius_ = 0, mu_ = 0, G_ = 0;
  lbm::FluidParams fluid_;
  coupling::CouplingParameters coupling_;
  PhysicalInputs si_;
  LatticeUnits units_;  // dx = dt = rho = 1 for lattice-unit inputs
  std::vector<PetscReal> sphere_velocity_si_;
};

}  // namespace

LBFE_REGISTER_SCENE(MovingSphereScene, "moving-sphere",
                    "sphere at constant prescribed velocity in a periodic cube: drag vs the fixed sphere (Galilean)");

}  // namespace lbfe
