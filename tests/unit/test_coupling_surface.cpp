// The surface on the lattice: watertight crossings, inside test, cut links, periodic images, touching
// bodies, and the local update of a moving surface (cover/uncover), against independent references
// (winding numbers, brute force over all triangles, a fresh build at the new position).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "coupling/surface_lattice.h"
#include "coupling/synthetic_surfaces.h"
#include "coupling/transfer.h"

namespace {

using lbfe::coupling::CrossLine;
using lbfe::coupling::CutLink;
using lbfe::coupling::FlippedNode;
using lbfe::coupling::Index3;
using lbfe::coupling::kQ;
using lbfe::coupling::kVelocity;
using lbfe::coupling::LatticeBox;
using lbfe::coupling::SurfaceLattice;
using lbfe::coupling::TriangleSurface;
using lbfe::coupling::Vec3;

LatticeBox WholeBox(PetscInt n, bool periodic) {
  LatticeBox b;
  b.n = {n, n, n};
  b.periodic = {periodic, periodic, periodic};
  b.lo = {0, 0, 0};
  b.hi = {n, n, n};
  return b;
}

// Generalised winding number (sum of signed solid angles / 4 pi, Van Oosterom & Strackee 1983):
// an inside test that shares nothing with the crossing predicate.
double Winding(const TriangleSurface &s, const Vec3 &p, PetscInt body) {
  double sum = 0;
  for (size_t t = 0; t < s.tri.size(); ++t) {
    if (s.body[t] != body) continue;
    Vec3 a, b, c;
    for (int k = 0; k < 3; ++k) {
      a[k] = s.x[s.tri[t][0]][k] - p[k];
      b[k] = s.x[s.tri[t][1]][k] - p[k];
      c[k] = s.x[s.tri[t][2]][k] - p[k];
    }
    auto norm = [](const Vec3 &v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
    auto dot = [](const Vec3 &u, const Vec3 &v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
    const Vec3 bc{b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
    const double la = norm(a), lb = norm(b), lc = norm(c);
    sum += 2 * std::atan2(dot(a, bc), la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la);
  }
  return sum / (4 * M_PI);
}

// Smallest crossing parameter of the link with any triangle of `body` and its images (brute force).
double BruteForceQ(const TriangleSurface &s, const LatticeBox &box, const CutLink &l) {
  double best = 1e300;
  const Vec3 o{l.node[0] + 0.5, l.node[1] + 0.5, l.node[2] + 0.5};
  for (size_t t = 0; t < s.tri.size(); ++t) {
    if (s.body[t] != l.body) continue;
    for (int mz = -1; mz <= 1; ++mz)
      for (int my = -1; my <= 1; ++my)
        for (int mx = -1; mx <= 1; ++mx) {
          const int m[3] = {mx, my, mz};
          bool skip = false;
          for (int a = 0; a < 3; ++a) skip |= !box.periodic[a] && m[a] != 0;
          if (skip) continue;
          std::array<Vec3, 3> p;
          for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) p[k][a] = s.x[s.tri[t][k]][a] + m[a] * box.n[a];
          double tc;
          Vec3 w;
          if (CrossLine(o, kVelocity[l.dir], p, &tc, &w) && tc >= -1e-9 && tc <= 1 + 1e-9) best = std::min(best, tc);
        }
  }
  return best;
}

// The whole periodic n^3 box and a rank's upper half of it (z from n/2).
std::vector<LatticeBox> WholeAndHalfBox(PetscInt n) {
  LatticeBox half = WholeBox(n, true);
  half.lo = {0, 0, n / 2};
  return {WholeBox(n, true), half};
}

// The test sphere of the Update tests (centre (11.3, 11.9, 12.2), radius 5.1) from its rest
// positions x0: scaled by 1 + breathe about the centre, shifted by drift along x, bent by bend.
void DeformSphere(const std::vector<Vec3> &x0, double breathe, double drift, double bend, std::vector<Vec3> *x) {
  for (size_t j = 0; j < x0.size(); ++j) {
    const Vec3 r{x0[j][0] - 11.3, x0[j][1] - 11.9, x0[j][2] - 12.2};
    for (int a = 0; a < 3; ++a) (*x)[j][a] = x0[j][a] + breathe * r[a];
    (*x)[j][0] += drift + bend * std::sin(0.5 * r[2]);
    (*x)[j][1] += 0.3 * bend * r[0] / 5.1;
  }
}

// Body id of every node of the n^3 lattice, to compare against after an Update.
std::vector<PetscInt> States(const SurfaceLattice &sl, PetscInt n) {
  std::vector<PetscInt> st(n * n * n);
  for (PetscInt k = 0; k < n; ++k)
    for (PetscInt j = 0; j < n; ++j)
      for (PetscInt i = 0; i < n; ++i) st[(k * n + j) * n + i] = sl.BodyAt({i, j, k});
  return st;
}

// The largest vertex motion from `was` to `now`.
double MaxMotion(const std::vector<Vec3> &now, const std::vector<Vec3> &was) {
  double motion = 0;
  for (size_t j = 0; j < now.size(); ++j) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += (now[j][a] - was[j][a]) * (now[j][a] - was[j][a]);
    motion = std::max(motion, std::sqrt(d2));
  }
  return motion;
}

// An updated lattice against a fresh Build of the same surface: the node states over the box's
// z-range, and the covered/uncovered lists against the states `before` the update. Returns the flips.
int ExpectStatesAndFlipsOfAFreshBuild(const SurfaceLattice &moving, const SurfaceLattice &fresh, const LatticeBox &box,
                                      PetscInt n, const std::vector<PetscInt> &before, int step) {
  int differ = 0;
  std::set<std::array<PetscInt, 3>> expect_cov, expect_unc, got_cov, got_unc;
  for (PetscInt k = box.lo[2]; k < box.hi[2]; ++k)
    for (PetscInt j = 0; j < n; ++j)
      for (PetscInt i = 0; i < n; ++i) {
        const PetscInt now = fresh.BodyAt({i, j, k}), old = before[(k * n + j) * n + i];
        differ += moving.BodyAt({i, j, k}) != now;
        if (old < 0 && now >= 0) expect_cov.insert({i, j, k});
        if (old >= 0 && now < 0) expect_unc.insert({i, j, k});
      }
  EXPECT_EQ(differ, 0) << "step " << step;
  for (const auto &f : moving.Covered()) got_cov.insert(f.node);
  for (const auto &f : moving.Uncovered()) got_unc.insert(f.node);
  EXPECT_EQ(got_cov, expect_cov) << "step " << step;
  EXPECT_EQ(got_unc, expect_unc) << "step " << step;
  return static_cast<int>(got_cov.size() + got_unc.size());
}

// The sphere of the Update tests (radius 5.1 at (11.3, 11.9, 12.2)) built on `box` with the given
// link tolerance (0: exact crossings, a fresh Build to the bit).
void BuildTestSphere(const LatticeBox &box, double tolerance, TriangleSurface *s, SurfaceLattice *sl) {
  lbfe::coupling::AppendIcosphere({11.3, 11.9, 12.2}, 5.1, 3, 0, s);
  ASSERT_EQ(sl->Setup(box), 0);
  ASSERT_EQ(sl->SetLinkTolerance(tolerance), 0);
  ASSERT_EQ(sl->Build(*s), 0);
}

// Links that differ, to the bit, between two lists of equal length (in order).
int MismatchedLinks(const std::vector<CutLink> &a, const std::vector<CutLink> &b) {
  int mismatched = 0;
  for (size_t l = 0; l < a.size(); ++l)
    mismatched += a[l].node != b[l].node || a[l].dir != b[l].dir || a[l].q != b[l].q || a[l].tri != b[l].tri ||
                  a[l].w != b[l].w || a[l].body != b[l].body;
  return mismatched;
}

TEST(CouplingCrossing, LinesThroughSharedVerticesAndEdgesCrossABoxExactlyTwice) {
  // Box faces gridded at every lattice coordinate offset by 1/2: axis and diagonal lines through
  // nodes pass exactly through mesh vertices and edges, the case a naive test counts 0 or 2 times.
  TriangleSurface s;
  lbfe::coupling::AppendBox({0.5, 0.5, 0.5}, {6.5, 6.5, 6.5}, 6, 0, &s);
  int lines = 0, bad = 0;
  for (int i = 1; i < kQ; ++i) {
    for (int y = 1; y <= 5; ++y)
      for (int z = 1; z <= 5; ++z) {
        // Start outside the box on the -c_i side, through an interior grid point of a face.
        const Vec3 mid{3.5, 0.5 + y, 0.5 + z};
        const Vec3 o{mid[0] - 10 * kVelocity[i][0], mid[1] - 10 * kVelocity[i][1], mid[2] - 10 * kVelocity[i][2]};
        int hits = 0;
        for (size_t t = 0; t < s.tri.size(); ++t) {
          const std::array<Vec3, 3> p{s.x[s.tri[t][0]], s.x[s.tri[t][1]], s.x[s.tri[t][2]]};
          double tc;
          Vec3 w;
          if (CrossLine(o, kVelocity[i], p, &tc, &w)) {
            ++hits;
            EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-14);
            for (int k = 0; k < 3; ++k) EXPECT_GE(w[k], -1e-14);
          }
        }
        ++lines;
        bad += hits != 2;
      }
  }
  EXPECT_EQ(bad, 0) << "of " << lines << " lines";
}

TEST(CouplingCrossing, ResultDoesNotDependOnTriangleOrientation) {
  const std::array<Vec3, 3> p{Vec3{0.2, 0.1, 0.3}, Vec3{1.9, 0.4, 0.6}, Vec3{0.7, 1.8, 0.4}};
  const std::array<Vec3, 3> r{p[0], p[2], p[1]};
  const int d[3] = {0, 0, 1};
  double t1, t2;
  Vec3 w1, w2;
  ASSERT_TRUE(CrossLine({0.8, 0.7, -1.0}, d, p, &t1, &w1));
  ASSERT_TRUE(CrossLine({0.8, 0.7, -1.0}, d, r, &t2, &w2));
  EXPECT_DOUBLE_EQ(t1, t2);
  EXPECT_DOUBLE_EQ(w1[1], w2[2]);
  // The crossing point is on the triangle's plane and on the line.
  const Vec3 x{w1[0] * p[0][0] + w1[1] * p[1][0] + w1[2] * p[2][0], w1[0] * p[0][1] + w1[1] * p[1][1] + w1[2] * p[2][1],
               w1[0] * p[0][2] + w1[1] * p[1][2] + w1[2] * p[2][2]};
  EXPECT_NEAR(x[0], 0.8, 1e-14);
  EXPECT_NEAR(x[1], 0.7, 1e-14);
  EXPECT_NEAR(x[2], -1.0 + t1, 1e-14);
}

// Every owned node of the lattice against the winding number, and every cut link against brute force.
void CheckAgainstReferences(const TriangleSurface &s, const LatticeBox &box, const SurfaceLattice &sl,
                            PetscInt nbodies) {
  int wrong = 0, solid = 0;
  for (PetscInt k = box.lo[2]; k < box.hi[2]; ++k)
    for (PetscInt j = box.lo[1]; j < box.hi[1]; ++j)
      for (PetscInt i = box.lo[0]; i < box.hi[0]; ++i) {
        PetscInt expect = -1;
        for (PetscInt b = nbodies - 1; b >= 0; --b)
          for (int mz = -1; mz <= 1; ++mz)
            for (int my = -1; my <= 1; ++my)
              for (int mx = -1; mx <= 1; ++mx) {
                const int m[3] = {mx, my, mz};
                bool skip = false;
                for (int a = 0; a < 3; ++a) skip |= !box.periodic[a] && m[a] != 0;
                if (skip) continue;
                const Vec3 p{i + 0.5 - m[0] * box.n[0], j + 0.5 - m[1] * box.n[1], k + 0.5 - m[2] * box.n[2]};
                if (std::fabs(Winding(s, p, b)) > 0.5) expect = b;
              }
        const PetscInt got = sl.BodyAt({i, j, k});
        wrong += got != expect;
        solid += got >= 0;
      }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(solid, 0);
  std::set<std::pair<std::array<PetscInt, 3>, int>> seen;
  int expected_links = 0;
  for (PetscInt k = box.lo[2]; k < box.hi[2]; ++k)
    for (PetscInt j = box.lo[1]; j < box.hi[1]; ++j)
      for (PetscInt i = box.lo[0]; i < box.hi[0]; ++i) {
        if (sl.BodyAt({i, j, k}) != -1) continue;
        for (int d = 1; d < kQ; ++d) {
          Index3 nb{i + kVelocity[d][0], j + kVelocity[d][1], k + kVelocity[d][2]};
          bool wall = false;
          for (int a = 0; a < 3; ++a) {
            if (box.periodic[a])
              nb[a] = (nb[a] + box.n[a]) % box.n[a];
            else
              wall |= nb[a] < 0 || nb[a] >= box.n[a];
          }
          expected_links += !wall && sl.BodyAt(nb) >= 0;
        }
      }
  EXPECT_EQ(static_cast<int>(sl.Links().size()), expected_links);
  for (const CutLink &l : sl.Links()) {
    EXPECT_TRUE(seen.insert({l.node, l.dir}).second) << "link listed twice";
    EXPECT_GT(l.q, 0.0);
    EXPECT_LE(l.q, 1.0);
    EXPECT_NEAR(l.w[0] + l.w[1] + l.w[2], 1.0, 1e-13);
    EXPECT_NEAR(l.q, BruteForceQ(s, box, l), 1e-12);
    // The crossing point lies on the link (modulo the period).
    const Vec3 x = LinkPoint(s, l);
    for (int a = 0; a < 3; ++a) {
      double d = l.node[a] + 0.5 + l.q * kVelocity[l.dir][a] - x[a];
      if (box.periodic[a]) d -= box.n[a] * std::round(d / box.n[a]);
      EXPECT_NEAR(d, 0.0, 1e-9);
    }
  }
}

TEST(CouplingSurfaceLattice, SphereThroughNodeLinesMatchesWindingNumberAndBruteForce) {
  // Centred on a node: vertices of the icosphere lie on lattice lines through nodes.
  TriangleSurface s;
  lbfe::coupling::AppendIcosphere({8.5, 8.5, 8.5}, 5.3, 3, 0, &s);
  const LatticeBox box = WholeBox(17, false);
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(box), 0);
  ASSERT_EQ(sl.Build(s), 0);
  CheckAgainstReferences(s, box, sl, 1);
  // Volume: solid nodes approximate the sphere's volume (polyhedron slightly smaller).
  const double v = 4.0 / 3.0 * M_PI * std::pow(5.3, 3);
  EXPECT_NEAR(sl.OwnedSolidCount() / v, 1.0, 0.05);
}

