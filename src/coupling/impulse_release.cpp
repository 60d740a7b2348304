#include "coupling/impulse_release.h"

#include <algorithm>
#include <cmath>

#include "coupling/transfer.h"

namespace lbfe::coupling {

PetscErrorCode ReadImpulseReleaseOptions(OptionsBlock &opts, ImpulseReleaseParameters *p) {
  PetscFunctionBeginUser;
  PetscInt mode = p->enabled ? 1 : 0;
  PetscCall(opts.Choice("-coupling_impulse_release",
                        "momentum of the nodes a moving surface covers and uncovers: none (to the solid in the step "
                        "it happens: a per-step force with an impulse per node crossed), or crossing (paid out in "
                        "equal shares over the time the surface takes to cross one lattice spacing: a smooth force "
                        "with the same time integral)",
                        {"none", "crossing"}, &mode));
  p->enabled = mode == 1;
  PetscCall(opts.Int("-coupling_impulse_release_max_steps",
                     "longest release (LB steps), for slow surfaces (crossing time 1/|u_s| beyond it)", &p->max_steps,
                     1, 100000));
  PetscFunctionReturn(0);
}

void ImpulseRelease::Deposit(const TriangleSurface &s, const std::vector<PetscInt> &gid,
                             const std::vector<FlippedNode> &nodes, const std::vector<Vec3> &impulse) {
  for (size_t l = 0; l < nodes.size(); ++l) {
    const Vec3 u = SurfaceVelocity(s, nodes[l].tri, nodes[l].w);
    const double speed = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    const double crossing = speed > 0 ? 1.0 / speed : (double)params_.max_steps;
    const PetscInt n = std::max<PetscInt>(1, std::min<PetscInt>(params_.max_steps, (PetscInt)std::lround(crossing)));
    for (int j = 0; j < 3; ++j) {
      Share share{gid[s.tri[nodes[l].tri][j]], {0, 0, 0}, n};
      for (int a = 0; a < 3; ++a) share.rate[a] = nodes[l].w[j] * impulse[l][a] / (double)n;
      shares_.push_back(share);
    }
    for (int a = 0; a < 3; ++a) deposited_[a] += impulse[l][a];
  }
}

void ImpulseRelease::Release(const std::vector<PetscInt> &gid, std::vector<Vec3> *vertex_force, Vec3 *total) {
  size_t kept = 0;
  for (Share &share : shares_) {
    auto it = std::lower_bound(gid.begin(), gid.end(), share.gid);
    if (it != gid.end() && *it == share.gid) {
      Vec3 &f = (*vertex_force)[it - gid.begin()];
      for (int a = 0; a < 3; ++a) {
        f[a] += share.rate[a];
        (*total)[a] += share.rate[a];
        released_[a] += share.rate[a];
      }
      --share.left;
    }
    if (share.left > 0) shares_[kept++] = share;
  }
  shares_.resize(kept);
}

void ImpulseRelease::TakeLeaving(const std::vector<PetscInt> &gid, std::vector<std::pair<PetscInt, Vec3>> *leaving) {
  leaving->clear();
  size_t kept = 0;
  for (const Share &share : shares_) {
    if (std::binary_search(gid.begin(), gid.end(), share.gid)) {
      shares_[kept++] = share;
      continue;
    }
    Vec3 rest;
    for (int a = 0; a < 3; ++a) {
      rest[a] = share.rate[a] * (double)share.left;
      released_[a] += rest[a];
      paid_on_leaving_[a] += rest[a];
    }
    leaving->push_back({share.gid, rest});
  }
  shares_.resize(kept);
}

Vec3 ImpulseRelease::Pending() const {
  Vec3 p{0, 0, 0};
  for (const Share &share : shares_)
    for (int a = 0; a < 3; ++a) p[a] += share.rate[a] * (double)share.left;
  return p;
}

void ImpulseRelease::Save(std::vector<double> *out) const {
  out->push_back((double)shares_.size());
  for (const Share &s : shares_)
    out->insert(out->end(), {(double)s.gid, s.rate[0], s.rate[1], s.rate[2], (double)s.left});
  out->insert(out->end(), deposited_.begin(), deposited_.end());
  out->insert(out->end(), released_.begin(), released_.end());
  out->insert(out->end(), paid_on_leaving_.begin(), paid_on_leaving_.end());
}

bool ImpulseRelease::Restore(const std::vector<double> &in, size_t *pos) {
  size_t p = *pos;
  if (p >= in.size()) return false;
  const size_t n = (size_t)in[p++];
  if (in.size() < p + 5 * n + 9) return false;
  shares_.resize(n);
  for (Share &s : shares_) {
    s = {(PetscInt)in[p], {in[p + 1], in[p + 2], in[p + 3]}, (PetscInt)in[p + 4]};
    p += 5;
  }
  for (int a = 0; a < 3; ++a)
    deposited_[a] = in[p + a], released_[a] = in[p + 3 + a], paid_on_leaving_[a] = in[p + 6 + a];
  *pos = p + 9;
  return true;
}

void HandNodeImpulses(const TriangleSurface &s, const std::vector<PetscInt> &gid, const std::vector<FlippedNode> &nodes,
                      const std::vector<Vec3> &impulse, ImpulseRelease *release, std::vector<Vec3> *vertex_force,
                      Vec3 *total) {
  if (release->Enabled()) {
    release->Deposit(s, gid, nodes, impulse);
    return;
  }
  SpreadNodeImpulses(s, nodes, impulse, vertex_force);
  for (const auto &x : impulse)
    for (int a = 0; a < 3; ++a) (*total)[a] += x[a];
}

}  // namespace lbfe::coupling
