// Fields on a distributed tetrahedral mesh to HDF5, one file per output step, plus an XDMF index
// that ParaView opens as a time series (Tetrahedron topology, node and cell attributes).
//
// File layout: /geometry (nvertices x 3, m), /topology (ncells x 4 vertex ids, 0-based),
// /vertex_fields/NAME (nvertices x 1 or 3), /cell_fields/NAME (ncells). Vertex rows follow the
// global vertex ids (the block rows of the displacement vector); cells follow rank order.
// Files are written under a temporary name and renamed when complete; the index is rewritten
// atomically after each step (as io/structured_fields.h).
#pragma once

#include <petscvec.h>

#include <string>
#include <vector>

namespace lbfe {

struct VertexField {
  Vec vec;  // global vector, block size 1 or 3, one block per vertex
  std::string name;
};
struct CellField {
  std::vector<double> values;  // one per local cell, local cell order
  std::string name;
};

class TetMeshFieldWriter {
 public:
  TetMeshFieldWriter() = default;
  ~TetMeshFieldWriter();
  TetMeshFieldWriter(const TetMeshFieldWriter &) = delete;
  TetMeshFieldWriter &operator=(const TetMeshFieldWriter &) = delete;

  // `coordinates`: global Vec of vertex positions, block size 3. `cells`: 4 global vertex ids per
  // local cell. Files go to dir/name_STEP.h5 and dir/name.xmf. Collective.
  PetscErrorCode Setup(MPI_Comm comm, const std::string &dir, const std::string &name, Vec coordinates,
                       const std::vector<PetscInt> &cells);
  PetscErrorCode Write(PetscInt step, double time, const std::vector<VertexField> &vertex_fields,
                       const std::vector<CellField> &cell_fields);
  const std::string &IndexPath() const { return xmf_; }

 private:
  struct Step {
    PetscInt step;
    double time;
    std::string file;
    std::vector<std::pair<std::string, PetscInt>> vertex, cell;  // name, components
  };
  PetscErrorCode WriteIndex() const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  std::string dir_, name_, xmf_;
  Vec coordinates_ = nullptr;
  IS topology_ = nullptr;
  PetscInt nvertices_ = 0, ncells_ = 0, nlocal_cells_ = 0;
  std::vector<Step> steps_;
};

}  // namespace lbfe