TEST(CouplingSurfaceLattice, PeriodicImagesGiveTheSameLinksAsTheShiftedSphere) {
  const PetscInt n = 16;
  const LatticeBox box = WholeBox(n, true);
  TriangleSurface a, b;
  lbfe::coupling::AppendIcosphere({1.3, 15.7, 2.1}, 4.6, 3, 0, &a);  // crosses all three faces
  lbfe::coupling::AppendIcosphere({9.3, 7.7, 10.1}, 4.6, 3, 0, &b);  // the same, shifted by 8 nodes
  SurfaceLattice la, lb;
  ASSERT_EQ(la.Setup(box), 0);
  ASSERT_EQ(lb.Setup(box), 0);
  ASSERT_EQ(la.Build(a), 0);
  ASSERT_EQ(lb.Build(b), 0);
  CheckAgainstReferences(a, box, la, 1);
  EXPECT_EQ(la.OwnedSolidCount(), lb.OwnedSolidCount());
  ASSERT_EQ(la.Links().size(), lb.Links().size());
  std::map<std::pair<std::array<PetscInt, 3>, int>, double> qb;
  for (const CutLink &l : lb.Links()) qb[{l.node, l.dir}] = l.q;
  int matched = 0;
  for (const CutLink &l : la.Links()) {
    const std::array<PetscInt, 3> shifted{(l.node[0] + 8) % n, (l.node[1] + 8) % n, (l.node[2] + 8) % n};
    auto it = qb.find({shifted, l.dir});
    ASSERT_NE(it, qb.end());
    EXPECT_NEAR(l.q, it->second, 1e-12);
    ++matched;
  }
  EXPECT_EQ(matched, static_cast<int>(lb.Links().size()));
}

