// The mass damping of an explicit dynamic relaxation, adapted to the structure's lowest mode as the
// relaxation finds it (-dry_relaxation adaptive of the compression scene, docs/compression.md).
//
// Mass damping c M damps a mode of frequency omega at the rate c/2 while omega > c/2, and at
// omega^2 / c below it: the lowest mode omega_1 relaxes fastest at critical damping c = 2 omega_1.
// An a-priori estimate that is too high (the compression column's beam estimate is about sqrt(2)
// times the stack's lowest mode) overdamps it and multiplies the step count by 2 omega_est/omega_1.
// Here omega^2 is the Rayleigh quotient of the motion between two samples,
//   omega^2 = du . K_t du / du . M du,  K_t du = -(r_n - r_{n-k}),  du = u_n - u_{n-k},
// r = F + F_c(u) - K u the out-of-balance force (read off the central difference's acceleration,
// r_{n+1} = M (a_{n+1} + c v_{n+1/2})), and c = 2 omega, clamped to [omega_est / 20, omega_est].
// The damping force -c M v_{n+1/2} enters the solid's external force before each step (the
// integrator's own mass damping stays 0), like the contact force (contact::ExplicitContact).
#pragma once

#include "fem/elasticity.h"
#include "fem/newmark.h"

namespace lbfe::scenes {

class AdaptiveDamping {
 public:
  ~AdaptiveDamping();
  // `omega_cap`: the a-priori estimate of the lowest mode (the start, and the largest omega used).
  PetscErrorCode Setup(fem::ElasticSolid &solid, fem::TimeIntegrator &integrator, double omega_cap);
  // Collective; call before each step, after the contact force is in the external force.
  PetscErrorCode AddDampingForce();
  // Collective; call after a step every so many steps: omega from the motion since the last call.
  PetscErrorCode Sample();
  double Omega() const { return omega_; }

 private:
  fem::ElasticSolid *solid_ = nullptr;
  fem::TimeIntegrator *integrator_ = nullptr;
  double omega_cap_ = 0, omega_ = 0, c_used_ = 0;
  bool have_previous_ = false;
  Vec vhalf_ = nullptr, u_prev_ = nullptr, r_prev_ = nullptr, r_ = nullptr, du_ = nullptr, work_ = nullptr;
};

}  // namespace lbfe::scenes
