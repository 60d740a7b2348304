// Field output of a lattice (density, velocity, node type) to HDF5 + XDMF, every N steps.
#pragma once

#include <string>

#include "io/structured_fields.h"
#include "lbm/lattice.h"

namespace lbfe::lbm {

class LatticeFieldOutput {
 public:
  // Files dir/name_STEP.h5 and dir/name.xmf; interval 0 writes only when Final() is called.
  PetscErrorCode Setup(const LatticeFluid &lf, const std::string &dir, const std::string &name, PetscInt interval);
  // Writes when step is a multiple of the interval.
  PetscErrorCode Maybe(LatticeFluid &lf, PetscInt step);
  // Writes the current state unless it was just written.
  PetscErrorCode Final(LatticeFluid &lf);

 private:
  StructuredFieldWriter writer_;
  PetscInt interval_ = 0, last_ = -1;
};

}  // namespace lbfe::lbm
