// l_fea = FE element size / lattice spacing. Khan & Aidun found l_fea = 2 necessary and sufficient
// with linear interpolation of velocity and force (docs/references.md, Coupling): a coarser surface leaves lattice
// nodes between its nodes unresolved, a finer one wastes FE work.
#pragma once

#include "coupling/surface_lattice.h"

namespace lbfe::coupling {

struct EdgeStats {
  double mean = 0, min = 0, max = 0;  // lattice units
  PetscInt edges = 0;
};

// Over the distinct edges of the triangles of every rank (collective; an edge shared by triangles
// on two ranks counts twice).
PetscErrorCode SurfaceEdgeStats(MPI_Comm comm, const TriangleSurface &s, EdgeStats *stats);

// Prints a warning (rank 0) when the mean edge length is off l_fea by more than `tolerance`
// (relative); *warned tells whether it did.
PetscErrorCode CheckElementSize(MPI_Comm comm, const EdgeStats &stats, double l_fea, double tolerance, bool *warned);

}  // namespace lbfe::coupling
