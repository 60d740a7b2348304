// Contact in a time-stepped FE solid (fem::TimeIntegrator), implicit-explicit: every step the
// contact force of the current surface is added to the solid's external force, and every
// `interval` steps, when the lumped contact tangent has grown past 3/4 of the spring D (or fallen
// below a quarter of it, which over-stiffens the response), D := `scale` x the tangent becomes the
// integrator's implicit spring (TimeIntegrator::SetImplicitStiffness, a refactorisation), so the
// step sees F_c(u_n) - D (u_{n+1} - u_n).
// A stiff repulsion then costs no time-step restriction, while D bounds its tangent (the tangent
// grows with the traction: refresh it often while the load builds up). The lubrication term stays
// explicit (capped, law.h).
#pragma once

#include <vector>

#include "contact/solid_contact.h"
#include "fem/elasticity.h"
#include "fem/newmark.h"

namespace lbfe::contact {

class ImplicitContact {
 public:
  ~ImplicitContact();
  PetscErrorCode Setup(fem::ElasticSolid &solid, fem::TimeIntegrator &integrator, SolidContact &contact,
                       PetscInt interval, double scale = 2.0);
  // Collective; call once before each integrator step, with the surface updated to its state.
  PetscErrorCode BeforeStep();
  PetscInt Refreshes() const { return refreshes_; }

 private:
  fem::TimeIntegrator *integrator_ = nullptr;
  SolidContact *contact_ = nullptr;
  PetscErrorCode NeedsRefresh(bool *refresh);
  Mat D_ = nullptr;
  std::vector<double> used_;  // per gathered vertex: the trace of the tangent D was built from
  PetscInt interval_ = 10, calls_ = 0, refreshes_ = 0;
  double scale_ = 2.0;
};

}  // namespace lbfe::contact
