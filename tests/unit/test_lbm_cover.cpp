// Covering nodes: CoverNodes equals node-by-node CoverNode, and covering every fluid node next to a
// static sphere removes all of its bounce-back links (its momentum-exchange force is then exactly
// zero). Prints the time to cover a large body (not asserted: linear in nodes + links).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "lbm/lattice.h"

namespace {

using namespace lbfe::lbm;
using Node = std::array<PetscInt, 3>;

int Sphere(PetscInt i, PetscInt j, PetscInt k) {
  const double x = i + 0.5 - 8, y = j + 0.5 - 8, z = k + 0.5 - 8;
  return x * x + y * y + z * z < 3.5 * 3.5 ? 0 : -1;
}

TEST(LatticeCover, BulkEqualsNodeByNodeAndDropsLinks) {
  const PetscInt n[3] = {16, 16, 16};
  const bool periodic[3] = {true, true, true};
  FluidParams p;
  p.force = {2e-5, 0, 0};
  LatticeFluid a, b;
  for (LatticeFluid *lf : {&a, &b}) {
    ASSERT_EQ(lf->Setup(PETSC_COMM_SELF, n, periodic, p), 0);
    ASSERT_EQ(lf->SetSolid(Sphere, 1), 0);
    for (int s = 0; s < 20; ++s) ASSERT_EQ(lf->Step(), 0);
  }
  double F[3];
  ASSERT_EQ(a.BodyForce(0, F), 0);
  ASSERT_GT(std::fabs(F[0]), 1e-6) << "the sphere must feel the flow before its shell is covered";
  // The fluid shell: every fluid node with a lattice neighbour inside the sphere.
  std::vector<Node> shell;
  for (PetscInt k = 0; k < n[2]; ++k)
    for (PetscInt j = 0; j < n[1]; ++j)
      for (PetscInt i = 0; i < n[0]; ++i) {
        if (Sphere(i, j, k) >= 0) continue;
        bool next = false;
        for (int q = 1; q < kQ; ++q) next = next || Sphere(i + kC[q][0], j + kC[q][1], k + kC[q][2]) >= 0;
        if (next) shell.push_back({i, j, k});
      }
  std::vector<std::array<double, 3>> ma(shell.size()), mb;
  for (std::size_t m = 0; m < shell.size(); ++m) ASSERT_EQ(a.CoverNode(shell[m], ma[m].data()), 0);
  ASSERT_EQ(b.CoverNodes(shell, &mb), 0);
  ASSERT_EQ(mb.size(), shell.size());
  for (std::size_t m = 0; m < shell.size(); ++m)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(ma[m][d], mb[m][d]);
  ASSERT_EQ(a.Step(), 0);
  ASSERT_EQ(b.Step(), 0);
  EXPECT_EQ(a.MemoryBytes(), b.MemoryBytes());
  for (LatticeFluid *lf : {&a, &b}) {
    ASSERT_EQ(lf->BodyForce(0, F), 0);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(F[d], 0.0) << "a link from a covered node into the sphere remains";
  }
  for (const Node &g : shell) {
    double fa[kQ], fb[kQ];
    a.Populations(g[0], g[1], g[2], fa);
    b.Populations(g[0], g[1], g[2], fb);
    for (int q = 0; q < kQ; ++q) EXPECT_EQ(fa[q], fb[q]);
  }
  // Uncovering restores the links once each (no duplicates): the sphere feels the flow again.
  std::vector<double> rb;
  ASSERT_EQ(a.UncoverNodes(shell, std::vector<std::array<double, 3>>(shell.size()), &rb), 0);
  ASSERT_EQ(a.Step(), 0);
  ASSERT_EQ(a.BodyForce(0, F), 0);
  EXPECT_GT(std::fabs(F[0]), 0.0);
}

TEST(LatticeCover, TimingOfALargeBody) {
  const PetscInt n[3] = {96, 96, 96};
  const bool periodic[3] = {true, true, true};
  FluidParams p;
  LatticeFluid lf;
  ASSERT_EQ(lf.Setup(PETSC_COMM_SELF, n, periodic, p), 0);
  // Static solid slabs give many links; the body to cover is a sphere of radius 30 among them.
  ASSERT_EQ(lf.SetSolid([](PetscInt, PetscInt, PetscInt k) { return k % 4 == 0 ? 0 : -1; }, 1), 0);
  ASSERT_EQ(lf.Initialise(1.0, std::array<double, 3>{0, 0, 0}.data()), 0);
  std::vector<Node> body;
  for (PetscInt k = 0; k < n[2]; ++k)
    for (PetscInt j = 0; j < n[1]; ++j)
      for (PetscInt i = 0; i < n[0]; ++i) {
        const double x = i - 48.0, y = j - 48.0, z = k - 48.0;
        if (x * x + y * y + z * z < 30.0 * 30.0 && k % 4) body.push_back({i, j, k});
      }
  std::vector<std::array<double, 3>> m;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(lf.CoverNodes(body, &m), 0);
  ASSERT_EQ(lf.Step(), 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[timing] CoverNodes of %zu nodes among %d^3 with slab links, plus one step: %.3f s\n", body.size(),
              (int)n[0], s);
}

}  // namespace
