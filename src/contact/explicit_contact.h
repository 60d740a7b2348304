// Contact in an explicit (central difference) FE solid: the step's new displacement
// u_{n+1} = u_n + dt v_n + ½ dt² a_n is known before the step, so the contact force that enters
// a_{n+1} is evaluated at u_{n+1} itself, with the half-step velocity v_n + ½ dt a_n for the
// lubrication term. Nothing lags: the repulsion is an ordinary stiffness of the explicit step,
// stable while dt stays below the critical step of the elastic and the contact stiffness together
// (CombinedCriticalStep). A force evaluated at u_n instead would act one step late, which makes
// even a soft spring grow (the lag's characteristic root is 1 + ½ (k dt²/m) per step).
#pragma once

#include "contact/solid_contact.h"
#include "fem/elasticity.h"
#include "fem/newmark.h"

namespace lbfe::contact {

class ExplicitContact {
 public:
  ~ExplicitContact();
  // `integrator` must be the central difference (beta = 0). Collective.
  PetscErrorCode Setup(fem::ElasticSolid &solid, fem::TimeIntegrator &integrator, SolidContact &contact);
  // Collective; call once before each integrator step. The contact geometry comes from u_{n+1}
  // and the half-step velocity directly (SolidContact::ApplyAt): the surface is left as it is.
  PetscErrorCode BeforeStep();

 private:
  fem::TimeIntegrator *integrator_ = nullptr;
  SolidContact *contact_ = nullptr;
  Vec unext_ = nullptr, vhalf_ = nullptr;
};

// The critical step of an explicit elastic solid with stiffness damping b (highest frequency
// omega_el) and an explicit contact spring whose own critical step is dt_contact (2 sqrt(m/k)):
// the contact adds k/m = (2/dt_contact)^2 to omega^2 at the contact nodes, an upper bound when it
// is added to omega_el^2 (both act on the same nodes in the worst case).
double CombinedCriticalStep(double omega_el, double b, double dt_contact);

}  // namespace lbfe::contact
