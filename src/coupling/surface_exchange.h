// Surface triangles from the ranks that hold them (the FE partition) to the lattice ranks whose
// region they reach (the DMDA partition), and vertex forces back.
//
// The two partitions differ. Every step each rank sends each of its triangles, with its vertices'
// positions and velocities, to the lattice ranks whose region (owned block + halo, one spacing of
// reach, periodic images included) meets the triangle's bounding box: the regions are exchanged once
// at Setup, the data with one MPI_Alltoall of counts and one MPI_Alltoallv. No rank gathers the
// whole surface, except once at start when Route(..., whole_bodies = true) sends every triangle of
// each body that reaches a region (the column inside test needs closed bodies).
// Forces on the received vertices go back, summed per vertex, to the rank that sent the vertex (the
// lowest such rank when several did), again with one all-to-all.
// While the surface moves little the same triangles go to the same ranks every step: the sender
// then reuses its vertex lookup, and the receiver, finding the same triangle ids in the same order,
// reuses its merge of the incoming vertices and only copies the new positions and velocities.
#pragma once

#include <petscsys.h>

#include <vector>

#include "coupling/surface_lattice.h"

namespace lbfe::coupling {

// What one rank holds of the surface: its triangles by global vertex id, and its vertices.
struct SourceSurface {
  std::vector<std::array<PetscInt, 3>> tri;  // global vertex ids
  std::vector<PetscInt> body;
  std::vector<PetscInt> vertex;       // global ids of the vertices the triangles use, sorted
  std::vector<Vec3> x, v;             // per entry of `vertex`, lattice units
  PetscInt Find(PetscInt gid) const;  // index in `vertex`, -1 if absent
};

class SurfaceExchange {
 public:
  // `box` is this rank's part of the lattice, `halo` that of its SurfaceLattice.
  PetscErrorCode Setup(MPI_Comm comm, const LatticeBox &box, PetscInt halo);
  // Collective. Builds this rank's local surface from every rank's `mine`. Local triangles are
  // ordered by their global vertex ids, so the result does not depend on the FE partition.
  PetscErrorCode Route(const SourceSurface &mine, bool whole_bodies, TriangleSurface *local);
  // Global id of each local vertex of the last Route.
  const std::vector<PetscInt> &LocalVertexIds() const { return local_gid_; }
  // Collective. Sends force[j] of each local vertex j (non-zero ones) back to its source rank; on
  // return, ids/forces are the sums that reached this rank, by global id (ascending).
  PetscErrorCode ReturnForces(const std::vector<Vec3> &force, std::vector<PetscInt> *ids, std::vector<Vec3> *forces);
  // Triangles received in the last Route (a measure of the exchange volume).
  PetscInt ReceivedTriangles() const { return received_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  PetscMPIInt size_ = 1, rank_ = 0;
  LatticeBox box_;
  std::vector<double> regions_;  // 6 per rank: lo, hi coordinates of its region plus reach
  std::vector<PetscInt> local_gid_;
  std::vector<PetscMPIInt> local_source_;
  // Sender side: the SourceSurface connectivity of the last Route and its vertex indices.
  std::vector<std::array<PetscInt, 3>> sent_tri_, sent_idx_;
  std::vector<PetscInt> sent_vertex_;
  // Receiver side: ids and bodies of the last received triangles (in arrival order), the counts per
  // rank, where each local vertex's x lies in the receive buffer, and the resulting connectivity.
  std::vector<double> recv_keys_;
  std::vector<int> recv_counts_;
  std::vector<size_t> vertex_offset_;
  std::vector<std::array<PetscInt, 3>> local_tri_;
  std::vector<PetscInt> local_body_;
  PetscInt received_ = 0;
  // Message buffers kept between calls (no allocation per step).
  std::vector<std::vector<double>> send_;
  std::vector<double> flat_, recv_;
};

}  // namespace lbfe::coupling
