// The contact's cached layout (src/contact/surface_contact.cpp): while no vertex and no plane has
// moved by half the slack, Evaluate tests each probe only against the candidates it listed at the
// layout and each plane only against the triangles that were near it. That must give the forces
// of a fresh evaluation (a new SurfaceContact, laid out at the current geometry) to round-off,
// also where the motion has brought new probes within reach, across a periodic boundary, and
// after a motion that forces a new layout.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact/surface_contact.h"
#include "contact_geometry_fixture.h"

namespace {

using namespace lbfe::contact;

// Repulsion onset 0.05, lubrication to 0.1, depth 0.2: rays 0.2 long, the slack 0.02.
ContactSetup SpheresSetup() {
  ContactSetup setup;
  setup.law.sc = 0.05;
  setup.law.sigma = 0.01;
  setup.law.amplitude = 1.0;
  setup.law.viscosity = 0.1;
  setup.law.cutoff = 0.1;
  setup.law.min_gap = 0.001;
  setup.probe_spacing = 0.05;
  setup.depth = 0.2;
  setup.period = {3.5, 0, 0};                             // the small sphere's image is 0.08 from the big one
  setup.planes = {Plane{{0, 0, 1}, -1.1, {0, 0, 0.01}}};  // 0.1 below the big sphere
  return setup;
}

// A big and a small sphere, 0.02 apart, with random velocities and curvature.
ContactGeometry TwoSpheres() {
  ContactGeometry g;
  AddIcosphere(&g, 1.0, {0, 0, 0}, 3, 0);
  AddIcosphere(&g, 0.7, {1.72, 0.2, -0.1}, 3, 1);
  const Vec3 d{1.72, 0.2, -0.1};
  const double gap = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - 1.7;
  for (size_t i = g.x.size() / 2; i < g.x.size(); ++i)
    for (int a = 0; a < 3; ++a) g.x[i][a] -= (gap - 0.02) * d[a] / (gap + 1.7);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto &v : g.v) v = {u(rng), u(rng), u(rng)};
  g.curvature = MeanCurvature(g);
  return g;
}

// Force, tangent and plane reaction of `cached` against a fresh evaluation at g.
void ExpectSameAsFresh(SurfaceContact &cached, const ContactGeometry &g, const ContactSetup &setup, ContactResult *r) {
  ASSERT_EQ(cached.Evaluate(g, r, true), 0);
  SurfaceContact fresh;
  ASSERT_EQ(fresh.Setup(PETSC_COMM_SELF, setup), 0);
  ContactResult f;
  ASSERT_EQ(fresh.Evaluate(g, &f, true), 0);
  double scale = 0, kscale = 0, df = 0, dk = 0;
  for (size_t i = 0; i < g.x.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      scale = std::max(scale, std::fabs(f.force[i][a]));
      df = std::max(df, std::fabs(f.force[i][a] - r->force[i][a]));
    }
  for (size_t i = 0; i < g.x.size(); ++i)
    for (int a = 0; a < 6; ++a) {
      kscale = std::max(kscale, std::fabs(f.stiffness[i][a]));
      dk = std::max(dk, std::fabs(f.stiffness[i][a] - r->stiffness[i][a]));
    }
  ASSERT_GT(scale, 0.0);
  EXPECT_LE(df, 1e-12 * scale);
  EXPECT_LE(dk, 1e-12 * kscale);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(r->plane_force[0][a], f.plane_force[0][a], 1e-12 * std::fabs(f.plane_force[0][2]) + 1e-300);
  EXPECT_EQ(r->active, f.active);
  EXPECT_EQ(r->min_gap, f.min_gap);
  EXPECT_EQ(r->max_traction, f.max_traction);
}

