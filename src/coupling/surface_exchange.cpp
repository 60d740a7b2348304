#include "coupling/surface_exchange.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lbfe::coupling {

namespace {
// Message markers (the first double of a non-empty message); see the header for the layouts.
constexpr double kShort = 1.0, kFull = 2.0;
constexpr int kShortVertexDoubles = 6;   // x, v
constexpr int kFullTriangleDoubles = 4;  // 3 global vertex ids, body
constexpr int kFullVertexDoubles = 7;    // global id, x, v
constexpr int kForceDoubles = 4;         // vertex id, force
// Which of a rank's triangles reach a region.
constexpr char kReachesNone = 0, kReachesSome = 1, kReachesAll = 2;

bool SameVertexTriple(const std::array<PetscInt, 4> &a, const std::array<PetscInt, 4> &b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}
bool VertexTripleLess(const std::array<PetscInt, 4> &a, const std::array<PetscInt, 4> &b) {
  return std::lexicographical_compare(a.begin(), a.begin() + 3, b.begin(), b.begin() + 3);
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
  // No block is shared yet with any rank: the first Route sends FULL messages.
  sent_tri_.clear();
  sent_idx_.clear();
  sent_body_.clear();
  sent_vertex_.clear();
  sent_topology_ = 0;
  sent_.assign(size_, SentBlock{});
  reach_.assign(size_, {});
  received_block_.assign(size_, ReceivedBlock{});
  local_gid_.clear();
  local_source_.clear();
  short_offset_.clear();
  short_count_.assign(size_, 0);
  local_tri_.clear();
  local_body_.clear();
  received_ = 0;
  send_count_.assign(size_, 0);
  send_displ_.assign(size_, 0);
  recv_count_.assign(size_, 0);
  recv_displ_.assign(size_, 0);
  reach_kind_.assign(size_, 0);
  send_short_.assign(size_, 0);
  cursor_.assign(size_, 0);
  base_.assign(size_, 0);
  stride_.assign(size_, 0);
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceExchange::Exchange() {
  PetscFunctionBeginUser;
  const double t0 = MPI_Wtime();
  PetscCallMPI(MPI_Alltoall(send_count_.data(), 1, MPI_INT, recv_count_.data(), 1, MPI_INT, comm_));
  wait_seconds_ += MPI_Wtime() - t0;
  send_displ_[0] = recv_displ_[0] = 0;
  for (int r = 1; r < size_; ++r) {
    send_displ_[r] = send_displ_[r - 1] + send_count_[r - 1];
    recv_displ_[r] = recv_displ_[r - 1] + recv_count_[r - 1];
  }
  recv_.resize(static_cast<size_t>(recv_displ_[size_ - 1]) + recv_count_[size_ - 1]);
  PetscCallMPI(MPI_Alltoallv(send_flat_.data(), send_count_.data(), send_displ_.data(), MPI_DOUBLE, recv_.data(),
                             recv_count_.data(), recv_displ_.data(), MPI_DOUBLE, comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceExchange::Route(const SourceSurface &mine, bool whole_bodies, TriangleSurface *local) {
  PetscFunctionBeginUser;
  PetscCheck(!regions_.empty(), PETSC_COMM_SELF, PETSC_ERR_ORDER, "SurfaceExchange::Route called before Setup");
  bool connectivity_changed;
  PetscCall(IndexSource(mine, &connectivity_changed));
  PetscCall(FindReach(mine, whole_bodies));
  PackMessages(mine, whole_bodies, connectivity_changed);
  PetscCall(Exchange());
  bool changed;
  PetscCall(ReadMessages(&changed));
  if (changed)
    PetscCall(Merge(local));
  else
    CopyShort(local);
  PetscFunctionReturn(0);
}

// Checks `mine` and, when its connectivity changed, indexes its triangles' vertices.
PetscErrorCode SurfaceExchange::IndexSource(const SourceSurface &mine, bool *connectivity_changed) {
  PetscFunctionBeginUser;
  const size_t nt = mine.tri.size();
  PetscCheck(mine.x.size() == mine.vertex.size() && mine.v.size() == mine.vertex.size(), PETSC_COMM_SELF,
             PETSC_ERR_ARG_SIZ, "SourceSurface: %zu vertices but %zu positions and %zu velocities", mine.vertex.size(),
             mine.x.size(), mine.v.size());
  PetscCheck(mine.body.size() == nt, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "SourceSurface: %zu triangles but %zu body ids (one per triangle)", nt, mine.body.size());
  const bool known = mine.topology != 0 && mine.topology == sent_topology_;
  *connectivity_changed = !known && (mine.tri != sent_tri_ || mine.vertex != sent_vertex_ || mine.body != sent_body_);
  sent_topology_ = mine.topology;
  if (*connectivity_changed) {
    sent_idx_.resize(nt);
    for (size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) {
        sent_idx_[t][k] = mine.Find(mine.tri[t][k]);
        PetscCheck(sent_idx_[t][k] >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
                   "SourceSurface: triangle %zu uses vertex %" PetscInt_FMT " that is not in its vertex list", t,
                   mine.tri[t][k]);
      }
    sent_tri_ = mine.tri;
    sent_body_ = mine.body;
    sent_vertex_ = mine.vertex;
  }
  PetscFunctionReturn(0);
}

// Whether box [l, h] or one of its periodic images meets rank r's region, and whether one image
// of it lies inside the region. Both are monotone in l and h (so is floating-point rounding): a
// box that does not meet a region holds no box that does, and one inside a region holds only
// boxes that meet it.
bool SurfaceExchange::Reaches(const double *l, const double *h, int r) const {
  for (int a = 0; a < 3; ++a) {
    const double r0 = regions_[6 * r + a], r1 = regions_[6 * r + 3 + a];
    if (box_.periodic[a]) {
      // A box within [r0, r1] meets it unshifted (the image test below accepts it too); others
      // need the images.
      if (l[a] >= r0 && h[a] <= r1) continue;
      const double L = static_cast<double>(box_.n[a]);
      if (std::ceil((r0 - h[a]) / L) > std::floor((r1 - l[a]) / L)) return false;
    } else if (h[a] < r0 || l[a] > r1) {
      return false;
    }
  }
  return true;
}

bool SurfaceExchange::Inside(const double *l, const double *h, int r) const {
  for (int a = 0; a < 3; ++a) {
    const double r0 = regions_[6 * r + a], r1 = regions_[6 * r + 3 + a];
    if (box_.periodic[a]) {
      const double L = static_cast<double>(box_.n[a]);
      if (std::ceil((r0 - l[a]) / L) > std::floor((r1 - h[a]) / L)) return false;
    } else if (l[a] < r0 || h[a] > r1) {
      return false;
    }
  }
  return true;
}

// reach_[r]: the triangles of `mine` that reach rank r's region.
PetscErrorCode SurfaceExchange::FindReach(const SourceSurface &mine, bool whole_bodies) {
  PetscFunctionBeginUser;
  const size_t nt = mine.tri.size();
  // The bounding box of all this rank's vertices decides most ranks at once: none of the triangles
  // reaches a region it does not meet, all of them reach one it lies inside (on one rank, or a
  // surface well inside one block, no triangle is looked at). Not for whole bodies: a body's box
  // comes from every rank and may reach a region that this rank's part of it does not.
  double slo[3] = {PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL},
         shi[3] = {PETSC_MIN_REAL, PETSC_MIN_REAL, PETSC_MIN_REAL};
  for (const Vec3 &x : mine.x)
    for (int a = 0; a < 3; ++a) {
      slo[a] = std::min(slo[a], x[a]);
      shi[a] = std::max(shi[a], x[a]);
    }
  bool any_partial = false;
  for (int r = 0; r < size_; ++r) {
    std::vector<PetscInt> &list = reach_[r];
    list.clear();
    reach_kind_[r] = nt == 0                                                          ? kReachesNone
                     : whole_bodies || (Reaches(slo, shi, r) && !Inside(slo, shi, r)) ? kReachesSome
                     : Reaches(slo, shi, r)                                           ? kReachesAll
                                                                                      : kReachesNone;
    if (reach_kind_[r] == kReachesAll) {
      list.resize(nt);
      std::iota(list.begin(), list.end(), PetscInt(0));
    }
    any_partial = any_partial || reach_kind_[r] == kReachesSome;
  }
  if (any_partial) TriangleBoxes(mine);
  if (whole_bodies) PetscCall(BodyBoxes(mine));
  if (any_partial)
    for (size_t t = 0; t < nt; ++t)
      for (int r = 0; r < size_; ++r)
        if (reach_kind_[r] == kReachesSome && Reaches(&lo_[3 * t], &hi_[3 * t], r))
          reach_[r].push_back(static_cast<PetscInt>(t));
  PetscFunctionReturn(0);
}

// lo_, hi_: the bounding box of each triangle.
void SurfaceExchange::TriangleBoxes(const SourceSurface &mine) {
  const std::vector<std::array<PetscInt, 3>> &idx = sent_idx_;
  const size_t nt = mine.tri.size();
  lo_.resize(3 * nt);
  hi_.resize(3 * nt);
  for (size_t t = 0; t < nt; ++t)
    for (int a = 0; a < 3; ++a) {
      lo_[3 * t + a] = std::min({mine.x[idx[t][0]][a], mine.x[idx[t][1]][a], mine.x[idx[t][2]][a]});
      hi_[3 * t + a] = std::max({mine.x[idx[t][0]][a], mine.x[idx[t][1]][a], mine.x[idx[t][2]][a]});
    }
}

// lo_, hi_ (triangle boxes on entry): the bounding box of each triangle's whole body (global
// reduction).
PetscErrorCode SurfaceExchange::BodyBoxes(const SourceSurface &mine) {
  PetscFunctionBeginUser;
  const size_t nt = mine.tri.size();
  PetscInt nb = 0, nb_local = 0;
  for (PetscInt b : mine.body) nb_local = std::max(nb_local, b + 1);
  PetscCallMPI(MPI_Allreduce(&nb_local, &nb, 1, MPIU_INT, MPI_MAX, comm_));
  std::vector<double> blo(3 * nb, PETSC_MAX_REAL), bhi(3 * nb, PETSC_MIN_REAL);
  for (size_t t = 0; t < nt; ++t)
    for (int a = 0; a < 3; ++a) {
      blo[3 * mine.body[t] + a] = std::min(blo[3 * mine.body[t] + a], lo_[3 * t + a]);
      bhi[3 * mine.body[t] + a] = std::max(bhi[3 * mine.body[t] + a], hi_[3 * t + a]);
    }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, blo.data(), (int)blo.size(), MPI_DOUBLE, MPI_MIN, comm_));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, bhi.data(), (int)bhi.size(), MPI_DOUBLE, MPI_MAX, comm_));
  for (size_t t = 0; t < nt; ++t)
    for (int a = 0; a < 3; ++a) {
      lo_[3 * t + a] = blo[3 * mine.body[t] + a];
      hi_[3 * t + a] = bhi[3 * mine.body[t] + a];
    }
  PetscFunctionReturn(0);
}

// Per destination: nothing (no triangle reaches it), SHORT (the block of last time) or FULL, into
// send_flat_ / send_count_.
void SurfaceExchange::PackMessages(const SourceSurface &mine, bool whole_bodies, bool connectivity_changed) {
  const std::vector<std::array<PetscInt, 3>> &idx = sent_idx_;
  for (int r = 0; r < size_; ++r) {
    SentBlock &b = sent_[r];
    const bool is_short = !reach_[r].empty() && !whole_bodies && !connectivity_changed && reach_[r] == b.tri;
    send_short_[r] = is_short;
    if (!is_short) {
      std::swap(b.tri, reach_[r]);
      b.vertex.clear();
      for (PetscInt t : b.tri) b.vertex.insert(b.vertex.end(), idx[t].begin(), idx[t].end());
      std::sort(b.vertex.begin(), b.vertex.end());
      b.vertex.erase(std::unique(b.vertex.begin(), b.vertex.end()), b.vertex.end());
    }
    const size_t ntr = b.tri.size(), nv = b.vertex.size();
    send_count_[r] = b.tri.empty() ? 0
                     : is_short    ? static_cast<int>(1 + kShortVertexDoubles * nv)
                                   : static_cast<int>(2 + kFullTriangleDoubles * ntr + kFullVertexDoubles * nv);
  }
  size_t total = 0;
  for (int r = 0; r < size_; ++r) total += static_cast<size_t>(send_count_[r]);
  send_flat_.resize(total);
  double *out = send_flat_.data();
  for (int r = 0; r < size_; ++r) {
    const SentBlock &b = sent_[r];
    if (b.tri.empty()) continue;
    if (send_short_[r]) {
      *out++ = kShort;
      for (PetscInt j : b.vertex) {
        for (int a = 0; a < 3; ++a) *out++ = mine.x[j][a];
        for (int a = 0; a < 3; ++a) *out++ = mine.v[j][a];
      }
    } else {
      *out++ = kFull;
      *out++ = static_cast<double>(b.tri.size());
      for (PetscInt t : b.tri) {
        for (int k = 0; k < 3; ++k) *out++ = static_cast<double>(mine.tri[t][k]);
        *out++ = static_cast<double>(mine.body[t]);
      }
      for (PetscInt j : b.vertex) {
        *out++ = static_cast<double>(mine.vertex[j]);
        for (int a = 0; a < 3; ++a) *out++ = mine.x[j][a];
        for (int a = 0; a < 3; ++a) *out++ = mine.v[j][a];
      }
    }
  }
}

// Per source: reads FULL blocks into received_block_, notes where each message's vertices lie;
// *changed: some block is not that of last time.
PetscErrorCode SurfaceExchange::ReadMessages(bool *changed) {
  PetscFunctionBeginUser;
  *changed = false;
  for (int r = 0; r < size_; ++r) {
    ReceivedBlock &b = received_block_[r];
    const int c = recv_count_[r];
    const size_t d = static_cast<size_t>(recv_displ_[r]);
    if (c == 0) {
      *changed = *changed || !b.key.empty();
      b.key.clear();
      b.gid.clear();
      continue;
    }
    if (recv_[d] == kShort) {
      PetscCheck(!b.key.empty() && static_cast<size_t>(c) == 1 + kShortVertexDoubles * b.gid.size(), PETSC_COMM_SELF,
                 PETSC_ERR_PLIB,
                 "SurfaceExchange: rank %d sent a SHORT message of %d doubles for a block of %zu vertices (1 + 6 per "
                 "vertex expected)",
                 r, c, b.gid.size());
      base_[r] = d + 1;
      stride_[r] = kShortVertexDoubles;
      continue;
    }
    PetscCheck(recv_[d] == kFull && c >= 2, PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "SurfaceExchange: message from rank %d starts with %g, neither SHORT (%g) nor FULL (%g)", r, recv_[d],
               kShort, kFull);
    const size_t ntr = static_cast<size_t>(recv_[d + 1]);
    const size_t vertex_doubles = static_cast<size_t>(c) - 2 - kFullTriangleDoubles * ntr;
    PetscCheck(
        static_cast<size_t>(c) >= 2 + kFullTriangleDoubles * ntr && vertex_doubles % kFullVertexDoubles == 0,
        PETSC_COMM_SELF, PETSC_ERR_PLIB,
        "SurfaceExchange: FULL message of %d doubles from rank %d does not hold %zu triangles and whole vertices", c, r,
        ntr);
    b.key.resize(ntr);
    for (size_t t = 0; t < ntr; ++t)
      for (int k = 0; k < 4; ++k) b.key[t][k] = static_cast<PetscInt>(recv_[d + 2 + kFullTriangleDoubles * t + k]);
    const size_t v0 = d + 2 + kFullTriangleDoubles * ntr;
    b.gid.resize(vertex_doubles / kFullVertexDoubles);
    for (size_t p = 0; p < b.gid.size(); ++p) b.gid[p] = static_cast<PetscInt>(recv_[v0 + kFullVertexDoubles * p]);
    base_[r] = v0 + 1;
    stride_[r] = kFullVertexDoubles;
    *changed = true;
  }
  PetscFunctionReturn(0);
}

// Every block is that of last time: the same local surface, with new positions and velocities.
void SurfaceExchange::CopyShort(TriangleSurface *local) const {
  const size_t n = short_offset_.size();
  local->x.resize(n);
  local->v.resize(n);
  const double *in = recv_.data();
  for (size_t j = 0; j < n; ++j) {
    const double *xv = in + short_offset_[j];
    local->x[j] = {xv[0], xv[1], xv[2]};
    local->v[j] = {xv[3], xv[4], xv[5]};
  }
  // The connectivity of last time: copied only into a surface that does not hold it already.
  if (local->topology != topology_ || local->tri.size() != local_tri_.size()) {
    local->tri = local_tri_;
    local->body = local_body_;
    local->topology = topology_;
  }
}

PetscErrorCode SurfaceExchange::Merge(TriangleSurface *local) {
  PetscFunctionBeginUser;
  // One local vertex per global id; stable, so among the copies of a vertex the first kept is from
  // the lowest sending rank (its return address).
  struct Copy {
    PetscInt gid;
    PetscMPIInt source;
    PetscInt slot;  // position in the source's block
  };
  std::vector<Copy> copies;
  for (int r = 0; r < size_; ++r)
    for (size_t p = 0; p < received_block_[r].gid.size(); ++p)
      copies.push_back({received_block_[r].gid[p], (PetscMPIInt)r, static_cast<PetscInt>(p)});
  std::stable_sort(copies.begin(), copies.end(), [](const Copy &a, const Copy &b) { return a.gid < b.gid; });
  copies.erase(std::unique(copies.begin(), copies.end(), [](const Copy &a, const Copy &b) { return a.gid == b.gid; }),
               copies.end());
  // Where each vertex will lie when every message is SHORT.
  std::vector<size_t> short_displ(size_, 0);
  for (int r = 0; r < size_; ++r) {
    const size_t nv = received_block_[r].gid.size();
    short_count_[r] = nv == 0 ? 0 : static_cast<int>(1 + kShortVertexDoubles * nv);
    if (r > 0) short_displ[r] = short_displ[r - 1] + static_cast<size_t>(short_count_[r - 1]);
  }
  const size_t n = copies.size();
  previous_gid_.swap(local_gid_);
  previous_source_.swap(local_source_);
  local_gid_.resize(n);
  local_source_.resize(n);
  short_offset_.resize(n);
  local->x.resize(n);
  local->v.resize(n);
  for (size_t j = 0; j < n; ++j) {
    const Copy &c = copies[j];
    local_gid_[j] = c.gid;
    local_source_[j] = c.source;
    short_offset_[j] = short_displ[c.source] + 1 + kShortVertexDoubles * static_cast<size_t>(c.slot);
    const double *xv = recv_.data() + base_[c.source] + static_cast<size_t>(stride_[c.source]) * c.slot;
    local->x[j] = {xv[0], xv[1], xv[2]};
    local->v[j] = {xv[3], xv[4], xv[5]};
  }
  // One local triangle per distinct vertex triple (a triangle reaches a rank once per sender at
  // most), ordered by the triple, taken in rank then arrival order.
  std::vector<std::array<PetscInt, 4>> tris;
  for (int r = 0; r < size_; ++r) tris.insert(tris.end(), received_block_[r].key.begin(), received_block_[r].key.end());
  std::sort(tris.begin(), tris.end(), VertexTripleLess);
  tris.erase(std::unique(tris.begin(), tris.end(), SameVertexTriple), tris.end());
  auto index = [&](PetscInt g) {
    return static_cast<PetscInt>(std::lower_bound(local_gid_.begin(), local_gid_.end(), g) - local_gid_.begin());
  };
  local_tri_.resize(tris.size());
  local_body_.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t) {
    local_tri_[t] = {index(tris[t][0]), index(tris[t][1]), index(tris[t][2])};
    local_body_[t] = tris[t][3];
  }
  received_ = static_cast<PetscInt>(tris.size());
  local->tri = local_tri_;
  local->body = local_body_;
  // A new number for every merged connectivity (unique over all exchanges of the process).
  static uint64_t next_topology = 0;
  topology_ = ++next_topology;
  local->topology = topology_;
  PetscFunctionReturn(0);
}

