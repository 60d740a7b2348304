// Surface triangles from the ranks that hold them (the FE partition) to the lattice ranks whose
// region they reach (the DMDA partition), and vertex forces back.
//
// The two partitions differ. Every step each rank finds, from the triangles' bounding boxes, the
// lattice ranks whose region (owned block + halo, one spacing of reach, periodic images included)
// each of its triangles meets: the regions are exchanged once at Setup, the data with one
// MPI_Alltoall of counts and one MPI_Alltoallv. No rank gathers the whole surface, except once at
// start when Route(..., whole_bodies = true) sends every triangle of each body that reaches a region
// (the column inside test needs closed bodies).
//
// Protocol. Sender and receiver both remember, per pair of ranks, the block last sent: its
// triangles and the sorted vertices they use. A rank sends rank r nothing when no triangle reaches
// r, otherwise one message of one of two kinds:
//   SHORT  kShort, then x and v (6 doubles) of each vertex of the block, in the block's order. Sent
//          when the triangles that reach r are those of the last block (same indices, and the
//          SourceSurface's tri, body and vertex unchanged) and the route is not whole_bodies.
//   FULL   kFull, triangle count, each triangle as (3 global vertex ids, body), then each vertex
//          once as (global id, x, v). Sent otherwise; both sides replace their block.
// While the surface moves little every message is SHORT: the receiver copies the positions and
// velocities into the local surface through an index map made at the last merge, and keeps its
// triangles. A FULL message (or a block gone empty) re-merges all blocks: one local vertex per global
// id, ascending, read from the lowest sending rank (its return address), and one local triangle per
// distinct vertex triple, ordered by the sorted global ids, so the local surface does not depend on
// the FE partition nor on which messages were SHORT.
// Forces on the received vertices go back, summed per vertex, to the rank that sent the vertex (the
// lowest such rank when several did), again with one all-to-all.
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
  // Per entry of `vertex`: its index in the source's own arrays, kept by the builder
  // (SourceFromSolid) so that a fixed topology is worked out once.
  std::vector<size_t> origin;
  // A number that changes whenever tri, body or vertex change (TriangleSurface::topology), so that
  // Route need not compare them; 0 (surfaces built by hand): unknown, compare.
  uint64_t topology = 0;
};

// A force for a vertex this rank no longer holds, to the rank it came from (ReturnForces).
struct RemoteForce {
  PetscInt gid;
  PetscMPIInt rank;
  Vec3 force;
};

class SurfaceExchange {
 public:
  // `box` is this rank's part of the lattice, `halo` that of its SurfaceLattice. Forgets any earlier
  // route (the next Route sends FULL blocks).
  PetscErrorCode Setup(MPI_Comm comm, const LatticeBox &box, PetscInt halo);
  // Collective. Builds this rank's local surface from every rank's `mine`. Local triangles are
  // ordered by their global vertex ids, so the result does not depend on the FE partition. `local`
  // is written whole every call (any TriangleSurface may be passed).
  PetscErrorCode Route(const SourceSurface &mine, bool whole_bodies, TriangleSurface *local);
  // Global id of each local vertex of the last Route.
  const std::vector<PetscInt> &LocalVertexIds() const { return local_gid_; }
  // The rank a vertex came from before the last change of the local surface (the return address it
  // had then), -1 when it was not local then.
  PetscMPIInt PreviousSource(PetscInt gid) const;
  // Collective. Sends force[j] of each local vertex j (non-zero ones) back to its source rank, and
  // each of `extra` (optional) to its rank; on return, ids/forces are the sums that reached this
  // rank, by global id (ascending).
  PetscErrorCode ReturnForces(const std::vector<Vec3> &force, std::vector<PetscInt> *ids, std::vector<Vec3> *forces,
                              const std::vector<RemoteForce> *extra = nullptr);
  // Triangles received in the last Route (a measure of the exchange volume).
  PetscInt ReceivedTriangles() const { return received_; }
  // Seconds since Setup in the count all-to-all that opens every Route and ReturnForces: the first
  // collective after the fluid or solid step, where a rank waits for the slowest (a few bytes; on
  // one rank ~0).
  double WaitSeconds() const { return wait_seconds_; }

