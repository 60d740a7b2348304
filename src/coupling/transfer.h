// Velocity to the lattice and force to the solid, with the weights of the cut links
// (REFERENCES §3, MacMeccan et al. 2009): u_b = sum_j xi_j v_j at the crossing point, and a link
// force F_b is spread as F_j += xi_j F_b. Because sum_j xi_j = 1 and sum_j xi_j x_j is the crossing
// point, the spread forces have the same total force and the same torque as the link forces
// applied at their crossing points.
#pragma once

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
ForceTorque LinkTotals(const std::vector<CutLink> &links, const std::vector<Vec3> &force);
// Totals of vertex forces applied at the vertices.
ForceTorque VertexTotals(const TriangleSurface &s, const std::vector<Vec3> &vertex_force);

// Largest vertex displacement between two positions of the same vertices (collective max). Errors
// with the vertex and the fix when it exceeds `limit` lattice spacings: the cover/uncover
// bookkeeping and the local inside test assume the surface never skips a node.
PetscErrorCode CheckSurfaceMotion(MPI_Comm comm, const std::vector<Vec3> &before, const std::vector<Vec3> &after,
                                  double limit, double *max_motion);

}  // namespace lbfe::coupling
