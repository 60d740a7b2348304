// Newmark on the committed cube mesh (clamped on x = 0): the step loop neither re-assembles a
// matrix nor sets the preconditioner/factorisation up again (counted through PETSc's log events),
// the external force added through the surface is consumed by one step, and the surface sees the
// integrator's state. Prescribed (time-dependent) Dirichlet displacements: a slow smooth ramp is
// quasi-static, a rigid motion prescribed on two faces carries the free body along exactly, the
// discrete energy balance holds with the reaction forces, and per-body loads.
#include <gtest/gtest.h>

#include <cmath>

#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "fem/newmark.h"
#include "fem/surface.h"
#include "fem_cube_fixture.h"

namespace {

using lbfe::fem::ElasticSolid;

int EventCount(const char *name) {
  PetscLogEvent id;
  PetscEventPerfInfo info;
  PetscLogEventGetId(name, &id);
  PetscLogEventGetPerfInfo(0, id, &info);
  return info.count;
}

void Build(ElasticSolid *solid) {
  lbfe::test::BuildCube(solid, {1e9, 0.3, 1000.0}, true);
}

void CheckNoSetupInSteps(const char *solver) {
  ElasticSolid solid;
  Build(&solid);
  Vec F;
  solid.CreateVector(&F);
  const PetscReal t[3] = {0, 0, -1e5};
  ASSERT_EQ(solid.AddTraction(22, t, F), 0);
  if (std::string(solver) == "mumps") {
    PetscOptionsSetValue(nullptr, "-fem_ksp_type", "preonly");
    PetscOptionsSetValue(nullptr, "-fem_pc_type", "cholesky");
    PetscOptionsSetValue(nullptr, "-fem_pc_factor_mat_solver_type", "mumps");
  }
  lbfe::fem::NewmarkParameters p;
  p.dt = 1e-5;
  p.rayleigh_mass = 10;
  p.rayleigh_stiffness = 1e-6;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, F, &ti), 0);
  ASSERT_EQ(ti->Initialize(nullptr, nullptr), 0);
  ASSERT_EQ(ti->Step(), 0);
  const int pc0 = EventCount("PCSetUp"), mat0 = EventCount("MatAssemblyEnd");
  ASSERT_GT(pc0, 0) << "the setup before the loop is counted";
  ASSERT_GT(mat0, 0);
  for (int n = 0; n < 5; ++n) ASSERT_EQ(ti->Step(), 0);
  EXPECT_EQ(EventCount("PCSetUp"), pc0) << solver << ": no preconditioner/factorisation setup per step";
  EXPECT_EQ(EventCount("MatAssemblyEnd"), mat0) << solver << ": no matrix assembly per step";
  PetscReal nrm;
  VecNorm(ti->Displacement(), NORM_INFINITY, &nrm);
  EXPECT_GT(nrm, 0);
  PetscOptionsClearValue(nullptr, "-fem_ksp_type");
  PetscOptionsClearValue(nullptr, "-fem_pc_type");
  PetscOptionsClearValue(nullptr, "-fem_pc_factor_mat_solver_type");
  VecDestroy(&F);
}

TEST(FemNewmark, StepsReuseTheGamgPreconditioner) {
  PetscLogDefaultBegin();
  CheckNoSetupInSteps("gamg");
}

TEST(FemNewmark, StepsReuseTheCachedCholeskyFactorisation) {
  PetscLogDefaultBegin();
  CheckNoSetupInSteps("mumps");
}

TEST(FemNewmark, SurfaceForcesAreConsumedByOneStepAndTheSurfaceSeesTheState) {
  ElasticSolid solid;
  Build(&solid);
  lbfe::fem::SolidSurface surface;
  ASSERT_EQ(surface.Build(solid), 0);
  lbfe::fem::NewmarkParameters p;
  p.dt = 1e-5;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  ASSERT_EQ(ti->Initialize(nullptr, nullptr), 0);
  // A force on every vertex of the x = 1 face, along +y.
  std::vector<PetscInt> ids;
  std::vector<double> f;
  for (size_t i = 0; i < surface.Vertices().size(); ++i)
    if (surface.ReferencePositions()[3 * i] > 1 - 1e-12) {
      ids.push_back(surface.Vertices()[i]);
      f.insert(f.end(), {0.0, 10.0, 0.0});
    }
  ASSERT_EQ(surface.AddNodalForces(ids, f), 0);
  ASSERT_EQ(ti->Step(), 0);
  PetscReal fext;
  VecNorm(solid.ExternalForce(), NORM_INFINITY, &fext);
  EXPECT_EQ(fext, 0) << "consumed by the step";
  ASSERT_EQ(surface.Update(*ti), 0);
  PetscReal vmax = 0;
  for (size_t i = 0; i < surface.Vertices().size(); ++i) {
    const PetscInt g = surface.Vertices()[i];
    const PetscInt idx[3] = {3 * g, 3 * g + 1, 3 * g + 2};
    PetscScalar u[3], v[3];
    VecGetValues(ti->Displacement(), 3, idx, u);
    VecGetValues(ti->Velocity(), 3, idx, v);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(surface.Displacements()[3 * i + d], u[d]);
      EXPECT_EQ(surface.Velocities()[3 * i + d], v[d]);
    }
    vmax = std::max(vmax, std::abs(surface.Velocities()[3 * i + 1]));
  }
  EXPECT_GT(vmax, 0) << "the force moved the face";
}