TEST(ContactLayout, CachedCandidatesGiveTheForcesOfAFreshEvaluation) {
  ContactSetup setup = SpheresSetup();
  ContactGeometry g = TwoSpheres();
  SurfaceContact cached;
  ASSERT_EQ(cached.Setup(PETSC_COMM_SELF, setup), 0);
  ContactResult r0;
  ExpectSameAsFresh(cached, g, setup, &r0);
  ASSERT_EQ(cached.Layouts(), 1);
  ASSERT_GT(r0.active, 20);
  // Both spheres and the plane move by less than half the slack (0.01): the small sphere 0.009
  // towards the big one, the big one 0.009 down, the plane 0.009 up (0.082 from the big sphere,
  // within reach now); new velocities.
  const Vec3 d{1.72, 0.2, -0.1};
  const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (size_t i = 0; i < g.x.size(); ++i) {
    if (i < g.x.size() / 2)
      g.x[i][2] -= 0.009;
    else
      for (int a = 0; a < 3; ++a) g.x[i][a] -= 0.009 * d[a] / l;
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto &v : g.v) v = {u(rng), u(rng), u(rng)};
  Plane plane = setup.planes[0];
  plane.offset += 0.009;
  cached.SetPlane(0, plane);
  setup.planes[0] = plane;
  ContactResult r1;
  ExpectSameAsFresh(cached, g, setup, &r1);
  EXPECT_EQ(cached.Layouts(), 1);         // the cached path
  EXPECT_GT(r1.active, r0.active + 100);  // probes that were out of reach at the layout now act
  EXPECT_LT(r1.min_gap, r0.min_gap);
  // A random motion of every vertex by up to 0.05 (a new layout) and one of up to 0.01 after it.
  for (double amp : {0.05, 0.01}) {
    for (auto &x : g.x)
      for (int a = 0; a < 3; ++a) x[a] += amp / std::sqrt(3.0) * u(rng);
    ContactResult r2;
    ExpectSameAsFresh(cached, g, setup, &r2);
  }
  EXPECT_GE(cached.Layouts(), 2);
}

// A plane that moves by more than half the slack is laid out again while the vertices keep their
// layout; they may then still move by half the slack either way from their layout positions, a
// whole slack since the plane's new layout, and the plane by half the slack more: here the big
// sphere's lowest vertex is 0.125 above the plane (beyond reach + slack = 0.12), rises by 0.0095
// while the plane rises by 0.0105 (a new plane layout at 0.124), then falls back to 0.0095 below
// its start while the plane rises by 0.0095 more: 0.0955 from it, within reach.
TEST(ContactLayout, APlaneLaidOutAgainStillFindsEveryTriangle) {
  ContactSetup setup = SpheresSetup();
  ContactGeometry g = TwoSpheres();
  double zmin = 0;
  for (size_t i = 0; i < g.x.size() / 2; ++i) zmin = std::min(zmin, g.x[i][2]);
  setup.planes[0].offset = zmin - 0.125;
  setup.planes[0].velocity = {0, 0, 0};
  SurfaceContact cached;
  ASSERT_EQ(cached.Setup(PETSC_COMM_SELF, setup), 0);
  ContactResult r;
  ExpectSameAsFresh(cached, g, setup, &r);
  const std::vector<Vec3> x0 = g.x;
  for (auto [dz, dplane] : {std::pair{0.0095, 0.0105}, std::pair{-0.0095, 0.0095}}) {
    for (size_t i = 0; i < g.x.size(); ++i) g.x[i][2] = x0[i][2] + dz;
    setup.planes[0].offset += dplane;
    cached.SetPlane(0, setup.planes[0]);
    ExpectSameAsFresh(cached, g, setup, &r);
  }
  EXPECT_EQ(cached.Layouts(), 1);
  EXPECT_LT(r.min_gap, 0.1);  // the big sphere within reach of the plane
  EXPECT_GT(std::fabs(r.plane_force[0][2]), 0.0);
}

// A diverging surface (one vertex flung far away, or NaN) is refused with an error at the next
// layout instead of subdividing its stretched triangles without bound (an unstable run once filled
// 24 GB with probe weights).
TEST(ContactLayout, ADivergedSurfaceIsRefused) {
  ContactSetup setup = SpheresSetup();
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  for (double far : {1e3, std::nan("")}) {
    ContactGeometry g = TwoSpheres();
    SurfaceContact c;
    ASSERT_EQ(c.Setup(PETSC_COMM_SELF, setup), 0);
    ContactResult r;
    ASSERT_EQ(c.Evaluate(g, &r), 0);
    // Within the mesh's own range (an edge of 2 x 64 spacings) still evaluates.
    g.x[0][2] += 2.0;
    EXPECT_EQ(c.Evaluate(g, &r), 0);
    g.x[0][2] = far;
    EXPECT_NE(c.Evaluate(g, &r), 0) << "vertex at " << far;
  }
  PetscPopErrorHandler();
}

}  // namespace
