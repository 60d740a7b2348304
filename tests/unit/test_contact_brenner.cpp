// Brenner's (1961) exact resistance of a sphere approaching a plane wall (src/contact/brenner.h):
// the published values lambda(0.1) = 11.46 and lambda(0.2) = 6.341, the Cox & Brenner (1967)
// small-gap expansion, Lorentz's far field, and the series' convergence at very small gaps.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/brenner.h"

namespace {

using namespace lbfe::contact;

TEST(Brenner, PublishedValues) {
  EXPECT_NEAR(BrennerSphereWall(0.1), 11.46, 0.005);
  EXPECT_NEAR(BrennerSphereWall(0.2), 6.341, 0.0005);
}

// Small gaps: lambda ~ a/h + (1/5) ln(a/h) + 0.971, within 1 % at h/a = 0.01 (the series gives
// 101.896, the expansion 101.892) and closer still further in.
TEST(Brenner, CoxBrennerSmallGap) {
  for (double h : {0.01, 1e-3, 1e-4}) {
    const double exact = BrennerSphereWall(h), asym = CoxBrennerSphereWall(h);
    EXPECT_NEAR(exact / asym, 1.0, 0.01) << "h/a = " << h;
  }
  EXPECT_NEAR(BrennerSphereWall(0.01) / CoxBrennerSphereWall(0.01), 1.0, 1e-4);
  // The expansion's error falls with the gap (it is O(h ln h) relative to a/h).
  EXPECT_LT(std::fabs(BrennerSphereWall(1e-3) - CoxBrennerSphereWall(1e-3)),
            std::fabs(BrennerSphereWall(1e-2) - CoxBrennerSphereWall(1e-2)));
}

// Far field: lambda -> 1 + (9/8)(a/z), z the centre's height; the next reflection is
// (9/8 a/z)^2, so the difference from Lorentz falls like (a/z)^2.
TEST(Brenner, LorentzFarField) {
  for (double z : {10.0, 20.0, 100.0}) {
    const double h = z - 1.0;
    const double exact = BrennerSphereWall(h), lorentz = LorentzSphereWall(h);
    const double second = std::pow(9.0 / 8.0 / z, 2);
    EXPECT_NEAR(exact - lorentz, second, 0.25 * second) << "z/a = " << z;
  }
  EXPECT_NEAR(BrennerSphereWall(1e4), 1.0, 2e-4);
}

// Monotone in the gap, finite and convergent down to h/a = 1e-6; invalid gaps give NaN.
TEST(Brenner, MonotoneAndDefined) {
  double previous = INFINITY;
  for (double h = 1e-6; h < 100; h *= 1.5) {
    const double l = BrennerSphereWall(h);
    ASSERT_TRUE(std::isfinite(l)) << h;
    EXPECT_LT(l, previous) << h;
    EXPECT_GT(l, 1.0) << h;
    previous = l;
  }
  EXPECT_NEAR(BrennerSphereWall(1e-6) * 1e-6, 1.0, 1e-4);
  EXPECT_TRUE(std::isnan(BrennerSphereWall(0.0)));
  EXPECT_TRUE(std::isnan(BrennerSphereWall(-0.1)));
}

// Two equal spheres approaching each other (Brenner's free-surface series, per approach speed):
// values of the same series summed in 40-digit arithmetic (mpmath), the far field 1 + (3/4)(2a/r)/...
// (the first reflection, per approach speed halved), and the Jeffrey & Onishi (1984) small-gap
// form a/(4h) + (9/40) ln(a/h) + 0.6728, whose error falls like h ln h.
TEST(Brenner, TwoSpheres) {
  EXPECT_NEAR(BrennerTwoSpheres(0.2), 2.3127716, 1e-6);
  EXPECT_NEAR(BrennerTwoSpheres(0.1), 3.7066488, 1e-6);
  EXPECT_NEAR(BrennerTwoSpheres(0.01), 26.711147, 1e-5);
  EXPECT_NEAR(BrennerTwoSpheres(1e-3) - JeffreyTwoSpheres(1e-3), 0.0003, 0.0002);
  EXPECT_LT(std::fabs(BrennerTwoSpheres(1e-3) - JeffreyTwoSpheres(1e-3)),
            std::fabs(BrennerTwoSpheres(1e-2) - JeffreyTwoSpheres(1e-2)));
  // Far apart: each sphere moves at U/2 into the other's Stokeslet, 3a/(2r) of its speed back
  // (first reflection); the next reflection is (3a/(2r))^2.
  for (double r : {20.0, 100.0}) {
    const double h = r - 2.0, first = 0.5 * (1.0 + 1.5 / r), second = std::pow(1.5 / r, 2);
    EXPECT_NEAR(BrennerTwoSpheres(h) / first - 1.0, second, 0.3 * second) << "r/a = " << r;
  }
  // Monotone; at small gaps weaker than the sphere-wall squeeze per approach speed (the mid-plane
  // slips): a/(4h) against a/(2h) for one sphere moving at U/2 towards a wall.
  double previous = INFINITY;
  for (double h = 1e-5; h < 100; h *= 1.5) {
    const double l = BrennerTwoSpheres(h);
    ASSERT_TRUE(std::isfinite(l)) << h;
    EXPECT_LT(l, previous) << h;
    if (h < 1) {
      EXPECT_LT(l, 0.5 * BrennerSphereWall(h)) << h;
    }
    previous = l;
  }
  EXPECT_TRUE(std::isnan(BrennerTwoSpheres(0.0)));
}

}  // namespace
