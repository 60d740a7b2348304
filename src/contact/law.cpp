#include "contact/law.h"

namespace lbfe::contact {

PetscErrorCode ReadContactLaw(OptionsBlock &opts, const ContactScales &scales, ContactLaw *law) {
  PetscReal sc = scales.default_sc, sigma = scales.default_sigma, amp = scales.default_amplitude, q = 1.0,
            min_gap = 0.01;
  PetscFunctionBeginUser;
  PetscCall(opts.Real("-contact_sc", "contact repulsion onset gap s_c, in units of the scene's contact length", &sc, 0,
                      PETSC_MAX_REAL, true));
  PetscCall(opts.Real("-contact_sigma", "contact repulsion decay length, in units of the scene's contact length",
                      &sigma, 0, PETSC_MAX_REAL, true));
  PetscCall(opts.Real("-contact_amplitude",
                      "contact repulsion amplitude A, in units of the scene's contact stress (the onset stiffness "
                      "is A/sigma)",
                      &amp, 0, PETSC_MAX_REAL, true));
  PetscCall(
      opts.Real("-contact_q", "lubrication multiplier q (1: Reynolds' pressure integrated over the area)", &q, 0, 10));
  PetscCall(opts.Real("-contact_min_gap", "gap (lattice spacings) below which the lubrication term is clipped",
                      &min_gap, 0, 1, true, true));
  law->sc = sc * scales.length;
  law->sigma = sigma * scales.length;
  law->amplitude = amp * scales.stress;
  law->q = q;
  law->viscosity = scales.viscosity;
  law->cutoff = scales.lattice_dx;
  law->min_gap = min_gap * scales.lattice_dx;
  PetscFunctionReturn(0);
}

double CriticalTimeStep(const ContactLaw &law, double mass_per_area, double traction, double lambda) {
  double dt = PETSC_MAX_REAL;
  if (law.amplitude > 0) {
    const double k = (law.amplitude + traction) / law.sigma;  // dp/d(-s) at the gap carrying `traction`
    dt = 2.0 * std::sqrt(mass_per_area / k);
  }
  const double eta = law.LubricationCoefficient(law.min_gap, lambda);
  if (eta > 0) dt = std::fmin(dt, 2.0 * mass_per_area / eta);
  return dt;
}

}  // namespace lbfe::contact
