// Analytic shapes, periodic assemblies and the model cells (microstructure.h).
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/lattice.h"
#include "geometry/microstructure.h"
#include "geometry/shapes.h"

namespace {

using lbfe::geom::Assembly;
using lbfe::geom::Cylinder;
using lbfe::geom::Point;
using lbfe::geom::Sphere;

TEST(GeometryShapes, SphereIsClosedAndBounded) {
  Sphere s({1, 2, 3}, 2.0);
  EXPECT_TRUE(s.Contains({1, 2, 5}));  // on the surface
  EXPECT_FALSE(s.Contains({1, 2, 5.001}));
  EXPECT_TRUE(s.Contains({1 + 1.4, 2 + 1.4, 3}));
  EXPECT_FALSE(s.Contains({1 + 1.42, 2 + 1.42, 3}));
  const auto b = s.Bounds();
  EXPECT_DOUBLE_EQ(b.lo[0], -1.0);
  EXPECT_DOUBLE_EQ(b.hi[2], 5.0);
  EXPECT_NEAR(s.Volume(), 4.0 / 3.0 * M_PI * 8.0, 1e-12);
}

TEST(GeometryShapes, TiltedFiniteCylinderHasFlatEndsAndTightBounds) {
  // Axis along (1, 1, 0)/sqrt2, radius 1, length 4, centred at the origin.
  Cylinder c({0, 0, 0}, {1, 1, 0}, 1.0, 4.0);
  const double h = 2.0 / std::sqrt(2.0);  // end-cap centre offset per axis
  EXPECT_TRUE(c.Contains({h, h, 0}));
  EXPECT_TRUE(c.Contains({h, h, 1.0}));  // rim of the end cap
  EXPECT_FALSE(c.Contains({h + 0.01, h + 0.01, 0}));
  EXPECT_FALSE(c.Contains({0, 0, 1.01}));
  EXPECT_TRUE(c.Contains({0.7, -0.7, 0}));  // radial distance 0.99
  const auto b = c.Bounds();
  // Extent along x: (L/2)|n_x| + r sqrt(1 - n_x^2) = sqrt2 + 1/sqrt2.
  EXPECT_NEAR(b.hi[0], std::sqrt(2.0) + 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(b.hi[2], 1.0, 1e-12);
  EXPECT_NEAR(c.Volume(), M_PI * 4.0, 1e-12);
  // Every point of a dense sample inside the cylinder lies inside its bounds.
  for (double x = -3; x <= 3; x += 0.1)
    for (double y = -3; y <= 3; y += 0.1)
      for (double z = -1.5; z <= 1.5; z += 0.1)
        if (c.Contains({x, y, z})) {
          EXPECT_GE(x, b.lo[0]);
          EXPECT_LE(x, b.hi[0]);
          EXPECT_GE(y, b.lo[1]);
          EXPECT_LE(y, b.hi[1]);
        }
}

TEST(GeometryShapes, HalfSpaceSolidBehindNormal) {
  lbfe::geom::HalfSpace h({0, 0, 2}, {0, 0, 1});
  EXPECT_TRUE(h.Contains({5, -3, 2}));
  EXPECT_TRUE(h.Contains({5, -3, 1}));
  EXPECT_FALSE(h.Contains({5, -3, 2.01}));
  EXPECT_DOUBLE_EQ(h.Bounds().hi[2], 2.0);
  EXPECT_TRUE(std::isinf(h.Bounds().lo[2]));
}

TEST(GeometryAssembly, PeriodicWrappingSeesImagesAcrossTheBoundary) {
  // A sphere near the x = 0 face of a periodic cell of side 10 is solid just inside x = 10.
  Assembly a({10, 10, 10}, {true, true, false});
  a.Add(std::make_unique<Sphere>(Point{0.5, 5, 5}, 2.0));
  EXPECT_EQ(a.BodyAt({9.5, 5, 5}), 0);   // image at x = 10.5, distance 1
  EXPECT_EQ(a.BodyAt({-0.5, 5, 5}), 0);  // a ghost node
  EXPECT_EQ(a.BodyAt({19.5, 5, 5}), 0);  // two periods away
  EXPECT_EQ(a.BodyAt({7.0, 5, 5}), -1);
  // z is not periodic: no image through z.
  Assembly b({10, 10, 10}, {true, true, false});
  b.Add(std::make_unique<Sphere>(Point{5, 5, 0.5}, 2.0));
  EXPECT_EQ(b.BodyAt({5, 5, 9.5}), -1);
  EXPECT_EQ(b.BodyAt({5, 5, 0.0}), 0);
}

TEST(GeometryAssembly, TouchingBodiesLowestIndexWinsAndContactIsSolid) {
  // Two crossed fibres of radius 1 touching at (2, 2, 2): axes at z = 1 (along x) and z = 3 (along y).
  Assembly a({4, 4, 4}, {true, true, true});
  a.Add(std::make_unique<Cylinder>(Point{2, 2, 1}, Point{1, 0, 0}, 1.0));
  a.Add(std::make_unique<Cylinder>(Point{2, 2, 3}, Point{0, 1, 0}, 1.0));
  EXPECT_EQ(a.BodyAt({2, 2, 2}), 0);  // the contact point belongs to both: lowest index
  EXPECT_EQ(a.BodyAt({2, 2, 2.0001}), 1);
  EXPECT_EQ(a.BodyAt({0.5, 2, 2.0001}), -1);  // above fibre 0, beside fibre 1 (distance 1.5 from its axis)
  // Radius 1.25, axes at z = 1.25 and 3.75: the top line of fibre 0 (y = 2.5, z = 2.5) is a row of
  // nodes, and node (2, 2, 2) at (2.5, 2.5, 2.5) is the contact point itself.
  Assembly c({5, 5, 5}, {true, true, true});
  c.Add(std::make_unique<Cylinder>(Point{2.5, 2.5, 1.25}, Point{1, 0, 0}, 1.25));
  c.Add(std::make_unique<Cylinder>(Point{2.5, 2.5, 3.75}, Point{0, 1, 0}, 1.25));
  std::vector<int> body;
  ASSERT_EQ(lbfe::geom::LatticeBodyIndex(PETSC_COMM_SELF, c, {0, 0, 0}, {5, 5, 5}, &body), 0);
  auto at = [&](int i, int j, int k) { return body[i + 5 * (j + 5 * k)]; };
  EXPECT_EQ(at(2, 2, 2), 0);  // the contact point: solid, counted once, lowest index
  EXPECT_EQ(at(0, 2, 2), 0);  // fibre 0's top line
  EXPECT_EQ(at(2, 0, 2), 1);  // fibre 1's bottom line
  EXPECT_EQ(at(2, 2, 3), 1);
  EXPECT_EQ(at(0, 0, 2), -1);
}

TEST(GeometryLattice, NodeIndexMatchesBodyAtEverywhereIncludingGhosts) {
  std::unique_ptr<Assembly> cell;
  ASSERT_EQ(lbfe::geom::BuildStackUnitCell(PETSC_COMM_SELF, 5.0, 12.0, lbfe::geom::Arrangement::Staggered, &cell), 0);
  // A block with one ghost layer all round (indices -1 .. N).
  const std::array<PetscInt, 3> lo{-1, -1, -1}, n{14, 14, 22};
  std::vector<int> body;
  ASSERT_EQ(lbfe::geom::LatticeBodyIndex(PETSC_COMM_SELF, *cell, lo, n, &body), 0);
  size_t mismatches = 0;
  for (PetscInt k = 0; k < n[2]; ++k)
    for (PetscInt j = 0; j < n[1]; ++j)
      for (PetscInt i = 0; i < n[0]; ++i) {
        const Point x{lo[0] + i + 0.5, lo[1] + j + 0.5, lo[2] + k + 0.5};
        mismatches += body[i + n[0] * (j + n[1] * k)] != cell->BodyAt(x);
      }
  EXPECT_EQ(mismatches, 0u);
}

// BodyAt (binned) against a direct search of every body over images k = -3 .. 3, for a mixed
// assembly of overlapping spheres and tilted finite cylinders, including points outside the domain.
TEST(GeometryAssembly, BinnedBodyAtEqualsDirectSearch) {
  Assembly a({23, 17, 12}, {true, true, false});
  unsigned state = 12345;
  auto uniform = [&state](double lo, double hi) {
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * (state >> 8) / double(1u << 24);
  };
  for (int b = 0; b < 30; ++b) {
    const Point c{uniform(-2, 25), uniform(-2, 19), uniform(0, 12)};
    if (b % 2)
      a.Add(std::make_unique<Sphere>(c, uniform(0.5, 4)));
    else
      a.Add(std::make_unique<Cylinder>(c, Point{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)}, uniform(0.5, 2),
                                       uniform(1, 30)));
  }
  a.Add(std::make_unique<lbfe::geom::HalfSpace>(Point{0, 0, 1}, Point{0, 0, 1}));
  size_t differ = 0, solid = 0;
  for (int n = 0; n < 200000; ++n) {
    const Point p{uniform(-30, 50), uniform(-20, 40), uniform(-2, 14)};
    int expect = -1;
    for (size_t b = 0; b < a.Size() && expect < 0; ++b)
      for (int kx = -3; kx <= 3 && expect < 0; ++kx)
        for (int ky = -3; ky <= 3 && expect < 0; ++ky)
          if (a.Body(b).Contains({p[0] + kx * 23.0, p[1] + ky * 17.0, p[2]})) expect = static_cast<int>(b);
    differ += a.BodyAt(p) != expect;
    solid += expect >= 0;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(solid, 20000u);
  EXPECT_LT(solid, 180000u);
}

TEST(GeometryCells, SimpleCubicAndSquareArrayRadii) {
  double a;
  ASSERT_EQ(lbfe::geom::SimpleCubicRadius(PETSC_COMM_SELF, 40.0, 0.125, &a), 0);
  EXPECT_NEAR(4.0 / 3.0 * M_PI * a * a * a / (40.0 * 40.0 * 40.0), 0.125, 1e-12);
  double L;
  ASSERT_EQ(lbfe::geom::SimpleCubicSide(PETSC_COMM_SELF, a, 0.125, &L), 0);
  EXPECT_NEAR(L, 40.0, 1e-10);
  ASSERT_EQ(lbfe::geom::SquareArrayRadius(PETSC_COMM_SELF, 50.0, 0.3, &a), 0);
  EXPECT_NEAR(M_PI * a * a / 2500.0, 0.3, 1e-12);
  ASSERT_EQ(lbfe::geom::SquareArraySide(PETSC_COMM_SELF, a, 0.3, &L), 0);
  EXPECT_NEAR(L, 50.0, 1e-10);

  std::unique_ptr<Assembly> cell;
  ASSERT_EQ(lbfe::geom::BuildSimpleCubicCell(PETSC_COMM_SELF, 40.0, 0.125, &cell), 0);
  double porosity;
  ASSERT_EQ(lbfe::geom::LatticePorosity(PETSC_COMM_SELF, *cell, &porosity), 0);
  // Node counting misses or adds fractions of the surface cells (radius 12.4 nodes here); the
  // error of such lattice-point counts is well below 2 % at these radii.
  EXPECT_NEAR(1.0 - porosity, 0.125, 0.02 * 0.125);
  ASSERT_EQ(lbfe::geom::BuildSquareArrayCell(PETSC_COMM_SELF, 50.0, 0.3, 1.0, &cell), 0);
  ASSERT_EQ(lbfe::geom::LatticePorosity(PETSC_COMM_SELF, *cell, &porosity), 0);
  EXPECT_NEAR(1.0 - porosity, 0.3, 0.02 * 0.3);  // radius 15.5 nodes
}

TEST(GeometryCells, BadParametersFailWithAnError) {
  PetscPushErrorHandler(PetscIgnoreErrorHandler, nullptr);
  double a;
  std::unique_ptr<Assembly> cell;
  EXPECT_NE(lbfe::geom::SimpleCubicRadius(PETSC_COMM_SELF, 40.0, 0.6, &a), 0);  // > pi/6
  EXPECT_NE(lbfe::geom::SquareArrayRadius(PETSC_COMM_SELF, 40.0, 0.8, &a), 0);  // > pi/4
  EXPECT_NE(lbfe::geom::BuildStackUnitCell(PETSC_COMM_SELF, 6.0, 5.0, lbfe::geom::Arrangement::Inline, &cell), 0);
  ASSERT_EQ(lbfe::geom::BuildSimpleCubicCell(PETSC_COMM_SELF, 10.5, 0.1, &cell), 0);
  double porosity;
  EXPECT_NE(lbfe::geom::LatticePorosity(PETSC_COMM_SELF, *cell, &porosity), 0);  // 10.5 nodes
  PetscPopErrorHandler();
}

}  // namespace