// --- Prescribed displacements ------------------------------------------------------------------

void LoadCube(ElasticSolid *solid, const lbfe::fem::Material &m = {1e9, 0.3, 1000.0}) {
  lbfe::test::BuildCube(solid, m, false);
}

// Fills v with f(X) at every owned vertex.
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

double MaxDiff(Vec a, Vec b) {
  Vec d;
  PetscReal n;
  VecDuplicate(a, &d);
  VecWAXPY(d, -1.0, b, a);
  VecNorm(d, NORM_INFINITY, &n);
  VecDestroy(&d);
  return n;
}

double MaxAbs(Vec a) {
  PetscReal n;
  VecNorm(a, NORM_INFINITY, &n);
  return n;
}

// Smooth ramp 0 -> 1 over [0, T]: s' and s'' vanish at both ends, so it starts and ends at rest.
double Ramp(double t, double T) {
  const double tau = std::min(std::max(t / T, 0.0), 1.0);
  return tau - std::sin(2 * M_PI * tau) / (2 * M_PI);
}

// Cube [0,1]^3, symmetry planes x = 0, y = 0, z = 0 and u_x = d on x = 1: uniaxial strain d along
// x, u = (d x, -ν d y, -ν d z), exact for P1. The static lifting reproduces it; so does a slow
// Newmark ramp (β = 1/4, γ = 1/2) of u_x on x = 1 at its end; the reactions balance σ A = E d and
// the strain energy is ½ E d² V.
TEST(FemPrescribed, StaticLiftingAndSlowRampGiveTheUniaxialSolution) {
  ElasticSolid solid;
  LoadCube(&solid);
  ASSERT_EQ(solid.AddDirichlet(21, {true, false, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(23, {false, true, false}), 0);
  ASSERT_EQ(solid.AddDirichlet(25, {false, false, true}), 0);
  ASSERT_EQ(solid.AddDirichlet(22, {true, false, false}), 0);
  const double d = 1e-3, E = solid.GetMaterial().E, nu = solid.GetMaterial().nu;
  Vec F, ustat, exact;
  solid.CreateVector(&F);
  solid.CreateVector(&ustat);
  solid.CreateVector(&exact);
  Fill(solid, exact,
       [&](const PetscScalar *x, PetscScalar *u) { u[0] = d * x[0], u[1] = -nu * d * x[1], u[2] = -nu * d * x[2]; });
  // g = (d x, 0, 0): d on x = 1, zero on the symmetry planes.
  auto g = [&](double scale, Vec G) {
    Fill(solid, G, [&](const PetscScalar *x, PetscScalar *u) { u[0] = scale * d * x[0], u[1] = 0, u[2] = 0; });
  };
  g(1.0, ustat);
  ASSERT_EQ(solid.SolveStatic(F, ustat, 1e-13), 0);
  EXPECT_LT(MaxDiff(ustat, exact), 1e-9 * d) << "static lifting";

  lbfe::fem::NewmarkParameters p;
  p.dt = 2e-3;  // lowest mode ~ 1.6e3 rad/s: ramp 50x its period
  const double T = 0.4;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  ASSERT_EQ(ti->SetPrescribedDisplacement([&](PetscReal t, Vec G) -> PetscErrorCode {
    g(Ramp(t, T), G);
    return 0;
  }),
            0);
  ASSERT_EQ(ti->Initialize(nullptr, nullptr), 0);
  const int n = (int)std::lround(T / p.dt);
  for (int k = 0; k < n; ++k) ASSERT_EQ(ti->Step(), 0);
  EXPECT_NEAR(ti->Time(), T, 1e-12);
  const double err = MaxDiff(ti->Displacement(), ustat);
  EXPECT_LT(err, 1e-6 * d) << "quasi-static ramp vs static solution";
  std::printf("quasi-static ramp: max |u - u_static| / d = %.3e\n", err / d);
  // Reactions on x = 1 and x = 0: ±E d A (A = 1); strain energy ½ E d² V (V = 1).
  Vec R;
  solid.CreateVector(&R);
  ASSERT_EQ(ti->ReactionForce(R), 0);
  double r[2] = {0, 0}, rsum[2];
  {
    const PetscScalar *x, *a;
    PetscInt nl;
    VecGetLocalSize(R, &nl);
    VecGetArrayRead(solid.Coordinates(), &x);
    VecGetArrayRead(R, &a);
    for (PetscInt i = 0; i < nl; i += 3) r[x[i] > 0.5 ? 1 : 0] += a[i];
    VecRestoreArrayRead(R, &a);
    VecRestoreArrayRead(solid.Coordinates(), &x);
  }
  MPI_Allreduce(r, rsum, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_NEAR(rsum[1], E * d, 1e-5 * E * d);
  EXPECT_NEAR(rsum[0], -E * d, 1e-5 * E * d);
  PetscReal ek, es;
  ti->Energies(&ek, &es);
  EXPECT_NEAR(es, 0.5 * E * d * d, 1e-6 * 0.5 * E * d * d);
  EXPECT_LT(ek, 1e-9 * es) << "at rest at the end of the ramp";
  VecDestroy(&R);
  VecDestroy(&F);
  VecDestroy(&ustat);
  VecDestroy(&exact);
}

// One face clamped, the opposite one moved (d, d/2, -d/4) by the slow ramp: the end state is the
// static solution for the same end displacement (not uniform strain; compared numerically).
TEST(FemPrescribed, SlowRampOfAClampedBarEndsAtTheStaticSolution) {
  ElasticSolid solid;
  Build(&solid);
  ASSERT_EQ(solid.AddDirichlet(22, {true, true, true}), 0);
  const double d = 1e-3, D[3] = {d, 0.5 * d, -0.25 * d};
  auto g = [&](double scale, Vec G) {
    Fill(solid, G, [&](const PetscScalar *x, PetscScalar *u) {
      for (int k = 0; k < 3; ++k) u[k] = x[0] > 0.5 ? scale * D[k] : 0.0;
    });
  };
  Vec F, ustat;
  solid.CreateVector(&F);
  solid.CreateVector(&ustat);
  g(1.0, ustat);
  ASSERT_EQ(solid.SolveStatic(F, ustat, 1e-13), 0);
  lbfe::fem::NewmarkParameters p;
  p.dt = 2e-3;
  const double T = 0.4;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  ASSERT_EQ(ti->SetPrescribedDisplacement([&](PetscReal t, Vec G) -> PetscErrorCode {
    g(Ramp(t, T), G);
    return 0;
  }),
            0);
  ASSERT_EQ(ti->Initialize(nullptr, nullptr), 0);
  for (int k = 0; k < (int)std::lround(T / p.dt); ++k) ASSERT_EQ(ti->Step(), 0);
  const double err = MaxDiff(ti->Displacement(), ustat);
  EXPECT_LT(err, 1e-6 * d);
  std::printf("clamped bar ramp: max |u - u_static| / d = %.3e\n", err / d);
  // Then the end held (a Vec target): the bar stays at the static solution.
  ASSERT_EQ(ti->SetPrescribedDisplacement(ustat), 0);
  for (int k = 0; k < 10; ++k) ASSERT_EQ(ti->Step(), 0);
  EXPECT_LT(MaxDiff(ti->Displacement(), ustat), 2e-6 * d);
  VecDestroy(&F);
  VecDestroy(&ustat);
}

// Started from the static solution of a non-zero end displacement, without a prescription: the
// constrained dofs hold it (lifted every step), so the bar stays in equilibrium, at rest.
TEST(FemPrescribed, NonZeroHeldDisplacementStaysInEquilibrium) {
  ElasticSolid solid;
  Build(&solid);
  ASSERT_EQ(solid.AddDirichlet(22, {true, true, true}), 0);
  const double d = 1e-3;
  Vec F, ustat;
  solid.CreateVector(&F);
  solid.CreateVector(&ustat);
  Fill(solid, ustat, [&](const PetscScalar *x, PetscScalar *u) {
    u[0] = x[0] > 0.5 ? d : 0.0, u[1] = x[0] > 0.5 ? -d : 0.0, u[2] = 0;
  });
  ASSERT_EQ(solid.SolveStatic(F, ustat, 1e-13), 0);
  lbfe::fem::NewmarkParameters p;
  p.dt = 1e-4;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  ASSERT_EQ(ti->Initialize(ustat, nullptr), 0);
  for (int k = 0; k < 20; ++k) ASSERT_EQ(ti->Step(), 0);
  EXPECT_LT(MaxDiff(ti->Displacement(), ustat), 1e-8 * d);
  EXPECT_LT(MaxAbs(ti->Velocity()), 1e-8 * d / p.dt);
  VecDestroy(&F);
  VecDestroy(&ustat);
}

// x = 0 and x = 1 clamped to a rigid motion at constant rates, u = t (V + W × X), starting with that
// velocity everywhere: the free body in between follows it exactly (u = g everywhere, no strain
// energy, kinetic energy constant), for Newmark (two parameter sets, one with stiffness damping,
// which a rigid motion does not feel) and central difference.
void CheckRigidMotion(const lbfe::fem::NewmarkParameters &p, int steps) {
  ElasticSolid solid;
  Build(&solid);
  ASSERT_EQ(solid.AddDirichlet(22, {true, true, true}), 0);
  const double V[3] = {0.3, -0.2, 0.1}, W[3] = {0.05, -0.1, 0.2};
  auto rate = [&](const PetscScalar *x, PetscScalar *u) {
    u[0] = V[0] + W[1] * x[2] - W[2] * x[1];
    u[1] = V[1] + W[2] * x[0] - W[0] * x[2];
    u[2] = V[2] + W[0] * x[1] - W[1] * x[0];
  };
  Vec v0, g;
  solid.CreateVector(&v0);
  solid.CreateVector(&g);
  Fill(solid, v0, rate);
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  ASSERT_EQ(ti->SetPrescribedDisplacement([&](PetscReal t, Vec G) -> PetscErrorCode {
    PetscCall(VecCopy(v0, G));
    PetscCall(VecScale(G, t));
    return 0;
  }),
            0);
  ASSERT_EQ(ti->Initialize(nullptr, v0), 0);
  PetscReal ek0, es0;
  ti->Energies(&ek0, &es0);
  for (int k = 0; k < steps; ++k) ASSERT_EQ(ti->Step(), 0);
  VecCopy(v0, g);
  VecScale(g, ti->Time());
  const double scale = MaxAbs(g);
  EXPECT_LT(MaxDiff(ti->Displacement(), g), 1e-9 * scale) << "u = g everywhere";
  EXPECT_LT(MaxDiff(ti->Velocity(), v0), 1e-9 * MaxAbs(v0)) << "v = V + W × X everywhere";
  EXPECT_LT(MaxAbs(ti->Acceleration()), 1e-9 * MaxAbs(v0) / p.dt);
  PetscReal ek, es, knorm;
  ti->Energies(&ek, &es);
  MatNorm(solid.Stiffness(), NORM_INFINITY, &knorm);
  EXPECT_LT(es, 1e-18 * knorm * scale * scale) << "no strain energy";
  EXPECT_NEAR(ek, ek0, 1e-12 * ek0);
  VecDestroy(&v0);
  VecDestroy(&g);
}

TEST(FemPrescribed, RigidMotionOfTheConstrainedFacesCarriesTheBodyNewmark) {
  lbfe::fem::NewmarkParameters p;
  p.dt = 1e-4;
  CheckRigidMotion(p, 30);
  p.beta = 0.3025, p.gamma = 0.6, p.rayleigh_stiffness = 1e-5;
  CheckRigidMotion(p, 30);
}

TEST(FemPrescribed, RigidMotionOfTheConstrainedFacesCarriesTheBodyCentralDifference) {
  ElasticSolid probe;
  Build(&probe);
  ASSERT_EQ(probe.AddDirichlet(22, {true, true, true}), 0);
  PetscReal omega;
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(probe, &omega), 0);
  lbfe::fem::NewmarkParameters p;
  p.beta = 0, p.gamma = 0.5, p.dt = 0.5 * 2 / omega;
  CheckRigidMotion(p, 200);
}

// Newmark β = 1/4, γ = 1/2 without damping conserves the discrete energy up to the work of the
// forces: E_{n+1} - E_n = ½ (u_{n+1} - u_n)ᵀ (R_{n+1} + R_n) with R the reactions at the
// constrained dofs. A fast sinusoid u_x = d sin(ω t) on x = 1 (x = 0 clamped) shakes the bar; the
// balance holds over the run to the solver tolerance, and the constrained velocity follows the
// Newmark relation (trapezoidal: (u_{n+1} - u_n) = Δt (v_n + v_{n+1}) / 2).
TEST(FemPrescribed, SinusoidalEndMotionKeepsTheDiscreteEnergyBalance) {
  ElasticSolid solid;
  Build(&solid);
  ASSERT_EQ(solid.AddDirichlet(22, {true, false, false}), 0);
  const double d = 1e-3, w = 2000.0;
  Vec g, R0, R1, du, u0, v0;
  solid.CreateVector(&g);
  solid.CreateVector(&R0);
  solid.CreateVector(&R1);
  solid.CreateVector(&du);
  solid.CreateVector(&u0);
  solid.CreateVector(&v0);
  lbfe::fem::NewmarkParameters p;
  p.dt = 2e-4;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  ASSERT_EQ(ti->SetPrescribedDisplacement([&](PetscReal t, Vec G) -> PetscErrorCode {
    Fill(solid, G,
         [&](const PetscScalar *x, PetscScalar *u) { u[0] = x[0] > 0.5 ? d * std::sin(w * t) : 0.0, u[1] = u[2] = 0; });
    return 0;
  }),
            0);
  // Starting velocity of the prescribed motion: d ω on x = 1.
  Fill(solid, v0,
       [&](const PetscScalar *x, PetscScalar *u) { u[0] = x[0] > 1 - 1e-12 ? d * w : 0.0, u[1] = u[2] = 0; });
  ASSERT_EQ(ti->Initialize(nullptr, v0), 0);
  ASSERT_EQ(ti->ReactionForce(R0), 0);
  PetscReal ek, es, work = 0, emax = 0;
  ti->Energies(&ek, &es);
  const double e0 = ek + es;
  for (int k = 0; k < 60; ++k) {
    VecCopy(ti->Displacement(), u0);
    VecCopy(ti->Velocity(), v0);
    ASSERT_EQ(ti->Step(), 0);
    ASSERT_EQ(ti->ReactionForce(R1), 0);
    VecWAXPY(du, -1.0, u0, ti->Displacement());
    PetscScalar a, b;
    VecDot(du, R0, &a);
    VecDot(du, R1, &b);
    work += 0.5 * (a + b);
    VecCopy(R1, R0);
    // Trapezoidal relation on every dof, the constrained ones included.
    VecAXPBYPCZ(du, -0.5 * p.dt, -0.5 * p.dt, 1.0, v0, ti->Velocity());
    EXPECT_LT(MaxAbs(du), 1e-12 * d);
    ti->Energies(&ek, &es);
    emax = std::max(emax, (double)(ek + es));
  }
  const double e1 = ek + es;
  EXPECT_GT(emax, 1e-3 * solid.GetMaterial().E * d * d) << "the motion strains the bar";
  EXPECT_NEAR(e1 - e0, work, 1e-10 * emax) << "E_N - E_0 = work of the reactions";
  std::printf("sinusoid: E_N - E_0 = %.6e J, work = %.6e J, |difference| / max E = %.2e\n", e1 - e0, (double)work,
              std::abs(e1 - e0 - work) / emax);
  for (Vec *v : {&g, &R0, &R1, &du, &u0, &v0}) VecDestroy(v);
}

// --- Per-body loads -----------------------------------------------------------------------------

// On the 8-fibre stack: AddBodyLoad on one fibre sums to the force, touches only that fibre and is
// proportional to the lumped mass; BodyAverage of a uniform field is that field, of X the fibre's
// centroid; the initial acceleration of the (free) fibre has mass-weighted mean force / mass.
TEST(FemBodies, BodyLoadIsTheForceSpreadByMassAndBodyAverageIsTheMassMean) {
  DM dm;
  ASSERT_EQ(lbfe::fem::LoadMesh(PETSC_COMM_WORLD, std::string(LBFE_SOURCE_DIR) + "/meshes/stack_staggered_n4.msh",
                                {{3, 1, "body_0"}, {3, 8, "body_7"}}, lbfe::fem::Partitioner::Metis, &dm),
            0);
  ElasticSolid solid;
  ASSERT_EQ(solid.Setup(dm, {1e9, 0.3, 1000.0}), 0);
  ASSERT_EQ(solid.NumBodies(), 8);
  const PetscInt body = 3;
  const PetscReal force[3] = {2.5, -1.0, 0.75};
  Vec F, u;
  solid.CreateVector(&F);
  solid.CreateVector(&u);
  ASSERT_EQ(solid.AddBodyLoad(body, force, F), 0);
  PetscReal volume, sum[3], mass;
  ASSERT_EQ(solid.BodyVolume(body, &volume), 0);
  mass = solid.GetMaterial().rho * volume;
  for (int d = 0; d < 3; ++d) {
    VecStrideSum(F, d, &sum[d]);
    EXPECT_NEAR(sum[d], force[d], 1e-12 * std::abs(force[d])) << "component " << d;
  }
  // Entry by entry: force_d m_a / m_body where body 3 has the vertex, zero elsewhere.
  {
    std::vector<char> on(solid.NumGlobalDofs() / 3, 0);
    for (PetscInt c = 0; c < solid.NumLocalCells(); ++c)
      if (solid.CellBody(c) == body)
        for (int a = 0; a < 4; ++a) on[solid.CellVertices(c)[a]] = 1;
    std::vector<char> all(on.size());
    MPI_Allreduce(on.data(), all.data(), (int)on.size(), MPI_CHAR, MPI_MAX, PETSC_COMM_WORLD);
    const PetscScalar *f, *m;
    PetscInt rstart, rend;
    VecGetOwnershipRange(F, &rstart, &rend);
    VecGetArrayRead(F, &f);
    VecGetArrayRead(solid.LumpedMass(), &m);
    double err = 0;
    for (PetscInt i = rstart; i < rend; ++i) {
      const double want = all[i / 3] ? force[i % 3] * m[i - rstart] / mass : 0.0;
      err = std::max(err, std::abs(f[i - rstart] - want));
    }
    VecRestoreArrayRead(F, &f);
    VecRestoreArrayRead(solid.LumpedMass(), &m);
    EXPECT_LT(err, 1e-14);
  }
  // Uniform field: the mean is the field; X: the centroid (volume mean of a linear field, exact).
  Fill(solid, u, [](const PetscScalar *, PetscScalar *v) { v[0] = 1.5, v[1] = -2.0, v[2] = 0.25; });
  PetscReal mean[3];
  ASSERT_EQ(solid.BodyAverage(body, u, mean), 0);
  EXPECT_NEAR(mean[0], 1.5, 1e-14);
  EXPECT_NEAR(mean[1], -2.0, 1e-14);
  EXPECT_NEAR(mean[2], 0.25, 1e-14);
  // Each fibre's centroid is its own: the 8 centroids are distinct.
  std::vector<std::array<PetscReal, 3>> centroids;
  for (PetscInt b = 0; b < solid.NumBodies(); ++b) {
    ASSERT_EQ(solid.BodyAverage(b, solid.Coordinates(), mean), 0);
    centroids.push_back({mean[0], mean[1], mean[2]});
  }
  for (size_t a = 0; a < centroids.size(); ++a)
    for (size_t b = a + 1; b < centroids.size(); ++b) {
      const double dx = centroids[a][0] - centroids[b][0], dy = centroids[a][1] - centroids[b][1],
                   dz = centroids[a][2] - centroids[b][2];
      EXPECT_GT(dx * dx + dy * dy + dz * dz, 0.1) << "bodies " << a << " and " << b;
    }
  // Free fibres, the load on body 3: Newmark's a(0) = M⁻¹ F has mass-mean force / mass on body 3
  // and zero on the others.
  lbfe::fem::NewmarkParameters p;
  p.dt = 1e-4;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, F, &ti), 0);
  ASSERT_EQ(ti->Initialize(nullptr, nullptr), 0);
  ASSERT_EQ(solid.BodyAverage(body, ti->Acceleration(), mean), 0);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(mean[d], force[d] / mass, 1e-9 * std::abs(force[d] / mass));
  ASSERT_EQ(solid.BodyAverage(0, ti->Acceleration(), mean), 0);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(mean[d], 0.0, 1e-9 * std::abs(force[0] / mass));
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_NE(solid.AddBodyLoad(8, force, F), 0) << "no body 8";
  EXPECT_NE(solid.BodyAverage(-1, u, mean), 0);
  PetscPopErrorHandler();
  VecDestroy(&F);
  VecDestroy(&u);
}

}  // namespace

