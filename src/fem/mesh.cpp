#include "fem/mesh.h"

#include <metis.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/collective.h"
#include "core/memory.h"
#include "core/subprocess.h"
#include "fem/mesh_check.h"
#include "fem/msh_file.h"

namespace lbfe::fem {

// The file's checks on rank 0, raised on every rank; then the memory the mesh will take, before
// PETSc reads it (whole, on rank 0).
static PetscErrorCode CheckOnRankZero(MPI_Comm comm, const std::string &path) {
  PetscMPIInt rank;
  MshCounts c;
  std::string msg;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) msg = CheckMshFile(path, &c);
  PetscCall(RaiseIfAnyRank(comm, msg, PETSC_ERR_FILE_OPEN));
  double counts[2] = {c.nodes, c.elements};
  PetscCallMPI(MPI_Bcast(counts, 2, MPI_DOUBLE, 0, comm));
  char what[PETSC_MAX_PATH_LEN + 96];
  std::snprintf(what, sizeof what, "the mesh '%s' (%.0f nodes, %.0f elements)", path.c_str(), counts[0], counts[1]);
  PetscCall(
      CheckMemoryFits(comm, MeshDistributedBytes(counts[0], counts[1]), what,
                      "use a coarser mesh (fewer -elements_across, or another -mesh) or more nodes of the machine",
                      MeshSerialBytes(counts[0], counts[1])));
  PetscFunctionReturn(0);
}

