// Scene `compression`: a saturated column of an orthogonal fibre stack on a rigid impermeable wall,
// loaded on its top layer, consolidating as the fluid drains upward into the free fluid above it;
// its tangent modulus E_b is fitted to the settlement history with the 1-D poroelastic theory and
// checked against an independent prediction (docs/compression.md).
//   lbfe -scene compression                                    the default demo (staggered, 4 layers)
//   lbfe -scene compression -fluid none                        the same stack dry and static
//   lbfe -scene compression -arrangement inline -porosity 0.6
// One command runs, unless their results are given: the permeability of the undeformed stack
// (fibre-cell's periodic unit cell, rigid fibres), the dry static compression (the same FE fibres
// and contact law, no fluid: E_static), and the saturated run. python/lbfe/consolidation.py then
// fits E_b (and K) to the settlement, and predicts it with no fitting from K and E_static.
// Lattice units (dx = dt = rho_f = 1); the physics is set by dimensionless groups: the porosity,
// sigma0/E_f, the fibres' modulus against the fluid's bulk modulus (-compressibility), rho_s/rho_f;
// or a felt in SI, from which the scene derives them (scenes/compression_units.h).
#include <cmath>
#include <fstream>

#include "contact/contact_statics.h"
#include "contact/explicit_contact.h"
#include "contact/implicit_contact.h"
#include "contact/implicit_contact_state.h"
#include "contact/law.h"
#include "contact/solid_contact.h"
#include "core/progress.h"
#include "core/subprocess.h"
#include "coupling/coupling_state.h"
#include "coupling/fe_surface.h"
#include "coupling/solid_body.h"
#include "fem/fields.h"
#include "fem/integrator_state.h"
#include "fem/newmark.h"
#include "fem/surface.h"
#include "io/timeseries.h"
#include "lbm/cell_flow.h"
#include "lbm/lattice_state.h"
#include "scenes/compression_column.h"
#include "scenes/compression_plate.h"
#include "scenes/compression_units.h"
#include "scenes/dry_damping.h"
#include "scenes/scene.h"

