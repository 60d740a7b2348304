#include "fem/upper_block_product.h"

namespace lbfe::fem {

PetscErrorCode UpperBlockProduct::Setup(Mat A, bool simd, bool *usable) {
  PetscBool seq;
  PetscInt bs, n;
  PetscBool done;
  PetscFunctionBeginUser;
  *usable = false;
  PetscCall(Release());
  PetscCall(PetscObjectTypeCompare((PetscObject)A, MATSEQSBAIJ, &seq));
  if (!seq) PetscFunctionReturn(0);
  PetscCall(MatGetBlockSize(A, &bs));
  if (bs != 3) PetscFunctionReturn(0);
  // Block-compressed rows, 0-based: SBAIJ's own i and j arrays (upper block triangle, sorted, the
  // diagonal block first).
  PetscCall(MatGetRowIJ(A, 0, PETSC_FALSE, PETSC_TRUE, &n, &ai_, &aj_, &done));
  if (!done) PetscFunctionReturn(0);
  PetscCall(MatSeqSBAIJGetArray(A, &v_));
  A_ = A;
  mbs_ = n;
#if defined(__x86_64__) && !defined(PETSC_USE_COMPLEX) && defined(PETSC_USE_REAL_DOUBLE)
  avx2_ = simd && __builtin_cpu_supports("avx2");
#endif
  if (avx2_) pad_.assign(4 * (size_t)mbs_, 0.0);
  *usable = true;
  PetscFunctionReturn(0);
}

PetscErrorCode UpperBlockProduct::Release() {
  PetscInt n;
  PetscBool done;
  PetscFunctionBeginUser;
  if (!A_) PetscFunctionReturn(0);
  PetscCall(MatSeqSBAIJRestoreArray(A_, &v_));
  PetscCall(MatRestoreRowIJ(A_, 0, PETSC_FALSE, PETSC_TRUE, &n, &ai_, &aj_, &done));
  A_ = nullptr;
  v_ = nullptr;
  ai_ = aj_ = nullptr;
  mbs_ = 0;
  avx2_ = false;
  pad_.clear();
  PetscFunctionReturn(0);
}

}  // namespace lbfe::fem
