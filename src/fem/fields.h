// Displacement (m, per vertex) and von Mises stress (Pa, per cell) of a solid to HDF5 + XDMF.
#pragma once

#include <string>

#include "fem/elasticity.h"
#include "io/plex_fields.h"

namespace lbfe::fem {

// Sets up `writer` for the solid's mesh (files dir/name_STEP.h5, dir/name.xmf).
PetscErrorCode SetupSolidWriter(const ElasticSolid &solid, const std::string &dir, const std::string &name,
                                TetMeshFieldWriter *writer);
PetscErrorCode WriteSolidState(const ElasticSolid &solid, TetMeshFieldWriter &writer, Vec u, PetscInt step,
                               double time);
// One-shot: set up a writer and write one step.
PetscErrorCode WriteSolidFields(const ElasticSolid &solid, Vec u, const std::string &dir, const std::string &name,
                                PetscInt step, double time);

}  // namespace lbfe::fem