// --- Central difference with stiffness-proportional damping ------------------------------------

// The free vibration of the cube clamped on x = 0 from a smooth initial displacement, N steps of
// `p`; returns the total energy left (J) and the displacement into u (created).
double FreeVibration(const lbfe::fem::NewmarkParameters &p, int steps, Vec *u) {
  ElasticSolid solid;
  Build(&solid);
  Vec u0;
  solid.CreateVector(&u0);
  Fill(solid, u0, [](const PetscScalar *x, PetscScalar *d) {
    d[0] = 0;
    d[1] = 1e-4 * x[0] * x[0];
    d[2] = 0;
  });
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  EXPECT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  EXPECT_EQ(ti->Initialize(u0, nullptr), 0);
  for (int k = 0; k < steps; ++k) EXPECT_EQ(ti->Step(), 0);
  PetscReal ek, es;
  ti->Energies(&ek, &es);
  VecDuplicate(ti->Displacement(), u);
  VecCopy(ti->Displacement(), *u);
  VecDestroy(&u0);
  return ek + es;
}

// Stiffness damping b K v in the central difference (one product K (u + b ṽ) per step) damps the
// vibration as Newmark's does: at a step well below the critical one, the energies left after
// 3000 steps agree within 2 % (the displacements do not: the lumped and the consistent mass shift
// the frequencies), and the undamped run keeps over twice as much, so a central difference that
// ignored b would fail.
TEST(FemCentralDifference, StiffnessDampingDampsLikeNewmark) {
  ElasticSolid probe;
  Build(&probe);
  PetscReal omega;
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(probe, &omega), 0);
  lbfe::fem::NewmarkParameters cd, nm;
  cd.beta = 0, cd.gamma = 0.5;
  cd.rayleigh_stiffness = nm.rayleigh_stiffness = 4.0 / omega;  // xi = 2 at omega_max
  cd.dt = nm.dt = 0.1 * lbfe::fem::CentralDifferenceCriticalStep(omega, cd.rayleigh_stiffness);
  const int steps = 3000;
  Vec ucd, unm, u0;
  const double e_cd = FreeVibration(cd, steps, &ucd), e_nm = FreeVibration(nm, steps, &unm);
  cd.rayleigh_stiffness = 0;
  const double e_free = FreeVibration(cd, steps, &u0);
  EXPECT_LT(e_cd, 0.5 * e_free) << "the damping took energy out";
  EXPECT_NEAR(e_cd / e_nm, 1.0, 0.02) << "central difference and Newmark damp alike";
  VecDestroy(&ucd);
  VecDestroy(&unm);
  VecDestroy(&u0);
}

