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
#include <vector>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

// The loops must not fuse a multiply and an add into one FMA (-march=native, LBFE_NATIVE): the
// sums would round differently from PETSc's.
#if defined(__GNUC__) && !defined(__clang__)
#define LBFE_NO_FMA_CONTRACT __attribute__((optimize("fp-contract=off")))
#else
#define LBFE_NO_FMA_CONTRACT
#endif

namespace lbfe::fem {

class UpperBlockProduct {
 public:
  // Reads the structure and values of `A` (MATSEQSBAIJ, block size 3; not owned, must outlive this
  // and keep its values). *usable = false (and nothing kept) for any other type or block size.
  // `simd`: the AVX2 loop where the CPU has it (false: the scalar one).
  PetscErrorCode Setup(Mat A, bool simd, bool *usable);
  PetscErrorCode Release();  // gives back the arrays Setup took (before A is destroyed)
  bool Ready() const { return v_ != nullptr; }
  bool Simd() const { return avx2_; }
  PetscInt BlockRows() const { return mbs_; }

  // z := K x (z zeroed first), calling row_done(i) after block row i. x and z must not overlap, and
  // row_done must not write x (it may read z). With AVX2 (checked at run time) the same sums four
  // lanes at a time (ApplyAvx2), else one at a time.
  template <class RowDone>
  void Apply(const PetscScalar *__restrict x, PetscScalar *z, RowDone &&row_done) {
#if defined(__x86_64__) && !defined(PETSC_USE_COMPLEX) && defined(PETSC_USE_REAL_DOUBLE)
    if (avx2_) {
      ApplyAvx2(x, z, row_done);
      return;
    }
#endif
    ApplyScalar(x, z, row_done);
  }

  template <class RowDone>
  LBFE_NO_FMA_CONTRACT void ApplyScalar(const PetscScalar *__restrict x, PetscScalar *z, RowDone &&row_done) const {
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

#if defined(__x86_64__) && !defined(PETSC_USE_COMPLEX) && defined(PETSC_USE_REAL_DOUBLE)
  // The same operations in the same order, lane by lane (separate multiplies and adds, no FMA: the
  // sums round as in ApplyScalar). Per upper block, the columns of A_ij (3 contiguous values each)
  // times the broadcast x_j give A_ij x_j; the same columns times x_i, summed pairwise then with
  // the third product (hadd), give A_ij^T x_i. z_j accumulates in a buffer of 4 per block row
  // (full-width loads and stores, the 4th lane unused).
  template <class RowDone>
  __attribute__((target("avx2"))) LBFE_NO_FMA_CONTRACT void ApplyAvx2(const PetscScalar *__restrict x, PetscScalar *z,
                                                                      RowDone &&row_done) {
    PetscScalar *__restrict zb = pad_.data();
    std::memset(zb, 0, sizeof(PetscScalar) * 4 * mbs_);
    const MatScalar *__restrict v = v_;
    const __m256i three = _mm256_set_epi64x(0, -1, -1, -1);
    for (PetscInt i = 0; i < mbs_; ++i) {
      const PetscInt *__restrict ib = aj_ + ai_[i];
      PetscInt n = ai_[i + 1] - ai_[i], j = 0;
      const PetscScalar x1 = x[3 * i], x2 = x[3 * i + 1], x3 = x[3 * i + 2];
      PetscScalar z1 = zb[4 * i], z2 = zb[4 * i + 1], z3 = zb[4 * i + 2];
      if (n > 0 && ib[0] == i) {
        z1 += v[0] * x1 + v[3] * x2 + v[6] * x3;
        z2 += v[3] * x1 + v[4] * x2 + v[7] * x3;
        z3 += v[6] * x1 + v[7] * x2 + v[8] * x3;
        v += 9;
        j = 1;
      }
      const __m256d xi = _mm256_set_pd(0.0, x3, x2, x1);
      __m256d zi = _mm256_set_pd(0.0, z3, z2, z1);
      for (; j < n; ++j, v += 9) {
        const PetscInt c = 3 * ib[j];
        const __m256d c0 = _mm256_loadu_pd(v), c1 = _mm256_loadu_pd(v + 3);
        const __m256d c2 = _mm256_maskload_pd(v + 6, three);  // not past the last block
        // A_ij^T x_i: lane r of column r times x_i, (p0 + p1) + p2.
        const __m256d p0 = _mm256_mul_pd(c0, xi), p1 = _mm256_mul_pd(c1, xi), p2 = _mm256_mul_pd(c2, xi);
        const __m256d h01 = _mm256_hadd_pd(p0, p1), h22 = _mm256_hadd_pd(p2, p2);
        const __m256d t = _mm256_add_pd(_mm256_permute2f128_pd(h01, h22, 0x20), _mm256_permute2f128_pd(h01, h22, 0x31));
        PetscScalar *zc = zb + 4 * ib[j];
        _mm256_storeu_pd(zc, _mm256_add_pd(_mm256_loadu_pd(zc), t));
        // A_ij x_j: (c0 x_j0 + c1 x_j1) + c2 x_j2.
        const __m256d s = _mm256_add_pd(_mm256_mul_pd(c0, _mm256_broadcast_sd(x + c)),
                                        _mm256_mul_pd(c1, _mm256_broadcast_sd(x + c + 1)));
        zi = _mm256_add_pd(zi, _mm256_add_pd(s, _mm256_mul_pd(c2, _mm256_broadcast_sd(x + c + 2))));
      }
      alignas(32) PetscScalar out[4];
      _mm256_store_pd(out, zi);
      z[3 * i] = out[0];
      z[3 * i + 1] = out[1];
      z[3 * i + 2] = out[2];
      row_done(i);
    }
  }
#endif

 private:
  Mat A_ = nullptr;
  PetscInt mbs_ = 0;
  const PetscInt *ai_ = nullptr, *aj_ = nullptr;
  MatScalar *v_ = nullptr;
  bool avx2_ = false;
  std::vector<PetscScalar> pad_;  // ApplyAvx2's z, 4 per block row
};

}  // namespace lbfe::fem
