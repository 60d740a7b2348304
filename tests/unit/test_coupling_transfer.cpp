// Velocity to the lattice and force to the solid: barycentric interpolation reproduces rigid motion,
// spreading conserves force and torque (also across periodic images), cover/uncover momentum
// balances, too-fast motion stops the run, and the l_fea check warns on coarse meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "coupling/element_size.h"
#include "coupling/surface_lattice.h"
#include "coupling/synthetic_surfaces.h"
#include "coupling/transfer.h"

namespace {

using namespace lbfe::coupling;

LatticeBox Periodic(PetscInt n) {
  LatticeBox b;
  b.n = {n, n, n};
  b.periodic = {true, true, true};
  b.hi = b.n;
  return b;
}

Vec3 Cross(const Vec3 &a, const Vec3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double Norm(const Vec3 &a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

TEST(CouplingTransfer, LinkVelocityReproducesRigidBodyMotion) {
  // u = U + Omega x (x - c) is linear in x, so barycentric interpolation is exact at every link.
  TriangleSurface s;
  AppendIcosphere({10.2, 9.7, 10.4}, 6.3, 3, 0, &s);
  const Vec3 U{0.01, -0.02, 0.005}, W{0.001, 0.002, -0.003}, c{10.2, 9.7, 10.4};
  auto rigid = [&](const Vec3 &x) {
    const Vec3 r{x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    const Vec3 wr = Cross(W, r);
    return Vec3{U[0] + wr[0], U[1] + wr[1], U[2] + wr[2]};
  };
  for (size_t j = 0; j < s.x.size(); ++j) s.v[j] = rigid(s.x[j]);
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(Periodic(21)), 0);
  ASSERT_EQ(sl.Build(s), 0);
  std::vector<Vec3> ub;
  LinkVelocities(s, sl.Links(), &ub);
  ASSERT_GT(ub.size(), 1000u);
  double worst = 0;
  for (size_t l = 0; l < ub.size(); ++l) {
    const Vec3 e = rigid(LinkPoint(s, sl.Links()[l]));
    worst = std::max(worst, Norm({ub[l][0] - e[0], ub[l][1] - e[1], ub[l][2] - e[2]}));
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(CouplingTransfer, SpreadingConservesForceAndTorqueAcrossPeriodicImages) {
  // A sphere cut by the periodic boundary: link crossing points are in the coordinates of the
  // triangle's vertices, so torque about any point is kept, not only about the centre.
  TriangleSurface s;
  AppendIcosphere({0.7, 18.9, 10.1}, 6.1, 3, 0, &s);
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(Periodic(20)), 0);
  ASSERT_EQ(sl.Build(s), 0);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> f(sl.Links().size());
  for (auto &x : f) x = {u(gen), u(gen), u(gen)};
  std::vector<Vec3> vf(s.x.size(), Vec3{0, 0, 0});
  SpreadLinkForces(s, sl.Links(), f, &vf);
  const ForceTorque a = LinkTotals(s, sl.Links(), f), b = VertexTotals(s, vf);
  double fscale = 0, tscale = 0;
  for (size_t l = 0; l < f.size(); ++l) {
    fscale += Norm(f[l]);
    tscale += Norm(Cross(LinkPoint(s, sl.Links()[l]), f[l]));
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::fabs(a.force[k] - b.force[k]), 1e-12 * fscale);
    EXPECT_LT(std::fabs(a.torque[k] - b.torque[k]), 1e-12 * tscale);
  }
  EXPECT_GT(Norm(a.torque), 1e-3 * tscale) << "random forces should leave a net torque to compare";
}

TEST(CouplingTransfer, CompactLinkTransferMatchesTheCutLinks) {
  // LinkTransfer's wall speeds are c_b . u_b of LinkVelocities and its spread momenta are
  // SpreadLinkForces of (s_b - offset_b) c_b; after the surface moves, updating only the links the
  // lattice re-evaluated gives what a full copy gives, and a copy of q that takes only the changed
  // ones (TakeChanged, as the fluid does) stays that of Fractions().
  TriangleSurface s;
  AppendIcosphere({10.3, 9.6, 10.2}, 6.2, 3, 0, &s);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto &v : s.v) v = {0.01 * u(gen), 0.01 * u(gen), 0.01 * u(gen)};
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(Periodic(21)), 0);
  ASSERT_EQ(sl.SetLinkTolerance(2e-3), 0);
  ASSERT_EQ(sl.Build(s), 0);
  LinkTransfer kept;
  kept.Assign(sl.Links());
  std::vector<double> held;  // q as the fluid holds it
  kept.Fractions(&held);
  double offset[kQ];
  for (int b = 0; b < kQ; ++b) offset[b] = 0.01 * b;
  size_t partial_updates = 0, reevaluated = 0;
  for (int step = 0; step <= 8; ++step) {
    if (step > 0) {  // a slow stretch: some links re-evaluated, most kept
      for (auto &x : s.x) x[0] = 10.3 + (x[0] - 10.3) * (1 + 1.5e-4);
      ASSERT_EQ(sl.Update(s, 1e-3), 0);
      if (sl.LinkListChanged()) {
        kept.Assign(sl.Links());
        kept.Fractions(&held);
      } else {
        kept.Update(sl.Links(), sl.ReEvaluated());
        ++partial_updates;
        reevaluated += sl.ReEvaluated().size();
      }
    }
    std::vector<int32_t> which;
    std::vector<double> q_changed, q_all;
    kept.TakeChanged(&which, &q_changed);
    for (size_t m = 0; m < which.size(); ++m) held[which[m]] = q_changed[m];
    kept.Fractions(&q_all);
    EXPECT_EQ(held, q_all) << "step " << step;
    const auto &links = sl.Links();
    LinkTransfer fresh;
    fresh.Assign(links);
    ASSERT_EQ(kept.Size(), links.size());
    std::vector<Vec3> ub;
    LinkVelocities(s, links, &ub);
    std::vector<double> cu, cu_fresh;
    kept.WallSpeeds(s, &cu);
    fresh.WallSpeeds(s, &cu_fresh);
    ASSERT_EQ(cu.size(), links.size());
    std::vector<double> cu_in_place(links.size());
    kept.WallSpeeds(s, cu_in_place.data());
    EXPECT_EQ(cu_in_place, cu);
    // Both transfers list every link once; kept keeps Assign's order through the partial updates.
    std::vector<int32_t> seen(links.size(), 0);
    for (int32_t l : kept.Order()) ++seen[l];
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(links.size()));
    std::vector<double> m(links.size());  // in kept's order
    std::vector<Vec3> f(links.size());    // in link order
    std::vector<double> cu_by_link(links.size());
    for (size_t k = 0; k < links.size(); ++k) cu_by_link[fresh.Order()[k]] = cu_fresh[k];
    for (size_t k = 0; k < links.size(); ++k) {
      const size_t l = kept.Order()[k];
      const int *c = kVelocity[links[l].dir];
      EXPECT_NEAR(cu[k], c[0] * ub[l][0] + c[1] * ub[l][1] + c[2] * ub[l][2], 1e-17);
      EXPECT_EQ(cu[k], cu_by_link[l]) << "step " << step << " link " << l;
      m[k] = u(gen);
      for (int a = 0; a < 3; ++a) f[l][a] = (m[k] - offset[links[l].dir]) * c[a];
    }
    std::vector<Vec3> vf(s.x.size(), Vec3{0, 0, 0}), ref(s.x.size(), Vec3{0, 0, 0});
    Vec3 total{0, 0, 0};
    kept.SpreadMomenta(s, m, offset, &vf, &total);
    SpreadLinkForces(s, links, f, &ref);
    const ForceTorque t = LinkTotals(s, links, f);
    for (size_t j = 0; j < vf.size(); ++j)
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(vf[j][a], ref[j][a], 1e-13);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(total[a], t.force[a], 1e-11);
    // A restart's copy in kept's order (AssignInOrder) transfers to the bit as kept does; an order
    // that is not a permutation of the links is refused (a plain Assign instead).
    LinkTransfer again;
    ASSERT_TRUE(again.AssignInOrder(links, kept.Order()));
    EXPECT_EQ(again.Order(), kept.Order());
    std::vector<double> cu_again;
    again.WallSpeeds(s, &cu_again);
    EXPECT_EQ(cu_again, cu);
    std::vector<Vec3> vf_again(s.x.size(), Vec3{0, 0, 0});
    Vec3 total_again{0, 0, 0};
    again.SpreadMomenta(s, m, offset, &vf_again, &total_again);
    EXPECT_EQ(vf_again, vf);
    std::vector<int32_t> twice(kept.Order());
    if (twice.size() > 1) twice[1] = twice[0];
    EXPECT_FALSE(again.AssignInOrder(links, twice));
    EXPECT_EQ(again.Order(), fresh.Order());
  }
  EXPECT_GT(partial_updates, 0u);
  EXPECT_GT(reevaluated, 0u) << "the stretch should re-evaluate some crossings";
}