TEST(CouplingSurfaceLattice, TouchingAndOverlappingBodiesKeepTheirOwnParity) {
  // Two spheres overlapping by 0.4 lu, and a box touching the second: a single parity over all
  // triangles would call the overlap fluid.
  TriangleSurface s;
  lbfe::coupling::AppendIcosphere({6.2, 9.1, 9.3}, 4.2, 3, 0, &s);
  lbfe::coupling::AppendIcosphere({14.2, 9.1, 9.3}, 4.2, 3, 1, &s);
  lbfe::coupling::AppendBox({18.4, 5.25, 5.25}, {22.3, 13.7, 13.1}, 4, 2, &s);
  LatticeBox box;
  box.n = {24, 18, 18};
  box.lo = {0, 0, 0};
  box.hi = box.n;
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(box), 0);
  ASSERT_EQ(sl.Build(s), 0);
  CheckAgainstReferences(s, box, sl, 3);
  for (const CutLink &l : sl.Links()) {
    const Index3 nb{l.node[0] + kVelocity[l.dir][0], l.node[1] + kVelocity[l.dir][1], l.node[2] + kVelocity[l.dir][2]};
    EXPECT_EQ(sl.BodyAt(nb), l.body);
    EXPECT_EQ(s.body[l.tri], l.body);
  }
}