PetscMPIInt SurfaceExchange::PreviousSource(PetscInt gid) const {
  auto it = std::lower_bound(previous_gid_.begin(), previous_gid_.end(), gid);
  return it != previous_gid_.end() && *it == gid ? previous_source_[it - previous_gid_.begin()] : -1;
}

PetscErrorCode SurfaceExchange::ReturnForces(const std::vector<Vec3> &force, std::vector<PetscInt> *ids,
                                             std::vector<Vec3> *forces, const std::vector<RemoteForce> *extra) {
  PetscFunctionBeginUser;
  PetscCheck(!regions_.empty(), PETSC_COMM_SELF, PETSC_ERR_ORDER, "SurfaceExchange::ReturnForces called before Setup");
  PetscCheck(force.size() == local_gid_.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "ReturnForces: %zu forces for %zu local vertices", force.size(), local_gid_.size());
  auto nonzero = [](const Vec3 &f) { return f[0] != 0 || f[1] != 0 || f[2] != 0; };
  std::fill(send_count_.begin(), send_count_.end(), 0);
  for (size_t j = 0; j < force.size(); ++j)
    if (nonzero(force[j])) send_count_[local_source_[j]] += kForceDoubles;
  if (extra)
    for (const RemoteForce &e : *extra) {
      PetscCheck(e.rank >= 0 && e.rank < size_, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
                 "ReturnForces: a force for vertex %" PetscInt_FMT " to rank %d of %d", e.gid, (int)e.rank, (int)size_);
      send_count_[e.rank] += kForceDoubles;
    }
  // Packed in vertex order per destination.
  size_t total = 0;
  for (int r = 0; r < size_; ++r) {
    cursor_[r] = total;
    total += static_cast<size_t>(send_count_[r]);
  }
  send_flat_.resize(total);
  for (size_t j = 0; j < force.size(); ++j) {
    if (!nonzero(force[j])) continue;
    double *out = send_flat_.data() + cursor_[local_source_[j]];
    out[0] = static_cast<double>(local_gid_[j]);
    for (int a = 0; a < 3; ++a) out[1 + a] = force[j][a];
    cursor_[local_source_[j]] += kForceDoubles;
  }
  if (extra)
    for (const RemoteForce &e : *extra) {
      double *out = send_flat_.data() + cursor_[e.rank];
      out[0] = static_cast<double>(e.gid);
      for (int a = 0; a < 3; ++a) out[1 + a] = e.force[a];
      cursor_[e.rank] += kForceDoubles;
    }
  PetscCall(Exchange());
  // Summed in rank order, then by id: the same order whatever the partition of the senders (a
  // stable sort by id keeps the arrival order among the copies of one id). The order is kept while
  // the same ids arrive in the same order (the usual step).
  const size_t nrecv = recv_.size() / kForceDoubles;
  bool same = nrecv == return_arrival_.size();
  for (size_t m = 0; m < nrecv && same; ++m)
    same = static_cast<PetscInt>(recv_[kForceDoubles * m]) == return_arrival_[m];
  if (!same) {
    return_arrival_.resize(nrecv);
    for (size_t m = 0; m < nrecv; ++m) return_arrival_[m] = static_cast<PetscInt>(recv_[kForceDoubles * m]);
    return_order_.resize(nrecv);
    std::iota(return_order_.begin(), return_order_.end(), size_t{0});
    std::stable_sort(return_order_.begin(), return_order_.end(),
                     [&](size_t a, size_t b) { return return_arrival_[a] < return_arrival_[b]; });
    return_ids_.clear();
    return_slot_.resize(nrecv);
    for (size_t m : return_order_) {
      if (return_ids_.empty() || return_ids_.back() != return_arrival_[m]) return_ids_.push_back(return_arrival_[m]);
      return_slot_[m] = return_ids_.size() - 1;
    }
  }
  *ids = return_ids_;
  forces->assign(return_ids_.size(), Vec3{0, 0, 0});
  for (size_t m : return_order_)
    for (int a = 0; a < 3; ++a) (*forces)[return_slot_[m]][a] += recv_[kForceDoubles * m + 1 + a];
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
