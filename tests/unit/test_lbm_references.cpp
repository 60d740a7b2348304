// Drag references: the interpolations return the tabulated values at the table points, are
// monotone between them, and the dilute series agree with the tables where both apply.
#include <gtest/gtest.h>

#include "lbm/references.h"

namespace {

using namespace lbfe::lbm;

TEST(LbmReferences, ZickHomsyTableAndDiluteSeries) {
  EXPECT_DOUBLE_EQ(SphereArrayDragZickHomsy(0.125), 4.292);
  EXPECT_DOUBLE_EQ(SphereArrayDragZickHomsy(0.343), 15.4);
  // Hasimoto / Sangani–Acrivos series vs Zick & Homsy at the two most dilute entries.
  EXPECT_NEAR(SphereArrayDragDilute(0.027), 2.008, 0.01 * 2.008);
  EXPECT_NEAR(SphereArrayDragDilute(0.064), 2.810, 0.01 * 2.810);
  double prev = 1.0;
  for (double c = 0.001; c < 0.52; c += 0.005) {
    const double K = SphereArrayDragZickHomsy(c);
    EXPECT_GT(K, prev) << "c = " << c;
    prev = K;
  }
  EXPECT_NEAR(SphereArrayDragZickHomsy(1e-6), 1.0, 0.02) << "an isolated sphere has K -> 1 (Stokes)";
}

TEST(LbmReferences, SanganiAcrivosTableAndDiluteSeries) {
  EXPECT_DOUBLE_EQ(CylinderArrayDragSanganiAcrivos(0.1), 24.83);
  EXPECT_DOUBLE_EQ(CylinderArrayDragSanganiAcrivos(0.4), 217.9);
  EXPECT_NEAR(CylinderArrayDragDilute(0.05), 15.56, 0.02 * 15.56);
  double prev = 0.0;
  for (double c = 0.01; c < 0.6; c += 0.01) {
    const double F = CylinderArrayDragSanganiAcrivos(c);
    EXPECT_GT(F, prev) << "c = " << c;
    prev = F;
  }
}

}  // namespace
