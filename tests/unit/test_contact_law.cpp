// The contact law and the surface probes (src/contact/): conservation of force and torque between
// two bodies, the plane's reaction, the repulsion's equilibrium gap, the discrete mean curvature,
// and the lubrication force of a sphere near a wall against Reynolds' integral.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact/law.h"
#include "contact/surface_contact.h"
#include "contact_geometry_fixture.h"

namespace {

using namespace lbfe::contact;

ContactLaw StiffLaw() {
  ContactLaw law;
  law.sc = 0.05;
  law.sigma = 0.01;
  law.amplitude = 1.0;
  return law;
}

TEST(ContactLaw, RepulsionIsContinuousAndCarriesTractionAtTheEquilibriumGap) {
  const ContactLaw law = StiffLaw();
  EXPECT_EQ(law.Repulsion(law.sc), 0.0);
  EXPECT_NEAR(law.Repulsion(law.sc - 1e-9), 1e-9 * law.amplitude / law.sigma, 1e-12);
  for (double p : {0.1, 1.0, 10.0}) EXPECT_NEAR(law.Repulsion(law.EquilibriumGap(p)), p, 1e-12 * p);
  // Stiffness is the derivative of the repulsion with respect to closing the gap.
  const double s = 0.02, h = 1e-7;
  EXPECT_NEAR(law.RepulsionStiffness(s), (law.Repulsion(s - h) - law.Repulsion(s + h)) / (2 * h),
              1e-6 * law.RepulsionStiffness(s));
  // Beyond kLinearRatio A the repulsion goes on linearly, continuous with a continuous slope.
  const double sl = law.LinearGap();
  EXPECT_NEAR(law.Repulsion(sl), ContactLaw::kLinearRatio * law.amplitude, 1e-9);
  EXPECT_NEAR(law.Repulsion(sl - 1e-9), law.Repulsion(sl) + 1e-9 * law.RepulsionStiffness(sl), 1e-9);
  EXPECT_NEAR(law.Repulsion(sl - 1.0) - law.Repulsion(sl - 2.0), -law.RepulsionStiffness(sl), 1e-6);
}

TEST(ContactLaw, LubricationVanishesAtTheCutoffAndIsClippedBelowTheMinimumGap) {
  ContactLaw law;
  law.viscosity = 0.2;
  law.cutoff = 1.0;
  law.min_gap = 0.01;
  EXPECT_EQ(law.LubricationCoefficient(1.0, 0.5), 0.0);
  EXPECT_NEAR(law.LubricationCoefficient(0.5, 0.5), 3 * 0.2 * 2.0 * (4.0 - 1.0), 1e-12);
  EXPECT_EQ(law.LubricationCoefficient(0.001, 0.5), law.LubricationCoefficient(0.01, 0.5));
  // Critical time step: the smaller of the spring's and the dashpot's.
  law.sc = 0.1;
  law.sigma = 0.01;
  law.amplitude = 2.0;
  const double m = 3.0;
  const double spring = 2 * std::sqrt(m / ((2.0 + 1.0) / 0.01));
  const double dashpot = 2 * m / law.LubricationCoefficient(0.01, 0.5);
  EXPECT_NEAR(CriticalTimeStep(law, m, 1.0, 0.5), std::min(spring, dashpot), 1e-12);
}

TEST(ContactSurface, MeanCurvatureOfASphereIsOneOverItsRadius) {
  ContactGeometry g;
  AddIcosphere(&g, 2.0, {0, 0, 0}, 4, 0);
  const auto h = MeanCurvature(g);
  // The area-weighted mean is exact for a closed surface (Steiner); single vertices scatter with
  // the mesh's irregularity (the icosphere's twelve five-valent vertices read 15% high).
  double mean = 0, worst = 0;
  for (double v : h) {
    mean += v / h.size();
    worst = std::max(worst, std::fabs(v - 0.5));
  }
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_LT(worst, 0.2 * 0.5);
}

// Two overlapping spheres with random velocities, probed both ways: the forces on all vertices sum
// to zero and so do their moments.
TEST(ContactSurface, ForcesBetweenBodiesAreEqualAndOppositeAndConserveTorque) {
  ContactGeometry g;
  AddIcosphere(&g, 1.0, {0, 0, 0}, 3, 0);
  AddIcosphere(&g, 0.7, {1.62, 0.2, -0.1}, 3, 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto &v : g.v) v = {u(rng), u(rng), u(rng)};
  ContactSetup setup;
  setup.law = StiffLaw();
  setup.law.viscosity = 0.1;
  setup.law.cutoff = 0.1;
  setup.law.min_gap = 0.001;
  setup.probe_spacing = 0.05;
  setup.depth = 0.2;
  SurfaceContact contact;
  ASSERT_EQ(contact.Setup(PETSC_COMM_SELF, setup), 0);
  g.curvature = MeanCurvature(g);
  ContactResult r;
  ASSERT_EQ(contact.Evaluate(g, &r), 0);
  ASSERT_GT(r.active, 50);
  EXPECT_LT(r.min_gap, 0.0);  // they interpenetrate
  double f[3] = {0, 0, 0}, m[3] = {0, 0, 0}, scale = 0, arm = 0;
  for (size_t i = 0; i < g.x.size(); ++i) {
    const Vec3 &x = g.x[i], &fi = r.force[i];
    for (int a = 0; a < 3; ++a) f[a] += fi[a];
    m[0] += x[1] * fi[2] - x[2] * fi[1];
    m[1] += x[2] * fi[0] - x[0] * fi[2];
    m[2] += x[0] * fi[1] - x[1] * fi[0];
    scale += std::sqrt(fi[0] * fi[0] + fi[1] * fi[1] + fi[2] * fi[2]);
    arm = std::max(arm, std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(std::fabs(f[a]), 1e-12 * scale);
    EXPECT_LT(std::fabs(m[a]), 1e-12 * scale * arm);
  }
  // The pair pushes the small sphere away from the big one (+x).
  double fx1 = 0;
  for (size_t i = 0; i < g.x.size(); ++i)
    if (i >= g.x.size() / 2) fx1 += r.force[i][0];
  EXPECT_GT(fx1, 0.0);
}

// A flat square patch parallel to a plane at gap s: every probe sees the same gap, so the plane's
// reaction is the traction times the area, and it balances the force on the patch.
TEST(ContactSurface, PlaneReactionIsTractionTimesArea) {
  ContactGeometry g;
  const double s = 0.03;
  g.x = {{0, 0, s}, {2, 0, s}, {2, 3, s}, {0, 3, s}};
  g.v.assign(4, {0, 0, 0});
  g.tri = {{0, 2, 1}, {0, 3, 2}};  // normals -z: facing the plane below
  g.body = {0, 0};
  g.probe = {1, 1};
  g.target = {1, 1};
  ContactSetup setup;
  setup.law = StiffLaw();
  setup.planes = {Plane{{0, 0, 1}, 0.0, {0, 0, 0}}};
  setup.probe_spacing = 0.4;
  SurfaceContact contact;
  ASSERT_EQ(contact.Setup(PETSC_COMM_SELF, setup), 0);
  ContactResult r;
  ASSERT_EQ(contact.Evaluate(g, &r), 0);
  const double expected = setup.law.Repulsion(s) * 6.0;
  EXPECT_NEAR(r.plane_force[0][2], -expected, 1e-12 * expected);
  double fz = 0;
  for (const auto &f : r.force) fz += f[2];
  EXPECT_NEAR(fz, expected, 1e-12 * expected);
}

// A sphere of radius R at gap h0 from a wall, approaching at U: the lubrication term integrated by
// the probes against Reynolds' pressure 3 mu U R / h^2 minus its value at the cut-off c,
//   F = 6 pi mu U R^2 [(1/h0 - 1/c) - (c - h0)/c^2]   (h = h0 + r^2/(2R), the gap up to c).
TEST(ContactSurface, LubricationOfASphereNearAWallMatchesReynolds) {
  ContactGeometry g;
  const double R = 1.0, h0 = 0.02, c = 0.2, mu = 0.3, U = 0.1;
  AddIcosphere(&g, R, {0, 0, R + h0}, 6, 0);
  for (auto &v : g.v) v = {0, 0, -U};
  g.curvature = MeanCurvature(g);
  ContactSetup setup;
  setup.law.viscosity = mu;
  setup.law.cutoff = c;
  setup.law.min_gap = 1e-4;
  setup.planes = {Plane{{0, 0, 1}, 0.0, {0, 0, 0}}};
  setup.probe_spacing = 0.005;
  setup.body_contact = false;
  SurfaceContact contact;
  ASSERT_EQ(contact.Setup(PETSC_COMM_SELF, setup), 0);
  ContactResult r;
  ASSERT_EQ(contact.Evaluate(g, &r), 0);
  const double reynolds = 6 * M_PI * mu * U * R * R * ((1 / h0 - 1 / c) - (c - h0) / (c * c));
  EXPECT_NEAR(-r.plane_force[0][2], reynolds, 0.03 * reynolds);
}

}  // namespace
