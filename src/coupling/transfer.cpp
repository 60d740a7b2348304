#include "coupling/transfer.h"

#include <cmath>

namespace lbfe::coupling {

namespace {
Vec3 Cross(const Vec3 &a, const Vec3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
void Add(Vec3 *a, const Vec3 &b) {
  for (int k = 0; k < 3; ++k) (*a)[k] += b[k];
}
void Spread(const TriangleSurface &s, PetscInt tri, const Vec3 &w, const Vec3 &f, std::vector<Vec3> *vf) {
  for (int j = 0; j < 3; ++j) {
    Vec3 &out = (*vf)[s.tri[tri][j]];
    for (int k = 0; k < 3; ++k) out[k] += w[j] * f[k];
  }
}
}  // namespace

void LinkVelocities(const TriangleSurface &s, const std::vector<CutLink> &links, std::vector<Vec3> *ub) {
  ub->resize(links.size());
  for (size_t l = 0; l < links.size(); ++l) (*ub)[l] = SurfaceVelocity(s, links[l].tri, links[l].w);
}

void SpreadLinkForces(const TriangleSurface &s, const std::vector<CutLink> &links, const std::vector<Vec3> &force,
                      std::vector<Vec3> *vertex_force) {
  for (size_t l = 0; l < links.size(); ++l) Spread(s, links[l].tri, links[l].w, force[l], vertex_force);
}

void SpreadNodeImpulses(const TriangleSurface &s, const std::vector<FlippedNode> &nodes,
                        const std::vector<Vec3> &impulse, std::vector<Vec3> *vertex_force) {
  for (size_t l = 0; l < nodes.size(); ++l) Spread(s, nodes[l].tri, nodes[l].w, impulse[l], vertex_force);
}

ForceTorque LinkTotals(const std::vector<CutLink> &links, const std::vector<Vec3> &force) {
  ForceTorque t;
  for (size_t l = 0; l < links.size(); ++l) {
    Add(&t.force, force[l]);
    Add(&t.torque, Cross(links[l].point, force[l]));
  }
  return t;
}

ForceTorque VertexTotals(const TriangleSurface &s, const std::vector<Vec3> &vertex_force) {
  ForceTorque t;
  for (size_t j = 0; j < vertex_force.size(); ++j) {
    Add(&t.force, vertex_force[j]);
    Add(&t.torque, Cross(s.x[j], vertex_force[j]));
  }
  return t;
}

PetscErrorCode CheckSurfaceMotion(MPI_Comm comm, const std::vector<Vec3> &before, const std::vector<Vec3> &after,
                                  double limit, double *max_motion) {
  PetscFunctionBeginUser;
  PetscCheck(before.size() == after.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "CheckSurfaceMotion: %zu vertices before, %zu after", before.size(), after.size());
  double local = 0;
  size_t worst = 0;
  for (size_t j = 0; j < before.size(); ++j) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (after[j][k] - before[j][k]) * (after[j][k] - before[j][k]);
    PetscCheck(std::isfinite(d2), PETSC_COMM_SELF, PETSC_ERR_FP,
               "surface vertex %zu has a non-finite position: the solid solution diverged", j);
    if (d2 > local * local) {
      local = std::sqrt(d2);
      worst = j;
    }
  }
  PetscCallMPI(MPI_Allreduce(&local, max_motion, 1, MPI_DOUBLE, MPI_MAX, comm));
  PetscCheck(*max_motion <= limit, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "the solid surface moved %g lattice spacings in one step (vertex %zu on the rank that found it at "
             "%g), more than the limit %g: the coupling cannot track a surface that skips lattice nodes; lower the "
             "solid velocity or the time step (more LB steps per unit time, e.g. a smaller -dx or larger tau)",
             (double)*max_motion, local == *max_motion ? worst : (size_t)0, (double)local, limit);
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
