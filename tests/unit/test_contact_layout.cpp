// The contact's cached layout (src/contact/surface_contact.cpp): while no vertex and no plane has
// moved by half the slack, Evaluate tests each probe only against the candidates it listed at the
// layout and each plane only against the triangles that were near it. That must give the forces
// of a fresh evaluation (a new SurfaceContact, laid out at the current geometry) to round-off,
// also where the motion has brought new probes within reach, across a periodic boundary, and
// after a motion that forces a new layout.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "contact/surface_contact.h"

namespace {

using namespace lbfe::contact;

// Icosphere of radius r at c (outward triangles), `level` subdivisions, appended to g as `body`.
void AddIcosphere(ContactGeometry *g, double r, const Vec3 &c, int level, PetscInt body) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> x = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<PetscInt, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto unit = [](Vec3 p) {
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return Vec3{p[0] / n, p[1] / n, p[2] / n};
  };
  for (auto &p : x) p = unit(p);
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<PetscInt, PetscInt>, PetscInt> mid;
    auto midpoint = [&](PetscInt a, PetscInt b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      x.push_back(unit({(x[a][0] + x[b][0]) / 2, (x[a][1] + x[b][1]) / 2, (x[a][2] + x[b][2]) / 2}));
      return mid[key] = static_cast<PetscInt>(x.size() - 1);
    };
    std::vector<std::array<PetscInt, 3>> next;
    for (const auto &tr : f) {
      const PetscInt a = midpoint(tr[0], tr[1]), b = midpoint(tr[1], tr[2]), cc = midpoint(tr[2], tr[0]);
      next.push_back({tr[0], a, cc});
      next.push_back({tr[1], b, a});
      next.push_back({tr[2], cc, b});
      next.push_back({a, b, cc});
    }
    f = next;
  }
  const PetscInt base = static_cast<PetscInt>(g->x.size());
  for (const auto &p : x) {
    g->x.push_back({c[0] + r * p[0], c[1] + r * p[1], c[2] + r * p[2]});
    g->v.push_back({0, 0, 0});
  }
  for (const auto &tr : f) {
    g->tri.push_back({base + tr[0], base + tr[1], base + tr[2]});
    g->body.push_back(body);
    g->probe.push_back(1);
    g->target.push_back(1);
  }
}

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

}  // namespace
