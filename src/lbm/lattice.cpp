#include "lbm/lattice.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/collective.h"
#include "core/memory.h"
#include "io/structured_fields.h"
#include "lbm/d3q19.h"

namespace lbfe::lbm {

PetscErrorCode ReadFluidOptions(OptionsBlock &opts, FluidParams *p) {
  PetscInt collision = p->collision == Collision::BGK ? 0 : 1;
  PetscFunctionBeginUser;
  PetscCall(opts.Choice("-lbm_collision", "collision model: bgk (single relaxation time) or trt (two relaxation times)",
                        {"bgk", "trt"}, &collision));
  p->collision = collision == 0 ? Collision::BGK : Collision::TRT;
  PetscCall(opts.Real("-lbm_tau", "relaxation time tau (tau+ for TRT); viscosity nu = (tau - 1/2)/3", &p->tau, 0.5,
                      PETSC_MAX_REAL, true));
  PetscCall(opts.Real("-lbm_trt_magic",
                      "TRT magic parameter (tau+ - 1/2)(tau- - 1/2); 3/16 puts bounce-back walls mid-link",
                      &p->trt_magic, 0.0, PETSC_MAX_REAL, true));
  PetscInt boundary = p->boundary == StaticBoundary::HalfWay ? 0 : 1;
  PetscCall(opts.Choice("-lbm_boundary",
                        "static solids and moving surfaces: halfway bounce-back, or interpolated (Bouzidi) bounce-back "
                        "with the exact wall distance",
                        {"halfway", "interpolated"}, &boundary));
  p->boundary = boundary == 0 ? StaticBoundary::HalfWay : StaticBoundary::Interpolated;
  PetscBool conserve = p->conserve_mass ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(opts.Bool("-lbm_conserve_mass",
                      "put back every step the fluid mass the boundaries changed (interpolated and moving links, "
                      "covered and uncovered nodes)",
                      &conserve));
  p->conserve_mass = conserve == PETSC_TRUE;
  PetscCall(opts.Int("-lbm_check_interval", "stability check (NaN, density, |u| > 0.3) every N steps (0: never)",
                     &p->check_interval, 0));
  const char *names[3] = {"-lbm_processors_x", "-lbm_processors_y", "-lbm_processors_z"};
  for (int a = 0; a < 3; ++a)
    PetscCall(opts.Int(names[a], "MPI ranks along this axis in the lattice's block decomposition (-1: PETSc decides)",
                       &p->processors[a], -1));
  for (int a = 0; a < 3; ++a)
    PetscCheck(p->processors[a] != 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE,
               "%s 0: give at least 1 rank along the axis, or -1 to let PETSc decide", names[a]);
  PetscFunctionReturn(0);
}

LatticeFluid::~LatticeFluid() {
  std::free(f_);
  if (da1_) (void)DMDestroy(&da1_);
  if (da3_) (void)DMDestroy(&da3_);
}

PetscErrorCode LatticeFluid::Setup(MPI_Comm comm, const PetscInt n[3], const bool periodic[3],
                                   const FluidParams &params, const PetscInt procs[3]) {
  PetscFunctionBeginUser;
  PetscCheck(!da1_, comm, PETSC_ERR_ARG_WRONGSTATE, "LatticeFluid::Setup called twice");
  for (int d = 0; d < 3; ++d)
    PetscCheck(n[d] >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE,
               "Lattice size %" PetscInt_FMT " along axis %d: need >= 1 node", n[d], d);
  PetscCheck(params.tau > 0.5, comm, PETSC_ERR_ARG_OUTOFRANGE, "tau = %g: need tau > 1/2 (viscosity (tau - 1/2)/3 > 0)",
             params.tau);
  PetscCheck(params.pressure_axis < 0 || (params.pressure_axis < 3 && periodic[params.pressure_axis]), comm,
             PETSC_ERR_ARG_WRONG, "The pressure drop needs a periodic axis; axis %d is not periodic",
             params.pressure_axis);
  comm_ = comm;
  params_ = params;
  for (int q = 0; q < kQ; ++q) wall_factor_[q] = 2.0 * kW[q] * params.rho0 / kCs2;
  for (int d = 0; d < 3; ++d) {
    n_[d] = n[d];
    periodic_[d] = periodic[d];
  }
  const DMBoundaryType bt[3] = {periodic[0] ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE,
                                periodic[1] ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE,
                                periodic[2] ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE};
  const PetscInt pm = procs ? procs[0] : params.processors[0], pn = procs ? procs[1] : params.processors[1],
                 pp = procs ? procs[2] : params.processors[2];
  {
    // DMDA's own messages for a grid that cannot work do not say which option to change.
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    const PetscInt grid[3] = {pm, pn, pp};
    PetscInt product = 1, given = 0;
    for (int a = 0; a < 3; ++a) {
      if (grid[a] == PETSC_DECIDE) continue;
      PetscCheck(grid[a] >= 1 && grid[a] <= n[a], comm, PETSC_ERR_ARG_OUTOFRANGE,
                 "%" PetscInt_FMT " ranks along axis %d of a lattice of %" PetscInt_FMT
                 " nodes there: give 1 to %" PetscInt_FMT " (-lbm_processors_%c), or -1 to let PETSc decide",
                 grid[a], a, n[a], n[a], "xyz"[a]);
      product *= grid[a];
      ++given;
    }
    PetscCheck(size % product == 0 && (given < 3 || product == size), comm, PETSC_ERR_ARG_INCOMP,
               "Lattice process grid %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT
               " (-1: free) does not fit %d MPI ranks: the ranks along the given axes must %s the rank count "
               "(-lbm_processors_x/y/z)",
               pm, pn, pp, size, given < 3 ? "divide" : "multiply to");
  }
  // Every scene's lattice is refused here, before any of it is allocated, when the node cannot
  // hold it.
  {
    char what[160];
    std::snprintf(what, sizeof what, "the %" PetscInt_FMT " x %" PetscInt_FMT " x %" PetscInt_FMT " lattice", n[0],
                  n[1], n[2]);
    PetscCall(CheckMemoryFits(comm, LatticeBytes(n), what,
                              "use fewer lattice nodes (the scene's resolution options, e.g. -diameter_lu or -n) or "
                              "more nodes of the machine"));
  }
  // Stencil width 0: the DMDA gives decomposition, ownership and output vectors; the lattice keeps
  // its own one-node halo and exchanges only the populations crossing each face.
  PetscCall(DMDACreate3d(comm, bt[0], bt[1], bt[2], DMDA_STENCIL_BOX, n[0], n[1], n[2], pm, pn, pp, 1, 0, nullptr,
                         nullptr, nullptr, &da1_));
  PetscCall(DMSetUp(da1_));
  PetscCall(DMDACreateCompatibleDMDA(da1_, 3, &da3_));
  PetscCall(DMDAGetCorners(da1_, &start_[0], &start_[1], &start_[2], &size_[0], &size_[1], &size_[2]));
  PetscCall(BuildNeighbours());

  sx_ = size_[0] + 2;
  sy_ = size_[1] + 2;
  sz_ = size_[2] + 2;
  const std::size_t cells = (std::size_t)(sx_ * sy_ * sz_);
  stride_ = (cells + 7) / 8 * 8;
  // 2 MB-aligned and advised as huge pages: the sweep walks 19 streams at once, which with 4 KB
  // pages misses the TLB every few nodes.
  constexpr std::size_t kHuge = 2u << 20;
  const std::size_t bytes = (kQ * stride_ * sizeof(double) + kHuge - 1) / kHuge * kHuge;
  f_ = static_cast<double *>(std::aligned_alloc(kHuge, bytes));
  if (f_) (void)madvise(f_, bytes, MADV_HUGEPAGE);
  // One rank's failure is every rank's: the others would wait for it in the first halo exchange.
  char failed[160] = "";
  if (!f_)
    std::snprintf(failed, sizeof failed,
                  "Cannot allocate %.3g GB for the lattice populations; use fewer nodes per rank (more ranks)",
                  bytes / 1e9);
  PetscCall(RaiseIfAnyRank(comm, failed, PETSC_ERR_MEM));
  std::memset(f_, 0, bytes);
  PetscCall(SetSolid(SolidFunction(), 0));
  const double zero[3] = {0, 0, 0};
  PetscCall(Initialise(params.rho0, zero));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::BuildNeighbours() {
  PetscInt m[3];
  const PetscInt *l[3];
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCall(DMDAGetInfo(da1_, nullptr, nullptr, nullptr, nullptr, &m[0], &m[1], &m[2], nullptr, nullptr, nullptr,
                        nullptr, nullptr, nullptr));
  PetscCall(DMDAGetOwnershipRanges(da1_, &l[0], &l[1], &l[2]));
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  rank_ = rank;
  // DMDA ranks are ordered x fastest: rank = px + m0 (py + m1 pz).
  PetscInt p[3] = {rank % m[0], (rank / m[0]) % m[1], rank / (m[0] * m[1])};
  for (int d = 0; d < 3; ++d) {
    for (int s = 0; s < 2; ++s) {
      PetscInt q[3] = {p[0], p[1], p[2]};
      q[d] += s ? 1 : -1;
      if (q[d] < 0 || q[d] >= m[d]) {
        if (!periodic_[d]) {
          nbr_[d][s] = MPI_PROC_NULL;
          continue;
        }
        q[d] = (q[d] + m[d]) % m[d];
      }
      nbr_[d][s] = (PetscMPIInt)(q[0] + m[0] * (q[1] + m[1] * q[2]));
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::SetSolid(const geom::Assembly &assembly) {
  PetscFunctionBeginUser;
  // q: where the segment from the fluid node centre along c_b first enters a body (bisection; the
  // far end is solid by construction).
  auto wall_fraction = [&assembly](PetscInt i, PetscInt j, PetscInt k, int dir) {
    const double x[3] = {i + 0.5, j + 0.5, k + 0.5};
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 40; ++it) {
      const double t = 0.5 * (lo + hi);
      const geom::Point p = {x[0] + t * kC[dir][0], x[1] + t * kC[dir][1], x[2] + t * kC[dir][2]};
      (assembly.Contains(p) ? hi : lo) = t;
    }
    return 0.5 * (lo + hi);
  };
  PetscCall(SetSolid(
      [&assembly](PetscInt i, PetscInt j, PetscInt k) {
        return assembly.BodyAt({i + 0.5, j + 0.5, k + 0.5});
      },
      (int)assembly.Size(), wall_fraction));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::SetSolid(const SolidFunction &body_at, int nbodies, const WallFraction &wall_fraction) {
  PetscFunctionBeginUser;
  wall_fraction_ = params_.boundary == StaticBoundary::Interpolated ? wall_fraction : nullptr;
  nbodies_ = nbodies;
  body_ft_.assign(6 * (std::size_t)nbodies, 0.0);
  const std::size_t cells = (std::size_t)(sx_ * sy_ * sz_);
  type_.assign(cells, kFluid);
  std::vector<int> body(cells, -1);
  for (std::int64_t lk = 0; lk < sz_; ++lk)
    for (std::int64_t lj = 0; lj < sy_; ++lj)
      for (std::int64_t li = 0; li < sx_; ++li) {
        const std::int64_t c = li + sx_ * (lj + sy_ * lk);
        PetscInt g[3] = {start_[0] + (PetscInt)li - 1, start_[1] + (PetscInt)lj - 1, start_[2] + (PetscInt)lk - 1};
        bool outside = false;
        for (int d = 0; d < 3; ++d) {
          if (g[d] >= 0 && g[d] < n_[d]) continue;
          if (periodic_[d])
            g[d] = (g[d] + n_[d]) % n_[d];
          else
            outside = true;
        }
        if (outside) {
          type_[c] = kWall;
        } else if (body_at) {
          const int b = body_at(g[0], g[1], g[2]);
          PetscCheck(b < nbodies, comm_, PETSC_ERR_ARG_OUTOFRANGE,
                     "Solid body id %d at node (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
                     ") exceeds the %d bodies declared",
                     b, g[0], g[1], g[2], nbodies);
          if (b >= 0) {
            type_[c] = kSolid;
            body[c] = b;
          }
        }
      }
  body_ = std::move(body);
  links_.clear();
  links_stale_ = false;
  for (std::int64_t k = 0; k < size_[2]; ++k)
    for (std::int64_t j = 0; j < size_[1]; ++j)
      for (std::int64_t i = 0; i < size_[0]; ++i) AddStaticLinks(Local(start_[0] + i, start_[1] + j, start_[2] + k));
  wall_fraction_ = nullptr;  // the shape it refers to need not outlive SetSolid
  BuildRuns();
  PetscFunctionReturn(0);
}

void LatticeFluid::AddStaticLinks(std::int64_t src) {
  if (type_[src] != kFluid) return;
  const std::int64_t li = src % sx_, lj = (src / sx_) % sy_, lk = src / (sx_ * sy_);
  for (int q = 1; q < kQ; ++q) {
    const std::int64_t dst = src + Offset(q);
    if (type_[dst] != kSolid && type_[dst] != kWall) continue;
    // Link midpoint x + c/2 in global lattice coordinates (node at i + 1/2): the lever arm of its force.
    const std::array<double, 3> r = {start_[0] + li - 1 + 0.5 + 0.5 * kC[q][0],
                                     start_[1] + lj - 1 + 0.5 + 0.5 * kC[q][1],
                                     start_[2] + lk - 1 + 0.5 + 0.5 * kC[q][2]};
    double frac = 0.5;
    std::int64_t behind = -1;
    if (wall_fraction_ && type_[dst] == kSolid) {
      frac =
          wall_fraction_(start_[0] + (PetscInt)li - 1, start_[1] + (PetscInt)lj - 1, start_[2] + (PetscInt)lk - 1, q);
      // q < 1/2 interpolates with the fluid node behind x; without one, fall back to q >= 1/2 form.
      const std::int64_t b = src - Offset(q);
      if (frac < 0.5 && type_[b] == kFluid) behind = b;
      if (frac < 0.5 && behind < 0) frac = 0.5;
    }
    links_.push_back({src, q, body_[dst], r, frac, behind, type_[dst] == kWall ? WallTerm(src, q) : 0.0});
  }
}

double LatticeFluid::WallTerm(std::int64_t src, int q) const {
  const std::int64_t l[3] = {src % sx_ + kC[q][0], (src / sx_) % sy_ + kC[q][1], src / (sx_ * sy_) + kC[q][2]};
  for (int d = 0; d < 3; ++d) {
    if (periodic_[d]) continue;
    const PetscInt g = start_[d] + (PetscInt)l[d] - 1;
    if (g >= 0 && g < n_[d]) continue;
    const auto &u = params_.wall_velocity[d][g < 0 ? 0 : 1];
    return WallCorrection(q, kC[q][0] * u[0] + kC[q][1] * u[1] + kC[q][2] * u[2]);
  }
  return 0.0;
}

void LatticeFluid::BuildRuns() const {
  runs_.clear();
  for (std::int64_t k = 1; k <= size_[2]; ++k)
    for (std::int64_t j = 1; j <= size_[1]; ++j) {
      const std::int64_t row = sx_ * (j + sy_ * k);
      std::int64_t i = 1;
      while (i <= size_[0]) {
        while (i <= size_[0] && type_[row + i] != kFluid) ++i;
        const std::int64_t i0 = i;
        while (i <= size_[0] && type_[row + i] == kFluid) ++i;
        if (i > i0) runs_.push_back({row + i0, (std::int32_t)(i - i0)});
      }
    }
  nodes_changed_ = false;
}

PetscErrorCode LatticeFluid::Initialise(double rho, const double u[3]) {
  PetscFunctionBeginUser;
  // Every slot of every node, halo included, holds f_q^eq: the same state in either AA layout.
  const std::size_t cells = (std::size_t)(sx_ * sy_ * sz_);
  for (int q = 0; q < kQ; ++q) std::fill(Slot(q), Slot(q) + cells, Equilibrium(q, rho, u));
  swapped_ = false;
  step_ = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::Initialise(double rho, const VelocityField &u_at) {
  PetscFunctionBeginUser;
  // The natural AA layout (swapped_ = false) holds f_q of node x in slot q at x + c_q: each slot
  // entry takes the equilibrium of the node x − c_q it came from.
  auto global = [this](int d, std::int64_t l) {
    const PetscInt g = start_[d] + (PetscInt)l - 1;
    if (periodic_[d]) return (g % n_[d] + n_[d]) % n_[d];
    return std::min(std::max<PetscInt>(g, 0), n_[d] - 1);
  };
  for (std::int64_t lk = 0; lk < sz_; ++lk)
    for (std::int64_t lj = 0; lj < sy_; ++lj)
      for (std::int64_t li = 0; li < sx_; ++li) {
        const std::int64_t t = li + sx_ * (lj + sy_ * lk);
        for (int q = 0; q < kQ; ++q) {
          const std::array<double, 3> u =
              u_at(global(0, li - kC[q][0]), global(1, lj - kC[q][1]), global(2, lk - kC[q][2]));
          Slot(q)[t] = Equilibrium(q, rho, u.data());
        }
      }
  swapped_ = false;
  step_ = 0;
  PetscFunctionReturn(0);
}

// The AA halo: on the low side of axis d, the slots with c_d = −1 of layer 0 pair with the low
// neighbour's last layer; on the high side, the slots with c_d = +1 of layer n_d + 1 with the high
// neighbour's layer 1.
//   pull (before an odd sweep): the halo receives the neighbours' f_i* that the sweep streams in;
//     axes go in turn, each over the halo rows the axes before have filled (edges, corners arrive).
//   push (before an even sweep): what the odd sweep streamed into the halo goes to the owners'
//     boundary layers; axes in turn, each over the halo rows of the axes after it, so a population
//     leaving through an edge travels on to the diagonal neighbour in the next axis' pass.
// Each (slot, location) has exactly one writer in a sweep, so the exchange only copies.
PetscErrorCode LatticeFluid::Exchange(bool push) {
  PetscFunctionBeginUser;
  const std::int64_t ext[3][2] = {{1, size_[0] + 1}, {1, size_[1] + 1}, {1, size_[2] + 1}};
  for (int d = 0; d < 3; ++d) {
    if (nbr_[d][0] == MPI_PROC_NULL && nbr_[d][1] == MPI_PROC_NULL) continue;
    const int a = (d + 1) % 3, b = (d + 2) % 3;
    auto with_halo = [&](int e) { return push ? e > d : e < d; };
    const std::int64_t alo = with_halo(a) ? 0 : ext[a][0], ahi = with_halo(a) ? ext[a][1] + 1 : ext[a][1];
    const std::int64_t blo = with_halo(b) ? 0 : ext[b][0], bhi = with_halo(b) ? ext[b][1] + 1 : ext[b][1];
    const std::int64_t plane = (ahi - alo) * (bhi - blo);
    const std::int64_t sd[3] = {1, sx_, sx_ * sy_};
    int up[5], down[5], nu = 0, nd = 0;
    for (int q = 1; q < kQ; ++q) {
      if (kC[q][d] == 1) up[nu++] = q;
      if (kC[q][d] == -1) down[nd++] = q;
    }
    const std::size_t count = 5 * (std::size_t)plane;
    sendbuf_.resize(2 * count);
    recvbuf_.resize(2 * count);
    auto pack = [&](double *buf, std::int64_t layer, const int *qs) {
      std::size_t m = 0;
      for (int t = 0; t < 5; ++t) {
        const double *s = Slot(qs[t]);
        for (std::int64_t jb = blo; jb < bhi; ++jb)
          for (std::int64_t ja = alo; ja < ahi; ++ja) buf[m++] = s[layer * sd[d] + ja * sd[a] + jb * sd[b]];
      }
    };
    auto unpack = [&](const double *buf, std::int64_t layer, const int *qs, double shift) {
      std::size_t m = 0;
      for (int t = 0; t < 5; ++t) {
        double *s = Slot(qs[t]);
        const double add = shift * kW[qs[t]];
        for (std::int64_t jb = blo; jb < bhi; ++jb)
          for (std::int64_t ja = alo; ja < ahi; ++ja) s[layer * sd[d] + ja * sd[a] + jb * sd[b]] = buf[m++] + add;
      }
    };
    // The four planes of this axis: what goes up (to the high neighbour's low side), what goes down,
    // and where each arrives. Push moves halo layers into boundary layers, pull the reverse.
    struct Plane {
      std::int64_t layer;
      const int *qs;
    };
    const std::int64_t last = size_[d];
    const Plane send_up = push ? Plane{last + 1, up} : Plane{last, down};
    const Plane send_down = push ? Plane{0, down} : Plane{1, up};
    const Plane recv_low = push ? Plane{1, up} : Plane{0, down};
    const Plane recv_high = push ? Plane{last, down} : Plane{last + 1, up};
    // Periodic pressure jump (a density step across the periodic boundary, Zhang & Kwok 2006):
    // populations entering at the inlet gain w_i Δρ, those re-entering at the outlet lose it.
    const bool jump = params_.pressure_axis == d;
    const double in = jump && start_[d] == 0 ? params_.pressure_drop : 0.0;
    const double out = jump && start_[d] + size_[d] == n_[d] ? -params_.pressure_drop : 0.0;
    if (nbr_[d][0] == rank_ && nbr_[d][1] == rank_) {
      // This rank is its own neighbour (a periodic axis it does not share): copy in place, without
      // buffers or messages; what it sends up arrives at its low side and vice versa.
      auto copy = [&](const Plane &from, const Plane &to, double shift) {
        for (int t = 0; t < 5; ++t) {
          double *s = Slot(to.qs[t]);
          const double add = shift * kW[to.qs[t]];
          for (std::int64_t jb = blo; jb < bhi; ++jb)
            for (std::int64_t ja = alo; ja < ahi; ++ja) {
              const std::int64_t c = ja * sd[a] + jb * sd[b];
              s[to.layer * sd[d] + c] = s[from.layer * sd[d] + c] + add;
            }
        }
      };
      copy(send_up, recv_low, in);
      copy(send_down, recv_high, out);
      continue;
    }
    pack(sendbuf_.data(), send_up.layer, send_up.qs);
    pack(sendbuf_.data() + count, send_down.layer, send_down.qs);
    MPI_Request req[4];
    const int tag_up = 700 + 2 * d, tag_down = 701 + 2 * d;
    PetscCallMPI(MPI_Irecv(recvbuf_.data(), (int)count, MPI_DOUBLE, nbr_[d][0], tag_up, comm_, &req[0]));
    PetscCallMPI(MPI_Irecv(recvbuf_.data() + count, (int)count, MPI_DOUBLE, nbr_[d][1], tag_down, comm_, &req[1]));
    PetscCallMPI(MPI_Isend(sendbuf_.data(), (int)count, MPI_DOUBLE, nbr_[d][1], tag_up, comm_, &req[2]));
    PetscCallMPI(MPI_Isend(sendbuf_.data() + count, (int)count, MPI_DOUBLE, nbr_[d][0], tag_down, comm_, &req[3]));
    PetscCallMPI(MPI_Waitall(4, req, MPI_STATUSES_IGNORE));
    if (nbr_[d][0] != MPI_PROC_NULL) unpack(recvbuf_.data(), recv_low.layer, recv_low.qs, in);
    if (nbr_[d][1] != MPI_PROC_NULL) unpack(recvbuf_.data() + count, recv_high.layer, recv_high.qs, out);
  }
  PetscFunctionReturn(0);
}

// Half-way bounce-back written where the next sweep reads: x receives in direction b̄ what it sent
// along b (Ladd 1994); a moving wall subtracts 2 w_b ρ₀ (c_b·u_b)/c_s² (Aidun, Lu & Ding 1998).
// Momentum exchange: the solid receives (f_b* + f_b̄) c_b, i.e. [2 f_b* − correction] c_b.
// Interpolated links (Bouzidi et al. 2001, linear):
//   q < 1/2:  f_b̄(x) = 2q f_b*(x) + (1 − 2q) f_b*(x − c_b)
//   q ≥ 1/2:  f_b̄(x) = f_b*(x)/(2q) + (2q − 1)/(2q) f_b̄*(x)
// Post() and Incoming() hide the AA layout: the location written is the solid node's, which no fluid
// node reads as its own post-collision population.
void LatticeFluid::BounceBack() {
  BounceBackStatic();
  if (params_.boundary == StaticBoundary::Interpolated)
    BounceBackMovingInterpolated();
  else
    BounceBackMoving();
}

void LatticeFluid::BounceBackStatic() {
  std::fill(body_ft_.begin(), body_ft_.end(), 0.0);
  for (const auto &L : links_) {
    const double fb = Post(L.dir, L.src);
    const int back = Opposite(L.dir);
    double reflected = fb;
    if (L.behind >= 0)
      reflected = 2 * L.q * fb + (1 - 2 * L.q) * Post(L.dir, L.behind);
    else if (L.q != 0.5)
      reflected = fb / (2 * L.q) + (2 * L.q - 1) / (2 * L.q) * Post(back, L.src);
    mass_pending_ += reflected - fb;
    // A moving wall's term after the mass count: what a wall moving along its normal brings in is
    // the flux through it (SetWallVelocity), which conserve_mass must not put back; a tangential
    // wall's terms cancel over each node's links.
    reflected -= L.wall_term;
    Incoming(back, L.src) = reflected;
    if (L.body < 0) continue;
    double *ft = &body_ft_[6 * (std::size_t)L.body];
    const double m = fb + reflected;
    const double F[3] = {m * kC[L.dir][0], m * kC[L.dir][1], m * kC[L.dir][2]};
    ft[0] += F[0];
    ft[1] += F[1];
    ft[2] += F[2];
    ft[3] += L.r[1] * F[2] - L.r[2] * F[1];
    ft[4] += L.r[2] * F[0] - L.r[0] * F[2];
    ft[5] += L.r[0] * F[1] - L.r[1] * F[0];
  }
}

void LatticeFluid::SetWallVelocity(int axis, int side, const std::array<double, 3> &u) {
  params_.wall_velocity[axis][side] = u;
  for (auto &L : links_)
    if (L.body < 0) L.wall_term = WallTerm(L.src, L.dir);
}

void LatticeFluid::BounceBackMoving() {
  for (std::size_t m = 0; m < moving_.size(); ++m) {
    const auto &L = moving_[m];
    const double fb = Post(L.dir, L.src);
    const double correction = WallCorrection(L.dir, moving_cu_[m]);
    Incoming(Opposite(L.dir), L.src) = fb - correction;
    moving_momentum_[m] = 2 * fb - correction;
    moving_mass_[m] = correction;
    mass_pending_ -= correction;
  }
}

// Bouzidi et al. (2001), linear, with the moving-wall term (Lallemand & Luo 2003): q < 1/2
// interpolates before the reflection with the fluid node behind x (half-way without one), q >= 1/2
// after it with x's own population leaving the wall; the wall term is scaled as the reflected
// population is.
void LatticeFluid::BounceBackMovingInterpolated() {
  for (std::size_t m = 0; m < moving_.size(); ++m) {
    const auto &L = moving_[m];
    const double fb = Post(L.dir, L.src);
    const int back = Opposite(L.dir);
    const double correction = WallCorrection(L.dir, moving_cu_[m]);
    const double q = moving_q_[m];
    double reflected;
    if (q < 0.5)
      reflected = (L.behind >= 0 ? 2 * q * fb + (1 - 2 * q) * Post(L.dir, L.behind) : fb) - correction;
    else
      reflected = (fb + (2 * q - 1) * Post(back, L.src) - correction) / (2 * q);
    Incoming(back, L.src) = reflected;
    moving_momentum_[m] = fb + reflected;
    moving_mass_[m] = fb - reflected;
    mass_pending_ -= fb - reflected;
  }
}

// The boundaries' mass change of all ranks, −δM, spread evenly over every fluid node as δρ on its
// rest population (Incoming(0, x) is slot 0 at x in either layout): an even density shift has no
// gradient, so it drives no flow and sends no sound wave, and f_0 carries no momentum. The
// collision relaxes the resulting non-equilibrium part at once. A covered or uncovered node counts
// only by how far its density is from ρ₀ (its volume leaves or joins the fluid at ρ₀): so the mass
// put back is the small defect of the links and of ρ̄ against ρ₀, not the node-sized bursts of a
// surface crossing nodes, which, put back at rest, would slow a fluid moving with the body (6 % of
// the flux-based drag of moving-sphere, measured).
PetscErrorCode LatticeFluid::RestoreMass() {
  PetscFunctionBeginUser;
  double mine[2] = {mass_pending_, 0.0}, all[2];
  for (const auto &r : runs_) mine[1] += r.length;
  PetscCallMPI(MPI_Allreduce(mine, all, 2, MPI_DOUBLE, MPI_SUM, comm_));
  mass_pending_ = 0;
  if (all[0] == 0.0 || all[1] == 0.0) PetscFunctionReturn(0);
  const double share = -all[0] / all[1];
  double *f0 = Slot(0);
  for (const auto &r : runs_)
    for (std::int64_t c = r.base; c < r.base + r.length; ++c) f0[c] += share;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::Step() {
  PetscFunctionBeginUser;
  if (nodes_changed_) BuildRuns();
  DropCoveredLinks();
  // The odd sweep follows an even one (swapped layout) and streams from the halo: pull. The even
  // sweep is local, but what the last odd sweep streamed into the halo must reach its owners: push.
  PetscCall(Exchange(/*push=*/!swapped_));
  BounceBack();
  mass_change_ = mass_pending_;
  if (params_.conserve_mass) PetscCall(RestoreMass());
  CollisionRates rates;
  rates.omega_plus = 1.0 / params_.tau;
  rates.omega_minus =
      params_.collision == Collision::BGK ? rates.omega_plus : 1.0 / (0.5 + params_.trt_magic / (params_.tau - 0.5));
  for (int d = 0; d < 3; ++d) rates.force[d] = params_.force[d];
  std::int64_t off[kQ];
  for (int q = 0; q < kQ; ++q) off[q] = Offset(q);
  StreamCollideAA(f_, stride_, off, runs_.data(), runs_.size(), rates, /*odd=*/swapped_);
  swapped_ = !swapped_;
  ++step_;
  if (params_.check_interval > 0 && step_ % params_.check_interval == 0) PetscCall(CheckStability());
  PetscFunctionReturn(0);
}

bool LatticeFluid::Owns(PetscInt i, PetscInt j, PetscInt k) const {
  return i >= start_[0] && i < start_[0] + size_[0] && j >= start_[1] && j < start_[1] + size_[1] && k >= start_[2] &&
         k < start_[2] + size_[2];
}

NodeType LatticeFluid::TypeAt(PetscInt i, PetscInt j, PetscInt k) const {
  return static_cast<NodeType>(type_[Local(i, j, k)]);
}

void LatticeFluid::Populations(PetscInt i, PetscInt j, PetscInt k, double f[kQ]) const {
  const std::int64_t c = Local(i, j, k);
  for (int q = 0; q < kQ; ++q) f[q] = Post(q, c);
}

void LatticeFluid::MacroscopicAt(std::int64_t c, double *rho, double u[3]) const {
  double s = 0, j[3] = {0, 0, 0};
  for (int q = 0; q < kQ; ++q) {
    const double v = Post(q, c);
    s += v;
    for (int d = 0; d < 3; ++d) j[d] += kC[q][d] * v;
  }
  *rho = s;
  // Post-collision momentum is Σ f c + F (Guo): the velocity at the node is (Σ f* c − F/2)/ρ.
  for (int d = 0; d < 3; ++d) u[d] = (j[d] - 0.5 * params_.force[d]) / s;
}

void LatticeFluid::Macroscopic(PetscInt i, PetscInt j, PetscInt k, double *rho, double u[3]) const {
  MacroscopicAt(Local(i, j, k), rho, u);
}

PetscErrorCode LatticeFluid::CheckStability() const {
  PetscMPIInt rank, size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  const double rho0 = params_.rho0;
  double bad[5] = {0, 0, 0, 0, 0};  // i, j, k, |u|, rho
  bool found = false;
  for (const auto &r : runs_) {
    for (std::int64_t c = r.base; c < r.base + r.length && !found; ++c) {
      double rho, u[3];
      MacroscopicAt(c, &rho, u);
      const double umag = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      if (std::isfinite(rho) && std::isfinite(umag) && rho > 0.5 * rho0 && rho < 1.5 * rho0 && umag <= 0.3) continue;
      found = true;
      bad[0] = (double)(start_[0] + c % sx_ - 1);
      bad[1] = (double)(start_[1] + (c / sx_) % sy_ - 1);
      bad[2] = (double)(start_[2] + c / (sx_ * sy_) - 1);
      bad[3] = umag;
      bad[4] = rho;
    }
    if (found) break;
  }
  PetscMPIInt mine = found ? rank : size, first;
  PetscCallMPI(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm_));
  if (first == size) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Bcast(bad, 5, MPI_DOUBLE, first, comm_));
  SETERRQ(comm_, PETSC_ERR_FP,
          "LBM unstable at step %" PetscInt_FMT
          ", cell (%d,%d,%d): |u| = %.3g (Ma = %.3g), rho = %.6g, tau = %g (%s). "
          "Increase -lbm_tau (>= 0.55 for BGK), reduce the drive, or refine the lattice.",
          step_, (int)bad[0], (int)bad[1], (int)bad[2], bad[3], bad[3] / std::sqrt(kCs2), bad[4], params_.tau,
          params_.collision == Collision::BGK ? "BGK" : "TRT");
}

PetscErrorCode LatticeFluid::WarnParameters(double expected_velocity) const {
  PetscFunctionBeginUser;
  if (params_.collision == Collision::BGK && params_.tau < 0.55)
    PetscCall(PetscPrintf(comm_,
                          "WARNING: tau = %g with BGK is close to the stability limit 1/2; use -lbm_tau >= 0.55 or "
                          "-lbm_collision trt.\n",
                          params_.tau));
  const double ma = std::fabs(expected_velocity) / std::sqrt(kCs2);
  if (ma > 0.1)
    PetscCall(PetscPrintf(comm_,
                          "WARNING: expected velocity %.3g (Mach %.3g) exceeds Ma = 0.1; compressibility errors grow "
                          "as Ma^2. Reduce the drive or raise -lbm_tau.\n",
                          expected_velocity, ma));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::SumFluid(double sum[8]) const {
  double local[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  PetscFunctionBeginUser;
  if (nodes_changed_) BuildRuns();  // nodes covered or uncovered since the last step
  for (const auto &r : runs_)
    for (std::int64_t c = r.base; c < r.base + r.length; ++c) {
      double rho, u[3];
      MacroscopicAt(c, &rho, u);
      local[0] += u[0];
      local[1] += u[1];
      local[2] += u[2];
      local[3] += 1.0;
      local[4] += rho * u[0];
      local[5] += rho * u[1];
      local[6] += rho * u[2];
      local[7] += rho;
    }
  PetscCallMPI(MPI_Allreduce(local, sum, 8, MPI_DOUBLE, MPI_SUM, comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::MeanVelocity(double u[3]) const {
  double s[8];
  PetscFunctionBeginUser;
  PetscCall(SumFluid(s));
  const double cells = (double)n_[0] * n_[1] * n_[2];
  for (int d = 0; d < 3; ++d) u[d] = s[d] / cells;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::MeanMomentum(double j[3], double *rho_mean) const {
  double s[8];
  PetscFunctionBeginUser;
  PetscCall(SumFluid(s));
  const double cells = (double)n_[0] * n_[1] * n_[2];
  for (int d = 0; d < 3; ++d) j[d] = s[4 + d] / cells;
  if (rho_mean) *rho_mean = s[3] > 0 ? s[7] / s[3] : params_.rho0;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::MeanFluidVelocity(double u[3]) const {
  double s[8];
  PetscFunctionBeginUser;
  PetscCall(SumFluid(s));
  for (int d = 0; d < 3; ++d) u[d] = s[3] > 0 ? s[d] / s[3] : 0.0;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::FluidNodeCount(PetscInt *count) const {
  double s[8];
  PetscFunctionBeginUser;
  PetscCall(SumFluid(s));
  *count = (PetscInt)std::llround(s[3]);
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::BodyForceTorque(int body, double ft[6]) const {
  PetscFunctionBeginUser;
  PetscCheck(body >= 0 && body < nbodies_, comm_, PETSC_ERR_ARG_OUTOFRANGE, "Body %d: the lattice has %d bodies", body,
             nbodies_);
  PetscCallMPI(MPI_Allreduce(&body_ft_[6 * (std::size_t)body], ft, 6, MPI_DOUBLE, MPI_SUM, comm_));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::BodyForce(int body, double F[3]) const {
  double ft[6];
  PetscFunctionBeginUser;
  PetscCall(BodyForceTorque(body, ft));
  for (int d = 0; d < 3; ++d) F[d] = ft[d];
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::BodyTorque(int body, const double centre[3], double T[3]) const {
  double ft[6];
  PetscFunctionBeginUser;
  PetscCall(BodyForceTorque(body, ft));
  // Σ (r − p) × F = Σ r × F − p × ΣF
  T[0] = ft[3] - (centre[1] * ft[2] - centre[2] * ft[1]);
  T[1] = ft[4] - (centre[2] * ft[0] - centre[0] * ft[2]);
  T[2] = ft[5] - (centre[0] * ft[1] - centre[1] * ft[0]);
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::SetMovingLinks(const std::vector<CutLink> &links) {
  PetscFunctionBeginUser;
  moving_.clear();
  moving_.reserve(links.size());
  moving_cu_.clear();
  moving_cu_.reserve(links.size());
  moving_q_.clear();
  moving_q_.reserve(links.size());
  for (const auto &L : links) {
    PetscCheck(Owns(L.node[0], L.node[1], L.node[2]), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "Moving link at node (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
               ") is not owned by this rank; pass each link to the rank owning its fluid node",
               L.node[0], L.node[1], L.node[2]);
    PetscCheck(L.dir >= 1 && L.dir < kQ, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "Moving link direction %d: need 1..18 (D3Q19 index, d3q19.h)", L.dir);
    PetscCheck(L.q > 0 && L.q <= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "Moving link at node (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
               ") has crossing fraction q = %g: need 0 < q <= 1",
               L.node[0], L.node[1], L.node[2], L.q);
    const std::int64_t src = Local(L.node[0], L.node[1], L.node[2]);
    const auto &c = kC[L.dir];
    // The node behind x (q < 1/2 interpolation): fluid for the caller and for this lattice.
    const std::int64_t b = src - Offset(L.dir);
    const bool behind = params_.boundary == StaticBoundary::Interpolated && L.behind_fluid && type_[b] == kFluid;
    moving_.push_back({src, L.dir, behind ? b : -1});
    moving_cu_.push_back(c[0] * L.u_wall[0] + c[1] * L.u_wall[1] + c[2] * L.u_wall[2]);
    moving_q_.push_back(L.q);
  }
  moving_momentum_.assign(moving_.size(), 0.0);
  moving_mass_.assign(moving_.size(), 0.0);
  hook_used_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::SetMovingLinkWallSpeeds(const std::vector<double> &c_dot_u, const std::vector<double> *q) {
  PetscFunctionBeginUser;
  PetscCheck(c_dot_u.size() == moving_.size() && (!q || q->size() == moving_.size()), PETSC_COMM_SELF,
             PETSC_ERR_ARG_SIZ,
             "SetMovingLinkWallSpeeds: %zu wall speeds (%zu fractions) for the %zu links of the last SetMovingLinks; "
             "call SetMovingLinks when the links change",
             c_dot_u.size(), q ? q->size() : c_dot_u.size(), moving_.size());
  std::copy(c_dot_u.begin(), c_dot_u.end(), moving_cu_.begin());
  if (q) std::copy(q->begin(), q->end(), moving_q_.begin());
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::SetMovingLinkFractions(const std::vector<std::int32_t> &which,
                                                    const std::vector<double> &q) {
  PetscFunctionBeginUser;
  PetscCheck(which.size() == q.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "SetMovingLinkFractions: %zu links but %zu fractions", which.size(), q.size());
  for (std::size_t m = 0; m < which.size(); ++m) {
    PetscCheck(which[m] >= 0 && (std::size_t)which[m] < moving_.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "SetMovingLinkFractions: link %d of %zu; call SetMovingLinks when the links change", (int)which[m],
               moving_.size());
    moving_q_[which[m]] = q[m];
  }
  PetscFunctionReturn(0);
}

std::vector<std::array<double, 3>> LatticeFluid::MovingLinkForces() const {
  std::vector<std::array<double, 3>> f(moving_.size());
  for (std::size_t m = 0; m < moving_.size(); ++m) {
    const auto &c = kC[moving_[m].dir];
    const double s = moving_momentum_[m];
    f[m] = {s * c[0], s * c[1], s * c[2]};
  }
  return f;
}

PetscErrorCode LatticeFluid::CoverNode(const std::array<PetscInt, 3> &ijk, double momentum[3]) {
  PetscFunctionBeginUser;
  PetscCheck(Owns(ijk[0], ijk[1], ijk[2]), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "CoverNode (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT ") is not owned by this rank", ijk[0],
             ijk[1], ijk[2]);
  const std::int64_t c = Local(ijk[0], ijk[1], ijk[2]);
  for (int d = 0; d < 3; ++d) momentum[d] = 0.0;
  if (type_[c] != kFluid) PetscFunctionReturn(0);
  // The node's volume leaves the fluid at the reference density: only ρ − ρ₀ counts as a change.
  mass_pending_ += params_.rho0;
  for (int q = 0; q < kQ; ++q) {
    const double f = Post(q, c);
    mass_pending_ -= f;
    for (int d = 0; d < 3; ++d) momentum[d] += kC[q][d] * f;
  }
  type_[c] = kCovered;
  links_stale_ = true;
  nodes_changed_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::CoverNodes(const std::vector<std::array<PetscInt, 3>> &nodes,
                                        std::vector<std::array<double, 3>> *momenta) {
  PetscFunctionBeginUser;
  momenta->resize(nodes.size());
  for (std::size_t m = 0; m < nodes.size(); ++m) PetscCall(CoverNode(nodes[m], (*momenta)[m].data()));
  PetscFunctionReturn(0);
}

// Static links exist only from fluid sources, and a source leaves the fluid only by CoverNode: one
// order-preserving pass removes what node-by-node erasure would have (same list, same force sums).
void LatticeFluid::DropCoveredLinks() {
  if (!links_stale_) return;
  links_.erase(
      std::remove_if(links_.begin(), links_.end(), [this](const StaticLink &L) { return type_[L.src] != kFluid; }),
      links_.end());
  links_stale_ = false;
}

PetscErrorCode LatticeFluid::CheckUncover(const std::array<PetscInt, 3> &ijk) const {
  PetscFunctionBeginUser;
  PetscCheck(Owns(ijk[0], ijk[1], ijk[2]), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "UncoverNode (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT ") is not owned by this rank", ijk[0],
             ijk[1], ijk[2]);
  const std::int64_t c = Local(ijk[0], ijk[1], ijk[2]);
  PetscCheck(type_[c] == kCovered, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "UncoverNode (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT ") was not covered (type %d)", ijk[0],
             ijk[1], ijk[2], (int)type_[c]);
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::UncoverNode(const std::array<PetscInt, 3> &ijk, const double u_s[3], double *rho_bar) {
  PetscFunctionBeginUser;
  PetscCall(CheckUncover(ijk));
  const std::int64_t c = Local(ijk[0], ijk[1], ijk[2]);
  // ρ̄: mean density of the owned fluid neighbours (Nguyen & Ladd 2002), ρ₀ without any.
  double sum = 0.0;
  int count = 0;
  for (int q = 1; q < kQ; ++q) {
    const PetscInt i = ijk[0] + kC[q][0], j = ijk[1] + kC[q][1], k = ijk[2] + kC[q][2];
    if (!Owns(i, j, k) || type_[Local(i, j, k)] != kFluid) continue;
    double rho, u[3];
    MacroscopicAt(Local(i, j, k), &rho, u);
    sum += rho;
    ++count;
  }
  *rho_bar = count ? sum / count : params_.rho0;
  for (int q = 0; q < kQ; ++q) Post(q, c) = Equilibrium(q, *rho_bar, u_s);
  for (int q = 0; q < kQ; ++q) mass_pending_ += Post(q, c);
  mass_pending_ -= params_.rho0;
  DropCoveredLinks();
  type_[c] = kFluid;
  AddStaticLinks(c);
  nodes_changed_ = true;
  PetscFunctionReturn(0);
}

namespace {
constexpr double kNotFluid = -1.0, kUnset = -2.0;  // ExchangeDensity markers (densities are > 0)
}  // namespace

// The owned nodes on the block's faces, then one scalar halo exchange axis by axis (as in
// Exchange(), over the halo rows of the axes before, so edge halos arrive too); across the
// periodic pressure jump the neighbour's density shifts by ±Δρ like its populations.
PetscErrorCode LatticeFluid::ExchangeDensity(std::vector<double> *rho) const {
  PetscFunctionBeginUser;
  rho->assign((std::size_t)(sx_ * sy_ * sz_), kNotFluid);
  double *r = rho->data();
  for (std::int64_t k = 1; k <= size_[2]; ++k)
    for (std::int64_t j = 1; j <= size_[1]; ++j) {
      const bool face_row = k == 1 || k == size_[2] || j == 1 || j == size_[1];
      for (std::int64_t i = 1; i <= size_[0]; ++i) {
        const std::int64_t c = i + sx_ * (j + sy_ * k);
        if (!face_row && i != 1 && i != size_[0]) {
          r[c] = kUnset;
          continue;
        }
        double u[3];
        if (type_[c] == kFluid) MacroscopicAt(c, &r[c], u);
      }
    }
  const std::int64_t ext[3][2] = {{1, size_[0] + 1}, {1, size_[1] + 1}, {1, size_[2] + 1}};
  const std::int64_t sd[3] = {1, sx_, sx_ * sy_};
  std::vector<double> send, recv;
  for (int d = 0; d < 3; ++d) {
    if (nbr_[d][0] == MPI_PROC_NULL && nbr_[d][1] == MPI_PROC_NULL) continue;
    const int a = (d + 1) % 3, b = (d + 2) % 3;
    const std::int64_t alo = a < d ? 0 : ext[a][0], ahi = a < d ? ext[a][1] + 1 : ext[a][1];
    const std::int64_t blo = b < d ? 0 : ext[b][0], bhi = b < d ? ext[b][1] + 1 : ext[b][1];
    const std::size_t count = (std::size_t)((ahi - alo) * (bhi - blo));
    send.resize(2 * count);
    recv.resize(2 * count);
    auto plane = [&](std::int64_t layer, auto &&visit) {
      std::size_t m = 0;
      for (std::int64_t jb = blo; jb < bhi; ++jb)
        for (std::int64_t ja = alo; ja < ahi; ++ja) visit(m++, r[layer * sd[d] + ja * sd[a] + jb * sd[b]]);
    };
    plane(size_[d], [&](std::size_t m, double v) { send[m] = v; });
    plane(1, [&](std::size_t m, double v) { send[count + m] = v; });
    MPI_Request req[4];
    const int tag_up = 720 + 2 * d, tag_down = 721 + 2 * d;
    PetscCallMPI(MPI_Irecv(recv.data(), (int)count, MPI_DOUBLE, nbr_[d][0], tag_up, comm_, &req[0]));
    PetscCallMPI(MPI_Irecv(recv.data() + count, (int)count, MPI_DOUBLE, nbr_[d][1], tag_down, comm_, &req[1]));
    PetscCallMPI(MPI_Isend(send.data(), (int)count, MPI_DOUBLE, nbr_[d][1], tag_up, comm_, &req[2]));
    PetscCallMPI(MPI_Isend(send.data() + count, (int)count, MPI_DOUBLE, nbr_[d][0], tag_down, comm_, &req[3]));
    PetscCallMPI(MPI_Waitall(4, req, MPI_STATUSES_IGNORE));
    const bool jump = params_.pressure_axis == d;
    const double in = jump && start_[d] == 0 ? params_.pressure_drop : 0.0;
    const double out = jump && start_[d] + size_[d] == n_[d] ? -params_.pressure_drop : 0.0;
    auto store = [&](const double *buf, double shift) {
      return [buf, shift](std::size_t m, double &v) { v = buf[m] > 0.0 ? buf[m] + shift : buf[m]; };
    };
    if (nbr_[d][0] != MPI_PROC_NULL) plane(0, store(recv.data(), in));
    if (nbr_[d][1] != MPI_PROC_NULL) plane(size_[d] + 1, store(recv.data() + count, out));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::UncoverNodes(const std::vector<std::array<PetscInt, 3>> &nodes,
                                          const std::vector<std::array<double, 3>> &u_s, std::vector<double> *rho_bar,
                                          const std::vector<std::array<double, 3>> *refill_dir,
                                          std::vector<std::array<double, 3>> *momentum) {
  PetscFunctionBeginUser;
  PetscCheck(u_s.size() == nodes.size() && (!refill_dir || refill_dir->size() == nodes.size()), PETSC_COMM_SELF,
             PETSC_ERR_ARG_SIZ, "UncoverNodes: %zu velocities (%zu refill directions) for %zu nodes; pass one per node",
             u_s.size(), refill_dir ? refill_dir->size() : u_s.size(), nodes.size());
  // A bad node on one rank must not leave the others waiting in the halo exchange. The same
  // reduction says whether any rank uncovers a node on its block's faces: only then can a ρ̄ need a
  // density from the halo (another rank or a periodic image), so only then is it exchanged.
  int flags[2] = {0, 0}, any[2];  // bad, on a face
  for (const auto &ijk : nodes) {
    const bool owned = Owns(ijk[0], ijk[1], ijk[2]);
    const std::int64_t c = owned ? Local(ijk[0], ijk[1], ijk[2]) : -1;
    if (c < 0 || type_[c] != kCovered) flags[0] = 1;
    for (int d = 0; d < 3 && owned; ++d)
      if (ijk[d] == start_[d] || ijk[d] == start_[d] + size_[d] - 1) flags[1] = 1;
  }
  PetscCallMPI(MPI_Allreduce(flags, any, 2, MPI_INT, MPI_MAX, comm_));
  if (flags[0])
    for (const auto &ijk : nodes) PetscCall(CheckUncover(ijk));
  PetscCheck(!any[0], PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "UncoverNodes: another rank was given a node it does not own or that was not covered");
  // Without the exchange every entry is "compute it here" and all neighbours are owned.
  std::vector<double> rho;
  if (any[1]) PetscCall(ExchangeDensity(&rho));
  // ρ̄ (Nguyen & Ladd 2002) from the densities before the batch, owned or halo, ρ₀ without any.
  rho_bar->resize(nodes.size());
  for (std::size_t m = 0; m < nodes.size(); ++m) {
    const std::int64_t c = Local(nodes[m][0], nodes[m][1], nodes[m][2]);
    double sum = 0.0;
    int count = 0;
    for (int q = 1; q < kQ; ++q) {
      const std::int64_t nb = c + Offset(q);
      double r = any[1] ? rho[nb] : kUnset;
      if (r == kUnset) {  // an owned node off the faces: the exchange left it to be computed here
        double u[3];
        if (type_[nb] != kFluid) continue;
        MacroscopicAt(nb, &r, u);
      }
      if (r == kNotFluid) continue;
      sum += r;
      ++count;
    }
    (*rho_bar)[m] = count ? sum / count : params_.rho0;
  }
  DropCoveredLinks();
  // The neighbours whose non-equilibrium parts the nodes take, chosen while the batch is not fluid yet.
  std::vector<int> from(nodes.size(), -1);
  if (refill_dir)
    for (std::size_t m = 0; m < nodes.size(); ++m) from[m] = RefillNeighbour(nodes[m], (*refill_dir)[m]);
  if (momentum) momentum->resize(nodes.size());
  for (std::size_t m = 0; m < nodes.size(); ++m) {
    const std::int64_t c = Local(nodes[m][0], nodes[m][1], nodes[m][2]);
    for (int q = 0; q < kQ; ++q) Post(q, c) = Equilibrium(q, (*rho_bar)[m], u_s[m].data());
    if (from[m] > 0) {
      // f_i*(x) = f_i^eq(ρ̄, u_s) + [f_i*(x_f) − f_i^eq(ρ_f, u_f)] (Caiazzo 2008, the first-order copy).
      const std::int64_t nb = c + Offset(from[m]);
      double rho_f, u_f[3];
      MacroscopicAt(nb, &rho_f, u_f);
      for (int q = 0; q < kQ; ++q) Post(q, c) += Post(q, nb) - Equilibrium(q, rho_f, u_f);
    }
    double mass = 0, j[3] = {0, 0, 0};
    for (int q = 0; q < kQ; ++q) {
      const double f = Post(q, c);
      mass += f;
      for (int d = 0; d < 3; ++d) j[d] += kC[q][d] * f;
    }
    mass_pending_ += mass - params_.rho0;
    if (momentum) (*momentum)[m] = {j[0], j[1], j[2]};
    type_[c] = kFluid;
  }
  for (const auto &ijk : nodes) AddStaticLinks(Local(ijk[0], ijk[1], ijk[2]));
  if (!nodes.empty()) nodes_changed_ = true;
  PetscFunctionReturn(0);
}

int LatticeFluid::RefillNeighbour(const std::array<PetscInt, 3> &g, const std::array<double, 3> &dir) const {
  const std::int64_t c = Local(g[0], g[1], g[2]);
  int best = -1;
  double best_cos = 0;
  for (int q = 1; q < kQ; ++q) {
    const double len = std::sqrt((double)(kC[q][0] * kC[q][0] + kC[q][1] * kC[q][1] + kC[q][2] * kC[q][2]));
    const double cosine = (kC[q][0] * dir[0] + kC[q][1] * dir[1] + kC[q][2] * dir[2]) / len;
    if (cosine <= best_cos || type_[c + Offset(q)] != kFluid) continue;
    if (!Owns(g[0] + kC[q][0], g[1] + kC[q][1], g[2] + kC[q][2])) continue;  // its f* are not all here
    best = q;
    best_cos = cosine;
  }
  return best;
}

PetscErrorCode LatticeFluid::FluidMass(double *mass) const {
  double s[8];
  PetscFunctionBeginUser;
  PetscCall(SumFluid(s));
  *mass = s[7];
  PetscFunctionReturn(0);
}

void LatticeFluid::Ownership(PetscInt start[3], PetscInt size[3]) const {
  for (int d = 0; d < 3; ++d) {
    start[d] = start_[d];
    size[d] = size_[d];
  }
}

PetscErrorCode LatticeFluid::FillFields(Vec rho, Vec u, Vec type) const {
  PetscScalar ***r, ***t, ****v;
  PetscFunctionBeginUser;
  PetscCall(DMDAVecGetArray(da1_, rho, &r));
  PetscCall(DMDAVecGetArray(da1_, type, &t));
  PetscCall(DMDAVecGetArrayDOF(da3_, u, &v));
  for (PetscInt k = start_[2]; k < start_[2] + size_[2]; ++k)
    for (PetscInt j = start_[1]; j < start_[1] + size_[1]; ++j)
      for (PetscInt i = start_[0]; i < start_[0] + size_[0]; ++i) {
        const std::int64_t c = Local(i, j, k);
        double dens = params_.rho0, vel[3] = {0, 0, 0};
        if (type_[c] == kFluid) MacroscopicAt(c, &dens, vel);
        r[k][j][i] = dens;
        t[k][j][i] = type_[c];
        for (int d = 0; d < 3; ++d) v[k][j][i][d] = vel[d];
      }
  PetscCall(DMDAVecRestoreArray(da1_, rho, &r));
  PetscCall(DMDAVecRestoreArray(da1_, type, &t));
  PetscCall(DMDAVecRestoreArrayDOF(da3_, u, &v));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeFluid::WriteFields(StructuredFieldWriter &writer, PetscInt step, double time) {
  Vec rho, u, type;
  PetscFunctionBeginUser;
  PetscCall(CheckStability());
  PetscCall(DMCreateGlobalVector(da1_, &rho));
  PetscCall(DMCreateGlobalVector(da1_, &type));
  PetscCall(DMCreateGlobalVector(da3_, &u));
  PetscCall(FillFields(rho, u, type));
  PetscCall(writer.Write(step, time, {{rho, "density"}, {u, "velocity"}, {type, "node_type"}}));
  PetscCall(VecDestroy(&rho));
  PetscCall(VecDestroy(&type));
  PetscCall(VecDestroy(&u));
  PetscFunctionReturn(0);
}

std::size_t LatticeFluid::MemoryBytes() const {
  return kQ * stride_ * sizeof(double) + type_.size() + body_.size() * sizeof(int) +
         links_.size() * sizeof(StaticLink) + runs_.size() * sizeof(FluidRun) +
         moving_.size() * (sizeof(MovingLink) + 2 * sizeof(double));
}

}  // namespace lbfe::lbm
