// gmsh tetrahedral meshes into DMPlex: load with checks, then partition (METIS by default) and
// distribute.
//
// Physical groups (the contract with python/lbfe/meshes.py) reach PETSc as the labels
// "Cell Sets" (3-D groups: body_K = 1 + K) and "Face Sets" (2-D groups: lateral_K = 1001 + K,
// end_a_K = 2001 + K, end_b_K = 3001 + K, cantilever clamp 101 / tip 102, symmetry planes 11/12/13,
// cube faces 21..26).
#pragma once

#include <petscdmplex.h>

#include <string>
#include <vector>

#include "fem/mesh_check.h"

namespace lbfe::fem {

inline constexpr const char *kCellSets = "Cell Sets";
inline constexpr const char *kFaceSets = "Face Sets";

// A physical group the caller needs: dimension 3 (Cell Sets) or 2 (Face Sets), its tag and name.
struct PhysicalGroup {
  PetscInt dim;
  PetscInt tag;
  std::string name;
};

enum class Partitioner { Metis, PTScotch };

// Loads a gmsh MSH file (2.2 or 4.1, ASCII or binary) as an interpolated DMPlex on rank 0, checks it
// (readable, complete, only linear tetrahedra, no repeated node, inverted or degenerate cell, the
// extent `expect` describes when given, every group in `required` present), then partitions and
// distributes it over `comm`. Errors, raised on every rank, name the file and what is wrong with it;
// *dm is then null (nothing to destroy).
PetscErrorCode LoadMesh(MPI_Comm comm, const std::string &path, const std::vector<PhysicalGroup> &required,
                        Partitioner partitioner, DM *dm, const MeshExtent *expect = nullptr);

// Partitions the cells of a serial mesh (all cells on rank 0) and distributes them (no overlap).
PetscErrorCode DistributeMesh(DM *dm, Partitioner partitioner);

// Runs `python -m lbfe.meshes ARGS -o out` (python/lbfe/meshes.py, gmsh API) on rank 0; errors
// with the command line when it fails. Collective.
PetscErrorCode GenerateMesh(MPI_Comm comm, const std::vector<std::string> &args, const std::string &out);

// Number of cells (dim 3) or faces (dim 2) tagged `tag`, summed over ranks (collective).
PetscErrorCode CountTagged(DM dm, PetscInt dim, PetscInt tag, PetscInt *count);

}  // namespace lbfe::fem
