#include "scenes/cell_flow_scene.h"

namespace lbfe {

PetscErrorCode ReadCellFlowOptions(OptionsBlock &opts, const PhysicalInputSpec &spec, double *u_target,
                                   lbm::CellFlowSetup *setup, PhysicalInputs *si) {
  PetscFunctionBeginUser;
  PetscCall(opts.Real("-u_target", "superficial velocity the drive aims at (lattice units)", u_target, 0.0, 0.1, true));
  PetscCall(lbm::ReadFluidOptions(opts, &setup->fluid));
  PetscCall(lbm::ReadSteadyOptions(opts, &setup->steady));
  PetscCall(ReadPhysicalInputs(opts, spec, si));
  PetscFunctionReturn(0);
}

PetscErrorCode ReadMatchLatticeFraction(OptionsBlock &opts, PetscBool *match) {
  PetscFunctionBeginUser;
  PetscCall(opts.Bool(
      "-match_lattice_fraction",
      "with -lbm_boundary halfway, build the body so that its lattice solid fraction matches -solid_fraction", match));
  PetscFunctionReturn(0);
}

PetscErrorCode BuildCellAtFraction(RunContext &ctx, double c, bool match, lbm::StaticBoundary boundary,
                                   const CellBuilder &build, const char *body, std::unique_ptr<geom::Assembly> *cell) {
  double c_build = c;
  PetscFunctionBeginUser;
  // The interpolated boundary sees the exact surface; only the staircase needs the volume match.
  if (match && boundary == lbm::StaticBoundary::HalfWay)
    PetscCall(lbm::MatchLatticeSolidFraction(ctx.comm, c, build, &c_build));
  if (c_build != c)
    PetscCall(ctx.ReportAdjusted("solid_fraction", c, c_build,
                                 std::string("the ") + body +
                                     " is built with this fraction so that its lattice solid fraction matches the "
                                     "given one (-match_lattice_fraction)"));
  PetscCall(build(c_build, cell));
  ctx.summary.Derived("solid_fraction_built", c_build);
  PetscFunctionReturn(0);
}

void SetCellFlowRun(RunContext &ctx, const char *name, double u_target, lbm::CellFlowSetup *setup) {
  setup->output_dir = ctx.output_dir;
  setup->name = name;
  setup->output_interval = ctx.output_interval;
  setup->progress_interval = ctx.progress_interval;
  setup->expected_velocity = u_target;
  setup->checkpoint = &ctx.checkpoint;
}

void ReportCellFlow(RunContext &ctx, const lbm::CellFlowResult &r) {
  ctx.summary.Figure("superficial_velocity", r.velocity);
  ctx.summary.Figure("force_balance", r.force_balance);
  ctx.summary.Figure("mean_density", r.mean_density);
  ctx.summary.Figure("steps", (double)r.steady.steps);
  ctx.summary.Figure("converged", r.steady.converged ? 1.0 : 0.0);
}

}  // namespace lbfe