namespace lbfe {
namespace {

using scenes::ColumnGeometry;

constexpr double kMaxStrain = 0.05;  // the small-strain range of the linear FE fibres
// -dry_relaxation statics: the static solve's residual |K u - F - F_c| / |F_c| it must reach
constexpr double kDryStaticsResidual = 1e-6;

// The saturated run's cost per LB step by module (LB, FE, coupling, contact) and the coupling's by
// stage, from the module timers between Start and Report: summary.json's ms_per_step,
// coupling_stage_ms_per_step and the figures fe_over_lb, coupling_over_lb, contact_over_lb.
class StepCosts {
 public:
  PetscErrorCode Start(RunContext &ctx, coupling::CoupledSolid &coupled) {
    PetscFunctionBeginUser;
    for (int i = 0; i < 4; ++i) t0_[i] = ctx.timers.Seconds(kModules[i]);
    PetscCall(coupled.Coupling().StageSeconds(&stages0_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Report(RunContext &ctx, coupling::CoupledSolid &coupled, PetscInt lb_steps) const {
    double ms[4];
    coupling::CouplingSeconds stages;
    nlohmann::json split;
    PetscFunctionBeginUser;
    const double per = 1e3 / std::max<PetscInt>(1, lb_steps);
    for (int i = 0; i < 4; ++i) ms[i] = per * (ctx.timers.Seconds(kModules[i]) - t0_[i]);
    ctx.summary.Extra("ms_per_step", {{"lbm", ms[0]}, {"fe", ms[1]}, {"coupling", ms[2]}, {"contact", ms[3]}});
    PetscCall(coupled.Coupling().StageSeconds(&stages));
    for (int i = 0; i < coupling::kCouplingStages; ++i)
      split[coupling::CouplingStageName(static_cast<coupling::CouplingStage>(i))] = per * (stages[i] - stages0_[i]);
    ctx.summary.Extra("coupling_stage_ms_per_step", split);
    ctx.summary.Figure("fe_over_lb", ms[1] / ms[0]);
    ctx.summary.Figure("coupling_over_lb", ms[2] / ms[0]);
    ctx.summary.Figure("contact_over_lb", ms[3] / ms[0]);
    PetscCall(PetscPrintf(ctx.comm, "  ms per LB step: LB %.3f, FE %.3f, coupling %.3f, contact %.3f\n", ms[0], ms[1],
                          ms[2], ms[3]));
    PetscFunctionReturn(0);
  }

 private:
  static constexpr Module kModules[4] = {Module::LBM, Module::FE, Module::Coupling, Module::Contact};
  double t0_[4] = {0, 0, 0, 0};
  coupling::CouplingSeconds stages0_{};
};

// The saturated run's parts, shared by WetRun's steps (destroyed in the reverse order of their set-up).
struct WetParts {
  WetParts() = default;
  WetParts(const WetParts &) = delete;
  WetParts &operator=(const WetParts &) = delete;
  ~WetParts() {
    (void)VecDestroy(&load);
    (void)VecDestroy(&full_load);
    (void)VecDestroy(&preload);
  }
  std::unique_ptr<fem::TimeIntegrator> integrator;
  contact::SolidContact contact;
  contact::ContactSetup csetup;
  lbm::LatticeFluid lf;
  coupling::CoupledSolid coupled;
  scenes::TopPlate plate;
  contact::ExplicitContact explicit_contact;
  contact::ImplicitContact implicit;
  Vec load = nullptr, full_load = nullptr, preload = nullptr;  // the fibres' load now, the increment, the preload
  double ramp_steps = 0, on_fibre = 1, z_plate = 0, plate_load = 0;
  PetscInt n[3] = {0, 0, 0};  // the lattice
};

// What the saturated run checkpoints: the pre-runs, the solid, the fluid, the coupling, the implicit
// contact's spring (the explicit step's contact has none: ExplicitContact works from u, v, a) and
// the loop's state, in that order.
struct WetCheckpoint {
  WetCheckpoint(fem::ElasticSolid &s, WetParts &w, Checkpointable &preruns, CheckpointState::SaveFn save,
                CheckpointState::LoadFn load, bool explicit_fe)
      : solid(s, *w.integrator),
        fluid(w.lf),
        coupling(w.coupled),
        contact(w.implicit, s.Stiffness()),
        loop(std::move(save), std::move(load)) {
    parts = {&preruns, &solid, &fluid, &coupling};
    if (!explicit_fe) parts.push_back(&contact);
    parts.push_back(&loop);
  }
  fem::IntegratorCheckpoint solid;
  lbm::LatticeCheckpoint fluid;
  coupling::CouplingCheckpoint coupling;
  contact::ImplicitContactCheckpoint contact;
  CheckpointState loop;
  std::vector<Checkpointable *> parts;
};

class CompressionScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override;
  PetscErrorCode Run(RunContext &ctx) override;

 private:
  PetscErrorCode ChooseStiffness(RunContext &ctx);
  PetscErrorCode ChooseElementSize(RunContext &ctx);
  PetscErrorCode ContactSetupFor(bool wet, contact::ContactSetup *setup) const;
  PetscErrorCode DryRun(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface);
  PetscErrorCode ReportDryStrain(RunContext &ctx, const std::vector<double> &uz);
  PetscErrorCode Relax(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface, double stress, Vec u,
                       std::vector<double> *uz, bool from_rest = false);
  PetscErrorCode DryPseudoTime(RunContext &ctx, fem::NewmarkParameters *np) const;
  double DryLowestMode() const;
  PetscErrorCode DryStatics(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                            contact::SolidContact &contact, PetscInt step, Vec F, Vec start, Vec u, bool *solved) const;
  PetscErrorCode ReportRest(RunContext &ctx, contact::SolidContact &contact, double stress, double top, PetscInt steps,
                            double seconds, PetscInt refreshes) const;
  double CrossingTraction(double stress) const;
  PetscErrorCode CheckDryExplicitSpeed(RunContext &ctx, fem::TimeIntegrator &integrator, PetscInt step) const;
  PetscErrorCode DryExplicitStep(RunContext &ctx, fem::ElasticSolid &solid, contact::SolidContact &contact,
                                 double stress, fem::NewmarkParameters *np) const;
  PetscErrorCode PreloadedStart(fem::ElasticSolid &solid, fem::SolidSurface &surface, contact::SolidContact &contact,
                                fem::TimeIntegrator &integrator);
  PetscErrorCode PermeabilityRun(RunContext &ctx);
  PetscErrorCode WetRun(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface, Checkpointable &preruns);
  PetscErrorCode PlanWetRun(RunContext &ctx, WetParts *w);
  PetscErrorCode SetupWetLoads(fem::ElasticSolid &solid, WetParts *w);
  PetscErrorCode SetupWetSolid(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface, WetParts *w);
  PetscErrorCode SetupWetFluid(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface, WetParts *w);
  PetscErrorCode StartCoupling(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface, WetCheckpoint &cp,
                               WetParts *w);
  PetscErrorCode Consolidate(RunContext &ctx, fem::ElasticSolid &solid, WetCheckpoint &cp, WetParts *w);
  PetscErrorCode SampleColumn(RunContext &ctx, fem::ElasticSolid &solid, WetParts &w, PetscInt step, TimeSeries *csv);
  PetscErrorCode CheckContactTimeStep(RunContext &ctx, contact::SolidContact &contact, fem::ElasticSolid &solid,
                                      contact::ContactLaw *law, double *dt_crit);
  PetscErrorCode ChooseIntegrator(RunContext &ctx, fem::ElasticSolid &solid, double dt_contact,
                                  fem::NewmarkParameters *np);
  PetscErrorCode Analyse(RunContext &ctx);
  PetscErrorCode SetupPlate(RunContext &ctx, double z0, const contact::ContactSetup &setup,
                            scenes::TopPlate *plate) const;
  PetscErrorCode ReportPlate(RunContext &ctx, const scenes::TopPlate &plate, fem::ElasticSolid &solid, Vec u);
  PetscErrorCode ReportSI(RunContext &ctx, const nlohmann::json &figures);
  // Restart (docs/checkpoint.md): the pre-runs' results, so that a restart does not run them again,
  // and the saturated run's loop state (FE steps done, column.csv's rows so far).
  PetscErrorCode SavePreRuns(CheckpointWriter &w) const;
  PetscErrorCode LoadPreRuns(RunContext &ctx, CheckpointReader &r);
  PetscErrorCode SaveLoop(CheckpointWriter &w) const;
  PetscErrorCode LoadLoop(CheckpointReader &r);

  // Options.
  PetscInt arrangement_ = 1, layers_ = 4, fluid_mode_ = 0, history_ = 1, max_steps_ = 200000;
  PetscReal porosity_ = 0.7, d_ = 8, load_ = 4e-5, compressibility_ = 0.1, density_ratio_ = 10.0, nu_ = 0.3;
  PetscReal run_time_ = 1.0, ramp_time_ = 0.3, margin_ = 1.0, permeability_ = 0, static_modulus_ = 0, preload_ = 2e-4;
  PetscReal gamma_ = 0.5, stiffness_damping_ = 0.0, dry_damping_ = 0.005, tangent_scale_ = 4.0;
  PetscInt dry_max_steps_ = 0, tangent_interval_ = 1, integrator_choice_ = 0;  // dry steps 0: by method
  PetscInt dry_relaxation_ = 4;  // 0: mode (implicit), 1: explicit, 2: legacy, 3: adaptive, 4: statics
  PetscReal dry_step_ = 0.3, dry_rtol_ = 1e-6, dry_tangent_scale_ = 1.5;
  PetscBool implicit_ = PETSC_TRUE, predictor_ = PETSC_TRUE, dry_monitor_ = PETSC_FALSE;

  contact::StaticsParameters statics_;  // -dry_relaxation statics: the static solve near rest
  PetscReal dry_switch_rtol_ = 0.2;     // ... once the distance still to go is below this

  scenes::FeltInputs felt_;         // SI inputs (none: lattice units)
  scenes::FeltScales felt_scales_;  // with them, what maps the run onto the felt
  PetscInt plate_ = 0;              // scenes::PlateMode: none, permeable, impermeable
  PetscReal elements_across_ = 0;   // FE elements across a fibre (0: d / -coupling_l_fea)
  PetscReal layer_ratio_ = 0.4;     // the fibres' axial element length over the section's
  PetscReal probe_spacing_ = 0.25;  // contact probes' spacing over the element size
  bool l_fea_given_ = false;        // -coupling_l_fea given
  PetscReal plate_mass_ = 1.0;
  lbm::FluidParams fluid_;
  coupling::CouplingParameters coupling_;
  fem::Partitioner partitioner_ = fem::Partitioner::Metis;
  contact::ContactLaw law_;
  lbm::SteadyControl steady_;
  // Derived.
  ColumnGeometry geom_;
  fem::Material material_;
  double sigma0_ = 0, E_ = 0, mu_ = 0;
  double k_ = 0, m_static_ = 0;     // permeability (lu^2) and static modulus (lu) of the load increment
  double sigmap_ = 0;               // the preload (lu)
  Vec preload_u_ = nullptr;         // the dry stack at rest under the preload (null: none)
  std::vector<double> preload_uz_;  // its layer displacements
  double height_ = 0;               // the column height under the preload
  PetscInt steps_ = 0;
  double contact_traction_ = 0;  // the load of one crossing over one element's area
  bool explicit_fe_ = false;     // the saturated run's FE integrator is the central difference
  bool damping_given_ = false;   // -rayleigh_stiffness given (else 0 explicit, 1 implicit)
  // The implicit-contact options the user gave ("-name value"): the explicit FE step ignores them.
  std::vector<std::string> implicit_only_given_;
  // Checkpointed: the summary's values the pre-runs gave; FE steps done and the CSV rows so far.
  nlohmann::json preruns_;
  PetscInt done_ = 0;
  std::vector<double> rows_;
  double mass_per_area_ = 0;  // the contact's, at the wet run's start (CheckContactTimeStep)
};

PetscErrorCode CompressionScene::ReadOptions(RunContext &ctx) {
  PetscFunctionBeginUser;
  OptionsBlock opts(ctx.comm, "compression: saturated fibre stack consolidating under load", &ctx.summary.Options());
  PetscCall(opts.Begin());
  PetscCall(opts.Choice("-arrangement", "layer arrangement", {"inline", "staggered"}, &arrangement_));
  PetscCall(opts.Real("-porosity", "porosity 1 - pi d/(4 s) (s rounded to whole nodes)", &porosity_, 1 - M_PI / 4, 1,
                      false, true));
  PetscCall(opts.Int("-layers", "fibre layers in the column", &layers_, 2, 64));
  PetscCall(opts.Real("-diameter_lu", "fibre diameter (lattice units)", &d_, 4, 200));
  PetscCall(opts.Real("-load",
                      "applied stress over the fibres' Young's modulus, sigma0/E_f (the increment on top of -preload)",
                      &load_, 0, 0.1, true));
  PetscCall(opts.Real("-preload",
                      "stress the dry stack carries at rest before the load, sigma_p/E_f (0: none); the crossings' "
                      "Hertz contacts make the stack stiffen with load, so E_b is a tangent modulus about a preload",
                      &preload_, 0, 0.1));
  PetscCall(opts.Choice("-load_history", "step or linear ramp", {"step", "ramp"}, &history_));
  PetscCall(opts.Real("-ramp_time", "ramp length in consolidation times H^2/c_v", &ramp_time_, 0, 10, true));
  PetscCall(opts.Real("-compressibility",
                      "the fibres' estimated stack modulus over the fluid's bulk modulus rho c_s^2 (sets E_f; the "
                      "incompressible theory needs it << 1)",
                      &compressibility_, 0, 0.3, true));
  PetscCall(opts.Real("-density_ratio", "fibre over fluid density", &density_ratio_, 0, 100, true));
  PetscCall(opts.Real("-poisson_ratio", "fibre Poisson ratio", &nu_, 0, 0.5, false, true));
  PetscCall(opts.Choice("-fluid", "saturated (lbm) or dry and static (none)", {"lbm", "none"}, &fluid_mode_));
  PetscCall(opts.Real("-run_time", "saturated run length in consolidation times H^2/c_v", &run_time_, 0, 100, true));
  PetscCall(opts.Int("-max_steps", "refuse a saturated run longer than this (LB steps)", &max_steps_, 1));
  PetscCall(opts.Real("-margin", "free fluid above the top layer, in fibre diameters", &margin_, 0.25, 20));
  PetscCall(opts.Choice("-plate",
                        "none: the load increment on the top layer's fibre; permeable: on a rigid top plate the fluid "
                        "passes (drained top); impermeable: on a rigid top plate that is the fluid's top wall "
                        "(undrained top)",
                        {"none", "permeable", "impermeable"}, &plate_));
  PetscCall(opts.Real("-plate_mass", "the top plate's mass over the top layer fibre's", &plate_mass_, 0, 1e6, true));
  PetscCall(
      opts.Real("-permeability", "K/d^2 of the stack if known (0: run the permeability pre-run)", &permeability_, 0));
  PetscCall(
      opts.Real("-static_modulus", "E_static/E_f if known (0: run the dry static compression)", &static_modulus_, 0));
  PetscCall(opts.Real("-dry_damping", "dry relaxation: mass-proportional damping (1/step)", &dry_damping_, 0, 1));
  PetscCall(opts.Int("-dry_max_steps",
                     "dry relaxation: step limit (0: 200000 explicit, whose steps are ~10x cheaper, 20000 otherwise)",
                     &dry_max_steps_, 0));
  PetscCall(opts.Choice("-dry_relaxation",
                        "dry relaxation: mode (implicit: pseudo-time step -dry_step/omega_1 and the mass damping "
                        "2 omega_1 of the column's estimated lowest mode omega_1, dissipative Newmark gamma = 1), "
                        "explicit (the central difference at 0.8 of its critical step, the same damping, the "
                        "contact at u_{n+1}: ~3x faster than mode where stable), legacy (implicit, unit steps, "
                        "damping -dry_damping, -newmark_gamma; ~4000 steps), adaptive (explicit, the mass damping "
                        "critical for the lowest mode as the motion's Rayleigh quotient finds it) or statics "
                        "(the default: adaptive until -dry_switch_rtol of rest, then the static contact solve; the "
                        "increment from the preload's rest state: 5-8x faster than explicit on the demo, stable at "
                        "n = 0.85)",
                        {"mode", "explicit", "legacy", "adaptive", "statics"}, &dry_relaxation_));
  PetscCall(opts.Real("-dry_step", "dry relaxation (mode): the pseudo-time step times the lowest mode's frequency",
                      &dry_step_, 0.01, 3));
  PetscCall(opts.Real("-dry_rtol",
                      "dry relaxation (mode): at rest when the distance still to go, estimated from the layers' "
                      "last moves and their decay, is below this times the top layer's displacement",
                      &dry_rtol_, 1e-12, 1e-3));
  // From near rest the contact set is settled: one factor, a long mixing history (measured: 35
  // iterations on the demo's increment), converged well below the relaxation's -dry_rtol.
  statics_.anderson_depth = 30;
  statics_.newton_iterations = 1;
  statics_.refresh_interval = 1000;
  statics_.max_iterations = 80;
  statics_.rtol = 1e-9;
  PetscCall(contact::ReadStaticsOptions(opts, &statics_));
  PetscCall(opts.Real("-dry_switch_rtol",
                      "dry relaxation (statics): the static solve starts when the distance still to go is below "
                      "this times the top layer's displacement",
                      &dry_switch_rtol_, 1e-9, 0.5));
  PetscCall(opts.Bool("-dry_monitor", "dry relaxation: print every sample of the rest test", &dry_monitor_));
  PetscCall(opts.Real("-dry_tangent_scale",
                      "dry relaxation (mode): the implicit contact spring over the lumped contact tangent (the "
                      "saturated run's is -contact_tangent_scale)",
                      &dry_tangent_scale_, 1, 100));
  PetscCall(opts.Int("-contact_tangent_interval",
                     "FE steps between checks of the implicit contact tangent (refreshed when it outgrows the spring)",
                     &tangent_interval_, 1));
  PetscCall(opts.Real("-contact_tangent_scale",
                      "the implicit contact spring over the lumped contact tangent (>= 2 for body pairs, whose "
                      "consistent tangent is up to twice the lumped one, plus margin for its growth)",
                      &tangent_scale_, 1, 100));
  PetscCall(opts.Choice("-fe_integrator",
                        "saturated run's FE time integrator: auto (explicit where stable at the FE step), explicit "
                        "(central difference, lumped mass, contact at u_{n+1}) or implicit (Newmark, implicit contact)",
                        {"auto", "explicit", "implicit"}, &integrator_choice_));
  PetscCall(opts.Real("-newmark_gamma", "implicit Newmark gamma (beta = (gamma + 1/2)^2/4)", &gamma_, 0.5, 1.0));
  PetscCall(opts.Real("-rayleigh_stiffness",
                      "stiffness-proportional damping b (steps; default 0 with the explicit integrator, 1 with the "
                      "implicit one)",
                      &stiffness_damping_, 0));
  damping_given_ = opts.WasSet("-rayleigh_stiffness");
  PetscCall(scenes::ReadFeltInputs(opts, &felt_));  // SI inputs (a felt): scenes/compression_units.h
  // The fluid mass the moving fibres' links and covered/uncovered nodes change is put back every
  // step by default: left to drift, it stiffened the saturated columns at rest (+20 % at n = 0.456,
  // ~1 % at 0.77; docs/microstructure.md), and the demo's E_b went from +1.4 % over E_static to -0.1 %.
  fluid_.conserve_mass = true;
  PetscCall(lbm::ReadFluidOptions(opts, &fluid_));
  PetscCall(lbm::ReadSteadyOptions(opts, &steady_));
  PetscCall(coupling::ReadCouplingOptions(opts, &coupling_));
  l_fea_given_ = opts.WasSet("-coupling_l_fea");
  PetscCall(opts.Real("-elements_across",
                      "FE elements across a fibre, element size d/N (0: d/-coupling_l_fea, 4 at the default d = 8); "
                      "the saturated run's coupling needs d/N of 1 to 3 lattice spacings",
                      &elements_across_, 0));
  PetscCall(opts.Real("-fe_layer_ratio",
                      "the fibres' axial element length over the section's element size (the swept mesh's layers; "
                      "0.4: bending within 2 % of Timoshenko at 12 across, docs/compression.md)",
                      &layer_ratio_, 0.1, 2));
  PetscCall(coupling::ReadPartitioner(opts, &partitioner_));
  // The contact law in units of its scales (the element size, and the load of one crossing over
  // one element's area); Run scales it once the geometry and the load are known.
  contact::ContactScales scales;
  scales.lattice_dx = 1.0;  // the lubrication's cut-off c and -contact_min_gap: lattice spacings
  scales.default_sc = 0.025;
  scales.default_sigma = 0.005;
  scales.default_amplitude = 0.5;
  PetscCall(contact::ReadContactLaw(opts, scales, &law_));
  PetscCall(opts.Real("-contact_probe_spacing",
                      "largest spacing of the contact probes on the fibre surface, in units of the FE element size "
                      "(0.25: half a lattice spacing at the default element size 2)",
                      &probe_spacing_, 0, 1, true));
  PetscCall(opts.Bool("-contact_implicit",
                      "contact repulsion implicit in the FE step (its tangent in the operator); false: explicit, "
                      "stable only below the critical time step",
                      &implicit_));
  PetscCall(opts.Bool("-contact_predictor",
                      "saturated run: implicit contact evaluated at the velocity predictor u + dt v (no artificial "
                      "dashpot; the dry relaxation always uses u); false: "
                      "at u (the spring's excess over the tangent then damps the motion)",
                      &predictor_));
  // Options of the implicit contact step: the explicit FE step ignores them (ChooseIntegrator says so).
  const std::vector<std::pair<const char *, std::string>> implicit_only = {
      {"-contact_implicit", implicit_ ? "true" : "false"},
      {"-contact_predictor", predictor_ ? "true" : "false"},
      {"-contact_tangent_interval", std::to_string(tangent_interval_)},
      {"-contact_tangent_scale", ctx.summary.Options().value("contact_tangent_scale", nlohmann::json()).dump()}};
  for (const auto &[name, value] : implicit_only)
    if (opts.WasSet(name)) implicit_only_given_.push_back(std::string(name) + " " + value);
  PetscCall(opts.End());
  PetscFunctionReturn(0);
}

// E_f from the compressibility target and a beam estimate of the stack modulus (docs/
// microstructure.md: staggered spans bend, 3 pi (d/s)^5 with Timoshenko's shear term; inline
// stacks are stiffer, taken as d/(2s)), so that M / (rho c_s^2) is about -compressibility.
PetscErrorCode CompressionScene::ChooseStiffness(RunContext &ctx) {
  PetscFunctionBeginUser;
  const auto arr = arrangement_ == 0 ? geom::Arrangement::Inline : geom::Arrangement::Staggered;
  PetscCall(scenes::ColumnGeometryFor(ctx.comm, arr, porosity_, d_, layers_, 0.0, &geom_));
  const double r = geom_.d / geom_.s;
  const double estimate =
      arr == geom::Arrangement::Staggered ? 3 * M_PI * std::pow(r, 5) / (1 + (7 + 6 * nu_) * r * r) : 0.5 * r;
  E_ = compressibility_ * (fluid_.rho0 / 3.0) / estimate;
  sigma0_ = load_ * E_;
  sigmap_ = preload_ * E_;
  mu_ = fluid_.rho0 * fluid_.Viscosity();
  material_ = {E_, nu_, density_ratio_ * fluid_.rho0};
  ctx.summary.Derived("youngs_modulus_lu", E_);
  ctx.summary.Derived("stack_modulus_estimate_over_ef", estimate);
  PetscFunctionReturn(0);
}

// The FE element size: d / -elements_across, or -coupling_l_fea (scenes::ColumnMeshFor). With
// -elements_across the element size becomes the coupling's l_fea, the length the contact law is
// scaled with and the probes' spacing unit, as -coupling_l_fea is without it.
PetscErrorCode CompressionScene::ChooseElementSize(RunContext &ctx) {
  scenes::ColumnMesh mesh;
  PetscFunctionBeginUser;
  PetscCheck(!(l_fea_given_ && elements_across_ > 0), ctx.comm, PETSC_ERR_ARG_INCOMP,
             "-elements_across and -coupling_l_fea both set the FE element size; give only one of them");
  PetscCall(scenes::ColumnMeshFor(ctx.comm, d_, elements_across_, coupling_.l_fea, fluid_mode_ == 0, &mesh));
  coupling_.l_fea = mesh.element;
  ctx.summary.Derived("elements_across", mesh.elements_across);
  ctx.summary.Derived("element_size_lu", mesh.element);
  ctx.summary.Derived("contact_probe_spacing_lu", probe_spacing_ * mesh.element);
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::ContactSetupFor(bool wet, contact::ContactSetup *setup) const {
  PetscFunctionBeginUser;
  setup->law = law_;
  if (wet) {
    setup->law.viscosity = mu_;
  } else {
    setup->law.viscosity = 0;
  }
  setup->planes = {contact::Plane{{0, 0, 1}, 0.0, {0, 0, 0}}};  // the bottom wall
  setup->period = {geom_.s, geom_.s, 0};
  setup->probe_spacing = probe_spacing_ * coupling_.l_fea;  // the element size (ChooseElementSize)
  setup->depth = 0.5;                                       // lattice spacings of interpenetration still found
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::Run(RunContext &ctx) {
  fem::ElasticSolid solid;
  fem::SolidSurface surface;
  PetscFunctionBeginUser;
  // The saturated run writes and reads checkpoints. The stop-signal handlers go in now: a signal
  // during the pre-runs is taken at the saturated run's first step, whose checkpoint holds the
  // pre-runs' results.
  if (fluid_mode_ == 0) {
    ctx.checkpoint.Enable();
    PetscCall(ctx.checkpoint.Begin());
  }
  // SI inputs: the groups the run keeps, then the scales of the stiffness it chooses.
  scenes::FeltGroups groups{load_, preload_, density_ratio_};
  PetscCall(scenes::DeriveFeltGroups(ctx, felt_, &groups));
  load_ = groups.load, preload_ = groups.preload, density_ratio_ = groups.density_ratio;
  PetscCall(ChooseStiffness(ctx));
  PetscCall(scenes::DeriveFeltScales(ctx, felt_, geom_.d, E_, mu_, fluid_.rho0, &felt_scales_));
  PetscCall(ChooseElementSize(ctx));
  // The contact law's stress scale: one crossing's load over one element's area, under the preload
  // if there is one (so that the law stays the same whatever load increment follows), else the load.
  law_.sc *= coupling_.l_fea;
  law_.sigma *= coupling_.l_fea;
  law_.amplitude *= CrossingTraction(sigmap_ > 0 ? sigmap_ : sigma0_);
  // 1. The column: the onset gap between layers, the mesh, the symmetry conditions.
  geom_.gap = law_.sc;
  ctx.summary.Derived("spacing_lu", geom_.s);
  ctx.summary.Derived("porosity", geom_.porosity);
  ctx.summary.Derived("sigma0", sigma0_);
  ctx.summary.Derived("viscosity", mu_);
  ctx.summary.Derived("rho_s", material_.rho);
  ctx.summary.Derived("rho_f", fluid_.rho0);
  ctx.summary.Derived("contact_sc_lu", law_.sc);
  ctx.summary.Derived("contact_sigma_lu", law_.sigma);
  ctx.summary.Derived("contact_amplitude_lu", law_.amplitude);
  {
    ScopedTimer t(ctx.timers, Module::Setup);
    PetscCall(scenes::BuildColumnSolid(ctx.comm, geom_, material_, coupling_.l_fea, layer_ratio_,
                                       ctx.Path("column.msh"), partitioner_, &solid));
    PetscCall(surface.Build(solid));
  }
  ctx.summary.Derived("fe_dofs", (long long)solid.NumGlobalDofs());
  ctx.summary.Figure("porosity", geom_.porosity);
  ctx.summary.Reference("porosity", porosity_);
  PetscCheck(
      plate_ == 0 || fluid_mode_ == 0, ctx.comm, PETSC_ERR_ARG_INCOMP,
      "-plate %s needs the saturated run: the dry stack is loaded on its top layer; drop -plate or use -fluid lbm",
      plate_ == 1 ? "permeable" : "impermeable");
  // 2. The dry static compression (E_static) and the permeability of the undeformed stack; a
  // restart takes their results from the checkpoint.
  CheckpointState preruns([this](CheckpointWriter &w) { return SavePreRuns(w); },
                          [this, &ctx](CheckpointReader &r) { return LoadPreRuns(ctx, r); });
  const bool restart = fluid_mode_ == 0 && ctx.checkpoint.Restarting();
  if (restart)
    PetscCall(ctx.checkpoint.Restore({&preruns}));
  else
    PetscCall(DryRun(ctx, solid, surface));
  ctx.summary.Derived("column_height", height_);
  ctx.summary.Derived("preload", sigmap_);
  ctx.summary.Derived("m_static", m_static_);
  ctx.summary.Figure("estatic_over_ef", m_static_ / E_);
  if (fluid_mode_ == 1) {
    PetscCall(ReportSI(ctx, nlohmann::json::object()));
    PetscCall(VecDestroy(&preload_u_));
    PetscCall(ctx.CheckOptionsUsed());
    PetscFunctionReturn(0);
  }
  // Only the saturated column needs the stack soft against the fluid (a dry run has none).
  PetscCheck(m_static_ < 0.1 * fluid_.rho0 / 3, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
             "the stack's static modulus %.3g (lattice) is %.2f of the fluid's bulk modulus 1/3: the incompressible "
             "poroelastic theory needs << 1; lower -compressibility (now %g)",
             m_static_, m_static_ * 3 / fluid_.rho0, compressibility_);
  if (permeability_ > 0)
    k_ = permeability_ * geom_.d * geom_.d;
  else if (!restart)
    PetscCall(PermeabilityRun(ctx));
  ctx.summary.Derived("k_permeability", k_);
  ctx.summary.Figure("k_over_d2", k_ / (geom_.d * geom_.d));
  if (!restart) {
    const auto &root = ctx.summary.Root();
    for (const char *key : {"figures", "derived", "extra", "references"})
      if (root.contains(key)) preruns_[key] = root[key];
  }
  // 3. The saturated column, then the fit and the prediction.
  PetscCall(WetRun(ctx, solid, surface, preruns));
  PetscCall(VecDestroy(&preload_u_));
  if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
  if (plate_ == 2) {
    // Sealed top and bottom: no drainage, so the drained consolidation theory has nothing to fit.
    PetscCall(PetscPrintf(ctx.comm, "compression: impermeable plate, undrained column: no consolidation fit\n"));
    PetscFunctionReturn(0);
  }
  PetscCall(Analyse(ctx));
  PetscFunctionReturn(0);
}

// The dry relaxation's pseudo-time (the rest state does not depend on the mass or the damping).
// The column's lowest mode for the dry relaxations' damping: a fixed-free column of the beam
// estimate's modulus M_est (= -compressibility rho_f c_s^2, ChooseStiffness) and density
// rho_s (1 - n), omega_1 = (pi / 2H) sqrt(M_est / (rho_s (1 - n))).
double CompressionScene::DryLowestMode() const {
  const double m_est = compressibility_ * fluid_.rho0 / 3.0, rho = material_.rho * (1 - geom_.porosity);
  return M_PI / (2 * geom_.Height()) * std::sqrt(m_est / rho);
}

// One crossing's load over one element's area at the column stress `stress`: the contact law's
// stress scale and the traction its stiffness estimates take.
double CompressionScene::CrossingTraction(double stress) const {
  return stress * geom_.s * geom_.s / (coupling_.l_fea * coupling_.l_fea);
}

// mode: the step -dry_step / omega_1 (DryLowestMode) and a critical mass damping 2 omega_1; Newmark
// gamma = 1 (beta = 9/16) damps the modes the large step does not resolve (spectral radius 1/3 for
// omega dt >> 1), which trapezoidal Newmark leaves ringing. legacy: unit steps of a solid of the
// fluid's density (dt = sqrt(rho_s/rho_f)), damping -dry_damping per step, -newmark_gamma: ~4000
// steps.
PetscErrorCode CompressionScene::DryPseudoTime(RunContext &ctx, fem::NewmarkParameters *np) const {
  PetscFunctionBeginUser;
  if (dry_relaxation_ == 2) {
    np->dt = std::sqrt(density_ratio_);
    np->gamma = gamma_;
    np->rayleigh_mass = dry_damping_ / np->dt;
  } else {
    const double omega = DryLowestMode();
    np->dt = dry_step_ / omega;
    np->gamma = 1.0;
    np->rayleigh_mass = 2 * omega;
    ctx.summary.Derived("dry_lowest_mode_estimate", omega);
  }
  np->beta = 0.25 * (np->gamma + 0.5) * (np->gamma + 0.5);
  ctx.summary.Derived("dry_pseudo_dt", np->dt);
  PetscFunctionReturn(0);
}

// -dry_relaxation explicit: dynamic relaxation with the central difference and the
// lumped mass of the real solid at 0.8 of the critical step of the elastic and the contact stiffness
// together (the contact's taken at twice the crossings' load, for the overshoot of a suddenly
// applied load), with the mass damping 2 omega_1 of the lowest-mode estimate (DryLowestMode). Modes
// above it decay as e^{-omega_1 t}; the estimate's modulus is about twice the stack's tangent, which
// overdamps the true lowest mode and sets the step count (docs/compression.md). A step costs one
// product with K and one contact evaluation instead of a solve with the factored tangent.
PetscErrorCode CompressionScene::DryExplicitStep(RunContext &ctx, fem::ElasticSolid &solid,
                                                 contact::SolidContact &contact, double stress,
                                                 fem::NewmarkParameters *np) const {
  double m_a;
  PetscReal omega_el;
  PetscFunctionBeginUser;
  const double omega_1 = DryLowestMode();
  ctx.summary.Derived("dry_lowest_mode_estimate", omega_1);
  PetscCall(contact.MinMassPerArea(solid.LumpedMass(), &m_a));
  const double traction = CrossingTraction(2 * stress);
  const double dt_contact =
      contact::CriticalTimeStep(contact.Geometry().Parameters().law, m_a, traction, contact.MaxCurvatureSum());
  PetscCall(fem::EstimateMaxFrequency(solid, &omega_el));
  *np = fem::NewmarkParameters{};
  np->dt = 0.8 * contact::CombinedCriticalStep(omega_el, 0.0, dt_contact);
  np->beta = 0;
  np->gamma = 0.5;
  np->rayleigh_mass = dry_relaxation_ >= 3 ? 0.0 : 2 * omega_1;  // adaptive: scenes::AdaptiveDamping's
  ctx.summary.Derived("dry_pseudo_dt", np->dt);
  PetscFunctionReturn(0);
}

// The explicit dry relaxation's guard: a quasi-static relaxation moves the solid by far less than
// a lattice spacing a step, so a node faster than 0.1 lu a step means the central difference (or
// its contact spring) has gone unstable: stop with the step and the option to change, before the
// diverging surface reaches the contact search.
PetscErrorCode CompressionScene::CheckDryExplicitSpeed(RunContext &ctx, fem::TimeIntegrator &integrator,
                                                       PetscInt step) const {
  PetscReal vmax;
  PetscFunctionBeginUser;
  PetscCall(VecNorm(integrator.Velocity(), NORM_INFINITY, &vmax));
  const double dt = integrator.Parameters().dt;
  PetscCheck(
      std::isfinite(vmax) && vmax * dt < 0.1, ctx.comm, PETSC_ERR_NOT_CONVERGED,
      "compression: the explicit dry relaxation went unstable at step %" PetscInt_FMT
      " (a node moved %.3g lu in one step of %.3g); use -dry_relaxation statics (the default) or mode (implicit)",
      step, (double)(vmax * dt), dt);
  PetscFunctionReturn(0);
}

// -dry_relaxation statics: near rest, the static equilibrium K u = F + F_c(u) directly from the
// relaxation's state (contact::ContactStatics: the fixed point of the spring K + D, D twice the
// lumped contact tangent, one Cholesky factor, Anderson mixing), which from there converges in a few tens of iterations
// where the relaxation would take thousands of steps. (From the unloaded stack it does not: the contact sets still
// switch.) `solved`: its equilibrium is in `u`; else the surface is back at the relaxation's.
PetscErrorCode CompressionScene::DryStatics(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                            contact::SolidContact &contact, PetscInt step, Vec F, Vec start, Vec u,
                                            bool *solved) const {
  contact::ContactStatics statics;
  contact::StaticsReport report;
  Vec x;
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCall(VecDuplicate(start, &x));
  PetscCall(VecCopy(start, x));
  PetscCall(statics.Setup(solid, surface, contact, statics_));
  PetscCall(statics.Solve(F, x, &report));
  // An equilibrium with the fibres apart (a solve that went astray passes them through each other).
  *solved = report.converged && report.residual <= kDryStaticsResidual && contact.Totals().min_gap > 0;
  PetscCall(PetscPrintf(ctx.comm,
                        "compression: dry statics from step %" PetscInt_FMT ": %" PetscInt_FMT
                        " iterations, %" PetscInt_FMT " factorisations, last change %.3g, residual %.3g (%.3g s)%s\n",
                        step, report.iterations, report.factorizations, (double)report.change, (double)report.residual,
                        MPI_Wtime() - t0, *solved ? "" : ": not converged, the relaxation goes on"));
  ctx.summary.Derived("dry_statics_iterations", (double)report.iterations);
  ctx.summary.Derived("dry_statics_residual", (double)report.residual);
  if (*solved)
    PetscCall(VecCopy(x, u));
  else
    PetscCall(surface.Update(start, nullptr));
  PetscCall(VecDestroy(&x));
  PetscFunctionReturn(0);
}

// The distance still to go of an iteration that converges geometrically, from its last moves
// (largest layer displacement change per step): m_n rho / (1 - rho), rho the mean decay factor of
// the moves over the last 10 steps. Infinite while it is not yet decaying (or before 20 steps).
static double RestEstimate(const std::vector<double> &moves) {
  const size_t n = moves.size(), span = 10;
  if (n < 20 || moves[n - 1 - span] <= 0) return INFINITY;
  const double rho = std::pow(moves[n - 1] / moves[n - 1 - span], 1.0 / span);
  return rho < 1 ? moves[n - 1] * rho / (1 - rho) : INFINITY;
}

// The rest test on the layers' displacements `uz` sampled every few steps: legacy, the top layer
// moved less than 1e-6 of itself since the last sample (after 200 steps); else the distance still to
// go (RestEstimate of the largest layer's moves) is below `rtol` of the top layer's displacement.
struct RestTest {
  bool legacy;
  std::vector<double> previous, moves;
  double change = 0;
  bool Sample(const std::vector<double> &uz, PetscInt step, double rtol) {
    change = 0;
    for (size_t k = legacy ? uz.size() - 1 : 0; k < uz.size(); ++k)
      change = std::fmax(change, std::fabs(uz[k] - previous[k]));
    previous = uz;
    if (legacy) return step > 200 && change <= 1e-6 * std::fabs(uz.back());
    moves.push_back(change);
    return ToGo() <= rtol * std::fabs(uz.back());
  }
  double ToGo() const { return legacy ? INFINITY : RestEstimate(moves); }
};

// The dry stack under the same load and contact law, to rest: damped Newmark in pseudo-time
// (DryPseudoTime) with the contact implicit, until it stops moving: with -dry_relaxation mode, when
// the distance still to go (RestEstimate of the layers' moves) is below -dry_rtol of the top
// layer's displacement; legacy, when the top layer moves less than 1e-6 of itself over 100 steps
// (at its decay of ~0.25 % a step, ~4.5e-6 still to go). Each step is a fixed-point iteration of
// the contact spring against the true tangent, which sets the step count more than the step does
// (docs/compression.md). explicit and adaptive: the central difference (DryExplicitStep), adaptive
// with scenes::AdaptiveDamping. (ContactStatics, the fixed-point solve the hertz scene uses, stalls
// from the unloaded stack: the faceted crossings of coarse fibres switch their contact sets between
// iterations, which damped dynamics rides through; near rest it converges, which statics uses:
// DryStatics once the rest test's distance still to go is below -dry_switch_rtol, or at once when
// `from_rest`, the start being the preload's rest state.) `u` holds the start and returns the rest
// state.
PetscErrorCode CompressionScene::Relax(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                       double stress, Vec u, std::vector<double> *uz, bool from_rest) {
  contact::SolidContact contact;
  contact::ContactSetup setup;
  contact::ImplicitContact implicit;
  std::unique_ptr<fem::TimeIntegrator> integrator;
  Vec F;
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCall(ContactSetupFor(false, &setup));
  PetscCall(contact.Setup(surface, setup, [](PetscInt tag) { return tag >= 1001 && tag < 2000; }));
  PetscCall(solid.CreateVector(&F));
  PetscCall(scenes::AddColumnLoad(solid, geom_, stress, F));
  if (dry_relaxation_ == 4 && from_rest) {  // the increment: the preload's rest state is near enough
    bool done = false;
    PetscCall(DryStatics(ctx, solid, surface, contact, 0, F, u, u, &done));
    if (done) {
      PetscCall(scenes::LayerDisplacements(solid, geom_, u, uz));
      PetscCall(ReportRest(ctx, contact, stress, uz->back(), 0, MPI_Wtime() - t0, 0));
      PetscCall(VecDestroy(&F));
      PetscFunctionReturn(0);
    }
  }
  fem::NewmarkParameters np;
  const bool legacy = dry_relaxation_ == 2, adaptive = dry_relaxation_ >= 3, dynamic = dry_relaxation_ == 1 || adaptive;
  bool solved = false;
  int statics_tries = dry_relaxation_ == 4 ? 3 : 0;  // at -dry_switch_rtol, then 10x and 100x nearer rest
  double switch_rtol = dry_switch_rtol_;
  const PetscInt max_steps = dry_max_steps_ > 0 ? dry_max_steps_ : dynamic ? 200000 : 20000;
  if (dynamic)
    PetscCall(DryExplicitStep(ctx, solid, contact, stress, &np));
  else
    PetscCall(DryPseudoTime(ctx, &np));
  PetscCall(fem::CreateIntegrator(solid, np, F, &integrator));
  PetscCall(integrator->Initialize(u, nullptr));
  PetscCall(surface.Update(*integrator));
  contact::ExplicitContact explicit_contact;
  scenes::AdaptiveDamping damping;
  if (adaptive) PetscCall(damping.Setup(solid, *integrator, DryLowestMode()));
  if (dynamic) {
    PetscCall(explicit_contact.Setup(solid, *integrator, contact));
  } else {
    PetscCall(
        implicit.Setup(solid, *integrator, contact, tangent_interval_, legacy ? tangent_scale_ : dry_tangent_scale_));
    // At u_n, not the predictor: the dry relaxation is pseudo-time, and the spring's dashpot helps it
    // to rest (with the predictor a staggered n = 0.75, d = 4 stack did not come to rest in 20000 steps).
    implicit.SetPredictor(false);
  }
  // The explicit steps are small: the moves are sampled every 50 (their decay is then measurable).
  const PetscInt every = legacy ? 100 : dynamic ? 50 : 1;
  RestTest test{legacy, std::vector<double>(geom_.layers, 0.0), {}};
  PetscInt step = 0;
  bool rest = false;
  for (step = 1; step <= max_steps && !rest && !solved; ++step) {
    if (dynamic)
      PetscCall(explicit_contact.BeforeStep());
    else
      PetscCall(implicit.BeforeStep());
    if (adaptive) PetscCall(damping.AddDampingForce());
    PetscCall(integrator->Step());
    if (!dynamic) PetscCall(surface.Update(*integrator));
    if (dynamic) PetscCall(CheckDryExplicitSpeed(ctx, *integrator, step));
    if (step % every) continue;
    if (adaptive) PetscCall(damping.Sample());
    PetscCall(scenes::LayerDisplacements(solid, geom_, integrator->Displacement(), uz));
    PetscCheck(std::isfinite(uz->back()), ctx.comm, PETSC_ERR_FP,
               "compression: the dry relaxation diverged at step %" PetscInt_FMT "; raise -contact_sigma", step);
    rest = test.Sample(*uz, step, dry_rtol_);
    if (statics_tries > 0 && test.ToGo() <= switch_rtol * std::fabs(uz->back())) {
      --statics_tries;  // if it fails, the relaxation goes on from where it was
      switch_rtol *= 0.1;
      PetscCall(DryStatics(ctx, solid, surface, contact, step, F, integrator->Displacement(), u, &solved));
      if (solved) PetscCall(scenes::LayerDisplacements(solid, geom_, u, uz));
    }
    if (dry_monitor_)
      PetscCall(
          PetscPrintf(ctx.comm,
                      "  dry %" PetscInt_FMT ": top layer %.10g, move %.3e, still to go %.3e, damping omega %.4g, "
                      "max traction %.4g (%.3g of the explicit step's)\n",
                      step, uz->back(), test.change, test.ToGo(), adaptive ? damping.Omega() : np.rayleigh_mass / 2,
                      contact.Totals().max_traction, contact.Totals().max_traction / CrossingTraction(2 * stress)));
  }
  PetscCheck(rest || solved, ctx.comm, PETSC_ERR_NOT_CONVERGED,
             "compression: the dry stack did not come to rest in %" PetscInt_FMT
             " steps (top layer still moving); raise -dry_max_steps, or -dry_damping with -dry_relaxation legacy",
             max_steps);
  if (!solved) PetscCall(VecCopy(integrator->Displacement(), u));
  PetscCall(ReportRest(ctx, contact, stress, uz->back(), step - 1, MPI_Wtime() - t0, implicit.Refreshes()));
  if (adaptive) ctx.summary.Derived("dry_damping_omega", damping.Omega());
  PetscCall(VecDestroy(&F));
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::ReportRest(RunContext &ctx, contact::SolidContact &contact, double stress, double top,
                                            PetscInt steps, double seconds, PetscInt refreshes) const {
  PetscFunctionBeginUser;
  PetscCall(PetscPrintf(
      ctx.comm,
      "compression: dry stack at rest under sigma/E_f = %.4g: top layer %.6g, %" PetscInt_FMT
      " steps (%.3g s, %" PetscInt_FMT " tangent refreshes), smallest gap %.3g, %" PetscInt_FMT " probes in contact\n",
      stress / E_, top, steps, seconds, refreshes, contact.Totals().min_gap, contact.Totals().active));
  ctx.summary.Derived("dry_min_gap", contact.Totals().min_gap);
  PetscFunctionReturn(0);
}

// The dry stack at rest under the preload (the wet run's start), then under the preload plus the
// load: E_static is the modulus of the increment, sigma0 over the strain it adds (with no preload,
// the secant modulus). Skipped parts: the preload when there is none, the loaded state when
// -static_modulus gives E_static.
PetscErrorCode CompressionScene::DryRun(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface) {
  std::vector<double> uz(geom_.layers, 0.0);
  Vec u;
  PetscFunctionBeginUser;
  ScopedTimer t(ctx.timers, Module::Contact);
  PetscCall(solid.CreateVector(&u));
  preload_uz_.assign(geom_.layers, 0.0);
  if (sigmap_ > 0) {
    PetscCall(Relax(ctx, solid, surface, sigmap_, u, &preload_uz_));
    PetscCall(VecDuplicate(u, &preload_u_));
    PetscCall(VecCopy(u, preload_u_));
    ctx.summary.Extra("preload_layer_displacements", preload_uz_);
    ctx.summary.Figure("preload_strain", -preload_uz_.back() / geom_.Height());
  }
  height_ = geom_.Height() + preload_uz_.back();
  if (static_modulus_ > 0) {
    m_static_ = static_modulus_ * E_;
  } else {
    PetscCall(Relax(ctx, solid, surface, sigmap_ + sigma0_, u, &uz, sigmap_ > 0));
    PetscCall(ReportDryStrain(ctx, uz));
    PetscCall(fem::WriteSolidFields(solid, u, ctx.output_dir, "dry", 0, 0.0));
  }
  PetscCall(VecDestroy(&u));
  PetscFunctionReturn(0);
}

// E_static from the dry rest states; with a preload also the total strain's secant modulus and the
// local exponent m of strain ~ stress^m (1: linear; 2/3: Hertz contacts alone). Refuses strains
// beyond the small-strain range of the linear FE.
PetscErrorCode CompressionScene::ReportDryStrain(RunContext &ctx, const std::vector<double> &uz) {
  PetscFunctionBeginUser;
  const double strain = -(uz.back() - preload_uz_.back()) / height_, total = -uz.back() / geom_.Height();
  PetscCheck(total < kMaxStrain, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
             "compression: the dry stack's strain %.3g under sigma/E_f = %g exceeds %g, beyond the small-strain range "
             "of linear elasticity; lower -load or -preload",
             total, (sigmap_ + sigma0_) / E_, kMaxStrain);
  m_static_ = sigma0_ / strain;
  ctx.summary.Extra("dry_layer_displacements", uz);
  ctx.summary.Figure("static_strain", strain);
  if (sigmap_ > 0) {
    const double ep = -preload_uz_.back() / geom_.Height();
    ctx.summary.Figure("esecant_over_ef", (sigmap_ + sigma0_) / (total * E_));
    ctx.summary.Figure("static_exponent", std::log(total / ep) / std::log((sigmap_ + sigma0_) / sigmap_));
  }
  PetscCall(PetscPrintf(ctx.comm, "compression: dry strain %.4g for sigma0/E_f = %g%s: E_static/E_f = %.4g\n", strain,
                        load_, sigmap_ > 0 ? " on the preload" : "", m_static_ / E_));
  PetscFunctionReturn(0);
}

// Through-plane permeability of the undeformed stack: fibre-cell's periodic unit cell (rigid
// analytic cylinders, layer pitch d), body-force driven Stokes flow, K = mu U / G.
PetscErrorCode CompressionScene::PermeabilityRun(RunContext &ctx) {
  std::unique_ptr<geom::Assembly> cell;
  lbm::CellFlowSetup setup;
  lbm::CellFlowResult res;
  PetscFunctionBeginUser;
  const double height = geom::StackPeriodLayers(geom_.arrangement) * geom_.d;
  PetscCheck(std::fabs(height - std::round(height)) < 1e-9, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-diameter_lu %g: the permeability cell (%d d) is not a whole number of nodes; give -permeability or a d "
             "with %d d whole",
             geom_.d, geom::StackPeriodLayers(geom_.arrangement), geom::StackPeriodLayers(geom_.arrangement));
  PetscCall(geom::BuildStackUnitCell(ctx.comm, geom_.d, geom_.s, geom_.arrangement, &cell));
  setup.n[0] = setup.n[1] = (PetscInt)geom_.s;
  setup.n[2] = (PetscInt)std::lround(height);
  setup.axis = 2;
  setup.drive = lbm::Drive::BodyForce;
  setup.fluid = fluid_;
  setup.steady = steady_;
  setup.gradient = mu_ * 1e-3 / (0.02 * geom_.d * geom_.d);  // U near 1e-3 for K ~ 0.02 d^2
  setup.expected_velocity = 1e-3;
  setup.output_dir = ctx.output_dir;
  setup.name = "permeability";
  setup.progress_interval = ctx.progress_interval;
  PetscCall(lbm::RunCellFlow(
      ctx.comm, ctx.timers, *cell, setup, [&] { return ctx.CheckOptionsUsed(); }, &res));
  k_ = mu_ * res.velocity / setup.gradient;
  PetscCall(PetscPrintf(ctx.comm,
                        "compression: permeability K/d^2 = %.4g (through the layers, %" PetscInt_FMT " steps)\n",
                        k_ / (geom_.d * geom_.d), res.steady.steps));
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::CheckContactTimeStep(RunContext &ctx, contact::SolidContact &contact,
                                                      fem::ElasticSolid &solid, contact::ContactLaw *law,
                                                      double *dt_crit_out) {
  double m_a;
  PetscFunctionBeginUser;
  // At the wet run's start state (a restart takes the checkpointed run's value).
  if (mass_per_area_ <= 0) PetscCall(contact.MinMassPerArea(solid.LumpedMass(), &mass_per_area_));
  m_a = mass_per_area_;
  const double dt = coupling_.lb_steps_per_fe;
  // The lubrication dashpot is capped at half its explicit limit (law.h).
  law->max_lubrication = m_a / dt;
  contact.Geometry().SetLaw(*law);
  const double traction = contact_traction_;
  const double dt_crit = contact::CriticalTimeStep(*law, m_a, traction, contact.MaxCurvatureSum());
  *dt_crit_out = dt_crit;
  ctx.summary.Derived("contact_critical_dt", dt_crit);
  ctx.summary.Derived("contact_mass_per_area", m_a);
  PetscCall(PetscPrintf(ctx.comm,
                        "compression: explicit contact stable time step %.3g (FE step %g, mass per area %.3g)\n",
                        dt_crit, dt, m_a));
  PetscCheck(
      implicit_ || dt < dt_crit, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
      "the explicit contact repulsion is too stiff for the time step: stable for dt < %.3g (2 sqrt(m_a/k), m_a = "
      "%.3g, k = (A + p)/sigma = %.3g) but the FE step is %g; raise -contact_sigma, lower -contact_amplitude or "
      "use -contact_implicit",
      dt_crit, m_a, (law->amplitude + traction) / law->sigma, dt);
  PetscFunctionReturn(0);
}

// The saturated run's FE integrator. The Newmark system at the LB time step is dominated by its
// mass, so an implicit step buys nothing in stability that the LB step needs, and its solve (a
// Cholesky factor as large as the lattice) cost ten LB steps. The central difference with the lumped
// mass costs one product with K per step; it is chosen (auto) when the step is below 0.8 of the
// critical step of the elastic and the contact stiffness together, the contact then evaluated at
// u_{n+1} (contact/explicit_contact.h).
PetscErrorCode CompressionScene::ChooseIntegrator(RunContext &ctx, fem::ElasticSolid &solid, double dt_contact,
                                                  fem::NewmarkParameters *np) {
  PetscFunctionBeginUser;
  np->dt = (double)coupling_.lb_steps_per_fe;
  const double b_explicit = damping_given_ ? stiffness_damping_ : 0.0,
               b_implicit = damping_given_ ? stiffness_damping_ : 1.0;
  double dt_crit = 0;
  if (integrator_choice_ != 2) {
    PetscReal omega;
    PetscCall(fem::EstimateMaxFrequency(solid, &omega));
    dt_crit = contact::CombinedCriticalStep(omega, b_explicit, dt_contact);
    ctx.summary.Derived("fe_omega_max", omega);
    ctx.summary.Derived("explicit_critical_dt", dt_crit);
    PetscCheck(integrator_choice_ != 1 || np->dt < dt_crit, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
               "-fe_integrator explicit: the FE step %g is beyond the explicit critical step %.3g (elastic omega_max "
               "%.3g, contact %.3g, stiffness damping %g); use -fe_integrator implicit (or auto), lower "
               "-rayleigh_stiffness or -coupling_lb_steps_per_fe",
               np->dt, dt_crit, (double)omega, dt_contact, b_explicit);
  }
  explicit_fe_ = integrator_choice_ == 1 || (integrator_choice_ == 0 && np->dt <= 0.8 * dt_crit);
  if (explicit_fe_) {
    np->beta = 0;
    np->gamma = 0.5;
    np->rayleigh_stiffness = b_explicit;
  } else {
    np->rayleigh_stiffness = b_implicit;
    np->gamma = gamma_;
    np->beta = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
  }
  ctx.summary.Derived("fe_integrator", explicit_fe_ ? "explicit" : "implicit");
  PetscCall(PetscPrintf(ctx.comm, "compression: FE integrator %s (FE step %g, explicit critical step %.3g)\n",
                        explicit_fe_ ? "explicit (central difference)" : "implicit (Newmark)", np->dt, dt_crit));
  for (const std::string &given : explicit_fe_ ? implicit_only_given_ : std::vector<std::string>()) {
    const bool dry = given.rfind("-contact_tangent", 0) == 0;  // the dry relaxation's contact is implicit
    const std::string w = given + " given -> used: ignored with the explicit step" +
                          (dry ? " (the dry relaxation's contact uses it)" : "") + ", use -fe_integrator implicit";
    PetscCall(PetscPrintf(ctx.comm, "lbfe: warning: %s\n", w.c_str()));
    ctx.summary.Root()["warnings"].push_back(w);
  }
  PetscFunctionReturn(0);
}

// The saturated run: its length, loads, contact and FE integrator, the fluid, the coupling (from a
// checkpoint on -restart), then the consolidation loop and its outputs.
PetscErrorCode CompressionScene::WetRun(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                        Checkpointable &preruns) {
  WetParts w;
  PetscFunctionBeginUser;
  PetscCall(PlanWetRun(ctx, &w));
  PetscCall(SetupWetLoads(solid, &w));
  PetscCall(SetupWetSolid(ctx, solid, surface, &w));
  PetscCall(SetupWetFluid(ctx, solid, surface, &w));
  WetCheckpoint cp(
      solid, w, preruns, [this](CheckpointWriter &wr) { return SaveLoop(wr); },
      [this](CheckpointReader &r) { return LoadLoop(r); }, explicit_fe_);
  PetscCall(StartCoupling(ctx, solid, surface, cp, &w));
  PetscCall(ctx.CheckOptionsUsed());
  PetscCall(Consolidate(ctx, solid, cp, &w));
  if (plate_) PetscCall(ReportPlate(ctx, w.plate, solid, w.integrator->Displacement()));
  if (ctx.checkpoint.Interrupted()) PetscFunctionReturn(0);
  {
    ScopedTimer t(ctx.timers, Module::IO);
    PetscCall(
        fem::WriteSolidFields(solid, w.integrator->Displacement(), ctx.output_dir, "column", steps_, (double)steps_));
  }
  PetscFunctionReturn(0);
}

// The run length from the consolidation time H^2/c_v, c_v = K M / mu, and the ramp's.
PetscErrorCode CompressionScene::PlanWetRun(RunContext &ctx, WetParts *w) {
  PetscFunctionBeginUser;
  const double H = height_, tc = H * H * mu_ / (k_ * m_static_);
  steps_ = (PetscInt)std::ceil(run_time_ * tc);
  ctx.summary.Derived("consolidation_time_estimate_lu", tc);
  ctx.summary.Derived("steps", (long long)steps_);
  PetscCheck(steps_ <= max_steps_, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
             "the saturated run needs %" PetscInt_FMT
             " steps (%.3g consolidation times of %.4g steps) > -max_steps %" PetscInt_FMT
             "; shorten -run_time, raise -compressibility or -max_steps",
             steps_, run_time_, tc, max_steps_);
  w->ramp_steps = history_ == 1 ? ramp_time_ * tc : 0.0;
  ctx.summary.Derived("ramp_time", w->ramp_steps);
  ctx.summary.Derived("load_start_time", 0.0);
  w->plate_load = history_ == 0 ? sigma0_ * geom_.s * geom_.s : 0.0;
  PetscFunctionReturn(0);
}

// The fibres' loads: the preload, the increment (full_load, ramped in by LoadAt) and their sum at
// the start. With a top plate the plate carries the increment; the fibres keep the preload.
PetscErrorCode CompressionScene::SetupWetLoads(fem::ElasticSolid &solid, WetParts *w) {
  PetscFunctionBeginUser;
  PetscCall(solid.CreateVector(&w->full_load));
  PetscCall(solid.CreateVector(&w->load));
  PetscCall(solid.CreateVector(&w->preload));
  PetscCall(scenes::AddColumnLoad(solid, geom_, sigma0_, w->full_load));
  if (sigmap_ > 0) PetscCall(scenes::AddColumnLoad(solid, geom_, sigmap_, w->preload));
  w->on_fibre = plate_ ? 0.0 : 1.0;
  w->z_plate = height_ + law_.sc;
  PetscCall(VecWAXPY(w->load, w->on_fibre * (history_ == 0 ? 1.0 : 0.0), w->full_load, w->preload));
  PetscFunctionReturn(0);
}

// The contact (with the plate's plane), its stable step, and the FE integrator that goes with it.
PetscErrorCode CompressionScene::SetupWetSolid(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                               WetParts *w) {
  PetscFunctionBeginUser;
  PetscCall(ContactSetupFor(true, &w->csetup));
  if (plate_) w->csetup.planes.push_back(contact::Plane{{0, 0, -1}, -w->z_plate, {0, 0, 0}});
  PetscCall(w->contact.Setup(surface, w->csetup, [](PetscInt tag) { return tag >= 1001 && tag < 2000; }));
  contact_traction_ = CrossingTraction(sigmap_ + sigma0_);
  ctx.summary.Derived("contact_traction_lu", contact_traction_);
  contact::ContactLaw wet_law = w->csetup.law;
  double dt_contact = 0;
  PetscCall(CheckContactTimeStep(ctx, w->contact, solid, &wet_law, &dt_contact));
  fem::NewmarkParameters np;
  PetscCall(ChooseIntegrator(ctx, solid, dt_contact, &np));
  ScopedTimer t(ctx.timers, Module::Setup);
  PetscCall(fem::CreateIntegrator(solid, np, w->load, &w->integrator));
  PetscFunctionReturn(0);
}

// The fluid: periodic across, walls below (the impermeable bottom) and above the free fluid (or the
// impermeable plate); the solid at its preloaded start.
PetscErrorCode CompressionScene::SetupWetFluid(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                               WetParts *w) {
  PetscFunctionBeginUser;
  const PetscInt nz = (PetscInt)std::ceil(plate_ == 2 ? w->z_plate : height_ + margin_ * geom_.d);
  w->n[0] = w->n[1] = (PetscInt)geom_.s;
  w->n[2] = nz;
  const bool periodic[3] = {true, true, false};
  ctx.summary.Derived("lattice", std::vector<PetscInt>{w->n[0], w->n[1], w->n[2]});
  ScopedTimer t(ctx.timers, Module::Setup);
  // With a plate the pore pressure is read against rho0 (a sealed column has no reservoir): the
  // fluid's mass must stay that of its start, less what an impermeable plate's motion displaces,
  // or it drifts (conserve_mass puts it back).
  lbm::FluidParams fp = fluid_;
  fp.conserve_mass = fp.conserve_mass || plate_ != 0;
  PetscCall(w->lf.Setup(ctx.comm, w->n, periodic, fp));
  const double zero[3] = {0, 0, 0};
  PetscCall(w->lf.Initialise(fluid_.rho0, zero));
  PetscCall(PreloadedStart(solid, surface, w->contact, *w->integrator));
  PetscFunctionReturn(0);
}

// The coupling from the solid's surface, the plate, the contact the FE step calls before each step.
// A restart puts the solid where the checkpoint left it before the coupling starts from its
// surface, then the populations, the implicit contact's spring and the loop's state over that.
PetscErrorCode CompressionScene::StartCoupling(RunContext &ctx, fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                               WetCheckpoint &cp, WetParts *w) {
  PetscFunctionBeginUser;
  PetscCheck(!(plate_ && ctx.checkpoint.Restarting()), ctx.comm, PETSC_ERR_SUP,
             "-restart with -plate: the plate's position and velocity are not checkpointed; run it again without "
             "-restart");
  if (ctx.checkpoint.Restarting()) {
    PetscCall(ctx.checkpoint.Restore({&cp.solid, &cp.loop}));
    PetscCall(surface.Update(*w->integrator));
  }
  coupling::MeshPlacement place;
  place.wetted = [](PetscInt tag) { return tag >= 1001 && tag < 2000; };
  {
    ScopedTimer t(ctx.timers, Module::Setup);
    PetscCall(w->coupled.Setup(w->lf, {true, true, false}, surface, *w->integrator, place, coupling_, ctx.timers));
  }
  if (plate_) PetscCall(SetupPlate(ctx, w->z_plate, w->csetup, &w->plate));
  if (explicit_fe_) {
    PetscCall(w->explicit_contact.Setup(solid, *w->integrator, w->contact));
  } else {
    PetscCall(w->implicit.Setup(solid, *w->integrator, w->contact, tangent_interval_, tangent_scale_));
    w->implicit.SetPredictor(predictor_);
  }
  if (ctx.checkpoint.Restarting()) {
    std::vector<Checkpointable *> rest = {&cp.coupling, &cp.fluid};
    if (!explicit_fe_) rest.push_back(&cp.contact);
    PetscCall(ctx.checkpoint.Restore(rest));
  }
  w->coupled.BeforeSolidStep([this, &ctx, w]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    ScopedTimer t(ctx.timers, Module::Contact);
    PetscCall(w->plate.Step((double)coupling_.lb_steps_per_fe, w->plate_load, w->contact, w->lf));
    if (explicit_fe_)
      PetscCall(w->explicit_contact.BeforeStep());
    else if (implicit_)
      PetscCall(w->implicit.BeforeStep());
    else
      PetscCall(w->contact.Apply());
    PetscFunctionReturn(0);
  });
  PetscFunctionReturn(0);
}

// Consolidation: every step LB -> forces + contact -> FE step -> move; a column.csv row now and
// then (the rows up to the checkpoint first, on a restart), the step costs at the end.
PetscErrorCode CompressionScene::Consolidate(RunContext &ctx, fem::ElasticSolid &solid, WetCheckpoint &cp,
                                             WetParts *w) {
  TimeSeries csv;
  PetscFunctionBeginUser;
  std::vector<std::string> cols = {"step",     "time",    "top_displacement", "bottom_pressure",
                                   "top_flux", "min_gap", "max_solid_speed",  "flipped_nodes"};
  for (PetscInt k = 0; k < geom_.layers; ++k) cols.push_back("layer_" + std::to_string(k));
  PetscCall(csv.Open(ctx.comm, ctx.Path("column.csv"), cols));
  if (ctx.checkpoint.Restarting()) {
    // The rows up to the checkpoint, as they were written (rows after it, from the interrupted run,
    // are dropped).
    PetscCheck(rows_.size() % cols.size() == 0, ctx.comm, PETSC_ERR_FILE_UNEXPECTED,
               "checkpoint: the saved column.csv rows are not whole rows of %zu columns; restart from previous.h5",
               cols.size());
    for (size_t r = 0; r < rows_.size(); r += cols.size())
      PetscCall(csv.Append(
          std::vector<double>(rows_.begin() + (std::ptrdiff_t)r, rows_.begin() + (std::ptrdiff_t)(r + cols.size()))));
  } else {
    PetscCall(SampleColumn(ctx, solid, *w, 0, &csv));
  }
  const PetscInt lbs = coupling_.lb_steps_per_fe, every = std::max<PetscInt>(1, steps_ / 400), nfe = steps_ / lbs;
  Progress progress(ctx.comm, nfe, 0.0, (double)w->n[0] * w->n[1] * w->n[2] * lbs, "MLUPS", 1e-6,
                    ctx.progress_interval);
  StepCosts costs;
  PetscCall(costs.Start(ctx, w->coupled));
  const PetscInt first = done_ + 1;
  for (PetscInt s = first; s <= nfe; ++s) {
    const PetscInt step = s * lbs;
    const double ramp = history_ == 1 ? std::min(1.0, step / std::max(w->ramp_steps, 1.0)) : 1.0;
    if (history_ == 1) PetscCall(VecWAXPY(w->load, w->on_fibre * ramp, w->full_load, w->preload));
    w->plate_load = ramp * sigma0_ * geom_.s * geom_.s;
    if (s == nfe - nfe / 4) w->plate.StartAverage();  // the plate's figures: means over the last quarter
    PetscCall(w->coupled.Step());
    PetscCall(progress.Update(s));
    if (step % every == 0 || s == nfe) PetscCall(SampleColumn(ctx, solid, *w, step, &csv));
    done_ = s;
    bool stop;
    PetscCall(ctx.checkpoint.AtStep(s, cp.parts, &stop));
    if (stop) break;
  }
  PetscCall(csv.Close());
  if (!ctx.checkpoint.Interrupted()) PetscCall(costs.Report(ctx, w->coupled, (nfe - first + 1) * lbs));
  PetscFunctionReturn(0);
}

// One column.csv row (kept in rows_ for the checkpoint): the layers' displacements from the
// preloaded state, the bottom pressure and the flux through the top, the smallest gap, the fastest
// solid node and the nodes covered or uncovered by the last surface move (all ranks).
PetscErrorCode CompressionScene::SampleColumn(RunContext &ctx, fem::ElasticSolid &solid, WetParts &w, PetscInt step,
                                              TimeSeries *csv) {
  std::vector<double> uz;
  double p, q;
  PetscReal vmax;
  PetscFunctionBeginUser;
  PetscCall(scenes::LayerDisplacements(solid, geom_, w.integrator->Displacement(), &uz));
  for (size_t k = 0; k < uz.size(); ++k) uz[k] -= preload_uz_[k];
  const PetscInt kflux = std::min<PetscInt>(w.n[2] - 2, (PetscInt)std::ceil(height_) + 1);
  PetscCall(scenes::ColumnFluid(w.lf, kflux, &p, &q));
  PetscCheck(std::isfinite(uz.back()) && std::isfinite(p), ctx.comm, PETSC_ERR_FP,
             "compression: non-finite top displacement or pressure at step %" PetscInt_FMT, step);
  PetscCall(VecNorm(w.integrator->Velocity(), NORM_INFINITY, &vmax));
  const auto &cnt = w.coupled.Coupling().Counters();
  PetscInt flipped = cnt.covered + cnt.uncovered;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &flipped, 1, MPIU_INT, MPI_SUM, ctx.comm));
  std::vector<double> row = {(double)step, (double)step,   uz.back(), p, q, w.contact.Totals().min_gap,
                             vmax,         (double)flipped};
  row.insert(row.end(), uz.begin(), uz.end());
  PetscCall(csv->Append(row));
  rows_.insert(rows_.end(), row.begin(), row.end());
  PetscFunctionReturn(0);
}

// The top plate (compression_plate.h) at z0 (the preloaded column's top plus the onset gap), its
// mass -plate_mass top-fibre masses. Its explicit step is stable for dt < 2 sqrt(M / K), K bounded
// by the repulsion's tangent (A + p)/sigma at the crossings' traction over the whole cell area.
PetscErrorCode CompressionScene::SetupPlate(RunContext &ctx, double z0, const contact::ContactSetup &setup,
                                            scenes::TopPlate *plate) const {
  PetscFunctionBeginUser;
  const double area = geom_.s * geom_.s, fibre = material_.rho * M_PI * geom_.d * geom_.d / 4 * geom_.s;
  const double M = plate_mass_ * fibre, K = (setup.law.amplitude + contact_traction_) / setup.law.sigma * area;
  const double dt = coupling_.lb_steps_per_fe, dt_crit = 2 * std::sqrt(M / K);
  PetscCheck(dt < dt_crit, ctx.comm, PETSC_ERR_ARG_OUTOFRANGE,
             "the top plate (mass %.3g) on the contact repulsion (stiffness up to %.3g) is stable for dt < %.3g, but "
             "the FE step is %g; raise -plate_mass",
             M, K, dt_crit, dt);
  plate->Setup(plate_ == 1 ? scenes::PlateMode::Permeable : scenes::PlateMode::Impermeable, setup.planes.size() - 1, z0,
               M, area, fluid_.rho0);
  ctx.summary.Derived("plate_start_lu", z0);
  ctx.summary.Derived("plate_mass_lu", M);
  ctx.summary.Derived("plate_critical_dt", dt_crit);
  PetscFunctionReturn(0);
}

// Figures of a run with a top plate: at its end plate_displacement (lu) and top_settlement (the top
// layer's, lu, > 0 down); as means over its last quarter plate_fluid_fraction and
// plate_contact_fraction (the shares of the plate's load the fluid and the fibres carry) and
// bottom_excess_pressure_over_load ((rho - rho0) c_s^2 of the bottom node layer over sigma0).
PetscErrorCode CompressionScene::ReportPlate(RunContext &ctx, const scenes::TopPlate &plate, fem::ElasticSolid &solid,
                                             Vec u) {
  std::vector<double> uz;
  PetscFunctionBeginUser;
  PetscCall(scenes::LayerDisplacements(solid, geom_, u, &uz));
  const double F = sigma0_ * geom_.s * geom_.s, pb = plate.MeanBottomPressure();
  ctx.summary.Figure("plate_displacement", plate.Displacement());
  ctx.summary.Figure("top_settlement", -(uz.back() - preload_uz_.back()));
  ctx.summary.Figure("plate_fluid_fraction", plate.MeanFluidForce() / F);
  ctx.summary.Figure("plate_contact_fraction", plate.MeanReaction() / F);
  ctx.summary.Figure("bottom_excess_pressure_over_load", pb / sigma0_);
  PetscCall(PetscPrintf(ctx.comm,
                        "compression: plate moved %.4g lu, top layer settled %.4g lu; over the last quarter the "
                        "fluid carries %.3f of the plate's load, the fibres %.3f; bottom excess pressure %.3f sigma0\n",
                        plate.Displacement(), -(uz.back() - preload_uz_.back()), plate.MeanFluidForce() / F,
                        plate.MeanReaction() / F, pb / sigma0_));
  PetscFunctionReturn(0);
}

// The wet run starts from the dry rest state under the preload (or the undeformed stack), at rest:
// the contact forces of that state go into the initial acceleration, which is then zero up to the
// dry relaxation's tolerance.
PetscErrorCode CompressionScene::PreloadedStart(fem::ElasticSolid &solid, fem::SolidSurface &surface,
                                                contact::SolidContact &contact, fem::TimeIntegrator &integrator) {
  Vec u, v;
  PetscFunctionBeginUser;
  PetscCall(solid.CreateVector(&u));
  PetscCall(solid.CreateVector(&v));
  if (preload_u_) PetscCall(VecCopy(preload_u_, u));
  PetscCall(surface.Update(u, v));
  if (preload_u_) PetscCall(contact.Apply());
  PetscCall(integrator.Initialize(u, v));
  PetscCall(surface.Update(integrator));
  PetscCall(VecDestroy(&u));
  PetscCall(VecDestroy(&v));
  PetscFunctionReturn(0);
}

// python/lbfe/consolidation.py on the run directory: the fit, the prediction, the figures.
PetscErrorCode CompressionScene::Analyse(RunContext &ctx) {
  int status = 0;
  PetscFunctionBeginUser;
  ScopedTimer t(ctx.timers, Module::IO);
  PetscCall(ctx.WriteSummary());  // the analysis reads summary.json's derived values
  PetscCall(RunPythonModule(ctx.comm, "lbfe.consolidation", {ctx.output_dir, "--json"}, ctx.Path("consolidation.log"),
                            &status));
  PetscCheck(status == 0, ctx.comm, PETSC_ERR_LIB,
             "the consolidation analysis failed (status %d); see %s (the run's data are in %s)", status,
             ctx.Path("consolidation.log").c_str(), ctx.Path("column.csv").c_str());
  nlohmann::json result;
  PetscCall(Summary::Read(ctx.Path("consolidation.json"), &result));
  const auto &f = result["figures"];
  auto get = [&](const char *k) { return f.contains(k) && f[k].is_number() ? f[k].get<double>() : NAN; };
  const double eb = get("eb"), eavg = get("eavg");
  ctx.summary.Figure("eb_over_ef", eb / E_);
  ctx.summary.Reference("eb_over_ef", m_static_ / E_);
  ctx.summary.Figure("eavg_over_ef", eavg / E_);
  ctx.summary.Figure("final_strain", sigma0_ / eavg);
  ctx.summary.Figure("fit_rms_error", get("fit_rms_error"));
  ctx.summary.Figure("prediction_rms_error", get("prediction_rms_error"));
  ctx.summary.Figure("consolidation_time_lu", get("consolidation_time"));
  ctx.summary.Figure("run_time_factor", get("run_time_factor"));
  PetscCall(PetscPrintf(ctx.comm,
                        "compression: E_b/E_f = %.4g (fit), E_avg/E_f = %.4g, E_static/E_f = %.4g, K/d^2 = %.4g; fit "
                        "rms %.2f%%, prediction rms %.2f%%\n",
                        eb / E_, eavg / E_, m_static_ / E_, k_ / (geom_.d * geom_.d), 100 * get("fit_rms_error"),
                        100 * get("prediction_rms_error")));
  PetscCall(ReportSI(ctx, f));
  PetscFunctionReturn(0);
}

// The pre-runs' results: what the saturated run and the analysis use (K, E_static, the preloaded
// height and layer displacements) and the summary's values they gave (figures, derived, extra).
PetscErrorCode CompressionScene::SavePreRuns(CheckpointWriter &w) const {
  PetscFunctionBeginUser;
  PetscCall(w.Real("preruns", "k", k_));
  PetscCall(w.Real("preruns", "m_static", m_static_));
  PetscCall(w.Real("preruns", "height", height_));
  PetscCall(w.Array("preruns", "preload_uz", preload_uz_));
  PetscCall(w.String("preruns", "summary", preruns_.dump()));
  // The contact's mass per area at the wet run's start (it sets the explicit step's choice).
  PetscCall(w.Real("preruns", "contact_mass_per_area", mass_per_area_));
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::LoadPreRuns(RunContext &ctx, CheckpointReader &r) {
  std::string text;
  PetscFunctionBeginUser;
  PetscCall(r.Real("preruns", "k", &k_));
  PetscCall(r.Real("preruns", "m_static", &m_static_));
  PetscCall(r.Real("preruns", "height", &height_));
  PetscCall(r.Array("preruns", "preload_uz", &preload_uz_));
  PetscCall(r.String("preruns", "summary", &text));
  PetscCall(r.Real("preruns", "contact_mass_per_area", &mass_per_area_));
  preruns_ = nlohmann::json::parse(text, nullptr, false);
  PetscCheck(preruns_.is_object() && preload_uz_.size() == (size_t)geom_.layers, ctx.comm, PETSC_ERR_FILE_UNEXPECTED,
             "checkpoint %s: its pre-run results are unreadable or for %zu layers (here %" PetscInt_FMT
             "); restart from previous.h5 or run again without -restart",
             r.Path().c_str(), preload_uz_.size(), geom_.layers);
  auto &root = ctx.summary.Root();
  for (const auto &[key, values] : preruns_.items())
    for (const auto &[name, value] : values.items())
      if (!(key == "extra" && name == "checkpoint")) root[key][name] = value;
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::SaveLoop(CheckpointWriter &w) const {
  PetscFunctionBeginUser;
  PetscCall(w.Int("scene", "done", done_));
  PetscCall(w.Array("scene", "rows", rows_));
  PetscFunctionReturn(0);
}

PetscErrorCode CompressionScene::LoadLoop(CheckpointReader &r) {
  std::int64_t done;
  PetscFunctionBeginUser;
  PetscCall(r.Int("scene", "done", &done));
  PetscCall(r.Array("scene", "rows", &rows_));
  done_ = (PetscInt)done;
  PetscFunctionReturn(0);
}

// With SI inputs (a felt), the figures in SI: E_static (and, after the saturated run, E_b, E_avg,
// K, c_v = K E_b / mu and the consolidation time) through the scales of scenes/compression_units.h.
// `figures`: consolidation.py's (empty after the dry run alone).
PetscErrorCode CompressionScene::ReportSI(RunContext &ctx, const nlohmann::json &figures) {
  PetscFunctionBeginUser;
  if (!felt_.Given()) PetscFunctionReturn(0);
  const double to_pa = felt_.modulus / E_, d2 = felt_.diameter * felt_.diameter;
  ctx.summary.Figure("estatic_pa", m_static_ * to_pa);
  PetscCall(PetscPrintf(ctx.comm, "compression: felt E_static = %.6g Pa", m_static_ * to_pa));
  if (figures.contains("eb") && figures["eb"].is_number() && k_ > 0) {
    const double eb = figures["eb"].get<double>() * to_pa, K = k_ / (geom_.d * geom_.d) * d2;
    const double cv = K * eb / felt_.viscosity, T = figures.value("consolidation_time", 0.0) * felt_scales_.units.dt;
    ctx.summary.Figure("eb_pa", eb);
    ctx.summary.Figure("eavg_pa", figures.value("eavg", 0.0) * to_pa);
    ctx.summary.Figure("k_m2", K);
    ctx.summary.Figure("cv_m2_s", cv);
    ctx.summary.Figure("consolidation_time_s", T);
    PetscCall(PetscPrintf(ctx.comm, ", E_b = %.6g Pa, K = %.6g m^2, c_v = %.6g m^2/s, consolidation time %.6g s", eb, K,
                          cv, T));
    PetscCall(scenes::ReportFeltRegime(ctx, felt_scales_, fluid_.rho0 * geom_.d * geom_.d / mu_,
                                       figures.value("consolidation_time", 0.0), geom_.layers));
  }
  PetscCall(PetscPrintf(ctx.comm, "\n"));
  PetscFunctionReturn(0);
}

}  // namespace

LBFE_REGISTER_SCENE(CompressionScene, "compression",
                    "saturated fibre stack under load: consolidation, fitted E_b, prediction vs de Boer/Terzaghi");

}  // namespace lbfe
