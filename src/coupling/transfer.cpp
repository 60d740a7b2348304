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

ForceTorque LinkTotals(const TriangleSurface &s, const std::vector<CutLink> &links, const std::vector<Vec3> &force) {
  ForceTorque t;
  for (size_t l = 0; l < links.size(); ++l) {
    Add(&t.force, force[l]);
    Add(&t.torque, Cross(LinkPoint(s, links[l]), force[l]));
  }
  return t;
}

void LinkTransfer::Assign(const std::vector<CutLink> &links) {
  tri_.resize(links.size());
  dir_.resize(links.size());
  w_.resize(links.size());
  for (size_t l = 0; l < links.size(); ++l) {
    tri_[l] = static_cast<int32_t>(links[l].tri);
    dir_[l] = static_cast<uint8_t>(links[l].dir);
    w_[l] = links[l].w;
  }
}

void LinkTransfer::Update(const std::vector<CutLink> &links, const std::vector<PetscInt> &changed) {
  for (PetscInt l : changed) {
    tri_[l] = static_cast<int32_t>(links[l].tri);
    dir_[l] = static_cast<uint8_t>(links[l].dir);
    w_[l] = links[l].w;
  }
}

void LinkTransfer::WallSpeeds(const TriangleSurface &s, std::vector<double> *c_dot_u) const {
  c_dot_u->resize(dir_.size());
  const auto *tri = s.tri.data();
  const Vec3 *v = s.v.data();
  double *out = c_dot_u->data();
  for (size_t l = 0; l < dir_.size(); ++l) {
    const auto &t = tri[tri_[l]];
    const Vec3 &w = w_[l];
    double u[3];
    for (int k = 0; k < 3; ++k) u[k] = w[0] * v[t[0]][k] + w[1] * v[t[1]][k] + w[2] * v[t[2]][k];
    const int *c = kVelocity[dir_[l]];
    out[l] = c[0] * u[0] + c[1] * u[1] + c[2] * u[2];
  }
}

void LinkTransfer::SpreadMomenta(const TriangleSurface &s, const std::vector<double> &momentum,
                                 const double offset[kQ], std::vector<Vec3> *vertex_force, Vec3 *total) const {
  const auto *tri = s.tri.data();
  Vec3 *vf = vertex_force->data();
  double sum[3] = {0, 0, 0};
  for (size_t l = 0; l < dir_.size(); ++l) {
    const int b = dir_[l];
    const double m = momentum[l] - offset[b];
    const double F[3] = {m * kVelocity[b][0], m * kVelocity[b][1], m * kVelocity[b][2]};
    const auto &t = tri[tri_[l]];
    const Vec3 &w = w_[l];
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) vf[t[j]][a] += w[j] * F[a];
    for (int a = 0; a < 3; ++a) sum[a] += F[a];
  }
  for (int a = 0; a < 3; ++a) (*total)[a] += sum[a];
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