// The damped critical step (2/ω)(√(1+ξ²) - ξ): with ξ = 1 it is 0.83 of 2/ω. A step of 0.95 of the
// undamped limit is refused with the damping and runs without it.
TEST(FemCentralDifference, StiffnessDampingLowersTheCriticalStep) {
  EXPECT_NEAR(lbfe::fem::CentralDifferenceCriticalStep(2.0, 0.0), 1.0, 1e-15);
  EXPECT_NEAR(lbfe::fem::CentralDifferenceCriticalStep(1.0, 2.0), 2 * (std::sqrt(2.0) - 1), 1e-15);
  ElasticSolid solid;
  Build(&solid);
  PetscReal omega;
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(solid, &omega), 0);
  lbfe::fem::NewmarkParameters p;
  p.beta = 0, p.gamma = 0.5, p.dt = 0.95 * 2 / omega;
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  EXPECT_EQ(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  p.rayleigh_stiffness = 2.0 / omega;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  EXPECT_NE(lbfe::fem::CreateIntegrator(solid, p, nullptr, &ti), 0);
  PetscPopErrorHandler();
}

// a := (F - K (u + b w) - a_R M_L w) / ((1 + γΔt a_R) M_L), zero on the constrained dofs: the
// central difference's acceleration, written with Vec operations of its own.
void ReferenceAcceleration(const ElasticSolid &solid, const lbfe::fem::NewmarkParameters &p, Vec F, Vec u, Vec w,
                           Vec a) {
  Vec x, r;
  VecDuplicate(u, &x);
  VecDuplicate(u, &r);
  VecWAXPY(x, p.rayleigh_stiffness, w, u);
  MatMult(solid.Stiffness(), x, r);
  VecAYPX(r, -1.0, F);
  VecPointwiseMult(x, solid.LumpedMass(), w);
  VecAXPY(r, -p.rayleigh_mass, x);
  VecPointwiseDivide(a, r, solid.LumpedMass());
  VecScale(a, 1.0 / (1 + p.gamma * p.dt * p.rayleigh_mass));
  solid.ZeroConstrained(a);
  VecDestroy(&x);
  VecDestroy(&r);
}

