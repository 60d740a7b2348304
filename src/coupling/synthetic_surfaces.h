// Closed triangulated surfaces built in code (lattice units): a geodesic sphere and a box. For
// tests, and for scenes that move a rigid surface without an FE mesh.
#pragma once

#include "coupling/surface_exchange.h"
#include "coupling/surface_lattice.h"

namespace lbfe::coupling {

// Appends an icosahedron subdivided `levels` times, projected on the sphere (centre, radius), with
// outward orientation; 20 * 4^levels triangles. Vertex velocities are zero.
void AppendIcosphere(const Vec3 &centre, double radius, int levels, PetscInt body, TriangleSurface *s);

// Appends the surface of the box [lo, hi] with `cells` squares per edge, each cut into two triangles.
void AppendBox(const Vec3 &lo, const Vec3 &hi, int cells, PetscInt body, TriangleSurface *s);

// This rank's share of the rigid surface `s` translated by `shift` and moving at `v`: every
// size-th triangle from `rank` on, and all vertices (global id = index in s), the form
// LatticeCoupling::Start and Move take.
SourceSurface RigidSourceSurface(const TriangleSurface &s, const Vec3 &shift, const Vec3 &v, PetscMPIInt rank,
                                 PetscMPIInt size);

}  // namespace lbfe::coupling