TEST(CouplingSurfaceLattice, OpenSurfaceIsReportedNotSilentlyMisflagged) {
  TriangleSurface s;
  lbfe::coupling::AppendIcosphere({8.2, 8.3, 8.1}, 4.4, 1, 0, &s);
  s.tri.erase(s.tri.begin() + 17);  // a hole
  s.body.pop_back();
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(WholeBox(17, false)), 0);
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode ierr = sl.Build(s);
  PetscPopErrorHandler();
  // Columns through the hole see one crossing: the solid runs on to the region's edge, and a link
  // into it finds no triangle, which must stop the run rather than give a wrong q.
  EXPECT_EQ(ierr, PETSC_ERR_ARG_WRONG);
}

TEST(CouplingSurfaceLattice, MovingSphereUpdatesLocallyAndFlipsExactlyTheSweptNodes) {
  // A sphere moved by one lattice spacing in 8 steps (0.125 per step, with a sideways drift): after
  // every local Update the node states equal a fresh Build at the new position, and the covered and
  // uncovered nodes are exactly the difference between consecutive states.
  const LatticeBox box = WholeBox(24, true);
  TriangleSurface s;
  SurfaceLattice moving;
  ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, 0, &s, &moving));
  const PetscInt total = 24 * 24 * 24;
  int covered = 0, uncovered = 0;
  for (int step = 1; step <= 8; ++step) {
    const std::vector<PetscInt> before = States(moving, 24);
    for (auto &x : s.x) {
      x[0] += 0.125;
      x[1] += 0.03;
    }
    ASSERT_EQ(moving.Update(s), 0);
    EXPECT_LT(moving.LastReclassified(), total / 4) << "the update visited most of the lattice";
    SurfaceLattice fresh;
    ASSERT_EQ(fresh.Setup(box), 0);
    ASSERT_EQ(fresh.Build(s), 0);
    ExpectStatesAndFlipsOfAFreshBuild(moving, fresh, box, 24, before, step);
    EXPECT_EQ(moving.Links().size(), fresh.Links().size());
    covered += static_cast<int>(moving.Covered().size());
    uncovered += static_cast<int>(moving.Uncovered().size());
    // The closest surface point of a flipped node is within reach of the surface's motion.
    for (const auto &f : moving.Covered()) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        double d = f.node[a] + 0.5 - f.point[a];
        d -= 24 * std::round(d / 24);
        d2 += d * d;
      }
      EXPECT_LT(std::sqrt(d2), 0.6);
    }
  }
  // Moving one spacing sweeps about one cross-section pi r^2 of nodes on each side.
  const double area = M_PI * 5.1 * 5.1;
  EXPECT_NEAR(covered / area, 1.0, 0.15);
  EXPECT_NEAR(uncovered / area, 1.0, 0.15);
}