PetscReal RelativeDifference(Vec x, Vec ref) {
  Vec d;
  PetscReal nd, nr;
  VecDuplicate(x, &d);
  VecWAXPY(d, -1.0, ref, x);
  VecNorm(d, NORM_INFINITY, &nd);
  VecNorm(ref, NORM_INFINITY, &nr);
  VecDestroy(&d);
  return nd / nr;
}

// The central difference's step (its vector updates fused into passes over the arrays) is the
// scheme of newmark.h on every dof: from a random state, with a load, an external force for the
// first step only, mass and stiffness damping and a clamped face, one step's u, v and a match the
// formulas evaluated with Vec operations to 1e-13, and the external force is consumed.
TEST(FemCentralDifference, StepIsTheSchemeOnEveryDof) {
  ElasticSolid solid;
  Build(&solid);
  PetscReal omega;
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(solid, &omega), 0);
  lbfe::fem::NewmarkParameters p;
  p.beta = 0, p.gamma = 0.5;
  p.rayleigh_stiffness = 0.2 / omega;
  p.rayleigh_mass = 0.05 * omega;
  p.dt = 0.5 * lbfe::fem::CentralDifferenceCriticalStep(omega, p.rayleigh_stiffness);
  Vec F, ext, u0, v0, a0, u1, vt, v1, a1, g;
  solid.CreateVector(&F);
  const PetscReal t[3] = {0, 1e5, -1e5};
  ASSERT_EQ(solid.AddTraction(22, t, F), 0);
  for (Vec *x : {&ext, &u0, &v0, &a0, &u1, &vt, &v1, &a1, &g}) solid.CreateVector(x);
  PetscRandom rnd;
  PetscRandomCreate(PETSC_COMM_WORLD, &rnd);
  PetscRandomSetSeed(rnd, 7);
  PetscRandomSeed(rnd);
  VecSetRandom(u0, rnd);
  VecScale(u0, 1e-6);
  VecSetRandom(v0, rnd);
  VecScale(v0, 1e-6 * omega);
  VecSetRandom(ext, rnd);
  PetscRandomDestroy(&rnd);
  std::unique_ptr<lbfe::fem::TimeIntegrator> ti;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(solid, p, F, &ti), 0);
  ASSERT_EQ(ti->Initialize(u0, v0), 0);
  solid.ZeroConstrained(v0);  // held dofs start at rest
  ReferenceAcceleration(solid, p, F, u0, v0, a0);
  EXPECT_LT(RelativeDifference(ti->Acceleration(), a0), 1e-13);
  VecAXPY(solid.ExternalForce(), 1.0, ext);
  ASSERT_EQ(ti->Step(), 0);
  // u1 = u0 + Δt v0 + ½Δt² a0, ṽ = v0 + ½Δt a0, a1 from F + ext at (u1, ṽ), v1 = ṽ + ½Δt a1.
  VecWAXPY(u1, p.dt, v0, u0);
  VecAXPY(u1, 0.5 * p.dt * p.dt, a0);
  VecWAXPY(vt, 0.5 * p.dt, a0, v0);
  VecWAXPY(g, 1.0, F, ext);
  ReferenceAcceleration(solid, p, g, u1, vt, a1);
  VecWAXPY(v1, 0.5 * p.dt, a1, vt);
  EXPECT_LT(RelativeDifference(ti->Displacement(), u1), 1e-13);
  EXPECT_LT(RelativeDifference(ti->Velocity(), v1), 1e-13);
  EXPECT_LT(RelativeDifference(ti->Acceleration(), a1), 1e-13);
  PetscReal left;
  VecNorm(solid.ExternalForce(), NORM_INFINITY, &left);
  EXPECT_EQ(left, 0.0) << "the step consumed the external force";
  for (Vec *x : {&F, &ext, &u0, &v0, &a0, &u1, &vt, &v1, &a1, &g}) VecDestroy(x);
}

// EstimateMaxFrequency runs its power iteration once per Dirichlet set: asked again it returns the
// same value a fresh solid computes (bit for bit), and a new AddDirichlet gives the value a solid
// built with both conditions computes, not the stale one.
TEST(FemCentralDifference, MaxFrequencyIsKeptUntilTheDirichletSetChanges) {
  ElasticSolid a, b, c;
  Build(&a);
  Build(&b);
  Build(&c);
  PetscReal wa1, wa2, wb;
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(a, &wa1), 0);
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(a, &wa2), 0);
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(b, &wb), 0);
  EXPECT_GT(wa1, 0);
  EXPECT_EQ(wa1, wa2);
  EXPECT_EQ(wa1, wb);
  ASSERT_EQ(a.AddDirichlet(22, {true, true, true}), 0);
  ASSERT_EQ(c.AddDirichlet(22, {true, true, true}), 0);
  PetscReal wa3, wc;
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(a, &wa3), 0);
  ASSERT_EQ(lbfe::fem::EstimateMaxFrequency(c, &wc), 0);
  EXPECT_EQ(wa3, wc) << "after AddDirichlet the estimate is that of the new set";
}
