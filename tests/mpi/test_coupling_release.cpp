// The impulse release (-coupling_impulse_release crossing) when the vertices it pays leave the rank
// that holds their shares (issue #15). A sphere moves along +x from rank 0's block into rank 1's,
// on a lattice split along x with the thinnest halo, through a fluid streaming across its path, its
// vertices reporting no velocity (a surface moved between steps, as a quasi-static solid is): every
// covered node's momentum is then released over max_steps LB steps, in which the sphere moves 20
// spacings and carries the vertices of those shares out of rank 0's region. Each such share must be
// paid to the vertex's source rank when the vertex leaves, not kept on rank 0: checked that the case
// occurs (momentum paid on leaving), that rank 0, which the sphere has left, holds nothing at the
// end, that every rank's books balance (deposited = released + pending), and that the momentum the
// vertices received over the run plus what is still pending equals that of the same run on one rank
// (where no vertex leaves) to round-off: the link forces and node impulses are those of one rank,
// only the leaving shares are paid sooner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "coupling/lattice_coupling.h"
#include "coupling/synthetic_surfaces.h"

namespace {

using namespace lbfe::coupling;

constexpr PetscInt kN[3] = {40, 12, 12};
constexpr double kRadius = 3.0, kSpeed = 0.1, kStartX = 8.0;
constexpr PetscInt kSteps = 240;  // 24 spacings: from x = 8 (rank 0) to x = 32 (rank 1's region only)

// This rank's share of the sphere after `step` steps: every size-th triangle, all vertices, at rest.
SourceSurface Moved(const TriangleSurface &unit, PetscInt step, PetscMPIInt rank, PetscMPIInt size) {
  const Vec3 centre{kStartX + kSpeed * (double)step, 6.0, 6.0};
  SourceSurface out;
  for (size_t t = 0; t < unit.tri.size(); ++t)
    if ((PetscMPIInt)(t % size) == rank) {
      out.tri.push_back(unit.tri[t]);
      out.body.push_back(unit.body[t]);
    }
  for (size_t j = 0; j < unit.x.size(); ++j) {
    out.vertex.push_back((PetscInt)j);
    out.x.push_back({centre[0] + unit.x[j][0], centre[1] + unit.x[j][1], centre[2] + unit.x[j][2]});
    out.v.push_back({0.0, 0.0, 0.0});
  }
  return out;
}

struct Books {
  Vec3 received{0, 0, 0};  // sum over steps and vertices of the returned forces (all ranks)
  Vec3 pending{0, 0, 0};   // all ranks, at the end
  Vec3 paid_on_leaving{0, 0, 0};
  double rank0_pending = 0;  // max norm
  double imbalance = 0;      // largest |deposited - released - pending| of any rank
  double scale = 0;          // largest |deposited| of any rank
};

PetscErrorCode MoveSphere(MPI_Comm comm, Books *b) {
  PetscMPIInt rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  TriangleSurface unit;
  AppendIcosphere({0, 0, 0}, kRadius, 2, 0, &unit);
  lbfe::lbm::FluidParams p;
  p.tau = 0.8;
  CouplingParameters cp;
  cp.halo = 2;
  cp.release.enabled = true;
  cp.release.max_steps = 200;
  const bool periodic[3] = {true, true, true};
  const PetscInt procs[3] = {size, 1, 1};
  lbfe::lbm::LatticeFluid lf;
  PetscCall(lf.Setup(comm, kN, periodic, p, procs));
  const double stream[3] = {0, 0.02, 0};  // across the path: the covered nodes carry momentum
  PetscCall(lf.Initialise(p.rho0, stream));
  LatticeCoupling coupling;
  PetscCall(coupling.Setup(lf, {true, true, true}, cp));
  PetscCall(coupling.Start(Moved(unit, 0, rank, size)));
  Vec3 received{0, 0, 0};
  for (PetscInt s = 1; s <= kSteps; ++s) {
    PetscCall(lf.Step());
    PetscCall(coupling.CollectLinkForces());
    std::vector<PetscInt> ids;
    std::vector<Vec3> f;
    PetscCall(coupling.ReturnForces(&ids, &f));
    for (const Vec3 &x : f)
      for (int a = 0; a < 3; ++a) received[a] += x[a];
    PetscCall(coupling.Move(Moved(unit, s, rank, size)));
  }
  const ImpulseRelease &r = coupling.Release();
  const Vec3 pending = r.Pending();
  double mine[12], sum[12];
  for (int a = 0; a < 3; ++a) {
    mine[a] = received[a];
    mine[3 + a] = pending[a];
    mine[6 + a] = r.PaidOnLeaving()[a];
  }
  double imbalance = 0, scale = 0, rank0 = 0;
  for (int a = 0; a < 3; ++a) {
    imbalance = std::max(imbalance, std::fabs(r.Deposited()[a] - r.Released()[a] - pending[a]));
    scale = std::max(scale, std::fabs(r.Deposited()[a]));
    if (rank == 0) rank0 = std::max(rank0, std::fabs(pending[a]));
  }
  mine[9] = imbalance;
  mine[10] = scale;
  mine[11] = rank0;
  PetscCallMPI(MPI_Allreduce(mine, sum, 9, MPI_DOUBLE, MPI_SUM, comm));
  PetscCallMPI(MPI_Allreduce(mine + 9, sum + 9, 3, MPI_DOUBLE, MPI_MAX, comm));
  for (int a = 0; a < 3; ++a) {
    b->received[a] = sum[a];
    b->pending[a] = sum[3 + a];
    b->paid_on_leaving[a] = sum[6 + a];
  }
  b->imbalance = sum[9];
  b->scale = sum[10];
  b->rank0_pending = sum[11];
  PetscFunctionReturn(0);
}

double MaxNorm(const Vec3 &a) {
  return std::max({std::fabs(a[0]), std::fabs(a[1]), std::fabs(a[2])});
}

TEST(ImpulseReleaseAcrossRanks, SharesFollowTheirVerticesOffTheRank) {
  PetscMPIInt size;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  ASSERT_EQ(size, 2) << "this test is written for 2 ranks";
  Books one, two;
  ASSERT_EQ(MoveSphere(PETSC_COMM_SELF, &one), 0);
  ASSERT_EQ(MoveSphere(PETSC_COMM_WORLD, &two), 0);
  ASSERT_GT(two.scale, 0);
  // The case happened: shares were pending on rank 0 when their vertices left it (never on one rank).
  EXPECT_GT(MaxNorm(two.paid_on_leaving), 1e-3 * two.scale);
  EXPECT_EQ(MaxNorm(one.paid_on_leaving), 0.0);
  // Rank 0 no longer holds any of the sphere, nor any momentum for it.
  EXPECT_EQ(two.rank0_pending, 0.0);
  EXPECT_LT(two.imbalance, 1e-12 * two.scale);
  EXPECT_LT(one.imbalance, 1e-12 * one.scale);
  // Momentum received plus pending: the one-rank books.
  double m = 0;
  for (int a = 0; a < 3; ++a) m = std::max(m, std::fabs(one.received[a]) + std::fabs(one.pending[a]));
  ASSERT_GT(m, 0);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(two.received[a] + two.pending[a], one.received[a] + one.pending[a], 1e-11 * m) << "axis " << a;
}

}  // namespace
