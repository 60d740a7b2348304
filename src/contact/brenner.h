// The Stokes resistance of a rigid sphere translating normal to a plane no-slip wall, the reference
// of the lubrication scene (docs/lubrication.md). A sphere of radius a, its surface a gap h from the
// wall, moving towards it at speed U in a fluid of viscosity mu at rest far away, feels
//   F = 6 pi mu a U lambda(h / a).
// Brenner (1961), Chem. Eng. Sci. 16, 242, exact in bispherical coordinates: cosh(alpha) = 1 + h/a,
//   lambda = (4/3) sinh(alpha) sum_{n>=1} n (n+1) / ((2n-1)(2n+3)) [B_n - 1],
//   B_n = (2 sinh((2n+1) alpha) + (2n+1) sinh(2 alpha)) / (4 sinh^2((n+1/2) alpha) - (2n+1)^2 sinh^2(alpha)).
// B_n - 1 is evaluated as a ratio of terms scaled by exp(-(2n+1) alpha), which neither overflows nor
// cancels at large n; the terms fall off like exp(-2n alpha), so the sum needs ~ 20 / alpha terms
// (alpha ~ sqrt(2 h/a) at small gaps: about 140 at h/a = 0.01, 1100 at 1e-4).
// Limits: small gaps, Cox & Brenner (1967), lambda ~ a/h + (1/5) ln(a/h) + 0.971; far from the wall
// (Lorentz 1907, Faxen), lambda ~ 1 + (9/8)(a/z) with z = a + h the centre's height.
//
// Two equal spheres approaching each other along their line of centres, each at U/2 (approach
// speed U), gap h between the surfaces: the mid-plane is a plane of symmetry (no normal velocity,
// no shear stress), so each sphere moves at U/2 towards a plane free surface a distance a + h/2
// from its centre. Brenner (1961) gives that problem in the same coordinates, cosh(alpha) = 1 +
// h/(2a), with
//   B_n = (4 cosh^2((n+1/2) alpha) + (2n+1)^2 sinh^2(alpha)) / (2 sinh((2n+1) alpha) - (2n+1) sinh(2 alpha)),
// and the force on each sphere is 6 pi mu a (U/2) lambda_free. Per approach speed:
//   F / (6 pi mu a U) = lambda_free / 2 ~ a/(4h) + (9/40) ln(a/h) + 0.6728 (h -> 0),
// the coefficients of Jeffrey & Onishi (1984), X11A - X12A for equal spheres, halved: 1/4 and 9/40
// (g1, g2), and (A11X - A12X)/2 = (0.9954 + 0.3502)/2 = 0.6728; the series' own limit of the
// difference is 0.6729 at h/a = 3e-4 (docs/lubrication.md). Far apart: lambda_free ~ 1 + (3/4)(2a/r)
// (the other sphere's Stokeslet, r the centre distance).
#pragma once

#include <cmath>

namespace lbfe::contact {

// Brenner's series in bispherical coordinates, (4/3) sinh(alpha) sum_{n>=1} n (n+1) / ((2n-1)(2n+3))
// [B_n - 1], with [B_n - 1] = bn_minus_one(m, e) for m = 2n + 1, e = exp(-m alpha); summed until a
// term no longer moves the sum.
template <class BnMinusOne>
double BrennerSeries(double alpha, BnMinusOne bn_minus_one) {
  double sum = 0;
  for (long n = 1; n < 10000000; ++n) {
    const double m = 2.0 * n + 1.0;
    const double term =
        (double)n * (n + 1.0) / ((2.0 * n - 1.0) * (2.0 * n + 3.0)) * bn_minus_one(m, std::exp(-m * alpha));
    sum += term;
    if (std::fabs(term) <= 1e-17 * std::fabs(sum)) break;
  }
  return 4.0 / 3.0 * std::sinh(alpha) * sum;
}

// Brenner's lambda(h/a) for a sphere approaching a plane wall; h_over_a > 0. Returns NaN otherwise.
inline double BrennerSphereWall(double h_over_a) {
  if (!(h_over_a > 0) || !std::isfinite(h_over_a)) return std::nan("");
  const double alpha = std::acosh(1.0 + h_over_a);
  const double s2a = std::sinh(2.0 * alpha), sa2 = std::sinh(alpha) * std::sinh(alpha);
  return BrennerSeries(alpha, [&](double m, double e) {
    // B_n - 1 = (N - D) / D with N - D = 2 (1 - e^{-x}) + m sinh 2a + m^2 sinh^2 a and
    // D e^{-x} = (1 - e^{-x})^2 - m^2 sinh^2(a) e^{-x}, x = m alpha.
    const double num = (2.0 * (1.0 - e) + m * s2a + m * m * sa2) * e;
    const double den = (1.0 - e) * (1.0 - e) - m * m * sa2 * e;
    return num / den;
  });
}

// Two equal spheres approaching each other at relative speed U, gap h between them: F / (6 pi mu a U)
// on each (Brenner's free-surface series, halved; see above). h_over_a > 0, NaN otherwise.
inline double BrennerTwoSpheres(double h_over_a) {
  if (!(h_over_a > 0) || !std::isfinite(h_over_a)) return std::nan("");
  const double alpha = std::acosh(1.0 + 0.5 * h_over_a);
  const double s2a = std::sinh(2.0 * alpha), sa2 = std::sinh(alpha) * std::sinh(alpha);
  return 0.5 * BrennerSeries(alpha, [&](double m, double e) {
           // B_n - 1 = (N - D) / D, scaled by e = e^{-x}, x = m alpha: with 4 cosh^2(x/2) = e^x + 2 + e^{-x},
           // (N - D) e = (2 (1 + e) + m^2 sinh^2 a + m sinh 2a) e and D e = 1 - e^2 - m sinh(2a) e.
           const double num = (2.0 * (1.0 + e) + m * m * sa2 + m * s2a) * e;
           const double den = -std::expm1(-2.0 * m * alpha) - m * s2a * e;
           return num / den;
         });
}

// Jeffrey & Onishi (1984) small-gap form of BrennerTwoSpheres: a/(4h) + (9/40) ln(a/h) + 0.6728.
inline double JeffreyTwoSpheres(double h_over_a) {
  return 0.25 / h_over_a + 0.225 * std::log(1.0 / h_over_a) + 0.6728;
}

// Cox & Brenner (1967), the small-gap expansion of lambda: a/h + (1/5) ln(a/h) + 0.971.
inline double CoxBrennerSphereWall(double h_over_a) {
  return 1.0 / h_over_a + 0.2 * std::log(1.0 / h_over_a) + 0.971;
}

// Lorentz's far-field (first reflection) value 1 + (9/8)(a/z), z/a = 1 + h/a.
inline double LorentzSphereWall(double h_over_a) {
  return 1.0 + 9.0 / 8.0 / (1.0 + h_over_a);
}

}  // namespace lbfe::contact
