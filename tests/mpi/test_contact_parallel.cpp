// Contact on 2 ranks: the 8 fibres of meshes/stack_staggered_n4.msh, squeezed so that every
// crossing interpenetrates and moving so that the lubrication acts, get the same contact forces
// on every vertex when the mesh is split over 2 ranks (METIS: crossings between fibres of
// different ranks) as when each rank holds the whole mesh, and the forces sum to zero.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>

#include "contact/solid_contact.h"
#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "fem/surface.h"

namespace {

using namespace lbfe;

const std::string kMesh = std::string(LBFE_SOURCE_DIR) + "/meshes/stack_staggered_n4.msh";

using Key = std::array<long long, 3>;
Key KeyOf(const PetscScalar *x) {
  return {std::llround(x[0] * 1e6), std::llround(x[1] * 1e6), std::llround(x[2] * 1e6)};
}

// Contact forces of the squeezed, moving stack, by reference position (every rank gets all).
void ContactForces(MPI_Comm comm, std::map<Key, std::array<double, 3>> *out, double *total) {
  std::vector<fem::PhysicalGroup> groups;
  for (int k = 0; k < 8; ++k) groups.push_back({3, 1 + k, "body_" + std::to_string(k)});
  DM dm;
  ASSERT_EQ(fem::LoadMesh(comm, kMesh, groups, fem::Partitioner::Metis, &dm), 0);
  fem::ElasticSolid solid;
  ASSERT_EQ(solid.Setup(dm, {1.0, 0.3, 1.0}), 0);
  fem::SolidSurface surface;
  ASSERT_EQ(surface.Build(solid), 0);
  Vec u, v, f;
  solid.CreateVector(&u);
  solid.CreateVector(&v);
  solid.CreateVector(&f);
  // u_z = -0.03 z (layer pitch d = 1: crossings overlap by 0.03), a shear-like velocity.
  {
    const PetscScalar *x;
    PetscScalar *a, *b;
    PetscInt n;
    VecGetLocalSize(u, &n);
    VecGetArrayRead(solid.Coordinates(), &x);
    VecGetArray(u, &a);
    VecGetArray(v, &b);
    for (PetscInt i = 0; i < n; i += 3) {
      a[i] = 0.01 * std::sin(x[i + 1]);
      a[i + 1] = 0.0;
      a[i + 2] = -0.03 * x[i + 2];
      b[i] = 0.0;
      b[i + 1] = 0.02 * x[i];
      b[i + 2] = -0.05 * x[i + 2];
    }
    VecRestoreArray(u, &a);
    VecRestoreArray(v, &b);
    VecRestoreArrayRead(solid.Coordinates(), &x);
  }
  ASSERT_EQ(surface.Update(u, v), 0);
  contact::ContactSetup setup;
  setup.law.sc = 0.05;
  setup.law.sigma = 0.01;
  setup.law.amplitude = 1.0;
  setup.law.viscosity = 0.1;
  setup.law.cutoff = 0.2;
  setup.law.min_gap = 0.01;
  setup.probe_spacing = 0.05;
  setup.depth = 0.2;
  setup.planes = {contact::Plane{{0, 0, 1}, 0.02, {0, 0, 0}}};  // the bottom layer presses on a wall
  contact::SolidContact contact;
  ASSERT_EQ(contact.Setup(surface, setup), 0);
  ASSERT_EQ(contact.Apply(f, false), 0);
  ASSERT_GT(contact.Totals().active, 100);
  // Everything to every rank, keyed by reference position.
  VecScatter all;
  Vec fx, xx;
  VecScatterCreateToAll(f, &all, &fx);
  VecDuplicate(fx, &xx);
  VecScatterBegin(all, f, fx, INSERT_VALUES, SCATTER_FORWARD);
  VecScatterEnd(all, f, fx, INSERT_VALUES, SCATTER_FORWARD);
  VecScatterBegin(all, solid.Coordinates(), xx, INSERT_VALUES, SCATTER_FORWARD);
  VecScatterEnd(all, solid.Coordinates(), xx, INSERT_VALUES, SCATTER_FORWARD);
  const PetscScalar *pf, *px;
  PetscInt n;
  VecGetLocalSize(fx, &n);
  VecGetArrayRead(fx, &pf);
  VecGetArrayRead(xx, &px);
  double sum[3] = {0, 0, 0};
  for (PetscInt i = 0; i < n; i += 3) {
    (*out)[KeyOf(px + i)] = {pf[i], pf[i + 1], pf[i + 2]};
    for (int a = 0; a < 3; ++a) sum[a] += pf[i + a];
  }
  // The forces of the bodies on each other cancel; what is left is the wall's push (+z).
  const auto &wall = contact.Totals().plane_force[0];
  *total = std::sqrt(std::pow(sum[0] + wall[0], 2) + std::pow(sum[1] + wall[1], 2) + std::pow(sum[2] + wall[2], 2));
  VecRestoreArrayRead(fx, &pf);
  VecRestoreArrayRead(xx, &px);
  VecScatterDestroy(&all);
  VecDestroy(&fx);
  VecDestroy(&xx);
  VecDestroy(&u);
  VecDestroy(&v);
  VecDestroy(&f);
}

TEST(ContactParallel, TwoRanksGiveTheOneRankForcesOnEveryVertex) {
  std::map<Key, std::array<double, 3>> serial, parallel;
  double serial_total, parallel_total;
  ContactForces(PETSC_COMM_SELF, &serial, &serial_total);
  ContactForces(PETSC_COMM_WORLD, &parallel, &parallel_total);
  ASSERT_EQ(serial.size(), parallel.size());
  double scale = 0, diff = 0;
  for (const auto &[k, f] : serial) {
    auto it = parallel.find(k);
    ASSERT_NE(it, parallel.end());
    for (int a = 0; a < 3; ++a) {
      scale = std::max(scale, std::fabs(f[a]));
      diff = std::max(diff, std::fabs(f[a] - it->second[a]));
    }
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(diff, 1e-12 * scale);
  EXPECT_LT(serial_total, 1e-10 * scale);
  EXPECT_LT(parallel_total, 1e-10 * scale);
}

}  // namespace