 private:
  // What was last sent to one rank: indices into SourceSurface::tri and ::vertex, ascending.
  struct SentBlock {
    std::vector<PetscInt> tri, vertex;
  };
  // What was last received from one rank: (3 global vertex ids, body) per triangle in arrival
  // order, and the global ids of the vertices in the message's order.
  struct ReceivedBlock {
    std::vector<std::array<PetscInt, 4>> key;
    std::vector<PetscInt> gid;
  };
  PetscErrorCode Exchange();  // send_flat_ / send_count_ -> recv_ / recv_count_, recv_displ_
  PetscErrorCode Merge(TriangleSurface *local);
  // The steps of Route.
  PetscErrorCode IndexSource(const SourceSurface &mine, bool *connectivity_changed);
  PetscErrorCode FindReach(const SourceSurface &mine, bool whole_bodies);
  bool Reaches(const double *lo, const double *hi, int rank) const;
  bool Inside(const double *lo, const double *hi, int rank) const;
  void TriangleBoxes(const SourceSurface &mine);
  PetscErrorCode BodyBoxes(const SourceSurface &mine);
  void PackMessages(const SourceSurface &mine, bool whole_bodies, bool connectivity_changed);
  PetscErrorCode ReadMessages(bool *changed);
  void CopyShort(TriangleSurface *local) const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  PetscMPIInt size_ = 1, rank_ = 0;
  LatticeBox box_;
  std::vector<double> regions_;  // 6 per rank: lo, hi coordinates of its region plus reach
  // Sender side: the SourceSurface connectivity of the last Route, its vertex indices, and the block
  // last sent to each rank.
  std::vector<std::array<PetscInt, 3>> sent_tri_, sent_idx_;
  std::vector<PetscInt> sent_body_, sent_vertex_;
  uint64_t sent_topology_ = 0;  // SourceSurface::topology of sent_tri_ (0: unknown)
  std::vector<SentBlock> sent_;
  std::vector<std::vector<PetscInt>> reach_;  // scratch: this Route's triangles per rank
  std::vector<char> reach_kind_;              // scratch: none, some or all of them per rank
  std::vector<double> lo_, hi_;               // bounding box per triangle
  // Receiver side: the block last received from each rank, and the merged local surface: global id
  // and return address (rank) of each local vertex, where its x lies in the receive buffer when
  // every message is SHORT, and the connectivity.
  std::vector<ReceivedBlock> received_block_;
  std::vector<PetscInt> local_gid_;
  std::vector<PetscMPIInt> local_source_;
  std::vector<PetscInt> previous_gid_;  // local_gid_ and local_source_ before the last Merge
  std::vector<PetscMPIInt> previous_source_;
  std::vector<size_t> short_offset_;
  std::vector<int> short_count_;  // the SHORT message size from each rank (0: empty block)
  std::vector<std::array<PetscInt, 3>> local_tri_;
  std::vector<PetscInt> local_body_;
  PetscInt received_ = 0;
  double wait_seconds_ = 0;
  uint64_t topology_ = 0;  // the number of the last merged connectivity (TriangleSurface::topology)
  // ReturnForces: the ids of the last forces received (in arrival order), the summation order (a
  // stable sort by id), each arrival's output slot and the output ids; kept while the same ids
  // arrive in the same order.
  std::vector<PetscInt> return_arrival_, return_ids_;
  std::vector<size_t> return_order_, return_slot_;
  // Message buffers and counts kept between calls (no allocation per step).
  std::vector<double> send_flat_, recv_;
  std::vector<int> send_count_, send_displ_, recv_count_, recv_displ_;
  std::vector<char> send_short_;  // per destination: this Route's message is SHORT
  std::vector<size_t> cursor_;    // per destination: write position in send_flat_ (ReturnForces)
  std::vector<size_t> base_;      // per source: where its message's first vertex x lies in recv_
  std::vector<int> stride_;       // per source: doubles per vertex entry (6 SHORT, 7 FULL)
};

}  // namespace lbfe::coupling