TEST(CouplingSurfaceLattice, IncrementalUpdateEqualsAFreshBuildOnAMovingDeformingSurface) {
  // The reuse in Update (bins, flags and link candidates kept while boxes stay within their slack,
  // link sets kept while no node flips) must not change anything: over a surface that first breathes
  // by 1e-4 (no node flips: links re-evaluated in place), then drifts and bends by up to 0.06 per
  // step (flips, layouts outgrown), every Update gives the states, the links (in order, to the bit)
  // and the flipped nodes of a fresh Build at the same position, on the whole box and on a rank's
  // half of it.
  const PetscInt n = 24;
  for (const LatticeBox &box : WholeAndHalfBox(n)) {
    TriangleSurface s;
    SurfaceLattice moving;
    ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, 0, &s, &moving));  // exact: a fresh Build to the bit
    const std::vector<Vec3> x0 = s.x;
    const int steps = 40;
    for (int step = 1; step <= steps; ++step) {
      const double breathe = step <= 10 ? 1e-4 * std::sin(0.7 * step) : 0.0;
      const double drift = step <= 10 ? 0.0 : 0.05 * (step - 10), bend = step <= 10 ? 0.0 : 0.01 * (step - 10);
      DeformSphere(x0, breathe, drift, bend, &s.x);
      const std::vector<PetscInt> before = States(moving, n);
      ASSERT_EQ(moving.Update(s), 0) << "step " << step;
      SurfaceLattice fresh;
      ASSERT_EQ(fresh.Setup(box), 0);
      ASSERT_EQ(fresh.Build(s), 0);
      ExpectStatesAndFlipsOfAFreshBuild(moving, fresh, box, n, before, step);
      ASSERT_EQ(moving.Links().size(), fresh.Links().size()) << "step " << step;
      EXPECT_EQ(MismatchedLinks(moving.Links(), fresh.Links()), 0) << "step " << step;
    }
    // Both paths ran: links re-evaluated in place on most breathing steps, layouts and link sets
    // rebuilt once the drift outgrew the slack and nodes flipped.
    EXPECT_LT(moving.LinkCollections(), 1 + steps - 5);
    EXPECT_GT(moving.LinkCollections(), 10);
    EXPECT_GT(moving.LayoutBuilds(), 3);
    EXPECT_LT(moving.LayoutBuilds(), 1 + steps);
  }
}

TEST(CouplingSurfaceLattice, CreepingSurfaceWithItsMotionBoundEqualsAFreshBuild) {
  // The coupled runs pass Update the step's largest vertex motion: only nodes within it of the
  // surface are re-classified, links next to flipped nodes alone are re-collected, and a link only
  // re-tests the triangle it crossed while its other candidates stay farther than the motion since
  // its last full search. A sphere creeping by up to 0.004 per step while it bends (nodes flip every
  // few steps) must still give, every step, the states, links (to the bit) and flipped nodes of a
  // fresh Build, on the whole box and on a rank's half of it.
  const PetscInt n = 24;
  for (const LatticeBox &box : WholeAndHalfBox(n)) {
    TriangleSurface s;
    SurfaceLattice moving;
    ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, 0, &s, &moving));  // exact: a fresh Build to the bit
    const std::vector<Vec3> x0 = s.x;
    const int steps = 60;
    size_t link_steps = 0;
    int flips = 0;
    PetscInt reclassified = 0;
    for (int step = 1; step <= steps; ++step) {
      const double drift = 0.003 * step, bend = 0.0005 * step;
      const std::vector<Vec3> was = s.x;
      DeformSphere(x0, 0.0, drift, bend, &s.x);
      const double motion = MaxMotion(s.x, was);
      const std::vector<PetscInt> before = States(moving, n);
      ASSERT_EQ(moving.Update(s, motion), 0) << "step " << step;
      reclassified += moving.LastReclassified();
      SurfaceLattice fresh;
      ASSERT_EQ(fresh.Setup(box), 0);
      ASSERT_EQ(fresh.Build(s), 0);
      flips += ExpectStatesAndFlipsOfAFreshBuild(moving, fresh, box, n, before, step);
      ASSERT_EQ(moving.Links().size(), fresh.Links().size()) << "step " << step;
      EXPECT_EQ(MismatchedLinks(moving.Links(), fresh.Links()), 0) << "step " << step;
      link_steps += moving.Links().size();
    }
    // The cheap paths ran: nodes flipped and only their neighbourhoods were re-collected, most link
    // evaluations re-tested one triangle (measured: 30 % searched all candidates, those of the start,
    // of the two layouts the drift outgrew, and of crossings within the creep of a triangle's edge),
    // and the band held a few nodes per step, not the surface.
    EXPECT_GT(flips, 10);
    EXPECT_GT(moving.PartialCollections(), 5);
    EXPECT_LT(static_cast<double>(moving.FullSearches()), 0.4 * static_cast<double>(link_steps));
    EXPECT_LT(reclassified, 20 * steps);
  }
}

