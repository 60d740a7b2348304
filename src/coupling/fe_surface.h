// The FE solid as a coupled surface: fem::SolidSurface (SI, the tet mesh's boundary triangles at
// X + u) as a SourceSurface in lattice units, and lattice vertex forces back as newtons, and the
// staggered LB–FE time step (docs/references.md, Coupling; MacMeccan et al. 2009):
//   k LB steps with bounce-back at u_b(t_n) -> averaged link + cover/uncover forces -> Newmark step
//   -> move the surface, re-flag nodes, new links with u_b(t_{n+1}).
#pragma once

#include <functional>

#include "core/timers.h"
#include "core/units.h"
#include "coupling/lattice_coupling.h"
#include "fem/newmark.h"
#include "fem/surface.h"

namespace lbfe::coupling {

// Lattice coordinates of a mesh point X (m): X / dx + offset. `wetted(face_tag)` picks the boundary
// triangles the fluid sees (null: all). A fibre whose end faces lie on periodic or mirror-symmetry
// planes of the lattice is wetted on its lateral surface only: the lattice joins that open tube to
// its periodic images, and the parity test sees a closed body.
struct MeshPlacement {
  LatticeUnits units;
  Vec3 offset{0, 0, 0};
  std::function<bool(PetscInt)> wetted;
};

// This rank's triangles of `surface` at X + u, with velocities, in lattice units.
PetscErrorCode SourceFromSolid(const fem::SolidSurface &surface, const MeshPlacement &place, SourceSurface *out);

class CoupledSolid {
 public:
  // The fluid is set up and initialised; the solid's integrator initialised and `surface` built
  // and updated from it. Checks l_fea on the surface (warning).
  PetscErrorCode Setup(lbm::LatticeFluid &fluid, const std::array<bool, 3> &periodic, fem::SolidSurface &surface,
                       fem::TimeIntegrator &solid, const MeshPlacement &place, const CouplingParameters &p,
                       Timers &timers);
  // One FE step: Parameters().lb_steps_per_fe LB steps, then the solid, then the surface (collective).
  PetscErrorCode Step();
  // Force of the fluid on the solid over the last step, per LB step, lattice units (all ranks).
  const Vec3 &LastForce() const { return last_force_; }
  double MeanEdgeLength() const { return mean_edge_; }
  // When set (a vector of the solid's layout), every step also adds the nodal forces (N) it hands to
  // the solid into `sum` (not assembled: the caller calls VecAssemblyBegin/End); null stops it.
  void AccumulateForces(Vec sum) { accumulate_ = sum; }
  // Called in every step after the fluid's forces reach the solid and before the solid steps (the
  // contact forces of the current surface go there).
  void BeforeSolidStep(std::function<PetscErrorCode()> hook) { before_solid_ = std::move(hook); }
  LatticeCoupling &Coupling() { return coupling_; }

 private:
  lbm::LatticeFluid *fluid_ = nullptr;
  fem::SolidSurface *surface_ = nullptr;
  fem::TimeIntegrator *solid_ = nullptr;
  Timers *timers_ = nullptr;
  MeshPlacement place_;
  LatticeCoupling coupling_;
  SourceSurface mine_;  // kept between steps: no allocation per step
  Vec3 last_force_{0, 0, 0};
  Vec accumulate_ = nullptr;
  std::function<PetscErrorCode()> before_solid_;
  double mean_edge_ = 0;
};

}  // namespace lbfe::coupling
