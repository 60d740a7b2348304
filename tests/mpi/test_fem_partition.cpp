// FE on 2 ranks: the METIS partition splits the mesh deterministically; the static solution and a
// few Newmark steps match the 1-rank solution vertex by vertex to the solver tolerance; the surface
// gathered from both ranks is the whole, closed surface; PT-Scotch also distributes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>

#include "fem/cantilever.h"
#include "fem/newmark.h"
#include "fem/surface.h"

namespace {

using lbfe::fem::ElasticSolid;
const std::string kMesh = std::string(LBFE_SOURCE_DIR) + "/meshes/cantilever_n4.msh";
const std::vector<lbfe::fem::PhysicalGroup> kGroups = {{3, 1, "body_0"}, {2, 101, "clamp"}, {2, 102, "tip"}};

void Build(MPI_Comm comm, lbfe::fem::Partitioner part, ElasticSolid *solid) {
  DM dm;
  ASSERT_EQ(lbfe::fem::LoadMesh(comm, kMesh, kGroups, part, &dm), 0);
  ASSERT_EQ(solid->Setup(dm, {1e9, 0.3, 1000.0}), 0);
  ASSERT_EQ(solid->AddDirichlet(lbfe::fem::kClampTag, {true, true, true}), 0);
}

void TipLoad(const ElasticSolid &solid, Vec F) {
  lbfe::fem::CantileverConfig cfg;
  cfg.force = 1.0;
  ASSERT_EQ(lbfe::fem::AddCantileverLoad(solid, cfg, F), 0);
}

using Key = std::array<long long, 3>;
Key KeyOf(const PetscScalar *x) {
  return {std::llround(x[0] * 1e6), std::llround(x[1] * 1e6), std::llround(x[2] * 1e6)};
}

// max over owned vertices of |u_par - u_ser| at the same position, over max |u_ser| (collective).
double Mismatch(const ElasticSolid &ser, Vec user, const ElasticSolid &par, Vec upar) {
  std::map<Key, PetscInt> index;
  const PetscScalar *xs, *us, *xp, *up;
  PetscInt ns, np;
  VecGetLocalSize(user, &ns);
  VecGetLocalSize(upar, &np);
  VecGetArrayRead(ser.Coordinates(), &xs);
  VecGetArrayRead(user, &us);
  VecGetArrayRead(par.Coordinates(), &xp);
  VecGetArrayRead(upar, &up);
  for (PetscInt i = 0; i < ns; i += 3) index[KeyOf(&xs[i])] = i;
  double err = 0, scale = 0, gerr, gscale;
  for (PetscInt i = 0; i < ns; ++i) scale = std::max(scale, std::abs(us[i]));
  for (PetscInt i = 0; i < np; i += 3) {
    auto it = index.find(KeyOf(&xp[i]));
    if (it == index.end()) return 1e300;
    for (int d = 0; d < 3; ++d) err = std::max(err, (double)std::abs(up[i + d] - us[it->second + d]));
  }
  VecRestoreArrayRead(ser.Coordinates(), &xs);
  VecRestoreArrayRead(user, &us);
  VecRestoreArrayRead(par.Coordinates(), &xp);
  VecRestoreArrayRead(upar, &up);
  MPI_Allreduce(&err, &gerr, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&scale, &gscale, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  return gerr / gscale;
}

// Cells of the whole mesh, from a 1-rank load of the same file.
PetscInt SerialCells() {
  ElasticSolid ser;
  Build(PETSC_COMM_SELF, lbfe::fem::Partitioner::Metis, &ser);
  return ser.NumLocalCells();
}

TEST(FemPartition, MetisSplitsTheMeshTheSameWayEveryTime) {
  const PetscInt cells = SerialCells();
  PetscInt first = -1;
  for (int run = 0; run < 2; ++run) {
    ElasticSolid solid;
    Build(PETSC_COMM_WORLD, lbfe::fem::Partitioner::Metis, &solid);
    const PetscInt n = solid.NumLocalCells();
    EXPECT_GT(n, cells / 4) << "each rank holds a fair share of the " << cells << " cells";
    if (run == 0) first = n;
    else EXPECT_EQ(n, first);
  }
}

TEST(FemPartition, PtScotchAlsoDistributes) {
  ElasticSolid solid;
  Build(PETSC_COMM_WORLD, lbfe::fem::Partitioner::PTScotch, &solid);
  PetscInt total = 0, n = solid.NumLocalCells();
  EXPECT_GT(n, 0);
  MPI_Allreduce(&n, &total, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_EQ(total, SerialCells());
}

TEST(FemPartition, OneAndTwoRanksGiveTheSameDisplacements) {
  ElasticSolid ser, par;
  Build(PETSC_COMM_SELF, lbfe::fem::Partitioner::Metis, &ser);
  Build(PETSC_COMM_WORLD, lbfe::fem::Partitioner::Metis, &par);
  Vec Fs, us, Fp, up;
  ser.CreateVector(&Fs);
  ser.CreateVector(&us);
  par.CreateVector(&Fp);
  par.CreateVector(&up);
  TipLoad(ser, Fs);
  TipLoad(par, Fp);
  const PetscReal rtol = 1e-11;
  ASSERT_EQ(ser.SolveStatic(Fs, us, rtol), 0);
  ASSERT_EQ(par.SolveStatic(Fp, up, rtol), 0);
  // The error of each solve is bounded by cond(K) · rtol; K's condition number here is ~1e4-1e5.
  EXPECT_LT(Mismatch(ser, us, par, up), 1e-6);
  PetscReal ds, dp;
  lbfe::fem::TipDeflection(ser, us, &ds);
  lbfe::fem::TipDeflection(par, up, &dp);
  EXPECT_NEAR(dp, ds, 1e-7 * ds);

  // Five Newmark steps of free vibration from that state, on a cached direct factorisation.
  PetscOptionsSetValue(nullptr, "-fem_ksp_type", "preonly");
  PetscOptionsSetValue(nullptr, "-fem_pc_type", "cholesky");
  PetscOptionsSetValue(nullptr, "-fem_pc_factor_mat_solver_type", "mumps");
  lbfe::fem::NewmarkParameters p;
  p.dt = 0.02 * 2 * PETSC_PI / lbfe::fem::TimoshenkoFirstFrequency({10e-3, 1e-3, 1e9, 0.3, 1000.0});
  std::unique_ptr<lbfe::fem::TimeIntegrator> ts, tp;
  ASSERT_EQ(lbfe::fem::CreateIntegrator(ser, p, nullptr, &ts), 0);
  ASSERT_EQ(lbfe::fem::CreateIntegrator(par, p, nullptr, &tp), 0);
  ASSERT_EQ(ts->Initialize(us, nullptr), 0);
  ASSERT_EQ(tp->Initialize(up, nullptr), 0);
  for (int n = 0; n < 5; ++n) {
    ASSERT_EQ(ts->Step(), 0);
    ASSERT_EQ(tp->Step(), 0);
  }
  PetscOptionsClearValue(nullptr, "-fem_ksp_type");
  PetscOptionsClearValue(nullptr, "-fem_pc_type");
  PetscOptionsClearValue(nullptr, "-fem_pc_factor_mat_solver_type");
  EXPECT_LT(Mismatch(ser, ts->Displacement(), par, tp->Displacement()), 1e-6);
  EXPECT_LT(Mismatch(ser, ts->Velocity(), par, tp->Velocity()), 1e-5);
  VecDestroy(&Fs);
  VecDestroy(&us);
  VecDestroy(&Fp);
  VecDestroy(&up);
}

TEST(FemPartition, SurfaceFromBothRanksIsTheWholeClosedSurface) {
  ElasticSolid ser, par;
  Build(PETSC_COMM_SELF, lbfe::fem::Partitioner::Metis, &ser);
  Build(PETSC_COMM_WORLD, lbfe::fem::Partitioner::Metis, &par);
  lbfe::fem::SolidSurface ss, sp;
  ASSERT_EQ(ss.Build(ser), 0);
  ASSERT_EQ(sp.Build(par), 0);
  lbfe::fem::SurfaceSnapshot as, ap;
  ASSERT_EQ(ss.GatherAll(&as), 0);
  ASSERT_EQ(sp.GatherAll(&ap), 0);
  EXPECT_EQ(as.triangles.size(), ap.triangles.size());
  EXPECT_EQ(as.vertices.size(), ap.vertices.size());
  PetscMPIInt rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  for (const auto &t : sp.Triangles()) EXPECT_EQ(t.owner, rank);
  // Each owned triangle's vertices are available locally (owned or ghost).
  for (const auto &t : sp.Triangles())
    for (PetscInt g : t.v) EXPECT_GE(sp.LocalIndex(g), 0);
  // Closed and outward: (1/3) Σ (x_c · n) A equals the mesh volume.
  double flux = 0;
  for (const auto &t : ap.triangles) {
    const double *p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = &ap.X[3 * (std::lower_bound(ap.vertices.begin(), ap.vertices.end(), t.v[k]) - ap.vertices.begin())];
    const double e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const double n[3] = {0.5 * (e1[1] * e2[2] - e1[2] * e2[1]), 0.5 * (e1[2] * e2[0] - e1[0] * e2[2]),
                         0.5 * (e1[0] * e2[1] - e1[1] * e2[0])};
    for (int d = 0; d < 3; ++d) flux += (p[0][d] + p[1][d] + p[2][d]) / 9 * n[d];
  }
  PetscReal volume;
  par.Volume(&volume);
  EXPECT_NEAR(flux, volume, 1e-10 * volume);
}

}  // namespace
