#include "coupling/surface_exchange.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lbfe::coupling {

namespace {
constexpr int kTriangleDoubles = 4 + 18;  // 3 vertex ids, body, then x and v of each vertex
constexpr int kForceDoubles = 4;          // vertex id, force

// `flat`: scratch for the packed send buffer (kept by the caller so that a step allocates nothing).
PetscErrorCode AllToAll(MPI_Comm comm, const std::vector<std::vector<double>> &send, std::vector<double> *flat_buffer,
                        std::vector<double> *recv, std::vector<int> *recv_counts) {
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  std::vector<int> sc(size), rc(size), sd(size, 0), rd(size, 0);
  for (int r = 0; r < size; ++r) sc[r] = static_cast<int>(send[r].size());
  PetscCallMPI(MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm));
  for (int r = 1; r < size; ++r) {
    sd[r] = sd[r - 1] + sc[r - 1];
    rd[r] = rd[r - 1] + rc[r - 1];
  }
  std::vector<double> &flat = *flat_buffer;
  flat.resize(static_cast<size_t>(sd[size - 1]) + sc[size - 1]);
  for (int r = 0; r < size; ++r) std::copy(send[r].begin(), send[r].end(), flat.begin() + sd[r]);
  recv->resize(static_cast<size_t>(rd[size - 1]) + rc[size - 1]);
  PetscCallMPI(MPI_Alltoallv(flat.data(), sc.data(), sd.data(), MPI_DOUBLE, recv->data(), rc.data(), rd.data(),
                             MPI_DOUBLE, comm));
  *recv_counts = rc;
  PetscFunctionReturn(0);
}
}  // namespace

PetscInt SourceSurface::Find(PetscInt gid) const {
  auto it = std::lower_bound(vertex.begin(), vertex.end(), gid);
  return (it != vertex.end() && *it == gid) ? static_cast<PetscInt>(it - vertex.begin()) : -1;
}

