// The contact law between two surfaces at a small gap: the Ding–Aidun lubrication correction and
// an exponential contact repulsion (Ding & Aidun, J. Stat. Phys. 112, 2003; MacMeccan et al.,
// JFM 618, 2009; Khan & Aidun), written as a traction–gap law (docs/contact.md):
//
//   p(s, U) = p_rep(s) + p_lub(s, U)                      (normal traction, > 0 pushes apart)
//   p_rep(s) = A (exp((s_c - s)/sigma) - 1)   for s < s_c, 0 beyond
//   p_lub(s, U) = q (3 mu U / lambda) (1/s'^2 - 1/c^2)  for s < c, 0 beyond; s' = max(s, s_min)
//
// s is the gap along the probe's normal, U the approach speed (> 0 when the surfaces close),
// lambda the sum of the two surfaces' mean curvatures at the probe (a sphere of radius a: 1/a; a
// cylinder of radius R: 1/(2R); a plane: 0), mu the fluid's dynamic viscosity and c the lattice
// spacing: the lattice resolves the lubrication flow in gaps wider than one spacing, the term adds
// what it misses below (Reynolds' pressure 3 mu U R*/s^2 between two curved surfaces, R* =
// 1/lambda), and vanishes continuously at s = c. Ding & Aidun's per-link form (q = 0.6) sums the
// same pressure over D3Q19 links; integrated over the surface area, q = 1 reproduces Reynolds.
// The repulsion here is continuous at s_c (Ding & Aidun's A exp((s_c - s)/sigma) jumps by A there,
// which makes a static equilibrium at s = s_c ambiguous); its stiffness at the onset is
// k_n = A / sigma (Pa/m), the number that decides both accuracy (the gap moves by about p / k_n
// under a traction p) and the stable time step. Below the gap where the repulsion reaches
// kLinearRatio A it continues linearly with the slope it has there (C1), so that a deep
// interpenetration (a start from a displaced plate, a large step) meets a stiff spring, not an
// overflowing exponential; an equilibrium at tractions below kLinearRatio A never sees it.
#pragma once

#include <petscsys.h>

#include <cmath>

#include "core/options.h"

namespace lbfe::contact {

struct ContactLaw {
  double sc = 0;         // repulsion onset gap s_c (length)
  double sigma = 1;      // repulsion decay length (length)
  double amplitude = 0;  // A (stress); 0: no repulsion
  double q = 1.0;        // lubrication multiplier (1 for the area form)
  double cutoff = 0;     // c: lubrication acts below this gap (length); 0: no lubrication
  double min_gap = 0;    // s_min: the lubrication's gap is clipped here (length)
  double viscosity = 0;  // dynamic viscosity mu (stress x time); 0: dry
  // Largest lubrication coefficient (stress x time / length; 0: none): the explicit dashpot is
  // stable for eta dt < 2 m_a, so a coupled run caps eta below that (CriticalTimeStep).
  double max_lubrication = 0;

  // The largest gap at which the law acts.
  double Reach() const { return std::fmax(amplitude > 0 ? sc : 0.0, Lubricated() ? cutoff : 0.0); }
  bool Lubricated() const { return viscosity > 0 && cutoff > 0; }

  static constexpr double kLinearRatio = 100.0;
  // The gap below which the repulsion is linear.
  double LinearGap() const { return sc - sigma * std::log1p(kLinearRatio); }
  double Repulsion(double s) const {
    if (amplitude <= 0 || s >= sc) return 0.0;
    const double sl = LinearGap();
    if (s >= sl) return amplitude * std::expm1((sc - s) / sigma);
    return amplitude * (kLinearRatio + (1 + kLinearRatio) * (sl - s) / sigma);
  }
  // d p_rep / d(-s): traction per unit closing of the gap.
  double RepulsionStiffness(double s) const {
    if (amplitude <= 0 || s >= sc) return 0.0;
    return amplitude / sigma * std::exp((sc - std::fmax(s, LinearGap())) / sigma);
  }
  // The stiffness an implicit or iterative solve should expect at gap s: the repulsion's, and its
  // onset value A/sigma a little before the onset (within 2 sigma), so that a contact about to close
  // is already held.
  double TangentStiffness(double s) const {
    if (amplitude <= 0 || s >= sc + 2 * sigma) return 0.0;
    return s < sc ? RepulsionStiffness(s) : amplitude / sigma;
  }
  // Lubrication traction per unit approach speed (stress x time / length), curvature sum lambda.
  double LubricationCoefficient(double s, double lambda) const {
    if (!Lubricated() || s >= cutoff) return 0.0;
    const double sp = std::fmax(s, min_gap);
    const double r = 1.0 / std::fmax(lambda, 1.0 / (1e6 * cutoff));  // a plane pair: R* capped at 1e6 c
    const double eta = q * 3.0 * viscosity * r * (1.0 / (sp * sp) - 1.0 / (cutoff * cutoff));
    return max_lubrication > 0 ? std::fmin(eta, max_lubrication) : eta;
  }
  double Traction(double s, double approach_speed, double lambda) const {
    return Repulsion(s) + LubricationCoefficient(s, lambda) * approach_speed;
  }
  // Gap at which the repulsion alone carries traction p (> 0): s_c - sigma ln(1 + p/A).
  double EquilibriumGap(double p) const { return sc - sigma * std::log1p(p / amplitude); }
};

// Scales a scene gives the dimensionless options: a length (the lattice spacing in a coupled run,
// the element size at the contact in a dry one) and a stress (the traction the contacts are
// expected to carry, e.g. the applied stress or Hertz's peak pressure).
struct ContactScales {
  double length = 1;
  double stress = 1;
  double viscosity = 0;     // mu of the fluid (0: dry run)
  double lattice_dx = 0;    // c for the lubrication (0: none)
  double default_sc = 0.2;  // s_c / length
  double default_sigma = 0.02;
  double default_amplitude = 0.5;  // A / stress
};

// -contact_sc, -contact_sigma (in units of scales.length), -contact_amplitude (in units of
// scales.stress), -contact_q, -contact_min_gap (in units of the lattice spacing) inside an open
// OptionsBlock; fills `law` in the scene's units.
PetscErrorCode ReadContactLaw(OptionsBlock &opts, const ContactScales &scales, ContactLaw *law);

// Stable time step of the explicit contact force on a surface of mass per area m_a (kg/m^2) at
// traction p: the repulsion is a spring of stiffness k = dp/d(-s) per area, stable for
// dt < 2 sqrt(m_a / k); the lubrication a dashpot of coefficient eta per area, stable for
// dt < 2 m_a / eta. Returns the smaller.
double CriticalTimeStep(const ContactLaw &law, double mass_per_area, double traction, double lambda);

}  // namespace lbfe::contact
