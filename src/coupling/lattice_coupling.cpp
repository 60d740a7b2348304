#include "coupling/lattice_coupling.h"

#include <algorithm>
#include <cmath>

#include "core/collective.h"
#include "coupling/transfer.h"

namespace lbfe::coupling {

namespace {
// Adds the wall-clock time of its scope to one stage.
class StageTimer {
 public:
  StageTimer(CouplingSeconds &s, CouplingStage stage) : s_(s), i_(static_cast<int>(stage)), t0_(MPI_Wtime()) {}
  ~StageTimer() { s_[i_] += MPI_Wtime() - t0_; }
  StageTimer(const StageTimer &) = delete;
  StageTimer &operator=(const StageTimer &) = delete;

 private:
  CouplingSeconds &s_;
  int i_;
  double t0_;
};
}  // namespace

const char *CouplingStageName(CouplingStage s) {
  static const char *names[kCouplingStages] = {"source",    "motion",      "route",         "place",
                                               "classify",  "links",       "cover",         "uncover",
                                               "set_links", "link_forces", "return_forces", "wait"};
  return names[static_cast<int>(s)];
}

PetscErrorCode LatticeCoupling::StageSeconds(CouplingSeconds *out) const {
  PetscFunctionBeginUser;
  CouplingSeconds mine = seconds_;
  const auto &l = lattice_.Seconds();
  mine[static_cast<int>(CouplingStage::Place)] += l.place;
  mine[static_cast<int>(CouplingStage::Classify)] += l.classify;
  mine[static_cast<int>(CouplingStage::Links)] += l.links;
  PetscCallMPI(MPI_Allreduce(mine.data(), out->data(), kCouplingStages, MPI_DOUBLE, MPI_MAX, fluid_->Comm()));
  PetscFunctionReturn(0);
}

PetscErrorCode ReadCouplingOptions(OptionsBlock &opts, CouplingParameters *p) {
  PetscFunctionBeginUser;
  PetscCall(opts.Real("-coupling_l_fea", "intended FE surface element size in lattice spacings (Khan & Aidun: 2)",
                      &p->l_fea, 0.0, PETSC_MAX_REAL, true));
  PetscCall(opts.Int("-coupling_lb_steps_per_fe", "LB steps per FE step (link forces averaged over them)",
                     &p->lb_steps_per_fe, 1));
  PetscCall(opts.Real("-coupling_max_motion",
                      "largest surface motion per step, lattice spacings (above it the run stops)", &p->max_motion, 0.0,
                      0.5, true));
  PetscCall(opts.Int("-coupling_halo", "lattice nodes beyond each rank's block in the surface flags", &p->halo, 2, 64));
  PetscCall(opts.Real("-coupling_link_tolerance",
                      "vertex motion (lattice spacings) after which a cut link's crossing is computed again; 0: "
                      "every link every step",
                      &p->link_tolerance, 0.0, SurfaceLattice::kSlack));
  PetscInt exchange = p->exchange == MomentumExchange::Standard ? 0 : 1;
  PetscCall(opts.Choice("-coupling_momentum_exchange",
                        "link forces on the moving surface: standard momentum exchange, or galilean (in the wall's "
                        "frame, Wen et al. 2014)",
                        {"standard", "galilean"}, &exchange));
  p->exchange = exchange == 0 ? MomentumExchange::Standard : MomentumExchange::Galilean;
  PetscInt refill = p->refill == Refill::Equilibrium ? 0 : 1;
  PetscCall(opts.Choice("-coupling_refill",
                        "uncovered nodes: equilibrium, or extrapolated (plus the non-equilibrium part of the fluid "
                        "neighbour along the surface normal)",
                        {"equilibrium", "extrapolated"}, &refill));
  p->refill = refill == 0 ? Refill::Equilibrium : Refill::Extrapolated;
  PetscCall(ReadImpulseReleaseOptions(opts, &p->release));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::Setup(lbm::LatticeFluid &fluid, const std::array<bool, 3> &periodic,
                                      const CouplingParameters &p) {
  PetscFunctionBeginUser;
  fluid_ = &fluid;
  params_ = p;
  release_.Setup(p.release);
  LatticeBox box;
  PetscInt start[3], size[3];
  fluid.Ownership(start, size);
  const PetscInt *n = fluid.Size();
  for (int a = 0; a < 3; ++a) {
    box.n[a] = n[a];
    box.lo[a] = start[a];
    box.hi[a] = start[a] + size[a];
    box.periodic[a] = periodic[a];
  }
  PetscCall(lattice_.Setup(box, p.halo));
  PetscCall(lattice_.SetLinkTolerance(p.link_tolerance));
  PetscCall(exchange_.Setup(fluid.Comm(), box, p.halo));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::SetLinks(bool relist) {
  PetscFunctionBeginUser;
  StageTimer timer(seconds_, CouplingStage::SetLinks);
  const auto &links = lattice_.Links();
  counters_.links = static_cast<PetscInt>(links.size());
  // The same links in the same order as the fluid holds: only c_b.u_b is new, and q for the
  // interpolated boundary (the half-way bounce-back takes none).
  const bool interpolated = fluid_->Params().boundary == lbm::StaticBoundary::Interpolated;
  links_stale_ = links_stale_ || relist;
  if (links_stale_) {
    // In the transfer's order, so that the per-link numbers pass without reordering.
    const auto &order = transfer_.Order();
    fluid_links_.resize(links.size());
    for (size_t k = 0; k < links.size(); ++k) {
      const CutLink &L = links[order[k]];
      fluid_links_[k].node = L.node;
      fluid_links_[k].dir = L.dir;
      fluid_links_[k].q = L.q;
      fluid_links_[k].u_wall = {0, 0, 0};  // set below, as on every step
      // The node behind the fluid end, as this rank's node states see it (other ranks' covered nodes too).
      const Index3 behind = {L.node[0] - kVelocity[L.dir][0], L.node[1] - kVelocity[L.dir][1],
                             L.node[2] - kVelocity[L.dir][2]};
      fluid_links_[k].behind_fluid = lattice_.BodyAt(behind) == -1;
    }
    PetscCall(fluid_->SetMovingLinks(fluid_links_));
    links_stale_ = false;
  }
  // Into the fluid's arrays: c_b.u_b of every link, and q of the links whose crossing the lattice
  // computed again since the fluid took them (the fluid holds the others' already).
  PetscCheck(fluid_->MovingLinkCount() == transfer_.Size(), PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "the fluid holds %zu moving links for %zu links", fluid_->MovingLinkCount(), transfer_.Size());
  transfer_.WallSpeeds(local_, fluid_->MovingLinkWallSpeedData());
  transfer_.TakeChanged(&changed_copies_, &link_q_);
  if (interpolated) PetscCall(fluid_->SetMovingLinkFractions(changed_copies_, link_q_));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::Start(const SourceSurface &mine) {
  PetscFunctionBeginUser;
  PetscCheck(fluid_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "LatticeCoupling::Start called before Setup");
  PetscCall(exchange_.Route(mine, true, &local_));
  // The lattice sees only this rank's triangles: a surface that is not closed fails on the ranks
  // near its hole alone, and the others would wait in the next exchange. Not PetscCall: agree first.
  PetscCall(AgreeOnError(fluid_->Comm(), lattice_.Build(local_)));
  transfer_.Assign(lattice_.Links());
  const LatticeBox &b = lattice_.Box();
  double discard[3];
  for (PetscInt k = b.lo[2]; k < b.hi[2]; ++k)
    for (PetscInt j = b.lo[1]; j < b.hi[1]; ++j)
      for (PetscInt i = b.lo[0]; i < b.hi[0]; ++i)
        if (lattice_.BodyAt({i, j, k}) >= 0) PetscCall(fluid_->CoverNode({i, j, k}, discard));
  fluid_->ClearMassChange();  // the start state: the covered populations were never fluid
  vertex_force_.assign(local_.x.size(), Vec3{0, 0, 0});
  total_ = {0, 0, 0};
  collected_steps_ = 0;
  leaving_.clear();
  previous_ids_ = mine.vertex;
  previous_x_ = mine.x;
  counters_.received_triangles = exchange_.ReceivedTriangles();
  PetscCall(SetLinks(true));
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::CollectLinkForces() {
  PetscFunctionBeginUser;
  StageTimer timer(seconds_, CouplingStage::LinkForces);
  const auto &s = fluid_->MovingLinkMomenta();
  PetscCheck(s.size() == transfer_.Size(), PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "the fluid returned %zu link momenta for %zu links", s.size(), transfer_.Size());
  // The reference pressure p0 = rho0 c_s^2 pushes on every link with 2 w_b rho0 c_b (the resting
  // populations' share of F_b). It is removed: on a closed staircase it cancels exactly (along each
  // direction there are as many fluid->solid as solid->fluid steps), and where a body meets a wall
  // (a clamped fibre's foot) the wall carries it, not the body.
  const double rho0 = fluid_->Params().rho0;
  double p0[kQ];
  for (int b = 0; b < kQ; ++b) p0[b] = 2.0 * lbm::kW[b] * rho0;
  if (params_.exchange == MomentumExchange::Galilean)
    transfer_.SpreadMomentaGalilean(local_, s, fluid_->MovingLinkMassFluxes(), p0, &vertex_force_, &total_);
  else
    transfer_.SpreadMomenta(local_, s, p0, &vertex_force_, &total_);
  if (release_.Enabled()) release_.Release(exchange_.LocalVertexIds(), &vertex_force_, &total_);
  ++collected_steps_;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::TotalForce(Vec3 *force) const {
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Allreduce(total_.data(), force->data(), 3, MPI_DOUBLE, MPI_SUM, fluid_->Comm()));
  const double steps = std::max<PetscInt>(1, collected_steps_);
  for (int a = 0; a < 3; ++a) (*force)[a] /= steps;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::ReturnForces(std::vector<PetscInt> *ids, std::vector<Vec3> *forces) {
  PetscFunctionBeginUser;
  PetscCheck(collected_steps_ > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER,
             "LatticeCoupling::ReturnForces without a fluid step since the last call");
  StageTimer timer(seconds_, CouplingStage::ReturnForces);
  const double inv = 1.0 / static_cast<double>(collected_steps_);
  for (auto &f : vertex_force_)
    for (int a = 0; a < 3; ++a) f[a] *= inv;
  const double w0 = exchange_.WaitSeconds();
  for (RemoteForce &e : leaving_)
    for (int a = 0; a < 3; ++a) e.force[a] *= inv;
  PetscCall(exchange_.ReturnForces(vertex_force_, ids, forces, &leaving_));
  leaving_.clear();
  MoveToWait(CouplingStage::ReturnForces, exchange_.WaitSeconds() - w0);
  std::fill(vertex_force_.begin(), vertex_force_.end(), Vec3{0, 0, 0});
  total_ = {0, 0, 0};
  collected_steps_ = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::CheckMotion(const SourceSurface &mine, bool *any_new) {
  PetscFunctionBeginUser;
  StageTimer timer(seconds_, CouplingStage::Motion);
  // The swept-node band of the lattice update needs a bound on every vertex's motion; a vertex new
  // to some rank's list has none, and then the update takes the largest motion it allows.
  // (Whether any rank has new vertices goes in the motion check's collective.)
  // Compared: the vertices this rank held last time too (all of them, as a rule).
  const int new_vertices = mine.vertex != previous_ids_;
  int flag = new_vertices;
  std::vector<Vec3> kept_before, kept_after;
  if (new_vertices)
    for (size_t j = 0; j < mine.vertex.size(); ++j) {
      auto it = std::lower_bound(previous_ids_.begin(), previous_ids_.end(), mine.vertex[j]);
      if (it == previous_ids_.end() || *it != mine.vertex[j]) continue;
      kept_before.push_back(previous_x_[it - previous_ids_.begin()]);
      kept_after.push_back(mine.x[j]);
    }
  PetscCall(CheckSurfaceMotion(fluid_->Comm(), new_vertices ? kept_before : previous_x_,
                               new_vertices ? kept_after : mine.x, params_.max_motion, &counters_.max_motion, &flag));
  if (new_vertices) previous_ids_ = mine.vertex;
  previous_x_ = mine.x;
  *any_new = flag != 0;
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::RouteSurface(const SourceSurface &mine) {
  PetscFunctionBeginUser;
  StageTimer timer(seconds_, CouplingStage::Route);
  const double w0 = exchange_.WaitSeconds();
  PetscCall(exchange_.Route(mine, false, &local_));
  counters_.received_triangles = exchange_.ReceivedTriangles();
  MoveToWait(CouplingStage::Route, exchange_.WaitSeconds() - w0);
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::PayLeavingShares() {
  PetscFunctionBeginUser;
  std::vector<std::pair<PetscInt, Vec3>> leaving;
  release_.TakeLeaving(exchange_.LocalVertexIds(), &leaving);
  for (const auto &[gid, impulse] : leaving) {
    const PetscMPIInt source = exchange_.PreviousSource(gid);
    PetscCheck(source >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "impulse release: vertex %" PetscInt_FMT " left this rank's surface but was not in it before", gid);
    leaving_.push_back({gid, source, impulse});
    for (int a = 0; a < 3; ++a) total_[a] += impulse[a];
  }
  PetscFunctionReturn(0);
}

// Covered nodes give their momentum to the solid (docs/references.md, Lattice Boltzmann).
PetscErrorCode LatticeCoupling::CoverFlipped() {
  PetscFunctionBeginUser;
  StageTimer timer(seconds_, CouplingStage::Cover);
  std::vector<Vec3> impulse;
  for (const FlippedNode &f : lattice_.Covered()) {
    double m[3];
    PetscCall(fluid_->CoverNode(f.node, m));
    impulse.push_back({m[0], m[1], m[2]});
  }
  HandNodeImpulses(local_, exchange_.LocalVertexIds(), lattice_.Covered(), impulse, &release_, &vertex_force_, &total_);
  counters_.covered = static_cast<PetscInt>(lattice_.Covered().size());
  PetscFunctionReturn(0);
}

// Uncovered nodes start at f^eq(rho_bar, u_s) (with the extrapolated refill, plus a fluid
// neighbour's non-equilibrium part) and take their momentum from the solid. One collective call on
// every rank (possibly with no node), so rho_bar counts fluid neighbours on any rank and the result
// does not depend on the decomposition; none at all when no rank uncovers a node (UncoverNodes
// computes and exchanges the block-face densities, about an LB sweep's worth of reads, whatever the
// batch).
PetscErrorCode LatticeCoupling::UncoverFlipped() {
  PetscFunctionBeginUser;
  const bool extrapolate = params_.refill == Refill::Extrapolated;
  std::vector<std::array<PetscInt, 3>> nodes;
  std::vector<std::array<double, 3>> us, normal, momentum;
  const LatticeBox &box = lattice_.Box();
  for (const FlippedNode &f : lattice_.Uncovered()) {
    nodes.push_back(f.node);
    us.push_back(SurfaceVelocity(local_, f.tri, f.w));
    if (!extrapolate) continue;
    // From the surface point to the node (the nearest periodic image): the way into the fluid.
    std::array<double, 3> d;
    for (int a = 0; a < 3; ++a) {
      d[a] = f.node[a] + 0.5 - f.point[a];
      if (box.periodic[a]) d[a] -= box.n[a] * std::round(d[a] / box.n[a]);
    }
    normal.push_back(d);
  }
  PetscInt mine_count = static_cast<PetscInt>(nodes.size()), all_count = 0;
  {
    StageTimer timer(seconds_, CouplingStage::Wait);
    PetscCallMPI(MPI_Allreduce(&mine_count, &all_count, 1, MPIU_INT, MPI_SUM, fluid_->Comm()));
  }
  StageTimer timer(seconds_, CouplingStage::Uncover);
  std::vector<double> rho_bar;
  if (all_count > 0)
    PetscCall(
        fluid_->UncoverNodes(nodes, us, &rho_bar, extrapolate ? &normal : nullptr, extrapolate ? &momentum : nullptr));
  std::vector<Vec3> impulse;
  for (size_t m = 0; m < nodes.size(); ++m) {
    if (extrapolate)
      impulse.push_back({-momentum[m][0], -momentum[m][1], -momentum[m][2]});
    else
      impulse.push_back({-rho_bar[m] * us[m][0], -rho_bar[m] * us[m][1], -rho_bar[m] * us[m][2]});
  }
  HandNodeImpulses(local_, exchange_.LocalVertexIds(), lattice_.Uncovered(), impulse, &release_, &vertex_force_,
                   &total_);
  counters_.uncovered = static_cast<PetscInt>(nodes.size());
  PetscFunctionReturn(0);
}

PetscErrorCode LatticeCoupling::Move(const SourceSurface &mine) {
  PetscFunctionBeginUser;
  PetscCheck(collected_steps_ == 0, PETSC_COMM_SELF, PETSC_ERR_ORDER,
             "LatticeCoupling::Move before ReturnForces: the link forces of the last steps would be lost");
  // 1. Motion since the last position, on the ranks that hold the vertices.
  bool any_new;
  PetscCall(CheckMotion(mine, &any_new));
  // 2. The triangles near each rank, re-flagged locally (unless nothing moved: then the same
  // triangles arrive in the same order, and only their velocities are new).
  const uint64_t topology = local_.topology;
  PetscCall(RouteSurface(mine));
  vertex_force_.assign(local_.x.size(), Vec3{0, 0, 0});
  if (release_.Enabled() && local_.topology != topology) PetscCall(PayLeavingShares());
  if (counters_.max_motion == 0) {
    counters_.covered = counters_.uncovered = 0;
    PetscCall(SetLinks(false));
    PetscFunctionReturn(0);
  }
  PetscCall(AgreeOnError(fluid_->Comm(), lattice_.Update(local_, any_new ? 0.5 : counters_.max_motion)));
  links_stale_ = links_stale_ || lattice_.LinkListChanged();
  {
    StageTimer timer(seconds_, CouplingStage::Links);  // (the lattice times its own part)
    if (lattice_.LinkListChanged())
      transfer_.Assign(lattice_.Links());
    else
      transfer_.Update(lattice_.Links(), lattice_.ReEvaluated());
  }
  // 3. Nodes the surface covered and uncovered.
  PetscCall(CoverFlipped());
  PetscCall(UncoverFlipped());
  // 4. Links at the new position with u_b(t_{n+1}).
  PetscCall(SetLinks(false));
  PetscFunctionReturn(0);
}

// Flattened: the local vertices' global ids (count, ids), the triangles (count, local vertex
// indices, body), the pending impulse per vertex, total_, collected_steps_, then the lattice's part.
void LatticeCoupling::SaveState(std::vector<double> *out) const {
  const auto &ids = exchange_.LocalVertexIds();
  out->clear();
  out->push_back((double)ids.size());
  out->insert(out->end(), ids.begin(), ids.end());
  out->push_back((double)local_.tri.size());
  for (size_t t = 0; t < local_.tri.size(); ++t)
    out->insert(out->end(),
                {(double)local_.tri[t][0], (double)local_.tri[t][1], (double)local_.tri[t][2], (double)local_.body[t]});
  for (const Vec3 &f : vertex_force_) out->insert(out->end(), f.begin(), f.end());
  out->insert(out->end(), total_.begin(), total_.end());
  out->push_back((double)collected_steps_);
  if (release_.Enabled()) {
    release_.Save(out);
    SaveLeaving(out);
  }
  const auto &order = transfer_.Order();
  out->push_back((double)order.size());
  out->insert(out->end(), order.begin(), order.end());
  std::vector<double> kept;
  lattice_.SaveKept(&kept);
  out->insert(out->end(), kept.begin(), kept.end());
}

void LatticeCoupling::SaveLeaving(std::vector<double> *out) const {
  out->push_back((double)leaving_.size());
  for (const RemoteForce &e : leaving_)
    out->insert(out->end(), {(double)e.gid, (double)e.rank, e.force[0], e.force[1], e.force[2]});
}

bool LatticeCoupling::RestoreLeaving(const std::vector<double> &in, size_t *pos) {
  if (*pos >= in.size()) return false;
  const size_t n = (size_t)in[*pos];
  if (in.size() < *pos + 1 + 5 * n) return false;
  leaving_.resize(n);
  for (size_t m = 0; m < n; ++m) {
    const double *e = &in[*pos + 1 + 5 * m];
    leaving_[m] = {(PetscInt)e[0], (PetscMPIInt)e[1], {e[2], e[3], e[4]}};
  }
  *pos += 1 + 5 * n;
  return true;
}

namespace {
// Whether the saved surface identity (from `pos`) is that of ids and s; advances pos past it.
bool SameSurface(const std::vector<double> &in, size_t *pos, const std::vector<PetscInt> &ids,
                 const TriangleSurface &s) {
  size_t p = *pos;
  if (p >= in.size() || (size_t)in[p] != ids.size() || in.size() < p + 1 + ids.size() + 1) return false;
  for (size_t j = 0; j < ids.size(); ++j)
    if ((PetscInt)in[p + 1 + j] != ids[j]) return false;
  p += 1 + ids.size();
  if ((size_t)in[p] != s.tri.size() || in.size() < p + 1 + 4 * s.tri.size()) return false;
  for (size_t t = 0; t < s.tri.size(); ++t) {
    const double *v = &in[p + 1 + 4 * t];
    if (v[0] != s.tri[t][0] || v[1] != s.tri[t][1] || v[2] != s.tri[t][2] || v[3] != s.body[t]) return false;
  }
  *pos = p + 1 + 4 * s.tri.size();
  return true;
}
}  // namespace

PetscErrorCode LatticeCoupling::RestoreState(const SourceSurface &mine, const std::vector<double> &in, bool *restored) {
  PetscFunctionBeginUser;
  PetscCall(exchange_.Route(mine, false, &local_));
  counters_.received_triangles = exchange_.ReceivedTriangles();
  vertex_force_.assign(local_.x.size(), Vec3{0, 0, 0});
  size_t pos = 0;
  bool same = SameSurface(in, &pos, exchange_.LocalVertexIds(), local_) && in.size() >= pos + 3 * local_.x.size() + 4;
  std::vector<double> kept;
  std::vector<int32_t> order;
  if (same) {
    for (size_t j = 0; j < local_.x.size(); ++j)
      for (int a = 0; a < 3; ++a) vertex_force_[j][a] = in[pos + 3 * j + a];
    pos += 3 * local_.x.size();
    for (int a = 0; a < 3; ++a) total_[a] = in[pos + a];
    collected_steps_ = (PetscInt)in[pos + 3];
    pos += 4;
    if (release_.Enabled() && !(release_.Restore(in, &pos) && RestoreLeaving(in, &pos)))
      pos = in.size();  // malformed: not restored
    const size_t n = pos < in.size() ? (size_t)in[pos] : 0;
    same = pos + 1 + n <= in.size();
    if (same) {
      order.assign(in.begin() + (std::ptrdiff_t)(pos + 1), in.begin() + (std::ptrdiff_t)(pos + 1 + n));
      kept.assign(in.begin() + (std::ptrdiff_t)(pos + 1 + n), in.end());
    }
  }
  PetscCall(lattice_.RestoreKept(local_, kept, restored));
  *restored = *restored && same;
  // The transfer order of the run that saved it (the fluid's links come in that order).
  if (*restored && !transfer_.AssignInOrder(lattice_.Links(), order)) *restored = false;
  if (!*restored) transfer_.Assign(lattice_.Links());
  PetscCall(SetLinks(true));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
