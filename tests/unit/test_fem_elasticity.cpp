// P1 elasticity on the committed irregular cube mesh: rigid-body modes in the kernel of K, mass
// totals, the traction patch test (uniaxial stress reproduced exactly), the outward surface; and
// the beam references; a Dirichlet condition on an internal face group (a mirror-symmetry plane
// through the body, generated with gmsh).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "fem/beam.h"
#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "fem/surface.h"

namespace {

using lbfe::fem::ElasticSolid;

const std::string kCube = std::string(LBFE_SOURCE_DIR) + "/meshes/cube.msh";
const lbfe::fem::Material kSteel{200e9, 0.3, 7800.0};

void LoadCube(ElasticSolid *solid) {
  DM dm;
  ASSERT_EQ(lbfe::fem::LoadMesh(PETSC_COMM_WORLD, kCube, {{3, 1, "body_0"}}, lbfe::fem::Partitioner::Metis, &dm), 0);
  ASSERT_EQ(solid->Setup(dm, kSteel), 0);
}

// Fills v with f(X) at every vertex.
template <class F>
void Fill(const ElasticSolid &solid, Vec v, F f) {
  const PetscScalar *x;
  PetscScalar *a;
  PetscInt n;
  VecGetLocalSize(v, &n);
  VecGetArrayRead(solid.Coordinates(), &x);
  VecGetArray(v, &a);
  for (PetscInt i = 0; i < n; i += 3) f(&x[i], &a[i]);
  VecRestoreArray(v, &a);
  VecRestoreArrayRead(solid.Coordinates(), &x);
}

TEST(FemElasticity, RigidBodyModesCostNoStrainEnergy) {
  ElasticSolid solid;
  LoadCube(&solid);
  Vec r, Kr;
  solid.CreateVector(&r);
  solid.CreateVector(&Kr);
  PetscReal knorm;
  MatNorm(solid.Stiffness(), NORM_INFINITY, &knorm);
  // Translation (1, -2, 0.5) plus rotation ω × X with ω = (0.3, -0.1, 0.7).
  Fill(solid, r, [](const PetscScalar *x, PetscScalar *u) {
    const double w[3] = {0.3, -0.1, 0.7};
    u[0] = 1 + w[1] * x[2] - w[2] * x[1];
    u[1] = -2 + w[2] * x[0] - w[0] * x[2];
    u[2] = 0.5 + w[0] * x[1] - w[1] * x[0];
  });
  MatMult(solid.Stiffness(), r, Kr);
  PetscReal res, rn;
  VecNorm(Kr, NORM_INFINITY, &res);
  VecNorm(r, NORM_INFINITY, &rn);
  EXPECT_LT(res, 1e-12 * knorm * rn);
  VecDestroy(&r);
  VecDestroy(&Kr);
}

TEST(FemElasticity, LumpedAndConsistentMassBothTotalRhoV) {
  ElasticSolid solid;
  LoadCube(&solid);
  PetscReal volume, lumped;
  solid.Volume(&volume);
  EXPECT_NEAR(volume, 1.0, 1e-12) << "unit cube";
  VecSum(solid.LumpedMass(), &lumped);
  EXPECT_NEAR(lumped, 3 * kSteel.rho * volume, 1e-9 * lumped) << "rho V per component";
  Vec ex, Mex;
  solid.CreateVector(&ex);
  solid.CreateVector(&Mex);
  Fill(solid, ex, [](const PetscScalar *, PetscScalar *u) { u[0] = 1, u[1] = 0, u[2] = 0; });
  MatMult(solid.Mass(), ex, Mex);
  PetscScalar m;
  VecDot(ex, Mex, &m);
  EXPECT_NEAR(m, kSteel.rho, 1e-9 * kSteel.rho) << "1ᵀ M 1 along x = total mass";
  VecDestroy(&ex);
  VecDestroy(&Mex);
}

// Traction σ on x = 1, symmetry planes x = 0, y = 0, z = 0 (u·n = 0): uniaxial stress, exact for P1:
// u = (σ x / E, -ν σ y / E, -ν σ z / E) (Zienkiewicz & Taylor, patch test form B).
TEST(FemElasticity, UniaxialTractionIsReproducedExactly) {
  ElasticSolid solid;
  LoadCube(&solid);
  ASSERT_EQ(solid.AddDirichlet(21, {true, false, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(23, {false, true, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(25, {false, false, true}), 0);
  const PetscReal sigma = 1e6, t[3] = {sigma, 0, 0};
  Vec F, u, exact;
  solid.CreateVector(&F);
  solid.CreateVector(&u);
  solid.CreateVector(&exact);
  ASSERT_EQ(solid.AddTraction(22, t, F), 0);
  PetscReal total;
  VecSum(F, &total);
  EXPECT_NEAR(total, sigma * 1.0, 1e-9 * sigma) << "traction integrates to σ A";
  ASSERT_EQ(solid.SolveStatic(F, u, 1e-13), 0);
  const PetscReal E = kSteel.E, nu = kSteel.nu;
  Fill(solid, exact, [&](const PetscScalar *x, PetscScalar *v) {
    v[0] = sigma * x[0] / E, v[1] = -nu * sigma * x[1] / E, v[2] = -nu * sigma * x[2] / E;
  });
  PetscReal scale, err;
  VecNorm(exact, NORM_INFINITY, &scale);
  VecAXPY(u, -1.0, exact);
  VecNorm(u, NORM_INFINITY, &err);
  EXPECT_LT(err, 1e-10 * scale);
  // Every cell: σ_xx = σ, all other stress components zero.
  std::vector<lbfe::fem::SymTensor> stress;
  solid.CellStrainStress(exact, nullptr, &stress);
  for (const auto &s : stress) {
    EXPECT_NEAR(s[0], sigma, 1e-9 * sigma);
    for (int k = 1; k < 6; ++k) EXPECT_NEAR(s[k], 0.0, 1e-9 * sigma);
  }
  EXPECT_NEAR(lbfe::fem::VonMises(stress[0]), sigma, 1e-9 * sigma);
  VecDestroy(&F);
  VecDestroy(&u);
  VecDestroy(&exact);
}

// The surface is closed and oriented outward: Σ n A = 0 and (1/3) Σ (x_c · n) A = V (divergence
// theorem with div x = 3).
TEST(FemSurface, TrianglesCloseTheBodyAndPointOutward) {
  ElasticSolid solid;
  LoadCube(&solid);
  lbfe::fem::SolidSurface surface;
  ASSERT_EQ(surface.Build(solid), 0);
  lbfe::fem::SurfaceSnapshot all;
  ASSERT_EQ(surface.GatherAll(&all), 0);
  ASSERT_GT(all.triangles.size(), 100u);
  double nA[3] = {0, 0, 0}, flux = 0;
  for (const auto &t : all.triangles) {
    const double *p[3];
    for (int k = 0; k < 3; ++k) {
      auto it = std::lower_bound(all.vertices.begin(), all.vertices.end(), t.v[k]);
      ASSERT_TRUE(it != all.vertices.end() && *it == t.v[k]);
      p[k] = &all.X[3 * (it - all.vertices.begin())];
    }
    const double e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const double n[3] = {0.5 * (e1[1] * e2[2] - e1[2] * e2[1]), 0.5 * (e1[2] * e2[0] - e1[0] * e2[2]),
                         0.5 * (e1[0] * e2[1] - e1[1] * e2[0])};
    for (int d = 0; d < 3; ++d) {
      nA[d] += n[d];
      flux += (p[0][d] + p[1][d] + p[2][d]) / 3 * n[d] / 3;
    }
    EXPECT_EQ(t.body, 0);
    EXPECT_GE(t.face_tag, 21);
    EXPECT_LE(t.face_tag, 26);
  }
  for (double c : nA) EXPECT_NEAR(c, 0.0, 1e-12);
  EXPECT_NEAR(flux, 1.0, 1e-12);
}

TEST(FemSurface, AddedNodalForcesReachTheExternalForceVector) {
  ElasticSolid solid;
  LoadCube(&solid);
  lbfe::fem::SolidSurface surface;
  ASSERT_EQ(surface.Build(solid), 0);
  ASSERT_FALSE(surface.Vertices().empty());
  const PetscInt g = surface.Vertices().front();
  ASSERT_EQ(surface.AddNodalForces({g, g}, {1, 2, 3, 0.5, 0.5, 0.5}), 0);
  Vec f = solid.ExternalForce();
  VecAssemblyBegin(f);
  VecAssemblyEnd(f);
  PetscScalar v[3];
  const PetscInt idx[3] = {3 * g, 3 * g + 1, 3 * g + 2};
  VecGetValues(f, 3, idx, v);
  EXPECT_DOUBLE_EQ(v[0], 1.5);
  EXPECT_DOUBLE_EQ(v[1], 2.5);
  EXPECT_DOUBLE_EQ(v[2], 3.5);
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_NE(surface.AddNodalForces({g}, {1, 2}), 0) << "3 values per vertex";
  EXPECT_NE(surface.AddNodalForces({-1}, {1, 2, 3}), 0) << "bad vertex id";
  PetscPopErrorHandler();
}

// Unit cube cut by the internal plane y = 1/2 (two fragment volumes, one body): faces tagged 11 on
// the plane (each between two tets), 21/22/23/25 on x = 0, x = 1, y = 0, z = 0. Written by gmsh's
// Python API; false when python or gmsh is missing.
bool MakeSplitCube(const std::string &out) {
  const std::string script = out + ".py";
  std::ofstream(script) << R"(import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.option.setNumber("General.NumThreads", 1)
gmsh.option.setNumber("Mesh.RandomSeed", 1)
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.option.setNumber("Mesh.CharacteristicLengthMax", 0.25)
a = gmsh.model.occ.addBox(0, 0, 0, 1, 0.5, 1)
b = gmsh.model.occ.addBox(0, 0.5, 0, 1, 0.5, 1)
gmsh.model.occ.fragment([(3, a)], [(3, b)])
gmsh.model.occ.synchronize()
def faces(axis, value, eps=1e-5):
    lo, hi = [-eps] * 3, [1 + eps] * 3
    lo[axis], hi[axis] = value - eps, value + eps
    return [t for _, t in gmsh.model.getEntitiesInBoundingBox(*lo, *hi, dim=2)]
gmsh.model.addPhysicalGroup(3, [t for _, t in gmsh.model.getEntities(3)], 1)
for tag, axis, value in [(11, 1, 0.5), (21, 0, 0.0), (22, 0, 1.0), (23, 1, 0.0), (25, 2, 0.0)]:
    gmsh.model.addPhysicalGroup(2, faces(axis, value), tag)
gmsh.model.mesh.generate(3)
gmsh.write(sys.argv[1])
gmsh.finalize()
)";
  const std::string cmd = std::string("'") + LBFE_PYTHON + "' '" + script + "' '" + out + "' > '" + out + ".log' 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// u_y = 0 on the internal plane y = 1/2, u_x = 0 on x = 0, u_z = 0 on z = 0, traction σ on x = 1:
// the constrained dofs are exactly the plane's y components (and the faces' normal ones), and the
// solution is uniaxial stress about the plane, u = (σ x, -ν σ (y - ½), -ν σ z) / E, exact for P1.
TEST(FemElasticity, DirichletOnAnInternalFaceGroupFixesThePlane) {
  const std::string msh = "fem_split_cube.msh";
  if (!MakeSplitCube(msh)) GTEST_SKIP() << "gmsh (python) unavailable; see " << msh << ".log";
  DM dm;
  ASSERT_EQ(lbfe::fem::LoadMesh(PETSC_COMM_WORLD, msh, {{3, 1, "body_0"}, {2, 11, "mid_plane"}},
                                lbfe::fem::Partitioner::Metis, &dm),
            0);
  // The plane's faces are interior: two cells each.
  {
    DMLabel label;
    IS is;
    const PetscInt *pts;
    PetscInt n;
    DMGetLabel(dm, lbfe::fem::kFaceSets, &label);
    DMLabelGetStratumIS(label, 11, &is);
    ASSERT_TRUE(is);
    ISGetLocalSize(is, &n);
    ASSERT_GT(n, 8);
    ISGetIndices(is, &pts);
    for (PetscInt f = 0; f < n; ++f) {
      PetscInt support;
      DMPlexGetSupportSize(dm, pts[f], &support);
      EXPECT_EQ(support, 2) << "face " << pts[f];
    }
    ISRestoreIndices(is, &pts);
    ISDestroy(&is);
  }
  ElasticSolid solid;
  ASSERT_EQ(solid.Setup(dm, kSteel), 0);
  ASSERT_EQ(solid.AddDirichlet(11, {false, true, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(21, {true, false, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(25, {false, false, true}), 0);
  // Constrained = {x dof: X = 0} ∪ {y dof: Y = ½} ∪ {z dof: Z = 0}, nothing else.
  {
    std::vector<PetscInt> want;
    const PetscScalar *x;
    PetscInt rstart, rend;
    VecGetOwnershipRange(solid.Coordinates(), &rstart, &rend);
    VecGetArrayRead(solid.Coordinates(), &x);
    const double plane[3] = {0.0, 0.5, 0.0};
    for (PetscInt i = rstart; i < rend; ++i)
      if (std::abs(x[i - rstart] - plane[i % 3]) < 1e-12) want.push_back(i);
    VecRestoreArrayRead(solid.Coordinates(), &x);
    EXPECT_EQ(solid.ConstrainedDofs(), want);
  }
  PetscReal area;
  ASSERT_EQ(solid.FaceArea(11, &area), 0);
  EXPECT_NEAR(area, 1.0, 1e-12) << "each plane face counted once";
  const PetscReal sigma = 1e6, t[3] = {sigma, 0, 0};
  Vec F, u, exact;
  solid.CreateVector(&F);
  solid.CreateVector(&u);
  solid.CreateVector(&exact);
  ASSERT_EQ(solid.AddTraction(22, t, F), 0);
  ASSERT_EQ(solid.SolveStatic(F, u, 1e-13), 0);
  const PetscReal E = kSteel.E, nu = kSteel.nu;
  Fill(solid, exact, [&](const PetscScalar *x, PetscScalar *v) {
    v[0] = sigma * x[0] / E, v[1] = -nu * sigma * (x[1] - 0.5) / E, v[2] = -nu * sigma * x[2] / E;
  });
  PetscReal scale, err, mean[3];
  VecNorm(exact, NORM_INFINITY, &scale);
  ASSERT_EQ(solid.FaceAverage(11, u, mean), 0);
  EXPECT_LT(std::abs(mean[1]), 1e-12 * scale) << "u_y = 0 on the plane";
  EXPECT_NEAR(mean[0], sigma * 0.5 / E, 1e-10 * scale);
  VecAXPY(u, -1.0, exact);
  VecNorm(u, NORM_INFINITY, &err);
  EXPECT_LT(err, 1e-10 * scale);
  VecDestroy(&F);
  VecDestroy(&u);
  VecDestroy(&exact);
}

// Static lifting with a non-zero prescribed displacement: u_x = d on x = 1 (x, y, z = 0 symmetry
// planes) is uniaxial strain, u = (d x, -ν d y, -ν d z), exact for P1.
TEST(FemElasticity, StaticSolveLiftsAPrescribedDisplacement) {
  ElasticSolid solid;
  LoadCube(&solid);
  ASSERT_EQ(solid.AddDirichlet(21, {true, false, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(23, {false, true, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(25, {false, false, true}), 0);
  ASSERT_EQ(solid.AddDirichlet(22, {true, false, false}), 0);
  const double d = 2e-4, nu = kSteel.nu;
  Vec F, u, exact;
  solid.CreateVector(&F);
  solid.CreateVector(&u);
  solid.CreateVector(&exact);
  Fill(solid, exact,
       [&](const PetscScalar *x, PetscScalar *v) { v[0] = d * x[0], v[1] = -nu * d * x[1], v[2] = -nu * d * x[2]; });
  // u on entry: the prescribed values at the constrained dofs and garbage elsewhere (ignored).
  Fill(solid, u, [&](const PetscScalar *x, PetscScalar *v) {
    v[0] = d * x[0] + (x[0] > 0 && x[0] < 1 ? 7.0 : 0.0), v[1] = 3.0 * (x[1] > 0), v[2] = 0;
  });
  ASSERT_EQ(solid.SolveStatic(F, u, 1e-13), 0);
  PetscReal err, es;
  solid.StrainEnergy(u, &es);
  VecAXPY(u, -1.0, exact);
  VecNorm(u, NORM_INFINITY, &err);
  EXPECT_LT(err, 1e-9 * d);
  EXPECT_NEAR(es, 0.5 * kSteel.E * d * d, 1e-8 * 0.5 * kSteel.E * d * d) << "½ E ε² V";
  VecDestroy(&F);
  VecDestroy(&u);
  VecDestroy(&exact);
}

TEST(FemBeam, TimoshenkoFrequencyTendsToEulerBernoulliWhenSlender) {
  lbfe::fem::CircularBeam slender{100.0, 1.0, 1e9, 0.3, 1000.0}, stocky{10.0, 1.0, 1e9, 0.3, 1000.0};
  const double rs = lbfe::fem::TimoshenkoFirstFrequency(slender) / lbfe::fem::EulerBernoulliFirstFrequency(slender);
  const double rk = lbfe::fem::TimoshenkoFirstFrequency(stocky) / lbfe::fem::EulerBernoulliFirstFrequency(stocky);
  EXPECT_NEAR(rs, 1.0, 2e-4) << "L/d = 100: shear and rotary inertia negligible";
  // L/d = 10: shear flexibility and rotary inertia lower ω1 by about 0.6 % (of order
  // (r/L)² (β1 L)² (1 + E/(κG)) with r² = I/A, β1 L = 1.875).
  EXPECT_LT(rk, 0.998);
  EXPECT_GT(rk, 0.985);
  // Tip deflection: bending term PL³/(3EI) plus the shear term.
  const double P = 1.0, d = lbfe::fem::TimoshenkoTipDeflection(stocky, P);
  const double eb = P * 1000.0 / (3 * 1e9 * stocky.SecondMoment());
  EXPECT_NEAR(d - eb, P * 10.0 / (stocky.ShearCoefficient() * stocky.ShearModulus() * stocky.Area()), 1e-12 * d);
}

}  // namespace