PetscErrorCode SurfaceExchange::Setup(MPI_Comm comm, const LatticeBox &box, PetscInt halo) {
  PetscFunctionBeginUser;
  comm_ = comm;
  box_ = box;
  PetscCallMPI(MPI_Comm_size(comm, &size_));
  PetscCallMPI(MPI_Comm_rank(comm, &rank_));
  // The coordinates SurfaceLattice::Place looks at: region nodes lo - halo .. hi + halo, plus one.
  double mine[6];
  for (int a = 0; a < 3; ++a) {
    mine[a] = static_cast<double>(box.lo[a] - halo) - 1.0;
    mine[3 + a] = static_cast<double>(box.hi[a] + halo) + 1.0;
  }
  regions_.resize(6 * static_cast<size_t>(size_));
  PetscCallMPI(MPI_Allgather(mine, 6, MPI_DOUBLE, regions_.data(), 6, MPI_DOUBLE, comm));
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceExchange::Route(const SourceSurface &mine, bool whole_bodies, TriangleSurface *local) {
  PetscFunctionBeginUser;
  PetscCheck(!regions_.empty(), PETSC_COMM_SELF, PETSC_ERR_ORDER, "SurfaceExchange::Route called before Setup");
  const size_t nt = mine.tri.size();
  if (mine.tri != sent_tri_ || mine.vertex != sent_vertex_) {
    sent_idx_.resize(nt);
    for (size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) {
        sent_idx_[t][k] = mine.Find(mine.tri[t][k]);
        PetscCheck(sent_idx_[t][k] >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
                   "SourceSurface: triangle %zu uses vertex %" PetscInt_FMT " that is not in its vertex list", t,
                   mine.tri[t][k]);
      }
    sent_tri_ = mine.tri;
    sent_vertex_ = mine.vertex;
  }
  PetscCheck(mine.x.size() == mine.vertex.size() && mine.v.size() == mine.vertex.size(), PETSC_COMM_SELF,
             PETSC_ERR_ARG_SIZ, "SourceSurface: %zu vertices but %zu positions and %zu velocities", mine.vertex.size(),
             mine.x.size(), mine.v.size());
  const std::vector<std::array<PetscInt, 3>> &idx = sent_idx_;
  // Bounding boxes: of each triangle, or of each triangle's whole body (global reduction).
  std::vector<double> lo(3 * nt), hi(3 * nt);
  for (size_t t = 0; t < nt; ++t)
    for (int a = 0; a < 3; ++a) {
      lo[3 * t + a] = std::min({mine.x[idx[t][0]][a], mine.x[idx[t][1]][a], mine.x[idx[t][2]][a]});
      hi[3 * t + a] = std::max({mine.x[idx[t][0]][a], mine.x[idx[t][1]][a], mine.x[idx[t][2]][a]});
    }
  if (whole_bodies) {
    PetscInt nb = 0, nb_local = 0;
    for (PetscInt b : mine.body) nb_local = std::max(nb_local, b + 1);
    PetscCallMPI(MPI_Allreduce(&nb_local, &nb, 1, MPIU_INT, MPI_MAX, comm_));
    std::vector<double> blo(3 * nb, PETSC_MAX_REAL), bhi(3 * nb, PETSC_MIN_REAL);
    for (size_t t = 0; t < nt; ++t)
      for (int a = 0; a < 3; ++a) {
        blo[3 * mine.body[t] + a] = std::min(blo[3 * mine.body[t] + a], lo[3 * t + a]);
        bhi[3 * mine.body[t] + a] = std::max(bhi[3 * mine.body[t] + a], hi[3 * t + a]);
      }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, blo.data(), (int)blo.size(), MPI_DOUBLE, MPI_MIN, comm_));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, bhi.data(), (int)bhi.size(), MPI_DOUBLE, MPI_MAX, comm_));
    for (size_t t = 0; t < nt; ++t)
      for (int a = 0; a < 3; ++a) {
        lo[3 * t + a] = blo[3 * mine.body[t] + a];
        hi[3 * t + a] = bhi[3 * mine.body[t] + a];
      }
  }
  // Whether box [l, h] or one of its periodic images meets rank r's region.
  auto reaches = [&](const double *l, const double *h, int r) {
    for (int a = 0; a < 3; ++a) {
      const double r0 = regions_[6 * r + a], r1 = regions_[6 * r + 3 + a];
      if (box_.periodic[a]) {
        const double L = static_cast<double>(box_.n[a]);
        if (std::ceil((r0 - h[a]) / L) > std::floor((r1 - l[a]) / L)) return false;
      } else if (h[a] < r0 || l[a] > r1) {
        return false;
      }
    }
    return true;
  };
  std::vector<std::vector<double>> &send = send_;
  send.resize(size_);
  for (auto &b : send) b.clear();
  for (size_t t = 0; t < nt; ++t)
    for (int r = 0; r < size_; ++r) {
      if (!reaches(&lo[3 * t], &hi[3 * t], r)) continue;
      auto &buf = send[r];
      for (int k = 0; k < 3; ++k) buf.push_back(static_cast<double>(mine.tri[t][k]));
      buf.push_back(static_cast<double>(mine.body[t]));
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) buf.push_back(mine.x[idx[t][k]][a]);
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) buf.push_back(mine.v[idx[t][k]][a]);
    }
  std::vector<double> &recv = recv_;
  std::vector<int> counts;
  PetscCall(AllToAll(comm_, send, &flat_, &recv, &counts));

  // The same triangles from the same ranks in the same order as last time: the same local surface,
  // with new positions and velocities.
  const size_t nrecv = recv.size() / kTriangleDoubles;
  bool same = counts == recv_counts_ && recv_keys_.size() == 4 * nrecv;
  for (size_t t = 0; t < nrecv && same; ++t)
    for (int k = 0; k < 4 && same; ++k) same = recv[kTriangleDoubles * t + k] == recv_keys_[4 * t + k];
  if (same) {
    local->x.resize(vertex_offset_.size());
    local->v.resize(vertex_offset_.size());
    for (size_t j = 0; j < vertex_offset_.size(); ++j) {
      const size_t xo = vertex_offset_[j], vo = xo + 9;
      local->x[j] = {recv[xo], recv[xo + 1], recv[xo + 2]};
      local->v[j] = {recv[vo], recv[vo + 1], recv[vo + 2]};
    }
    local->tri = local_tri_;
    local->body = local_body_;
    PetscFunctionReturn(0);
  }
  recv_counts_ = counts;
  recv_keys_.resize(4 * nrecv);
  for (size_t t = 0; t < nrecv; ++t)
    for (int k = 0; k < 4; ++k) recv_keys_[4 * t + k] = recv[kTriangleDoubles * t + k];
  // Unpack: one local vertex per global id (the lowest sending rank is its return address), one
  // triangle per distinct vertex triple (a triangle reaches a rank once per sender at most).
  struct Incoming {
    std::array<PetscInt, 3> g;
    PetscInt body;
    size_t offset;
  };
  std::vector<Incoming> tris;
  struct Seen {
    PetscInt gid;
    PetscMPIInt source;
    size_t offset;  // of its x in recv
  };
  std::vector<Seen> seen;
  size_t off = 0;
  for (int r = 0; r < size_; ++r) {
    for (int c = 0; c < counts[r]; c += kTriangleDoubles, off += kTriangleDoubles) {
      Incoming in;
      for (int k = 0; k < 3; ++k) in.g[k] = static_cast<PetscInt>(recv[off + k]);
      in.body = static_cast<PetscInt>(recv[off + 3]);
      in.offset = off;
      tris.push_back(in);
      for (int k = 0; k < 3; ++k) seen.push_back({in.g[k], (PetscMPIInt)r, off + 4 + 3 * k});
    }
  }
  std::sort(tris.begin(), tris.end(), [](const Incoming &a, const Incoming &b) { return a.g < b.g; });
  tris.erase(std::unique(tris.begin(), tris.end(), [](const Incoming &a, const Incoming &b) { return a.g == b.g; }),
             tris.end());
  // Stable: among copies of a vertex the first kept is from the lowest sending rank.
  std::stable_sort(seen.begin(), seen.end(), [](const Seen &a, const Seen &b) { return a.gid < b.gid; });
  seen.erase(std::unique(seen.begin(), seen.end(), [](const Seen &a, const Seen &b) { return a.gid == b.gid; }),
             seen.end());
  local->x.resize(seen.size());
  local->v.resize(seen.size());
  local->tri.clear();
  local->body.clear();
  local_gid_.resize(seen.size());
  local_source_.resize(seen.size());
  vertex_offset_.resize(seen.size());
  for (size_t j = 0; j < seen.size(); ++j) {
    local_gid_[j] = seen[j].gid;
    local_source_[j] = seen[j].source;
    vertex_offset_[j] = seen[j].offset;
    const size_t xo = seen[j].offset, vo = seen[j].offset + 9;
    local->x[j] = {recv[xo], recv[xo + 1], recv[xo + 2]};
    local->v[j] = {recv[vo], recv[vo + 1], recv[vo + 2]};
  }
  auto index = [&](PetscInt g) {
    return static_cast<PetscInt>(std::lower_bound(local_gid_.begin(), local_gid_.end(), g) - local_gid_.begin());
  };
  for (const Incoming &in : tris) {
    local->tri.push_back({index(in.g[0]), index(in.g[1]), index(in.g[2])});
    local->body.push_back(in.body);
  }
  received_ = static_cast<PetscInt>(tris.size());
  local_tri_ = local->tri;
  local_body_ = local->body;
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceExchange::ReturnForces(const std::vector<Vec3> &force, std::vector<PetscInt> *ids,
                                             std::vector<Vec3> *forces) {
  PetscFunctionBeginUser;
  PetscCheck(force.size() == local_gid_.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "ReturnForces: %zu forces for %zu local vertices", force.size(), local_gid_.size());
  std::vector<std::vector<double>> &send = send_;
  send.resize(size_);
  for (auto &b : send) b.clear();
  for (size_t j = 0; j < force.size(); ++j) {
    if (force[j][0] == 0 && force[j][1] == 0 && force[j][2] == 0) continue;
    auto &buf = send[local_source_[j]];
    buf.push_back(static_cast<double>(local_gid_[j]));
    buf.insert(buf.end(), force[j].begin(), force[j].end());
  }
  std::vector<double> &recv = recv_;
  std::vector<int> counts;
  PetscCall(AllToAll(comm_, send, &flat_, &recv, &counts));
  // Summed in rank order, then by id: the same order whatever the partition of the senders (a
  // stable sort by id keeps the arrival order among the copies of one id).
  const size_t nrecv = recv.size() / kForceDoubles;
  std::vector<std::pair<PetscInt, size_t>> order(nrecv);
  for (size_t m = 0; m < nrecv; ++m) order[m] = {static_cast<PetscInt>(recv[kForceDoubles * m]), m};
  std::stable_sort(
      order.begin(), order.end(),
      [](const std::pair<PetscInt, size_t> &a, const std::pair<PetscInt, size_t> &b) { return a.first < b.first; });
  ids->clear();
  forces->clear();
  for (const auto &[g, m] : order) {
    if (ids->empty() || ids->back() != g) {
      ids->push_back(g);
      forces->push_back({0, 0, 0});
    }
    for (int a = 0; a < 3; ++a) forces->back()[a] += recv[kForceDoubles * m + 1 + a];
  }
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
