// The explicit step's own product with K (fem/upper_block_product.h): bitwise PETSc's SBAIJ MatMult
// on the committed cube mesh, in the scalar and the AVX2 loop, each block row final when its hook
// runs; other formats are refused; and the central difference with it (the default) steps to
// bitwise the same state as with MatMult and a separate pass (-fem_explicit_fused false).
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "fem/newmark.h"
#include "fem/upper_block_product.h"
#include "fem_cube_fixture.h"

namespace {

using lbfe::fem::ElasticSolid;

void Build(ElasticSolid *solid) {
  lbfe::test::BuildCube(solid, {1e9, 0.3, 1000.0}, true);
}

void CheckProduct(bool simd) {
  ElasticSolid solid;
  Build(&solid);
  Mat S;
  Vec x, y;
  ASSERT_EQ(MatConvert(solid.Stiffness(), MATSBAIJ, MAT_INITIAL_MATRIX, &S), 0);
  solid.CreateVector(&x);
  solid.CreateVector(&y);
  PetscRandom rnd;
  PetscRandomCreate(PETSC_COMM_SELF, &rnd);
  VecSetRandom(x, rnd);
  PetscRandomDestroy(&rnd);
  ASSERT_EQ(MatMult(S, x, y), 0);
  lbfe::fem::UpperBlockProduct product;
  bool usable = false;
  ASSERT_EQ(product.Setup(S, simd, &usable), 0);
  ASSERT_TRUE(usable);
  if (simd && !__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  EXPECT_EQ(product.Simd(), simd);
  PetscInt n;
  VecGetLocalSize(x, &n);
  ASSERT_EQ(3 * product.BlockRows(), n);
  const PetscScalar *xa, *ya;
  VecGetArrayRead(x, &xa);
  VecGetArrayRead(y, &ya);
  std::vector<PetscScalar> z(n, -1.0), seen(n, 0.0);
  std::vector<PetscInt> order;
  product.Apply(xa, z.data(), [&](PetscInt i) {
    order.push_back(i);
    for (int d = 0; d < 3; ++d) seen[3 * i + d] = z[3 * i + d];  // what the hook sees
  });
  PetscInt differ = 0, early = 0;
  for (PetscInt k = 0; k < n; ++k) {
    differ += z[k] != ya[k];
    early += seen[k] != ya[k];
  }
  EXPECT_EQ(differ, 0) << "entries of K x that differ from MatMult_SeqSBAIJ (bitwise)";
  EXPECT_EQ(early, 0) << "entries not yet final when their block row's hook ran";
  ASSERT_EQ((PetscInt)order.size(), product.BlockRows());
  for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(order[i], (PetscInt)i);
  VecRestoreArrayRead(x, &xa);
  VecRestoreArrayRead(y, &ya);
  ASSERT_EQ(product.Release(), 0);
  // AIJ (and anything but SBAIJ with 3x3 blocks) is refused, not misread.
  ASSERT_EQ(product.Setup(solid.Stiffness(), simd, &usable), 0);
  EXPECT_FALSE(usable);
  EXPECT_FALSE(product.Ready());
  MatDestroy(&S);
  VecDestroy(&x);
  VecDestroy(&y);
}

TEST(FemExplicitProduct, ScalarLoopIsPetscsProduct) {
  CheckProduct(false);
}
TEST(FemExplicitProduct, Avx2LoopIsPetscsProduct) {
  CheckProduct(true);
}

// 60 central-difference steps under a traction, with the fused product or MatMult + a pass.
void Steps(bool fused, Vec out) {
  ElasticSolid solid;
  Build(&solid);
  Vec F;
  solid.CreateVector(&F);
  const PetscReal t[3] = {0, 1e5, -1e5};
  ASSERT_EQ(solid.AddTraction(22, t, F), 0);
  PetscOptionsSetValue(nullptr, "-fem_explicit_fused", fused ? "true" : "false");
  lbfe::fem::NewmarkParameters p;
  p.beta = 0;
  p.dt = 2e-7;
  p.rayleigh_mass = 10;
  p.rayleigh_stiffness = 1e-9;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, F, &ti), 0);
  PetscOptionsClearValue(nullptr, "-fem_explicit_fused");
  ASSERT_EQ(ti->Initialize(nullptr, nullptr), 0);
  for (int k = 0; k < 60; ++k) ASSERT_EQ(ti->Step(), 0);
  ASSERT_EQ(VecCopy(ti->Displacement(), out), 0);
  VecDestroy(&F);
}

TEST(FemExplicitProduct, FusedStepIsTheSameState) {
  ElasticSolid layout;
  Build(&layout);
  Vec a, b;
  layout.CreateVector(&a);
  layout.CreateVector(&b);
  Steps(true, a);
  Steps(false, b);
  PetscReal na;
  VecNorm(a, NORM_INFINITY, &na);
  EXPECT_GT(na, 0) << "the traction moved the cube";
  PetscInt n, differ = 0;
  VecGetLocalSize(a, &n);
  const PetscScalar *pa, *pb;
  VecGetArrayRead(a, &pa);
  VecGetArrayRead(b, &pb);
  for (PetscInt k = 0; k < n; ++k) differ += pa[k] != pb[k];
  VecRestoreArrayRead(a, &pa);
  VecRestoreArrayRead(b, &pb);
  EXPECT_EQ(differ, 0) << "displacements that differ (bitwise) between the fused and the separate step";
  VecDestroy(&a);
  VecDestroy(&b);
}

}  // namespace
