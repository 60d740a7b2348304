// Contact for the FE solid: the surface of every body of a fem::SolidSurface (its current X + u
// and v, as of the surface's last Update) against itself and rigid planes, the forces added into
// the solid's external force for its next step (SurfaceContact does the geometry).
//
// Parallel: every rank holds the whole contact surface (its topology from SolidSurface::GatherAll
// once, at Setup; the displacements and velocities gathered per evaluation) and probes only the
// triangles it owns; the forces reach the vertices' owners in
// the solid's next step, like the fluid's. Each probe is evaluated once, on one rank, with the
// same arithmetic whatever the partition: 1 and 2 ranks give the same forces up to the order in
// which a vertex's contributions are summed (round-off). The gather costs O(contact surface) per
// evaluation on every rank: right for a periodic cell or a column of a few layers, not for a
// large felt (docs/contact.md).
#pragma once

#include <petscmat.h>

#include <functional>
#include <vector>

#include "contact/surface_contact.h"
#include "fem/surface.h"

namespace lbfe::contact {

// Totals of the last evaluation over all ranks.
struct ContactTotals {
  std::vector<Vec3> plane_force;  // force of the bodies on each plane
  std::vector<Vec3> body_force;   // contact force on each body (planes' and other bodies')
  double min_gap = PETSC_MAX_REAL;
  double max_traction = 0;
  PetscInt active = 0, probes = 0;
};

class SolidContact {
 public:
  SolidContact() = default;
  ~SolidContact();
  SolidContact(const SolidContact &) = delete;
  SolidContact &operator=(const SolidContact &) = delete;
  // `takes_part(face_tag)`: whether a boundary triangle with that tag is a contact surface (null:
  // every one). Computes the surface's mean curvature from the reference positions. Collective.
  PetscErrorCode Setup(fem::SolidSurface &surface, const ContactSetup &setup,
                       std::function<bool(PetscInt)> takes_part = nullptr);
  // Collective. Gathers the surface, evaluates the contact forces, adds them to the solid's
  // external force (for its next step, unless `to_solid` is false) and, when `force` is given, into
  // `force` too (assembled).
  PetscErrorCode Apply(Vec force = nullptr, bool to_solid = true);
  // Collective. The same at displacement u and velocity v (vectors of the solid's layout) instead
  // of the surface's state, which stays as it is (no SolidSurface::Update); without `tangent`,
  // no tangent (AddTangent then adds nothing).
  PetscErrorCode ApplyAt(Vec u, Vec v, bool tangent = true, Vec force = nullptr, bool to_solid = true);
  // Collective. Adds the lumped contact tangent of the last Apply into A (3x3 blocks on the vertex
  // dofs; the blocks must be in A's pattern, as the diagonal blocks of the stiffness are).
  PetscErrorCode AddTangent(Mat A, double scale = 1.0) const;
  const ContactTotals &Totals() const { return totals_; }
  // This rank's forces and tangent of the last Apply, per vertex of the gathered surface.
  const ContactResult &Result() const { return result_; }
  SurfaceContact &Geometry() { return contact_; }
  fem::SolidSurface &Surface() { return *surface_; }
  // The smallest reference-surface mass per area over the contact triangles' vertices
  // (lumped mass / a third of the triangle areas at each vertex), for the stable time step.
  PetscErrorCode MinMassPerArea(Vec lumped_mass, double *mass_per_area) const;
  // The largest mean curvature sum of two contact surfaces (twice the largest vertex value).
  double MaxCurvatureSum() const { return 2 * max_curvature_; }
  double Seconds() const { return seconds_; }

 private:
  PetscErrorCode GatherTopology();
  PetscErrorCode Gather();
  PetscErrorCode GatherFrom(Vec u, Vec v);
  PetscErrorCode Evaluate(Vec force, bool to_solid, bool tangent);
  PetscErrorCode SumTotals();

  MPI_Comm comm_ = MPI_COMM_NULL;
  PetscMPIInt rank_ = 0;
  fem::SolidSurface *surface_ = nullptr;
  std::function<bool(PetscInt)> takes_part_;
  SurfaceContact contact_;
  fem::SurfaceSnapshot snapshot_;
  ContactGeometry geometry_;
  ContactResult result_;
  ContactTotals totals_;
  std::vector<PetscInt> ids_;
  std::vector<PetscInt> vertex_body_;  // per snapshot vertex
  PetscInt nbodies_ = 0;
  std::vector<double> forces_;
  // The per-evaluation gather: surface vertex i of rank r's Vertices() is snapshot vertex
  // gathered_index_[offset_r + i] (all ranks' lists concatenated; counts_, displs_ in doubles).
  std::vector<PetscInt> gathered_index_;
  std::vector<PetscMPIInt> counts_, displs_;
  std::vector<double> send_, received_, sums_;
  VecScatter to_all_ = nullptr;  // the solid's layout -> every snapshot vertex (ApplyAt)
  Vec all_u_ = nullptr, all_v_ = nullptr;
  double max_curvature_ = 0;
  double seconds_ = 0;
};

}  // namespace lbfe::contact
