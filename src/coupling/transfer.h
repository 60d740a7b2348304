// Velocity to the lattice and force to the solid, with the weights of the cut links
// (docs/references.md, Coupling, MacMeccan et al. 2009): u_b = sum_j xi_j v_j at the crossing point, and a link
// force F_b is spread as F_j += xi_j F_b. Because sum_j xi_j = 1 and sum_j xi_j x_j is the crossing
// point, the spread forces have the same total force and the same torque as the link forces
// applied at their crossing points.
#pragma once

#include <cstdint>

#include "coupling/surface_lattice.h"

namespace lbfe::coupling {

// Solid velocity at a point of triangle `tri` with barycentric weights w.
// (Inline: it runs once per cut link per step.)
inline Vec3 SurfaceVelocity(const TriangleSurface &s, PetscInt tri, const Vec3 &w) {
  Vec3 u{0, 0, 0};
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) u[k] += w[j] * s.v[s.tri[tri][j]][k];
  return u;
}
// The crossing point of a link, sum_j xi_j x_j, in the coordinates of its triangle's vertices.
inline Vec3 LinkPoint(const TriangleSurface &s, const CutLink &link) {
  Vec3 x{0, 0, 0};
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) x[k] += link.w[j] * s.x[s.tri[link.tri][j]][k];
  return x;
}
// u_b at every link, in the order of `links`.
void LinkVelocities(const TriangleSurface &s, const std::vector<CutLink> &links, std::vector<Vec3> *ub);

// Adds xi_j F_b of every link to the force on its triangle's vertices. `vertex_force` is sized to the
// surface's vertices (and zeroed) by the caller.
void SpreadLinkForces(const TriangleSurface &s, const std::vector<CutLink> &links, const std::vector<Vec3> &force,
                      std::vector<Vec3> *vertex_force);
// The same for impulses at covered and uncovered nodes, applied at their closest surface points.
void SpreadNodeImpulses(const TriangleSurface &s, const std::vector<FlippedNode> &nodes,
                        const std::vector<Vec3> &impulse, std::vector<Vec3> *vertex_force);

struct ForceTorque {
  Vec3 force{0, 0, 0};
  Vec3 torque{0, 0, 0};  // about the origin of the lattice coordinates
};
// Totals of link forces applied at their crossing points.
ForceTorque LinkTotals(const TriangleSurface &s, const std::vector<CutLink> &links, const std::vector<Vec3> &force);
// Totals of vertex forces applied at the vertices.
ForceTorque VertexTotals(const TriangleSurface &s, const std::vector<Vec3> &vertex_force);

// The per-step transfer of a fixed set of cut links, from compact copies of what it reads of each
// link (triangle, direction, weights: 33 bytes instead of a CutLink's 80), taken again only for the
// links whose crossing changed. The fluid's moving bounce-back needs only c_b.u_b of each link and
// gives back a scalar s_b per link (force s_b c_b), so both directions are one number per link.
// The copies are grouped by triangle (at Assign), and the per-link numbers exchanged with the fluid
// are in that order (hand the fluid its links in Order()): a triangle's vertex velocities are read
// once for all its links, its links' forces are summed in registers and added to its vertices once,
// and the per-link arrays are read and written front to back (after an LB sweep none of them is in
// cache). A link whose triangle changes in an Update stays where it is (a group of its own: correct,
// only less grouped until the next Assign).
class LinkTransfer {
 public:
  // Copies of every link (after the link list changed).
  void Assign(const std::vector<CutLink> &links);
  // Assign with the copies in a given Order() (a restarted run's, coupling/coupling_state.h);
  // false, and a plain Assign, when `order` is not a permutation of the links.
  bool AssignInOrder(const std::vector<CutLink> &links, const std::vector<int32_t> &order);
  // Copies of the links `changed` only (indices into the same list as the last Assign).
  void Update(const std::vector<CutLink> &links, const std::vector<PetscInt> &changed);
  size_t Size() const { return dir_.size(); }
  // The links in transfer order: entry k is the index (into the Assign list) of the k-th link of
  // WallSpeeds and SpreadMomenta.
  const std::vector<int32_t> &Order() const { return link_; }
  // c_b . u_b per link in Order(), u_b = sum_j xi_j v_j (SurfaceVelocity) on the surface `s` the
  // links index.
  void WallSpeeds(const TriangleSurface &s, std::vector<double> *c_dot_u) const;
  // The same into c_dot_u[0 .. Size()) (the fluid's own array: LatticeFluid::MovingLinkWallSpeedData).
  void WallSpeeds(const TriangleSurface &s, double *c_dot_u) const;
  // Each link's force (s_b - offset[b]) c_b, momentum[k] for the k-th link of Order(), spread as
  // SpreadLinkForces does, added to vertex_force (sized to the surface's vertices) and to *total.
  void SpreadMomenta(const TriangleSurface &s, const std::vector<double> &momentum, const double offset[kQ],
                     std::vector<Vec3> *vertex_force, Vec3 *total) const;
  // The Galilean-invariant form (Wen et al. 2014): (s_b - offset[b]) c_b - d_b u_b, d_b = mass[k] the
  // mass the link took from the fluid and u_b = sum_j xi_j v_j the wall velocity at the crossing.
  void SpreadMomentaGalilean(const TriangleSurface &s, const std::vector<double> &momentum,
                             const std::vector<double> &mass, const double offset[kQ], std::vector<Vec3> *vertex_force,
                             Vec3 *total) const;
  // The crossing fraction q of each link, in Order().
  void Fractions(std::vector<double> *q) const { *q = q_; }
  // The copies the Update calls since the last Assign or TakeChanged wrote (positions in Order(),
  // ascending within each Update) and their q: all that changed of Fractions() since; then forgets
  // them.
  void TakeChanged(std::vector<int32_t> *copies, std::vector<double> *q);

 private:
  // Per copy k (grouped by triangle): the link it copies, its triangle, direction and weights; and
  // per link, its copy.
  std::vector<int32_t> link_, tri_;
  std::vector<uint8_t> dir_;
  std::vector<Vec3> w_;
  std::vector<double> q_;
  std::vector<int32_t> copy_;
  std::vector<int32_t> count_;    // Assign's counting sort
  std::vector<int32_t> changed_;  // TakeChanged
};

// Largest vertex displacement between two positions of the same vertices (collective max). Errors
// with the vertex and the fix when it exceeds `limit` lattice spacings: the cover/uncover
// bookkeeping and the local inside test assume the surface never skips a node.
// `flag` (optional): an int reduced (max over ranks) in the same collective.
PetscErrorCode CheckSurfaceMotion(MPI_Comm comm, const std::vector<Vec3> &before, const std::vector<Vec3> &after,
                                  double limit, double *max_motion, int *flag = nullptr);

}  // namespace lbfe::coupling
