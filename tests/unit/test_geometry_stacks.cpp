// Orthogonal fibre stacks (docs/references.md, Micro-structures): positions, periodic cells, exact and lattice
// porosity.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "geometry/lattice.h"
#include "geometry/microstructure.h"

namespace {

using namespace lbfe::geom;

const Arrangement kBoth[] = {Arrangement::Inline, Arrangement::Staggered};

double AxisDistance(const FibreAxis &a, const FibreAxis &b) {
  // Distance between an x-fibre and a y-fibre (perpendicular skew lines) is |dz|; parallel fibres
  // are apart by the in-plane and vertical separations.
  if (a.direction != b.direction) return std::fabs(a.centre[2] - b.centre[2]);
  const int across = 1 - a.direction;
  return std::hypot(a.centre[across] - b.centre[across], a.centre[2] - b.centre[2]);
}

TEST(GeometryStacks, LayersAreOrthogonalTouchingAndNeverOverlap) {
  for (Arrangement arr : kBoth)
    for (double s : {1.0, 1.5, 3.0}) {
      StackParams p;
      p.diameter = 1.0;
      p.spacing = s;
      p.layers = 6;
      p.arrangement = arr;
      p.fibres_per_layer = 3;
      const auto axes = StackFibreAxes(p);
      ASSERT_EQ(axes.size(), 18u);
      const double period = 3 * s;
      for (size_t i = 0; i < axes.size(); ++i) {
        EXPECT_EQ(axes[i].direction, axes[i].layer % 2);
        EXPECT_DOUBLE_EQ(axes[i].centre[2], axes[i].layer + 0.5);
        for (size_t j = i + 1; j < axes.size(); ++j) {
          // Closest periodic image in-plane: no two fibres closer than d (touching allowed).
          FibreAxis b = axes[j];
          double best = 1e300;
          for (int shift = -1; shift <= 1; ++shift) {
            FibreAxis c = b;
            c.centre[1 - c.direction] += shift * period;
            best = std::min(best, AxisDistance(axes[i], c));
          }
          EXPECT_GE(best, p.diameter - 1e-12) << ArrangementName(arr) << " s=" << s << " fibres " << i << "," << j;
          if (axes[j].layer == axes[i].layer + 1) {
            EXPECT_DOUBLE_EQ(best, p.diameter);  // successive layers touch
          }
        }
      }
    }
}

TEST(GeometryStacks, StaggeredShiftsEverySecondSameOrientationLayerByHalfSpacing) {
  const double s = 4.0;
  for (int l = 0; l < 8; ++l) {
    EXPECT_DOUBLE_EQ(LayerOffset(Arrangement::Inline, s, l), LayerOffset(Arrangement::Inline, s, l + 2));
    EXPECT_DOUBLE_EQ(
        std::fabs(LayerOffset(Arrangement::Staggered, s, l) - LayerOffset(Arrangement::Staggered, s, l + 2)), 0.5 * s);
    EXPECT_DOUBLE_EQ(LayerOffset(Arrangement::Staggered, s, l), LayerOffset(Arrangement::Staggered, s, l + 4));
  }
}

TEST(GeometryStacks, UnitCellIsPeriodicAndTheSmallestOne) {
  for (Arrangement arr : kBoth) {
    std::unique_ptr<Assembly> cell;
    ASSERT_EQ(BuildStackUnitCell(PETSC_COMM_SELF, 2.0, 5.0, arr, &cell), 0);
    const Point L = cell->Length();
    EXPECT_DOUBLE_EQ(L[2], StackPeriodLayers(arr) * 2.0);
    // A column of many layers, unwrapped in z, agrees with the cell wrapped in z.
    StackParams p{2.0, 5.0, 4 * StackPeriodLayers(arr), arr, 1};
    std::unique_ptr<Assembly> column;
    ASSERT_EQ(BuildStackColumn(PETSC_COMM_SELF, p, 0.0, p.layers * 2.0, &column), 0);
    size_t differ = 0, solid = 0;
    for (double z = 0.05; z < p.layers * 2.0; z += 0.3)
      for (double y = -4.9; y < 10; y += 0.37)
        for (double x = -4.9; x < 10; x += 0.41) {
          const bool in = cell->Contains({x, y, z});
          differ += in != column->Contains({x, y, z});
          solid += in;
        }
    EXPECT_EQ(differ, 0u);
    EXPECT_GT(solid, 0u);
    // Half the period in z is not a period: the structure differs there (so the cell is smallest
    // along z); same for half the spacing in-plane.
    size_t shifted_z = 0, shifted_y = 0;
    for (double z = 0.05; z < L[2]; z += 0.2)
      for (double y = 0.05; y < L[1]; y += 0.2)
        for (double x = 0.05; x < L[0]; x += 0.2) {
          shifted_z += cell->Contains({x, y, z}) != cell->Contains({x, y, z + 0.5 * L[2]});
          shifted_y += cell->Contains({x, y, z}) != cell->Contains({x, y + 0.5 * L[1], z});
        }
    EXPECT_GT(shifted_z, 0u) << ArrangementName(arr);
    EXPECT_GT(shifted_y, 0u) << ArrangementName(arr);
  }
}

TEST(GeometryStacks, PorosityFormulaAndItsInversions) {
  EXPECT_NEAR(StackPorosity(1.0, 1.0), 1.0 - M_PI / 4.0, 1e-15);
  double s, d;
  ASSERT_EQ(StackSpacingForPorosity(PETSC_COMM_SELF, 3.0, 0.8, &s), 0);
  EXPECT_NEAR(StackPorosity(3.0, s), 0.8, 1e-14);
  ASSERT_EQ(StackDiameterForPorosity(PETSC_COMM_SELF, 20.0, 0.6, &d), 0);
  EXPECT_NEAR(StackPorosity(d, 20.0), 0.6, 1e-14);
  PetscPushErrorHandler(PetscIgnoreErrorHandler, nullptr);
  EXPECT_NE(StackSpacingForPorosity(PETSC_COMM_SELF, 3.0, 0.2, &s), 0);  // below 1 - pi/4
  EXPECT_NE(StackDiameterForPorosity(PETSC_COMM_SELF, 3.0, 1.0, &d), 0);
  StackParams bad{2.0, 1.9, 4, Arrangement::Inline, 1};
  EXPECT_NE(CheckStackParams(PETSC_COMM_SELF, bad), 0);  // s < d: overlapping fibres
  bad.spacing = 2.0;
  bad.layers = 0;
  EXPECT_NE(CheckStackParams(PETSC_COMM_SELF, bad), 0);
  std::unique_ptr<Assembly> column;
  StackParams tall{2.0, 4.0, 5, Arrangement::Staggered, 2};
  EXPECT_NE(BuildStackColumn(PETSC_COMM_SELF, tall, 1.0, 10.0, &column), 0);  // top 11 > 10
  PetscPopErrorHandler();
}

// Bound on the node-counting error: a node can be misassigned only within half a cell diagonal
// (sqrt2/2 in the fibre cross-section) of the surface, an annulus of area ~ 2 sqrt2 pi R around a
// disk of area pi R^2, so |n_lattice - n| <= (1 - n) 2 sqrt2 / R = (1 - n) 4 sqrt2 / d.
double CountingBound(double d, double n) {
  return (1.0 - n) * 4.0 * std::sqrt(2.0) / d;
}

// Lattice porosity of the unit cell -> 1 - pi d/(4 s) as d grows at fixed s/d. Lattice-point
// counts fluctuate with d (Gauss circle problem), so the trend is asserted on the mean error over
// a coarse and a fine group of diameters.
TEST(GeometryStacks, LatticePorosityConvergesToExact) {
  for (Arrangement arr : kBoth)
    for (double ratio : {1.0, 2.0, 3.0}) {
      double coarse = 0, fine = 0, worst = 0;
      for (int d : {4, 6, 8, 10, 34, 36, 38, 40}) {
        std::unique_ptr<Assembly> cell;
        ASSERT_EQ(BuildStackUnitCell(PETSC_COMM_SELF, d, ratio * d, arr, &cell), 0);
        double n;
        ASSERT_EQ(LatticePorosity(PETSC_COMM_SELF, *cell, &n), 0);
        const double exact = StackPorosity(d, ratio * d), err = std::fabs(n - exact);
        (d <= 10 ? coarse : fine) += err / 4;
        worst = std::max(worst, err / CountingBound(d, exact));
        std::printf("%-9s s/d %.0f d %2d: lattice %.6f exact %.6f error %.2e (%.2f of bound)\n", ArrangementName(arr),
                    ratio, d, n, exact, err, err / CountingBound(d, exact));
      }
      // Measured: worst 0.14 of the bound, fine/coarse 0.1-0.2 (O(1/d) gives 0.17).
      EXPECT_LT(worst, 0.25) << ArrangementName(arr) << " s/d " << ratio;
      EXPECT_LT(fine, 0.35 * coarse) << ArrangementName(arr) << " s/d " << ratio;
    }
}

TEST(GeometryStacks, Lattice200CubedIsFast) {
  StackParams p{10.0, 25.0, 18, Arrangement::Staggered, 8};
  std::unique_ptr<Assembly> column;
  ASSERT_EQ(BuildStackColumn(PETSC_COMM_SELF, p, 10.0, 200.0, &column), 0);
  std::vector<int> body;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(LatticeBodyIndex(PETSC_COMM_SELF, *column, {0, 0, 0}, {200, 200, 200}, &body), 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  size_t fluid = 0;
  for (int b : body) fluid += b < 0;
  // Stack region is 180 of the 200 nodes in z; the remainder is fluid.
  const double n_stack = 1.0 - (1.0 - fluid / 8e6) * 200.0 / 180.0;
  std::printf("200^3 staggered column: %.2f s, stack porosity %.5f (exact %.5f)\n", seconds, n_stack,
              StackPorosity(10.0, 25.0));
  EXPECT_LT(std::fabs(n_stack - StackPorosity(10.0, 25.0)), 0.25 * CountingBound(10.0, StackPorosity(10.0, 25.0)));
  EXPECT_LT(seconds, 20.0);
}

}  // namespace