TEST(CouplingSurfaceLattice, SheetSlidingIntoALinkTakesOverItsCrossing) {
  // A link whose crossed triangle stays crossed can still get an earlier crossing: a thin sheet of
  // the same body (no node inside it) slides across the link between its fluid node and the face it
  // crosses. The re-test of the crossed triangle alone must stop once the surface has moved as far
  // as the sheet's distance from the link: every step equals a fresh Build, to the bit, and the link
  // from node (5, 7, 7) along +x moves from the big box's face (q = 0.7) to the sheet (q = 0.2).
  const LatticeBox box = WholeBox(16, true);
  TriangleSurface s;
  lbfe::coupling::AppendBox({6.2, 2.2, 2.2}, {12.2, 13.8, 13.8}, 6, 0, &s);
  const size_t fixed = s.x.size();
  lbfe::coupling::AppendBox({5.7, 7.55, 6.0}, {5.9, 10.55, 9.0}, 3, 0, &s);  // edge 0.05 from y = 7.5
  SurfaceLattice moving;
  ASSERT_EQ(moving.Setup(box), 0);
  ASSERT_EQ(moving.SetLinkTolerance(0), 0);  // exact crossings: a fresh Build to the bit
  ASSERT_EQ(moving.Build(s), 0);
  auto q_of_link = [](const SurfaceLattice &sl) {
    for (const CutLink &l : sl.Links())
      if (l.node == Index3{5, 7, 7} && l.dir == 1) return l.q;
    return -1.0;
  };
  EXPECT_NEAR(q_of_link(moving), 0.7, 1e-12);
  const double speed = 0.002;
  for (int step = 1; step <= 40; ++step) {
    for (size_t j = fixed; j < s.x.size(); ++j) s.x[j][1] -= speed;
    ASSERT_EQ(moving.Update(s, speed), 0) << "step " << step;
    SurfaceLattice fresh;
    ASSERT_EQ(fresh.Setup(box), 0);
    ASSERT_EQ(fresh.Build(s), 0);
    EXPECT_TRUE(moving.Covered().empty() && moving.Uncovered().empty()) << "step " << step;
    ASSERT_EQ(moving.Links().size(), fresh.Links().size()) << "step " << step;
    EXPECT_EQ(MismatchedLinks(moving.Links(), fresh.Links()), 0) << "step " << step;
  }
  EXPECT_NEAR(q_of_link(moving), 0.2, 1e-12);
  EXPECT_EQ(moving.LayoutBuilds(), 1) << "the sheet moved 0.08 < kSlack: one layout throughout";
}

TEST(CouplingSurfaceLattice, KeptCrossingsStayWithinTheToleranceBound) {
  // With a link tolerance, a link keeps its crossing while its triangle's vertices have moved less
  // than the tolerance since it was computed. A sphere creeping by 2e-4 per step while it bends
  // (a few tolerances in all, nodes flipping): every step the links (which exist, in order, their
  // bodies) are those of a fresh Build exactly, and each kept crossing is within the bound of
  // SurfaceLattice::SetLinkTolerance of the exact crossing on its (current) triangle:
  //   |w_k - w_k,exact| <= tol (1 + 1/|cos a|) / h_k,   |q - q_exact| <= tol / (|cos a| |c|),
  // with w_exact the extended barycentric weights where the link's line meets the triangle's plane;
  // the crossing point is the kept weights at the current vertices.
  const double tol = 1e-3;
  const PetscInt n = 24;
  for (const LatticeBox &box : WholeAndHalfBox(n)) {
    TriangleSurface s;
    SurfaceLattice moving;
    ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, tol, &s, &moving));
    const std::vector<Vec3> x0 = s.x;
    const int steps = 80;
    size_t link_steps = 0, kept_differ = 0;
    int flips = 0;
    double worst = 0;  // largest error over its bound
    const PetscInt evaluations0 = moving.ExactEvaluations();
    for (int step = 1; step <= steps; ++step) {
      const double drift = 2e-4 * step, bend = 1e-4 * step;
      const std::vector<Vec3> was = s.x;
      DeformSphere(x0, 0.0, drift, bend, &s.x);
      const double motion = MaxMotion(s.x, was);
      ASSERT_LT(motion, tol);
      ASSERT_EQ(moving.Update(s, motion), 0) << "step " << step;
      flips += static_cast<int>(moving.Covered().size() + moving.Uncovered().size());
      SurfaceLattice fresh;
      ASSERT_EQ(fresh.Setup(box), 0);
      ASSERT_EQ(fresh.Build(s), 0);
      const auto &a = moving.Links(), &b = fresh.Links();
      ASSERT_EQ(a.size(), b.size()) << "step " << step;
      for (size_t l = 0; l < a.size(); ++l) {
        ASSERT_TRUE(a[l].node == b[l].node && a[l].dir == b[l].dir && a[l].body == b[l].body)
            << "step " << step << " link " << l;
        kept_differ += a[l].w != b[l].w || a[l].q != b[l].q;
        const auto &t = s.tri[a[l].tri];
        const Vec3 &p0 = s.x[t[0]], &p1 = s.x[t[1]], &p2 = s.x[t[2]];
        const std::array<Vec3, 3> p{p0, p1, p2};
        auto sub = [](const Vec3 &u, const Vec3 &v) { return Vec3{u[0] - v[0], u[1] - v[1], u[2] - v[2]}; };
        auto cross = [](const Vec3 &u, const Vec3 &v) {
          return Vec3{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        };
        auto dot = [](const Vec3 &u, const Vec3 &v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
        const Vec3 nrm = cross(sub(p1, p0), sub(p2, p0));
        const Vec3 o{a[l].node[0] + 0.5, a[l].node[1] + 0.5, a[l].node[2] + 0.5};
        const Vec3 d{(double)kVelocity[a[l].dir][0], (double)kVelocity[a[l].dir][1], (double)kVelocity[a[l].dir][2]};
        const double nn = std::sqrt(dot(nrm, nrm)), dd = std::sqrt(dot(d, d));
        const double cosa = std::fabs(dot(nrm, d)) / (nn * dd);
        const double te = dot(nrm, sub(p0, o)) / dot(nrm, d);
        const Vec3 X{o[0] + te * d[0], o[1] + te * d[1], o[2] + te * d[2]};
        const double qe = std::min(1.0, std::max(1e-6, te));
        const double eps = 1e-12;
        worst = std::max(worst, (std::fabs(a[l].q - qe) - eps) / (tol / (cosa * dd)));
        for (int k = 0; k < 3; ++k) {
          const Vec3 &pi = p[(k + 1) % 3], &pj = p[(k + 2) % 3];
          const double we = dot(nrm, cross(sub(pi, X), sub(pj, X))) / (nn * nn);
          const double h = nn / std::sqrt(dot(sub(pj, pi), sub(pj, pi)));
          worst = std::max(worst, (std::fabs(a[l].w[k] - we) - eps) / (tol * (1 + 1 / cosa) / h));
        }
      }
      link_steps += a.size();
    }
    EXPECT_LE(worst, 1.0) << "a kept crossing is off by more than its bound";
    // Not vacuous: crossings were kept (differing from exact ones), most evaluations skipped, nodes
    // flipped (new links searched while their triangle had drifted), and every triangle was
    // re-referenced several times (the surface moved 0.016 + bending, 16 tolerances).
    EXPECT_GT(kept_differ, link_steps / 4);
    EXPECT_GT(worst, 0.3);  // measured 0.9: the bound is nearly attained
    EXPECT_GT(flips, 0);
    const double exact = static_cast<double>(moving.ExactEvaluations() - evaluations0);
    EXPECT_LT(exact, 0.5 * static_cast<double>(link_steps));
    EXPECT_GT(exact, 0.05 * static_cast<double>(link_steps));
  }
}

