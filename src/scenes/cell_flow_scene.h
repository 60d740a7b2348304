// What the steady periodic-cell flow scenes (cylinder-array, sphere-array, fibre-cell) share: their
// drive and fluid options, the cell built to a lattice solid fraction, the run's outputs, and the
// figures every steady cell flow reports (lbm/cell_flow.h runs the flow).
#pragma once

#include <functional>
#include <memory>

#include "core/options.h"
#include "lbm/cell_flow.h"
#include "scenes/physical_inputs.h"
#include "scenes/scene.h"

namespace lbfe {

// -u_target (the superficial velocity the drive aims at), the fluid's and the steady loop's
// options, then the SI inputs of `spec`.
PetscErrorCode ReadCellFlowOptions(OptionsBlock &opts, const PhysicalInputSpec &spec, double *u_target,
                                   lbm::CellFlowSetup *setup, PhysicalInputs *si);

// -match_lattice_fraction (on by default in the scenes that read it).
PetscErrorCode ReadMatchLatticeFraction(OptionsBlock &opts, PetscBool *match);

using CellBuilder = std::function<PetscErrorCode(double, std::unique_ptr<geom::Assembly> *)>;

// The cell of solid fraction c, or with `match` and half-way walls the one whose lattice solid
// fraction (nodes inside the body) is c (lbm::MatchLatticeSolidFraction), reported as an adjusted
// -solid_fraction naming `body`; derived solid_fraction_built.
PetscErrorCode BuildCellAtFraction(RunContext &ctx, double c, bool match, lbm::StaticBoundary boundary,
                                   const CellBuilder &build, const char *body, std::unique_ptr<geom::Assembly> *cell);

// The run's output directory and name, its field and progress intervals, the checkpoint, and the
// drive's target velocity into `setup`.
void SetCellFlowRun(RunContext &ctx, const char *name, double u_target, lbm::CellFlowSetup *setup);

// Figures superficial_velocity, force_balance, mean_density, steps and converged.
void ReportCellFlow(RunContext &ctx, const lbm::CellFlowResult &r);

}  // namespace lbfe
