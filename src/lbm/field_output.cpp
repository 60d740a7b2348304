#include "lbm/field_output.h"

namespace lbfe::lbm {

PetscErrorCode LatticeFieldOutput::Setup(const LatticeFluid &lf, const std::string &dir, const std::string &name,
                                         PetscInt interval) {
  PetscFunctionBeginUser;
  const PetscInt *n = lf.Size();
  const double origin[3] = {0.5, 0.5, 0.5};  // node (i, j, k) sits at (i + 1/2, j + 1/2, k + 1/2)
  PetscCall(writer_.Setup(lf.Comm(), dir, name, n[0], n[1], n[2], 1.0, origin));
  interval_ = interval;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFieldOutput::Maybe(LatticeFluid &lf, PetscInt step) {
  PetscFunctionBeginUser;
  if (interval_ > 0 && step % interval_ == 0) {
    PetscCall(lf.WriteFields(writer_, step, (double)step));
    last_ = step;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFieldOutput::Final(LatticeFluid &lf) {
  PetscFunctionBeginUser;
  if (last_ != lf.StepsTaken()) PetscCall(lf.WriteFields(writer_, lf.StepsTaken(), (double)lf.StepsTaken()));
  last_ = lf.StepsTaken();
  PetscFunctionReturn(0);
}

}  // namespace lbfe::lbm
