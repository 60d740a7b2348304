// Time integration of M ü + C u̇ + K u = F behind a small interface (REFERENCES.md §2):
//   Newmark (β > 0): implicit, K_eff = K + M/(βΔt²) + γC/(βΔt) assembled once, its KSP set up once
//     and reused every step (prefix -fem_: CG + GAMG by default, or a cached Cholesky factorisation
//     with -fem_ksp_type preonly -fem_pc_type cholesky -fem_pc_factor_mat_solver_type mumps);
//   central difference (β = 0, γ = ½): explicit with the lumped mass, stable for Δt < 2/ω_max.
// Damping is Rayleigh, C = a M + b K. Dirichlet dofs keep their initial displacement, zero velocity.
// F at step n+1 = the fixed load vector + the solid's external force vector (then cleared).
#pragma once

#include <petscksp.h>

#include <memory>

#include "fem/elasticity.h"

namespace lbfe::fem {

struct NewmarkParameters {
  PetscReal beta = 0.25;
  PetscReal gamma = 0.5;
  PetscReal dt = 0.0;              // s
  PetscReal rayleigh_mass = 0.0;   // a (1/s)
  PetscReal rayleigh_stiffness = 0.0;  // b (s)
};

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator();
  // Sets u(0), v(0) (copied) and a(0) = M⁻¹ (F - C v - K u).
  virtual PetscErrorCode Initialize(Vec u0, Vec v0) = 0;
  // Advances one step Δt.
  virtual PetscErrorCode Step() = 0;

  Vec Displacement() const { return u_; }
  Vec Velocity() const { return v_; }
  Vec Acceleration() const { return a_; }
  PetscReal Time() const { return time_; }
  PetscInt StepCount() const { return steps_; }
  const NewmarkParameters &Parameters() const { return p_; }
  // ½vᵀMv and ½uᵀKu of the current state (J).
  PetscErrorCode Energies(PetscReal *kinetic, PetscReal *strain) const;

 protected:
  TimeIntegrator(ElasticSolid &solid, const NewmarkParameters &p, Vec load);
  PetscErrorCode CurrentForce(Vec F) const;  // load + external force
  PetscErrorCode ClearExternalForce() const;

  ElasticSolid &solid_;
  NewmarkParameters p_;
  Vec load_ = nullptr;  // not owned; may be null
  Vec u_ = nullptr, v_ = nullptr, a_ = nullptr, work_ = nullptr, work2_ = nullptr;
  PetscReal time_ = 0;
  PetscInt steps_ = 0;
};

// Highest natural frequency ω_max (rad/s) of M_lumped⁻¹ K over the free dofs, by power iteration
// on M^-½ K M^-½ (Rayleigh quotient; converges from below, so the printed Δt_crit = 2/ω_max is
// an estimate, and the explicit integrator also watches for growth).
PetscErrorCode EstimateMaxFrequency(const ElasticSolid &solid, PetscReal *omega_max);

// Newmark with β > 0, or central difference with β = 0 (checks Δt < Δt_crit and errors otherwise).
// `load` (may be null) is the fixed part of F; it must outlive the integrator.
PetscErrorCode CreateIntegrator(ElasticSolid &solid, const NewmarkParameters &p, Vec load,
                                std::unique_ptr<TimeIntegrator> *integrator);

}  // namespace lbfe::fem
