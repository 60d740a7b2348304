// z = K x for a symmetric matrix of 3x3 blocks held as its upper block triangle (MATSEQSBAIJ, block
// size 3, one rank), with a hook called for each block row as soon as that row of z is final.
//
// Why: the explicit FE step is one product with K and a pass over the vectors (fem/newmark.cpp).
// PETSc's own MatMult_SeqSBAIJ_3 costs about 3.6x this loop on Debian's build (0.54 vs 0.15 ms on
// the demo's 16200 dofs, docs/design.md), and a separate pass after it reads every vector again.
//
// Arithmetic: the same operations in the same order as MatMult_SeqSBAIJ_3 (PETSc 3.18), so z is
// bitwise the same: block row i adds its diagonal block (upper entries, mirrored) times x_i into
// z_i, then for each upper block A_ij (j > i, column-major as SBAIJ stores it) adds A_ij^T x_i into
// z_j and A_ij x_j into z_i. z_i gets contributions from block rows <= i only, so it is final after
// block row i: `row_done(i)` may then read and overwrite z[3i..3i+2] (and anything else of row i).
// Built without FMA contraction (the project's default flags) the sums round like PETSc's.
#pragma once

#include <petscmat.h>

#include <cstring>

namespace lbfe::fem {

class UpperBlockProduct {
 public:
  // Reads the structure and values of `A` (MATSEQSBAIJ, block size 3; not owned, must outlive this
  // and keep its values). *usable = false (and nothing kept) for any other type or block size.
  PetscErrorCode Setup(Mat A, bool *usable);
  PetscErrorCode Release();  // gives back the arrays Setup took (before A is destroyed)
  bool Ready() const { return v_ != nullptr; }
  PetscInt BlockRows() const { return mbs_; }

  // z := K x (z zeroed first), calling row_done(i) after block row i. x and z must not overlap, and
  // row_done must not write x (it may read z).
  template <class RowDone>
  void Apply(const PetscScalar *__restrict x, PetscScalar *z, RowDone &&row_done) const {
    std::memset(z, 0, sizeof(PetscScalar) * 3 * mbs_);
    const MatScalar *__restrict v = v_;
    for (PetscInt i = 0; i < mbs_; ++i) {
      const PetscInt *__restrict ib = aj_ + ai_[i];
      PetscInt n = ai_[i + 1] - ai_[i], j = 0;
      const PetscScalar x1 = x[3 * i], x2 = x[3 * i + 1], x3 = x[3 * i + 2];
      PetscScalar z1 = z[3 * i], z2 = z[3 * i + 1], z3 = z[3 * i + 2];
      if (n > 0 && ib[0] == i) {  // the diagonal block, symmetric: its upper entries
        z1 += v[0] * x1 + v[3] * x2 + v[6] * x3;
        z2 += v[3] * x1 + v[4] * x2 + v[7] * x3;
        z3 += v[6] * x1 + v[7] * x2 + v[8] * x3;
        v += 9;
        j = 1;
      }
      for (; j < n; ++j, v += 9) {
        const PetscInt c = 3 * ib[j];
        z[c] += v[0] * x1 + v[1] * x2 + v[2] * x3;  // A_ij^T x_i into z_j
        z[c + 1] += v[3] * x1 + v[4] * x2 + v[5] * x3;
        z[c + 2] += v[6] * x1 + v[7] * x2 + v[8] * x3;
        z1 += v[0] * x[c] + v[3] * x[c + 1] + v[6] * x[c + 2];  // A_ij x_j into z_i
        z2 += v[1] * x[c] + v[4] * x[c + 1] + v[7] * x[c + 2];
        z3 += v[2] * x[c] + v[5] * x[c + 1] + v[8] * x[c + 2];
      }
      z[3 * i] = z1;
      z[3 * i + 1] = z2;
      z[3 * i + 2] = z3;
      row_done(i);
    }
  }

 private:
  Mat A_ = nullptr;
  PetscInt mbs_ = 0;
  const PetscInt *ai_ = nullptr, *aj_ = nullptr;
  MatScalar *v_ = nullptr;
};

}  // namespace lbfe::fem
