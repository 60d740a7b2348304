// Newmark on the committed cube mesh (clamped on x = 0): the step loop neither re-assembles a
// matrix nor sets the preconditioner/factorisation up again (counted through PETSc's log events),
// the external force added through the surface is consumed by one step, and the surface sees the
// integrator's state.
#include <gtest/gtest.h>

#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "fem/newmark.h"
#include "fem/surface.h"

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
  DM dm;
  ASSERT_EQ(lbfe::fem::LoadMesh(PETSC_COMM_WORLD, std::string(LBFE_SOURCE_DIR) + "/meshes/cube.msh",
                                {{3, 1, "body_0"}, {2, 21, "face_x0"}}, lbfe::fem::Partitioner::Metis, &dm),
            0);
  ASSERT_EQ(solid->Setup(dm, {1e9, 0.3, 1000.0}), 0);
  ASSERT_EQ(solid->AddDirichlet(21, {true, true, true}), 0);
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

}  // namespace