TEST(CouplingSurfaceLattice, RestoredKeptStateContinuesBitForBit) {
  // A checkpoint's restart (coupling/coupling_state.h): a lattice built afresh at the surface of
  // step 30 and given the kept state of one that moved there (SaveKept / RestoreKept) has its links
  // to the bit, and keeps them equal over 30 more steps; one built afresh without it has the exact
  // crossings instead of the kept ones, and parts from the moving one.
  const double tol = 1e-3;
  const LatticeBox box = WholeBox(24, true);
  TriangleSurface s;
  SurfaceLattice moving;
  ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, tol, &s, &moving));
  const std::vector<Vec3> x0 = s.x;
  auto update = [&](SurfaceLattice *sl, const std::vector<Vec3> &was) { return sl->Update(s, MaxMotion(s.x, was)); };
  for (int step = 1; step <= 30; ++step) {
    const std::vector<Vec3> was = s.x;
    DeformSphere(x0, 0.0, 2e-4 * step, 1e-4 * step, &s.x);
    ASSERT_EQ(update(&moving, was), 0);
  }
  std::vector<double> saved;
  moving.SaveKept(&saved);
  SurfaceLattice restored, rebuilt, other;
  bool ok = false;
  for (SurfaceLattice *sl : {&restored, &rebuilt, &other}) {
    ASSERT_EQ(sl->Setup(box), 0);
    ASSERT_EQ(sl->SetLinkTolerance(tol), 0);
    ASSERT_EQ(sl->Build(s), 0);
  }
  ASSERT_EQ(restored.RestoreKept(s, saved, &ok), 0);
  EXPECT_TRUE(ok);
  ASSERT_EQ(restored.Links().size(), moving.Links().size());
  EXPECT_EQ(MismatchedLinks(restored.Links(), moving.Links()), 0);
  EXPECT_GT(MismatchedLinks(rebuilt.Links(), moving.Links()), 0);  // kept crossings differ from exact ones
  // A state that is not this lattice's (here: none) is refused, leaving the exact crossings.
  ASSERT_EQ(other.RestoreKept(s, {}, &ok), 0);
  EXPECT_FALSE(ok);
  EXPECT_EQ(MismatchedLinks(other.Links(), rebuilt.Links()), 0);
  int rebuilt_differ = 0;
  for (int step = 31; step <= 60; ++step) {
    const std::vector<Vec3> was = s.x;
    DeformSphere(x0, 0.0, 2e-4 * step, 1e-4 * step, &s.x);
    for (SurfaceLattice *sl : {&moving, &restored, &rebuilt}) ASSERT_EQ(update(sl, was), 0);
    ASSERT_EQ(restored.Links().size(), moving.Links().size()) << "step " << step;
    EXPECT_EQ(MismatchedLinks(restored.Links(), moving.Links()), 0) << "step " << step;
    EXPECT_EQ(restored.ReEvaluated(), moving.ReEvaluated()) << "step " << step;
    if (rebuilt.Links().size() == moving.Links().size())
      rebuilt_differ += MismatchedLinks(rebuilt.Links(), moving.Links());
  }
  EXPECT_GT(rebuilt_differ, 0);
}