TEST(CouplingTransfer, CoverUncoverMomentumBalancesForATranslatingSphere) {
  // Fluid at rest density 1 moving with u_f; sphere translating at U over one spacing. Each covered
  // node gives its momentum u_f to the solid, each uncovered one takes rho u_s = U from it
  // (docs/references.md, Lattice Boltzmann): the vertex impulses must add up to exactly that, and the fluid's loss.
  const Vec3 uf{0.02, -0.01, 0.004}, U{0.1, 0.05, 0.0};
  TriangleSurface s;
  AppendIcosphere({12.1, 12.4, 11.8}, 5.2, 3, 0, &s);
  for (auto &v : s.v) v = U;
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(Periodic(26)), 0);
  ASSERT_EQ(sl.Build(s), 0);
  Vec3 solid{0, 0, 0}, fluid{0, 0, 0};
  int ncov = 0, nunc = 0;
  for (int step = 0; step < 10; ++step) {
    for (auto &x : s.x)
      for (int a = 0; a < 3; ++a) x[a] += U[a];
    ASSERT_EQ(sl.Update(s), 0);
    std::vector<Vec3> vf(s.x.size(), Vec3{0, 0, 0});
    std::vector<Vec3> imp_cov(sl.Covered().size(), uf), imp_unc;
    for (const auto &n : sl.Uncovered()) {
      const Vec3 us = SurfaceVelocity(s, n.tri, n.w);
      imp_unc.push_back({-us[0], -us[1], -us[2]});
      for (int a = 0; a < 3; ++a) fluid[a] += us[a];
    }
    for (size_t i = 0; i < imp_cov.size(); ++i)
      for (int a = 0; a < 3; ++a) fluid[a] -= uf[a];
    SpreadNodeImpulses(s, sl.Covered(), imp_cov, &vf);
    SpreadNodeImpulses(s, sl.Uncovered(), imp_unc, &vf);
    const ForceTorque t = VertexTotals(s, vf);
    for (int a = 0; a < 3; ++a) solid[a] += t.force[a];
    ncov += static_cast<int>(sl.Covered().size());
    nunc += static_cast<int>(sl.Uncovered().size());
  }
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(solid[a] + fluid[a], 0.0, 1e-12 * (ncov + nunc));
  // Travel |U| 10 = 1.118 spacings sweeps about pi r^2 |travel| nodes in front and behind.
  const double swept = M_PI * 5.2 * 5.2 * Norm(U) * 10;
  EXPECT_NEAR(ncov / swept, 1.0, 0.15);
  EXPECT_NEAR(nunc / swept, 1.0, 0.15);
}

