#include "scenes/dry_damping.h"

#include <algorithm>
#include <cmath>

namespace lbfe::scenes {

AdaptiveDamping::~AdaptiveDamping() {
  for (Vec *v : {&vhalf_, &u_prev_, &r_prev_, &r_, &du_, &work_}) (void)VecDestroy(v);
}

PetscErrorCode AdaptiveDamping::Setup(fem::ElasticSolid &solid, fem::TimeIntegrator &integrator, double omega_cap) {
  PetscFunctionBeginUser;
  PetscCheck(integrator.Parameters().beta == 0 && integrator.Parameters().rayleigh_mass == 0, solid.Comm(),
             PETSC_ERR_ARG_WRONG, "adaptive damping needs the central difference without its own mass damping");
  solid_ = &solid;
  integrator_ = &integrator;
  omega_cap_ = omega_ = omega_cap;
  have_previous_ = false;
  for (Vec *v : {&vhalf_, &u_prev_, &r_prev_, &r_, &du_, &work_}) PetscCall(solid.CreateVector(v));
  PetscFunctionReturn(0);
}

// -c M v_{n+1/2}, v_{n+1/2} = v_n + dt a_n / 2 (kept: the next sample reads the step's r with it).
PetscErrorCode AdaptiveDamping::AddDampingForce() {
  PetscFunctionBeginUser;
  c_used_ = 2 * omega_;
  PetscCall(VecWAXPY(vhalf_, 0.5 * integrator_->Parameters().dt, integrator_->Acceleration(), integrator_->Velocity()));
  PetscCall(solid_->ZeroConstrained(vhalf_));
  PetscCall(VecPointwiseMult(work_, solid_->LumpedMass(), vhalf_));
  PetscCall(VecAXPY(solid_->ExternalForce(), -c_used_, work_));
  PetscFunctionReturn(0);
}

// r_{n+1} = M (a_{n+1} + c v_{n+1/2}); omega^2 = -du . dr / du . M du between samples.
PetscErrorCode AdaptiveDamping::Sample() {
  PetscScalar stiff, mass;
  PetscFunctionBeginUser;
  PetscCall(VecWAXPY(work_, c_used_, vhalf_, integrator_->Acceleration()));
  PetscCall(VecPointwiseMult(r_, solid_->LumpedMass(), work_));
  PetscCall(solid_->ZeroConstrained(r_));
  if (have_previous_) {
    PetscCall(VecWAXPY(du_, -1.0, u_prev_, integrator_->Displacement()));
    PetscCall(solid_->ZeroConstrained(du_));
    PetscCall(VecAYPX(r_prev_, -1.0, r_));  // r_prev := r - r_prev
    PetscCall(VecPointwiseMult(work_, solid_->LumpedMass(), du_));
    PetscCall(VecDot(du_, work_, &mass));
    PetscCall(VecDot(du_, r_prev_, &stiff));
    const double w2 = -PetscRealPart(stiff) / PetscRealPart(mass);
    if (PetscRealPart(mass) > 0 && std::isfinite(w2))
      omega_ = std::clamp(std::sqrt(std::fmax(w2, 0.0)), omega_cap_ / 20, omega_cap_);
  }
  PetscCall(VecCopy(integrator_->Displacement(), u_prev_));
  PetscCall(VecCopy(r_, r_prev_));
  have_previous_ = true;
  PetscFunctionReturn(0);
}

}  // namespace lbfe::scenes
