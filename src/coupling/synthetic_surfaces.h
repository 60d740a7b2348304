// Closed triangulated surfaces built in code (lattice units): a geodesic sphere and a box. For
// tests, and for scenes that move a rigid surface without an FE mesh.
#pragma once

#include "coupling/surface_lattice.h"

namespace lbfe::coupling {

// Appends an icosahedron subdivided `levels` times, projected on the sphere (centre, radius), with
// outward orientation; 20 * 4^levels triangles. Vertex velocities are zero.
void AppendIcosphere(const Vec3 &centre, double radius, int levels, PetscInt body, TriangleSurface *s);

// Appends the surface of the box [lo, hi] with `cells` squares per edge, each cut into two triangles.
void AppendBox(const Vec3 &lo, const Vec3 &hi, int cells, PetscInt body, TriangleSurface *s);

}  // namespace lbfe::coupling
