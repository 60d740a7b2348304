#include "coupling/transfer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/collective.h"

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
  const size_t n = links.size();
  int32_t ntri = 0;
  for (const CutLink &L : links) ntri = std::max(ntri, static_cast<int32_t>(L.tri) + 1);
  // Counting sort by triangle, stable (links of one triangle keep their order).
  count_.assign(static_cast<size_t>(ntri) + 1, 0);
  for (const CutLink &L : links) ++count_[L.tri + 1];
  for (int32_t t = 0; t < ntri; ++t) count_[t + 1] += count_[t];
  link_.resize(n);
  tri_.resize(n);
  dir_.resize(n);
  w_.resize(n);
  q_.resize(n);
  copy_.resize(n);
  changed_.clear();
  for (size_t l = 0; l < n; ++l) {
    const int32_t k = count_[links[l].tri]++;
    link_[k] = static_cast<int32_t>(l);
    copy_[l] = k;
    tri_[k] = static_cast<int32_t>(links[l].tri);
    dir_[k] = static_cast<uint8_t>(links[l].dir);
    w_[k] = links[l].w;
    q_[k] = links[l].q;
  }
}

bool LinkTransfer::AssignInOrder(const std::vector<CutLink> &links, const std::vector<int32_t> &order) {
  const size_t n = links.size();
  std::vector<int32_t> copy(n, -1);
  bool permutation = order.size() == n;
  for (size_t k = 0; k < order.size() && permutation; ++k) {
    permutation = order[k] >= 0 && (size_t)order[k] < n && copy[order[k]] < 0;
    if (permutation) copy[order[k]] = static_cast<int32_t>(k);
  }
  if (!permutation) {
    Assign(links);
    return false;
  }
  link_ = order;
  copy_ = std::move(copy);
  changed_.clear();
  tri_.resize(n);
  dir_.resize(n);
  w_.resize(n);
  q_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const CutLink &L = links[link_[k]];
    tri_[k] = static_cast<int32_t>(L.tri);
    dir_[k] = static_cast<uint8_t>(L.dir);
    w_[k] = L.w;
    q_[k] = L.q;
  }
  return true;
}

void LinkTransfer::Update(const std::vector<CutLink> &links, const std::vector<PetscInt> &changed) {
  for (PetscInt l : changed) {
    const int32_t k = copy_[l];
    tri_[k] = static_cast<int32_t>(links[l].tri);
    dir_[k] = static_cast<uint8_t>(links[l].dir);
    w_[k] = links[l].w;
    q_[k] = links[l].q;
    changed_.push_back(k);
  }
}

void LinkTransfer::TakeChanged(std::vector<int32_t> *copies, std::vector<double> *q) {
  q->resize(changed_.size());
  for (size_t m = 0; m < changed_.size(); ++m) (*q)[m] = q_[changed_[m]];
  std::swap(*copies, changed_);
  changed_.clear();
}

namespace {
// kVelocity as doubles (no int conversion per link).
struct DoubleVelocities {
  double c[kQ][3];
  DoubleVelocities() {
    for (int q = 0; q < kQ; ++q)
      for (int a = 0; a < 3; ++a) c[q][a] = kVelocity[q][a];
  }
};
const DoubleVelocities kC;
}  // namespace

void LinkTransfer::WallSpeeds(const TriangleSurface &s, std::vector<double> *c_dot_u) const {
  c_dot_u->resize(dir_.size());
  WallSpeeds(s, c_dot_u->data());
}

void LinkTransfer::WallSpeeds(const TriangleSurface &s, double *c_dot_u) const {
  double *__restrict out = c_dot_u;
  const size_t n = dir_.size();
  for (size_t k = 0; k < n;) {
    // One triangle's links: its vertex velocities once (locals: the stores to `out` cannot alias them).
    const int32_t t = tri_[k];
    const auto &tv = s.tri[t];
    double v[3][3];
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) v[j][a] = s.v[tv[j]][a];
    for (; k < n && tri_[k] == t; ++k) {
      const Vec3 &w = w_[k];
      const double *c = kC.c[dir_[k]];
      double cu = 0;
      for (int a = 0; a < 3; ++a) cu += c[a] * (w[0] * v[0][a] + w[1] * v[1][a] + w[2] * v[2][a]);
      out[k] = cu;
    }
  }
}

