// The solid surface as the coupling sees it: the boundary triangles of every body of the tet mesh,
// their vertices' reference positions X, current displacements u and velocities v, and a way to
// add nodal forces from outside (the fluid's link forces, contact forces).
//
// Units: SI throughout — positions and displacements in m, velocities in m/s, forces in N.
// The current position of a surface vertex is X + u (docs/references.md, Coupling).
//
// Numbering: a vertex's global id g is its block index in the solid's global displacement vector
// (dofs 3g, 3g+1, 3g+2 are its x, y, z components). Ids are fixed for the life of the mesh and are
// the same on every rank; they depend on the partition (a 1-rank and a 2-rank run number differently).
//
// Ownership: with a non-overlapping cell partition every boundary triangle belongs to the one tet
// that holds it, and that tet to one rank. Triangles() lists only this rank's triangles (`owner` is
// then this rank); Vertices() lists the vertices they use, owned or ghost, so that u and v at every
// vertex of an owned triangle are available locally. GatherAll() gives every rank the whole surface
// (for small problems, or for a coupling partitioned differently from the FE mesh).
//
// P2 solids (ElasticSolid::Order() == 2): each boundary face is handed out as 4 linear triangles
// through its midside nodes, whose ids are node ids like the corners'; forces added at them are
// nodal forces on the quadratic element (docs/fem.md).
//
// Validity: Build() once after the solid is set up. ReferencePositions() is valid from then on.
// Displacements() and Velocities() are those of the integrator's state at the last Update()
// (collective); call Update() after each time step before reading them.
//
// Forces: AddNodalForces() adds into the external nodal force vector consumed by the NEXT time step
// of the integrator (then cleared to zero, so add the full force again every step). Any rank may
// add to any vertex id, owned or not; the values reach their owner inside the next step (collective
// there, not here). Dofs under a Dirichlet condition ignore what is added.
#pragma once

#include <petscvec.h>

#include <array>
#include <map>
#include <vector>

namespace lbfe::fem {

class ElasticSolid;
class TimeIntegrator;

struct SurfaceTriangle {
  std::array<PetscInt, 3> v;  // global vertex ids, ordered so (X1 - X0) x (X2 - X0) points out of the body
  PetscInt body;              // body index K (its tets carry cell-set tag 1 + K)
  PetscInt face_tag;          // the physical group tag of the face (e.g. 1001 + K lateral, 101 clamp)
  PetscMPIInt owner;          // rank owning the triangle (the rank of its tet)
};

// The whole surface on every rank (GatherAll). Vertex arrays are indexed like `vertices`.
struct SurfaceSnapshot {
  std::vector<SurfaceTriangle> triangles;  // every rank's triangles, rank order
  std::vector<PetscInt> vertices;          // global ids, sorted ascending
  std::vector<double> X, u, v;             // 3 per vertex: reference position (m), displacement (m), velocity (m/s)
};

class SolidSurface {
 public:
  SolidSurface() = default;
  ~SolidSurface();
  SolidSurface(const SolidSurface &) = delete;
  SolidSurface &operator=(const SolidSurface &) = delete;

  // Collective. Extracts the boundary triangles (faces with one adjacent tet) of `solid`'s mesh.
  PetscErrorCode Build(ElasticSolid &solid);
  // Collective. Copies u and v at Vertices() from the integrator's current state.
  PetscErrorCode Update(const TimeIntegrator &integrator);
  // Collective. The same from displacement and velocity vectors of the solid's layout (v may be
  // null: zero velocity), e.g. the iterates of a static contact solve.
  PetscErrorCode Update(Vec u, Vec v);
  // Not collective. Adds forces[3i..3i+2] (N) at vertex ids[i] into the external force vector of
  // `solid` for the next time step.
  PetscErrorCode AddNodalForces(const std::vector<PetscInt> &ids, const std::vector<double> &forces);
  // Collective. The whole surface (every rank's triangles, u and v as of the last Update()).
  PetscErrorCode GatherAll(SurfaceSnapshot *all) const;

  const std::vector<SurfaceTriangle> &Triangles() const { return triangles_; }
  MPI_Comm Comm() const { return comm_; }
  // Global ids of the vertices of this rank's triangles (owned and ghost), sorted ascending.
  const std::vector<PetscInt> &Vertices() const { return vertices_; }
  // Index of global id g in Vertices(), or -1 when this rank's triangles do not use it.
  PetscInt LocalIndex(PetscInt g) const;
  // 3 per entry of Vertices(): reference position X (m), displacement u (m), velocity v (m/s).
  const std::vector<double> &ReferencePositions() const { return X_; }
  const std::vector<double> &Displacements() const { return u_; }
  const std::vector<double> &Velocities() const { return v_; }

 private:
  // P2: the face as 4 linear triangles through its midside nodes (added to point_of).
  PetscErrorCode AddSubTriangles(ElasticSolid &solid, PetscInt face, const PetscInt fv[3], const SurfaceTriangle &t,
                                 std::map<PetscInt, PetscInt> *point_of);

  MPI_Comm comm_ = MPI_COMM_NULL;
  ElasticSolid *solid_ = nullptr;
  std::vector<SurfaceTriangle> triangles_;
  std::vector<PetscInt> vertices_;
  std::vector<double> X_, u_, v_;
  VecScatter gather_ = nullptr;   // global displacement-layout Vec -> Vertices() (3 per vertex)
  Vec local_ = nullptr;           // sequential buffer for the scatter
  std::vector<PetscInt> direct_;  // one rank: the global dofs of Vertices() (3 each), read directly
};

}  // namespace lbfe::fem
