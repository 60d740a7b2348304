// Hertz's elastic contact of two smooth bodies (Johnson, Contact Mechanics, 1985, §4.2; see
// in docs/references.md): point contact of curvature radii R1, R2 with 1/R = 1/R1 + 1/R2 and
// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (a rigid flat: R2 = inf, E2 = inf).
#pragma once

#include <cmath>

namespace lbfe::contact {

struct HertzPair {
  double R = 1;      // effective radius
  double Estar = 1;  // effective modulus
  // Contact radius a = (3 F R / (4 E*))^(1/3).
  double Radius(double F) const { return std::cbrt(3 * F * R / (4 * Estar)); }
  // Approach of distant points delta = a^2 / R.
  double Approach(double F) const { return Radius(F) * Radius(F) / R; }
  // Peak pressure p0 = 3 F / (2 pi a^2).
  double PeakPressure(double F) const { return 3 * F / (2 * M_PI * Radius(F) * Radius(F)); }
  // Load for an approach: F = (4/3) E* sqrt(R) delta^(3/2).
  double Force(double delta) const { return 4.0 / 3.0 * Estar * std::sqrt(R) * std::pow(delta, 1.5); }
};

// An elastic sphere of radius r on a rigid flat.
inline HertzPair SphereOnFlat(double r, double E, double nu) {
  return {r, E / (1 - nu * nu)};
}
// Two equal elastic spheres of radius r.
inline HertzPair EqualSpheres(double r, double E, double nu) {
  return {r / 2, E / (2 * (1 - nu * nu))};
}

}  // namespace lbfe::contact