TEST(CouplingTransfer, MotionOverHalfASpacingStopsWithAClearError) {
  std::vector<Vec3> a{{1, 1, 1}, {2, 2, 2}}, b = a;
  double m;
  b[1][2] += 0.3;
  ASSERT_EQ(CheckSurfaceMotion(PETSC_COMM_WORLD, a, b, 0.5, &m), 0);
  EXPECT_DOUBLE_EQ(m, 0.3);
  b[1][0] += 0.6;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_EQ(CheckSurfaceMotion(PETSC_COMM_WORLD, a, b, 0.5, &m), PETSC_ERR_ARG_OUTOFRANGE);
  b[1][0] = NAN;
  EXPECT_EQ(CheckSurfaceMotion(PETSC_COMM_WORLD, a, b, 0.5, &m), PETSC_ERR_FP);
  PetscPopErrorHandler();
}

TEST(CouplingElementSize, EdgeStatisticsAndWarningFollowLfea) {
  // Icosphere level L on radius R: edges about R * 1.05 / 2^L (the icosahedron's edge is 1.05 R).
  TriangleSurface s;
  AppendIcosphere({0, 0, 0}, 16.0, 3, 0, &s);
  EdgeStats st;
  ASSERT_EQ(SurfaceEdgeStats(PETSC_COMM_SELF, s, &st), 0);
  EXPECT_EQ(st.edges, 30 * 64);  // E = 3F/2 with F = 20 * 4^3
  EXPECT_NEAR(st.mean, 16.0 * 1.0515 / 8, 0.15 * 16.0 * 1.0515 / 8);
  EXPECT_LE(st.min, st.mean);
  EXPECT_GE(st.max, st.mean);
  bool warned = true;
  ASSERT_EQ(CheckElementSize(PETSC_COMM_SELF, st, 2.0, 0.5, &warned), 0);
  EXPECT_FALSE(warned);
  ASSERT_EQ(CheckElementSize(PETSC_COMM_SELF, st, 0.5, 0.5, &warned), 0);
  EXPECT_TRUE(warned);
}

}  // namespace
