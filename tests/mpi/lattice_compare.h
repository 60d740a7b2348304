// A decomposed lattice against its one-rank twin, for the 1-vs-2-rank tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "lbm/lattice.h"

namespace lbfe::lbm {

// The largest population difference over the nodes `par` owns, reduced over PETSC_COMM_WORLD; node
// types must agree, and `visit` (if given) sees every fluid node compared.
inline double MaxPopulationDifference(const LatticeFluid &par, const LatticeFluid &ser,
                                      const std::function<void(PetscInt, PetscInt, PetscInt)> &visit = nullptr) {
  PetscInt s[3], z[3];
  par.Ownership(s, z);
  double diff = 0.0;
  for (PetscInt k = s[2]; k < s[2] + z[2]; ++k)
    for (PetscInt j = s[1]; j < s[1] + z[1]; ++j)
      for (PetscInt i = s[0]; i < s[0] + z[0]; ++i) {
        EXPECT_EQ(par.TypeAt(i, j, k), ser.TypeAt(i, j, k));
        if (par.TypeAt(i, j, k) != kFluid) continue;
        double a[kQ], b[kQ];
        par.Populations(i, j, k, a);
        ser.Populations(i, j, k, b);
        for (int q = 0; q < kQ; ++q) diff = std::max(diff, std::fabs(a[q] - b[q]));
        if (visit) visit(i, j, k);
      }
  double global;
  MPI_Allreduce(&diff, &global, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  return global;
}

}  // namespace lbfe::lbm
