#include "contact/explicit_contact.h"

#include <cmath>

namespace lbfe::contact {

ExplicitContact::~ExplicitContact() {
  (void)VecDestroy(&unext_);
  (void)VecDestroy(&vhalf_);
}

PetscErrorCode ExplicitContact::Setup(fem::ElasticSolid &solid, fem::TimeIntegrator &integrator,
                                      SolidContact &contact) {
  PetscFunctionBeginUser;
  PetscCheck(integrator.Parameters().beta == 0, solid.Comm(), PETSC_ERR_ARG_WRONG,
             "explicit contact needs the central difference integrator (beta = 0), not beta = %g",
             (double)integrator.Parameters().beta);
  integrator_ = &integrator;
  contact_ = &contact;
  PetscCall(solid.CreateVector(&unext_));
  PetscCall(solid.CreateVector(&vhalf_));
  PetscFunctionReturn(0);
}

PetscErrorCode ExplicitContact::BeforeStep() {
  const double dt = integrator_->Parameters().dt;
  PetscFunctionBeginUser;
  Vec u = integrator_->Displacement(), v = integrator_->Velocity(), a = integrator_->Acceleration();
  PetscCall(VecWAXPY(vhalf_, 0.5 * dt, a, v));
  PetscCall(VecWAXPY(unext_, dt, vhalf_, u));           // u + dt v + ½ dt² a
  PetscCall(contact_->ApplyAt(unext_, vhalf_, false));  // the surface stays at the integrator's state
  PetscFunctionReturn(0);
}

double CombinedCriticalStep(double omega_el, double b, double dt_contact) {
  const double wc = dt_contact > 0 ? 2.0 / dt_contact : 0.0;
  return fem::CentralDifferenceCriticalStep(std::sqrt(omega_el * omega_el + wc * wc), b);
}

}  // namespace lbfe::contact