void LinkTransfer::SpreadMomenta(const TriangleSurface &s, const std::vector<double> &momentum, const double offset[kQ],
                                 std::vector<Vec3> *vertex_force, Vec3 *total) const {
  Vec3 *vf = vertex_force->data();
  const double *__restrict m = momentum.data();
  double sum[3] = {0, 0, 0};
  const size_t n = dir_.size();
  for (size_t k = 0; k < n;) {
    // One triangle's links: their forces on its three vertices summed here, added once.
    const int32_t t = tri_[k];
    double acc[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    for (; k < n && tri_[k] == t; ++k) {
      const int b = dir_[k];
      const double mb = m[k] - offset[b];
      const double F[3] = {mb * kC.c[b][0], mb * kC.c[b][1], mb * kC.c[b][2]};
      const Vec3 &w = w_[k];
      for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a) acc[j][a] += w[j] * F[a];
      for (int a = 0; a < 3; ++a) sum[a] += F[a];
    }
    const auto &tv = s.tri[t];
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) vf[tv[j]][a] += acc[j][a];
  }
  for (int a = 0; a < 3; ++a) (*total)[a] += sum[a];
}

void LinkTransfer::SpreadMomentaGalilean(const TriangleSurface &s, const std::vector<double> &momentum,
                                         const std::vector<double> &mass, const double offset[kQ],
                                         std::vector<Vec3> *vertex_force, Vec3 *total) const {
  Vec3 *vf = vertex_force->data();
  const double *__restrict m = momentum.data();
  const double *__restrict d = mass.data();
  double sum[3] = {0, 0, 0};
  const size_t n = dir_.size();
  for (size_t k = 0; k < n;) {
    const int32_t t = tri_[k];
    const auto &tv = s.tri[t];
    double v[3][3];
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) v[j][a] = s.v[tv[j]][a];
    double acc[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    for (; k < n && tri_[k] == t; ++k) {
      const int b = dir_[k];
      const double mb = m[k] - offset[b];
      const Vec3 &w = w_[k];
      double F[3];
      for (int a = 0; a < 3; ++a) F[a] = mb * kC.c[b][a] - d[k] * (w[0] * v[0][a] + w[1] * v[1][a] + w[2] * v[2][a]);
      for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a) acc[j][a] += w[j] * F[a];
      for (int a = 0; a < 3; ++a) sum[a] += F[a];
    }
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) vf[tv[j]][a] += acc[j][a];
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
                                  double limit, double *max_motion, int *flag) {
  PetscFunctionBeginUser;
  PetscCheck(before.size() == after.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "CheckSurfaceMotion: %zu vertices before, %zu after", before.size(), after.size());
  double local = 0;
  size_t worst = 0, nonfinite = before.size();
  for (size_t j = 0; j < before.size(); ++j) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (after[j][k] - before[j][k]) * (after[j][k] - before[j][k]);
    if (!std::isfinite(d2)) {
      nonfinite = j;
      break;
    }
    if (d2 > local * local) {
      local = std::sqrt(d2);
      worst = j;
    }
  }
  // A diverged solid is found on the ranks holding the vertices: the same reduction tells every rank.
  const bool bad = nonfinite < before.size();
  double mine[3] = {local, flag ? static_cast<double>(*flag) : 0.0, bad ? 1.0 : 0.0}, all[3];
  PetscCallMPI(MPI_Allreduce(mine, all, 3, MPI_DOUBLE, MPI_MAX, comm));
  if (all[2] > 0)
    PetscCall(RaiseIfAnyRank(
        comm,
        bad ? "surface vertex " + std::to_string(nonfinite) + " has a non-finite position: the solid solution diverged"
            : std::string(),
        PETSC_ERR_FP));
  *max_motion = all[0];
  if (flag) *flag = static_cast<int>(all[1]);
  PetscCheck(*max_motion <= limit, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "the solid surface moved %g lattice spacings in one step (vertex %zu on the rank that found it at "
             "%g), more than the limit %g: the coupling cannot track a surface that skips lattice nodes; lower the "
             "solid velocity or the time step (more LB steps per unit time, e.g. a smaller -dx or larger tau)",
             (double)*max_motion, local == *max_motion ? worst : (size_t)0, (double)local, limit);
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