PetscErrorCode GenerateMesh(MPI_Comm comm, const std::vector<std::string> &args, const std::string &out) {
  int status = 0;
  PetscFunctionBeginUser;
  // No shell: the arguments (paths included) reach python as they are.
  std::vector<std::string> argv(args);
  argv.insert(argv.end(), {"-o", out});
  PetscCall(RunPythonModule(comm, "lbfe.meshes", argv, out + ".log", &status));
  std::vector<std::string> full = {LBFE_PYTHON, "-m", "lbfe.meshes"};
  full.insert(full.end(), argv.begin(), argv.end());
  PetscCheck(status == 0, comm, PETSC_ERR_LIB, "mesh generation failed (status %d): %s; see %s.log", status,
             CommandLine(full).c_str(), out.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode CountTagged(DM dm, PetscInt dim, PetscInt tag, PetscInt *count) {
  DMLabel label;
  PetscInt n = 0;
  PetscFunctionBeginUser;
  PetscCall(DMGetLabel(dm, dim == 3 ? kCellSets : kFaceSets, &label));
  if (label) PetscCall(DMLabelGetStratumSize(label, tag, &n));
  PetscCallMPI(MPI_Allreduce(&n, count, 1, MPIU_INT, MPI_SUM, PetscObjectComm((PetscObject)dm)));
  PetscFunctionReturn(0);
}

// The tags present in a label, for error messages (collective).
static PetscErrorCode PresentTags(DM dm, const char *name, std::string *out) {
  DMLabel label;
  PetscInt n = 0;
  std::set<PetscInt> tags;
  PetscFunctionBeginUser;
  PetscCall(DMGetLabel(dm, name, &label));
  if (label) {
    IS values;
    const PetscInt *v;
    PetscCall(DMLabelGetValueIS(label, &values));
    PetscCall(ISGetLocalSize(values, &n));
    PetscCall(ISGetIndices(values, &v));
    tags.insert(v, v + n);
    PetscCall(ISRestoreIndices(values, &v));
    PetscCall(ISDestroy(&values));
  }
  std::ostringstream s;
  for (PetscInt t : tags) s << (s.tellp() > 0 ? ", " : "") << t;
  *out = tags.empty() ? std::string("none") : s.str();
  PetscFunctionReturn(0);
}

// PETSc's reader, which parses on rank 0 while the other ranks wait in its collective calls. What
// the file check did not foresee and the reader raises there cannot be agreed on (the others are
// inside PETSc): on several ranks it becomes a C++ exception, which the application records in
// summary.json before it aborts the job (application.cpp, ExceptionFailure). Not a hang.
static PetscErrorCode ReadOnRankZero(MPI_Comm comm, const std::string &path, DM *dm) {
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  const PetscErrorCode ierr = DMPlexCreateGmshFromFile(comm, path.c_str(), PETSC_TRUE, dm);
  if (ierr && size > 1)
    throw std::runtime_error("PETSc's gmsh reader failed on mesh file '" + path + "': " + PetscErrorText(ierr) +
                             " (the other ranks were left inside the reader); fix or regenerate the file");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

// Every cell a linear tetrahedron of a 3-D mesh.
static PetscErrorCode CheckTetrahedra(MPI_Comm comm, const std::string &path, DM dm) {
  PetscInt dim, cstart, cend, bad = 0, nbad = 0;
  PetscFunctionBeginUser;
  PetscCall(DMGetDimension(dm, &dim));
  PetscCheck(dim == 3, comm, PETSC_ERR_ARG_WRONG,
             "mesh file '%s' is %" PetscInt_FMT "-D; the solid needs a 3-D tetrahedral mesh", path.c_str(), dim);
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cstart, &cend));
  for (PetscInt c = cstart; c < cend; ++c) {
    DMPolytopeType ct;
    PetscCall(DMPlexGetCellType(dm, c, &ct));
    if (ct != DM_POLYTOPE_TETRAHEDRON) ++bad;
  }
  PetscCallMPI(MPI_Allreduce(&bad, &nbad, 1, MPIU_INT, MPI_SUM, comm));
  PetscCheck(nbad == 0, comm, PETSC_ERR_ARG_WRONG,
             "mesh file '%s' has %" PetscInt_FMT
             " cells that are not linear tetrahedra; mesh with 3-D simplices, order 1",
             path.c_str(), nbad);
  PetscFunctionReturn(0);
}

// The physical groups the caller needs, else the error names those missing and those present.
static PetscErrorCode CheckGroups(MPI_Comm comm, const std::string &path, const std::vector<PhysicalGroup> &required,
                                  DM dm) {
  std::string missing;
  PetscFunctionBeginUser;
  for (const auto &g : required) {
    PetscInt n;
    PetscCall(CountTagged(dm, g.dim, g.tag, &n));
    if (n == 0)
      missing += (missing.empty() ? "" : ", ") + g.name + " (" + std::to_string(g.dim) + "-D tag " +
                 std::to_string(g.tag) + ")";
  }
  if (!missing.empty()) {
    std::string cells, faces;
    PetscCall(PresentTags(dm, kCellSets, &cells));
    PetscCall(PresentTags(dm, kFaceSets, &faces));
    SETERRQ(comm, PETSC_ERR_ARG_WRONG,
            "mesh file '%s' lacks the physical group(s) %s; it has 3-D tags {%s} and 2-D tags {%s}. "
            "Generate it with python -m lbfe.meshes",
            path.c_str(), missing.c_str(), cells.c_str(), faces.c_str());
  }
  PetscFunctionReturn(0);
}

// Steps 3-6 of LoadMesh on the mesh as read.
static PetscErrorCode CheckAndDistribute(MPI_Comm comm, const std::string &path,
                                         const std::vector<PhysicalGroup> &required, Partitioner partitioner, DM *dm,
                                         const MeshExtent *expect) {
  PetscFunctionBeginUser;
  // 3. Linear tetrahedra.
  PetscCall(CheckTetrahedra(comm, path, *dm));
  // 4. The physical groups the caller needs (first: a mesh for another scene fails here, naming
  // what it has, before its size is compared).
  PetscCall(CheckGroups(comm, path, required, *dm));
  // 5. Shapes: no repeated node, no inverted or degenerate cell, the size the scene expects.
  PetscCall(CheckMeshGeometry(*dm, path, expect));
  // 6. Partition and distribute.
  PetscCall(DistributeMesh(dm, partitioner));
  PetscFunctionReturn(0);
}

PetscErrorCode LoadMesh(MPI_Comm comm, const std::string &path, const std::vector<PhysicalGroup> &required,
                        Partitioner partitioner, DM *dm, const MeshExtent *expect) {
  PetscFunctionBeginUser;
  *dm = nullptr;
  // 1. The file, whole, on rank 0: PETSc's reader would raise its errors there alone (a hang).
  PetscCall(CheckOnRankZero(comm, path));
  // 2. Parse on rank 0, interpolated (faces exist, so Face Sets are filled).
  PetscCall(ReadOnRankZero(comm, path, dm));
  PetscCall(PetscObjectSetName((PetscObject)*dm, "solid"));
  // Not PetscCall: a mesh that fails its checks is destroyed here (the caller gets no DM to free).
  const PetscErrorCode ierr = CheckAndDistribute(comm, path, required, partitioner, dm, expect);
  if (ierr) PetscCall(DMDestroy(dm));
  PetscFunctionReturn(ierr);
}

// METIS k-way partition of the cell dual graph (cells adjacent through faces), handed to DMPlex by
// a shell partitioner: Debian's PETSc is built without METIS/ParMETIS. Deterministic for a given mesh.
static PetscErrorCode SetMetisPartition(DM dm, PetscPartitioner part) {
  MPI_Comm comm = PetscObjectComm((PetscObject)dm);
  PetscMPIInt size;
  PetscInt nv = 0, *offsets = nullptr, *adjacency = nullptr;
  int status = METIS_OK;
  IS numbering;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  // Collective: every rank must build its share of the graph (all cells sit on rank 0).
  PetscCall(DMPlexCreatePartitionerGraph(dm, 0, &nv, &offsets, &adjacency, &numbering));
  std::vector<PetscInt> sizes(size, 0), points;
  if (nv > 0) {
    std::vector<idx_t> xadj(offsets, offsets + nv + 1), adj(adjacency, adjacency + offsets[nv]), where(nv, 0);
    idx_t n = (idx_t)nv, ncon = 1, nparts = (idx_t)size, objval = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_NUMBERING] = 0;
    if (nparts > 1)
      status = METIS_PartGraphKway(&n, &ncon, xadj.data(), adj.data(), nullptr, nullptr, nullptr, &nparts, nullptr,
                                   nullptr, options, &objval, where.data());
    for (PetscInt p = 0; p < size; ++p)
      for (PetscInt c = 0; c < nv; ++c)
        if (where[c] == p) {
          points.push_back(c);
          ++sizes[p];
        }
  }
  PetscCall(PetscFree(offsets));
  PetscCall(PetscFree(adjacency));
  PetscCall(ISDestroy(&numbering));
  // The graph sits on rank 0: its failure is raised on every rank (the others would wait in the
  // distribution).
  PetscCall(RaiseIfAnyRank(comm,
                           status == METIS_OK ? std::string()
                                              : "METIS_PartGraphKway failed (status " + std::to_string(status) +
                                                    ") on " + std::to_string(nv) + " cells into " +
                                                    std::to_string(size) + " parts; try -fem_partitioner ptscotch",
                           PETSC_ERR_LIB));
  PetscCall(PetscPartitionerSetType(part, PETSCPARTITIONERSHELL));
  PetscCall(PetscPartitionerShellSetPartition(part, size, sizes.data(), points.data()));
  PetscFunctionReturn(0);
}

PetscErrorCode DistributeMesh(DM *dm, Partitioner partitioner) {
  MPI_Comm comm = PetscObjectComm((PetscObject)*dm);
  PetscMPIInt size;
  PetscPartitioner part;
  DM dist = nullptr;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  if (size == 1) PetscFunctionReturn(0);
  PetscCall(DMPlexGetPartitioner(*dm, &part));
  if (partitioner == Partitioner::Metis)
    PetscCall(SetMetisPartition(*dm, part));
  else
    PetscCall(PetscPartitionerSetType(part, PETSCPARTITIONERPTSCOTCH));
  PetscCall(DMPlexDistribute(*dm, 0, nullptr, &dist));
  if (dist) {
    PetscCall(DMDestroy(dm));
    *dm = dist;
    PetscCall(PetscObjectSetName((PetscObject)*dm, "solid"));
  }
  PetscFunctionReturn(0);
}

}  // namespace lbfe::fem
