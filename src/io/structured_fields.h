// Fields on a DMDA lattice to HDF5, one file per output step, plus an XDMF file that ParaView
// opens as a time series (3DCoRectMesh, node-centred attributes).
//
// Each step file is written under a temporary name and renamed when complete; the XDMF index is
// rewritten atomically after each step, so a crash never leaves an index pointing at a partial file.
#pragma once

#include <petscdmda.h>

#include <string>
#include <vector>

namespace lbfe {

struct FieldRef {
  Vec vec;           // a global vector of a DMDA with dof 1 (scalar) or 3 (vector)
  std::string name;  // dataset and attribute name
};

class StructuredFieldWriter {
 public:
  // Files go to dir/name_STEP.h5 and dir/name.xmf. Grid spacing dx (m or lu) and origin.
  PetscErrorCode Setup(MPI_Comm comm, const std::string &dir, const std::string &name, PetscInt nx, PetscInt ny,
                       PetscInt nz, double dx, const double origin[3]);
  PetscErrorCode Write(PetscInt step, double time, const std::vector<FieldRef> &fields);
  const std::string &IndexPath() const { return xmf_; }

 private:
  struct Step {
    PetscInt step;
    double time;
    std::string file;
    std::vector<std::pair<std::string, PetscInt>> fields;  // name, components
  };
  PetscErrorCode WriteIndex() const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  std::string dir_, name_, xmf_;
  PetscInt n_[3] = {0, 0, 0};
  double dx_ = 1.0, origin_[3] = {0, 0, 0};
  std::vector<Step> steps_;
};

}  // namespace lbfe
