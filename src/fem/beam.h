// Beam theory references for a circular fibre of length L and diameter d (docs/references.md, Micro-structures):
// the cantilever tip deflection (Timoshenko: bending + shear) and the first bending frequency.
#pragma once

#include <petscsys.h>

namespace lbfe::fem {

struct CircularBeam {
  PetscReal length, diameter, E, nu, rho;
  PetscReal Area() const { return PETSC_PI * diameter * diameter / 4; }
  PetscReal SecondMoment() const { return PETSC_PI * diameter * diameter * diameter * diameter / 64; }
  PetscReal ShearModulus() const { return E / (2 * (1 + nu)); }
  // Timoshenko shear coefficient of a solid circle, κ = 6(1+ν)/(7+6ν) (Cowper 1966).
  PetscReal ShearCoefficient() const { return 6 * (1 + nu) / (7 + 6 * nu); }
};

// Tip load P: δ = PL³/(3EI) + PL/(κGA).
PetscReal TimoshenkoTipDeflection(const CircularBeam &b, PetscReal P);
// Uniform load q per length: δ = qL⁴/(8EI) + qL²/(2κGA).
PetscReal TimoshenkoUniformDeflection(const CircularBeam &b, PetscReal q);
// Euler–Bernoulli clamped-free first mode: ω1 = 1.8751² √(EI/(ρAL⁴)) (rad/s).
PetscReal EulerBernoulliFirstFrequency(const CircularBeam &b);
// Timoshenko beam (shear flexibility and rotary inertia) clamped-free first mode (rad/s), from a
// converged 1-D Timoshenko beam model (linear elements, reduced-integration shear: no locking;
// 400 elements: discretisation error below 1e-5).
PetscReal TimoshenkoFirstFrequency(const CircularBeam &b);

}  // namespace lbfe::fem