// Flipped nodes that differ, to the bit, between two lists (in order); -1 when the lengths differ.
int MismatchedFlips(const std::vector<FlippedNode> &a, const std::vector<FlippedNode> &b) {
  if (a.size() != b.size()) return -1;
  int mismatched = 0;
  for (size_t i = 0; i < a.size(); ++i)
    mismatched += a[i].node != b[i].node || a[i].body != b[i].body || a[i].tri != b[i].tri || a[i].w != b[i].w ||
                  a[i].point != b[i].point;
  return mismatched;
}

TEST(CouplingSurfaceLattice, TriangleBoundsSkipWorkButChangeNothing) {
  // The per-triangle bounds of an Update (SetTriangleBounds): a triangle still farther from every
  // node than the motion since its clearance was measured is not visited by the swept-node band, and
  // a triangle whose drift plus the motion since is below the link tolerance is not measured again.
  // A sphere creeping by ~2e-4 per step while it bends (the compression column's regime: nodes flip
  // now and then, triangles pass the tolerance every few steps), with and without the bounds: every
  // step the node states, the covered and uncovered nodes, the links, their crossings and the
  // re-evaluated links are the same to the bit, the states are those of a fresh Build, and the
  // bounds skipped most of the work (measured: band visits 0.8 %, drift computations 41 % of the
  // unbounded ones, and 149 of the 150 Updates left the placed triangles to be moved when read).
  for (const double tol : {1e-3, 0.0}) {
    const PetscInt n = 24;
    for (const LatticeBox &box : WholeAndHalfBox(n)) {
      TriangleSurface s, same;
      SurfaceLattice bounded, every;
      ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, tol, &s, &bounded));
      ASSERT_NO_FATAL_FAILURE(BuildTestSphere(box, tol, &same, &every));
      every.SetTriangleBounds(false);
      const std::vector<Vec3> x0 = s.x;
      const int steps = 150;
      int flips = 0;
      for (int step = 1; step <= steps; ++step) {
        const std::vector<Vec3> was = s.x;
        DeformSphere(x0, 0.0, 2e-4 * step, 5e-5 * step, &s.x);
        const double motion = MaxMotion(s.x, was);
        const std::vector<PetscInt> before = States(bounded, n);
        ASSERT_EQ(bounded.Update(s, motion), 0) << "step " << step;
        ASSERT_EQ(every.Update(s, motion), 0) << "step " << step;
        ASSERT_EQ(States(bounded, n), States(every, n)) << "step " << step;
        EXPECT_EQ(MismatchedFlips(bounded.Covered(), every.Covered()), 0) << "step " << step;
        EXPECT_EQ(MismatchedFlips(bounded.Uncovered(), every.Uncovered()), 0) << "step " << step;
        ASSERT_EQ(bounded.Links().size(), every.Links().size()) << "step " << step;
        EXPECT_EQ(MismatchedLinks(bounded.Links(), every.Links()), 0) << "step " << step;
        EXPECT_EQ(bounded.ReEvaluated(), every.ReEvaluated()) << "step " << step;
        flips += static_cast<int>(bounded.Covered().size() + bounded.Uncovered().size());
        if (step % 25 == 0) {
          SurfaceLattice fresh;
          ASSERT_EQ(fresh.Setup(box), 0);
          ASSERT_EQ(fresh.Build(s), 0);
          ExpectStatesAndFlipsOfAFreshBuild(bounded, fresh, box, n, before, step);
        }
      }
      EXPECT_GT(flips, 0);
      EXPECT_LT(bounded.SweptTriangles(), every.SweptTriangles() / 10) << "tolerance " << tol;
      EXPECT_GT(bounded.LazyPlacements(), steps / 2);
      EXPECT_EQ(every.LazyPlacements(), 0);
      if (tol > 0) {
        EXPECT_LT(bounded.DriftEvaluations(), every.DriftEvaluations() / 2);
      }
    }
  }
}

TEST(CouplingSurfaceLattice, LinkToleranceOutsideItsRangeIsRefused) {
  SurfaceLattice sl;
  ASSERT_EQ(sl.Setup(WholeBox(8, true)), 0);
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  const PetscErrorCode negative = sl.SetLinkTolerance(-1e-3), wide = sl.SetLinkTolerance(0.5);
  PetscPopErrorHandler();
  EXPECT_EQ(negative, PETSC_ERR_ARG_OUTOFRANGE);
  EXPECT_EQ(wide, PETSC_ERR_ARG_OUTOFRANGE);
  EXPECT_EQ(sl.LinkTolerance(), SurfaceLattice::kDefaultLinkTolerance);
}

}  // namespace
