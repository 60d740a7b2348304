// The momentum of the lattice nodes a moving surface covers and uncovers, released to the solid
// over the time the surface takes to cross one lattice spacing (docs/references.md, Coupling:
// "Covered and uncovered nodes"). A node crossed hands its momentum over in one step: on a sphere
// moving at V = 0.02 each is rho V = 0.02 against a mean drag of 0.035, so the per-step force
// fluctuates by 2.5 times its mean, though its time average is right. Held back and paid out in
// equal shares over n = round(1/|u_s|) LB steps (u_s the surface velocity at the node's surface
// point, lattice units; at most -coupling_impulse_release_max_steps), the force the solid receives
// is the impulse train seen through a moving box of one crossing time: for a surface crossing the
// lattice at a steady speed the train repeats every crossing, and the box of that length passes its
// mean only. The time integral is exact (every impulse is paid in full, n shares, in floating point
// up to rounding) and the torque too (each share goes to the vertices the impulse was spread on);
// the release lags the crossing by half its length.
// Kept per global vertex id, on the lattice rank that covered or uncovered the node. A vertex that
// leaves this rank's surface region while a share of it is pending has the rest of that share paid
// at once, to the rank the vertex came from (TakeLeaving, LatticeCoupling::Move): a shorter release
// for it, but no momentum stays behind on a rank that no longer holds the vertex (on one rank the
// region is the whole surface and no vertex leaves).
#pragma once

#include <petscsys.h>

#include <utility>
#include <vector>

#include "core/options.h"
#include "coupling/surface_lattice.h"

namespace lbfe::coupling {

struct ImpulseReleaseParameters {
  bool enabled = false;      // -coupling_impulse_release crossing (false: none, paid at once)
  PetscInt max_steps = 200;  // -coupling_impulse_release_max_steps: the longest release
};

// -coupling_impulse_release none|crossing, -coupling_impulse_release_max_steps.
PetscErrorCode ReadImpulseReleaseOptions(OptionsBlock &opts, ImpulseReleaseParameters *p);

class ImpulseRelease {
 public:
  void Setup(const ImpulseReleaseParameters &p) {
    params_ = p;
    shares_.clear();
  }
  bool Enabled() const { return params_.enabled; }
  // Holds impulse[l] of node l (spread on nodes[l].tri at nodes[l].w of surface s, whose local
  // vertices have the global ids gid) for release over its crossing time.
  void Deposit(const TriangleSurface &s, const std::vector<PetscInt> &gid, const std::vector<FlippedNode> &nodes,
               const std::vector<Vec3> &impulse);
  // One LB step's shares onto vertex_force (local vertices with the global ids gid, ascending);
  // their sum is added to *total.
  void Release(const std::vector<PetscInt> &gid, std::vector<Vec3> *vertex_force, Vec3 *total);
  // After the local surface changed (gid: its vertices' global ids, ascending): the shares of the
  // vertices no longer in it are paid out whole, as (global id, the rest of the share) in *leaving,
  // for the caller to send to the vertex's source rank; counted as released and in PaidOnLeaving.
  void TakeLeaving(const std::vector<PetscInt> &gid, std::vector<std::pair<PetscInt, Vec3>> *leaving);
  // This rank's sums since Setup: deposited, released, still pending (deposited = released + pending).
  const Vec3 &Deposited() const { return deposited_; }
  const Vec3 &Released() const { return released_; }
  // The part of Released() that TakeLeaving paid.
  const Vec3 &PaidOnLeaving() const { return paid_on_leaving_; }
  Vec3 Pending() const;
  // Checkpoint (LatticeCoupling::SaveState): the pending shares and the sums, flattened; Restore
  // reads them from in[*pos] on and advances *pos (false: malformed, nothing restored).
  void Save(std::vector<double> *out) const;
  bool Restore(const std::vector<double> &in, size_t *pos);

 private:
  struct Share {
    PetscInt gid;   // global vertex id
    Vec3 rate;      // per LB step
    PetscInt left;  // steps still to pay
  };
  ImpulseReleaseParameters params_;
  std::vector<Share> shares_;
  Vec3 deposited_{0, 0, 0}, released_{0, 0, 0}, paid_on_leaving_{0, 0, 0};
};

// The impulses of covered or uncovered nodes: spread on their vertices and added to *total now, or,
// with the release enabled, held by it.
void HandNodeImpulses(const TriangleSurface &s, const std::vector<PetscInt> &gid, const std::vector<FlippedNode> &nodes,
                      const std::vector<Vec3> &impulse, ImpulseRelease *release, std::vector<Vec3> *vertex_force,
                      Vec3 *total);

}  // namespace lbfe::coupling
