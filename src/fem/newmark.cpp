#include "fem/newmark.h"

#include <cmath>
#include <vector>

#include "fem/upper_block_product.h"

namespace lbfe::fem {

TimeIntegrator::TimeIntegrator(ElasticSolid &solid, const NewmarkParameters &p, Vec load)
    : solid_(solid), p_(p), load_(load) {}

TimeIntegrator::~TimeIntegrator() {
  (void)VecDestroy(&u_);
  (void)VecDestroy(&v_);
  (void)VecDestroy(&a_);
  (void)VecDestroy(&work_);
  (void)VecDestroy(&work2_);
  (void)VecDestroy(&target_);
}

PetscErrorCode TimeIntegrator::StateVectors(Vec u0, Vec v0) {
  PetscFunctionBeginUser;
  const Vec given[5] = {u0, v0, nullptr, nullptr, nullptr};
  Vec *state[5] = {&u_, &v_, &a_, &work_, &work2_};
  for (int i = 0; i < 5; ++i) {
    if (!*state[i]) PetscCall(solid_.CreateVector(state[i]));
    if (given[i] == *state[i]) continue;  // Initialize(Displacement(), ...): already in place
    if (given[i])
      PetscCall(VecCopy(given[i], *state[i]));
    else
      PetscCall(VecZeroEntries(*state[i]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::SetPrescribedDisplacement(Vec g) {
  PetscFunctionBeginUser;
  prescribed_set_ = g != nullptr;
  if (!g) PetscFunctionReturn(0);
  if (!target_) PetscCall(solid_.CreateVector(&target_));
  PetscCall(solid_.SetConstrained(target_, g));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::SetPrescribedDisplacement(PrescribedDisplacement g) {
  PetscFunctionBeginUser;
  prescribed_fn_ = std::move(g);
  if (!target_) PetscCall(solid_.CreateVector(&target_));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::ReactionForce(Vec) {
  PetscFunctionBeginUser;
  SETERRQ(solid_.Comm(), PETSC_ERR_SUP, "this time integrator does not compute reaction forces");
}

PetscErrorCode TimeIntegrator::KeepConstrained(Vec R) const {
  PetscFunctionBeginUser;
  PetscCall(VecCopy(R, work_));
  PetscCall(VecZeroEntries(R));
  PetscCall(solid_.SetConstrained(R, work_));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::SetImplicitStiffness(Mat) {
  PetscFunctionBeginUser;
  SETERRQ(solid_.Comm(), PETSC_ERR_SUP, "this time integrator takes no implicit stiffness (use Newmark, beta > 0)");
}

PetscErrorCode TimeIntegrator::PrescribedTarget() {
  PetscFunctionBeginUser;
  if (!target_) PetscCall(solid_.CreateVector(&target_));
  if (prescribed_fn_)
    PetscCall(prescribed_fn_(time_ + p_.dt, target_));
  else if (!prescribed_set_)
    PetscCall(solid_.SetConstrained(target_, u_));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::InitialConstrainedState() {
  PetscFunctionBeginUser;
  if (prescribed_fn_) {
    PetscCall(prescribed_fn_(0.0, target_));
    PetscCall(solid_.SetConstrained(u_, target_));
  }
  if (!HasPrescribedDisplacement()) PetscCall(solid_.ZeroConstrained(v_));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::Energies(PetscReal *kinetic, PetscReal *strain) const {
  PetscFunctionBeginUser;
  PetscCall(solid_.KineticEnergy(v_, kinetic));
  PetscCall(solid_.StrainEnergy(u_, strain));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::CurrentForce(Vec F) const {
  PetscFunctionBeginUser;
  Vec ext = solid_.ExternalForce();
  // Forces added from any rank (SolidSurface::AddNodalForces) reach their owners here.
  PetscCall(VecAssemblyBegin(ext));
  PetscCall(VecAssemblyEnd(ext));
  PetscCall(VecCopy(ext, F));
  if (load_) PetscCall(VecAXPY(F, 1.0, load_));
  PetscFunctionReturn(0);
}

PetscErrorCode TimeIntegrator::ClearExternalForce() const {
  PetscFunctionBeginUser;
  PetscCall(VecZeroEntries(solid_.ExternalForce()));
  PetscFunctionReturn(0);
}

namespace {

PetscErrorCode CheckFinite(Vec u, const char *what, PetscInt step) {
  PetscReal n;
  PetscFunctionBeginUser;
  PetscCall(VecNorm(u, NORM_INFINITY, &n));
  PetscCheck(std::isfinite(n), PetscObjectComm((PetscObject)u), PETSC_ERR_FP,
             "FE %s is not finite at step %" PetscInt_FMT "; the time step is too large or the solve failed", what,
             step);
  PetscFunctionReturn(0);
}

// max |g| over the constrained dofs (collective).
PetscErrorCode ConstrainedMax(const ElasticSolid &solid, Vec g, PetscReal *gmax) {
  PetscInt rstart;
  const PetscScalar *a;
  PetscReal m = 0;
  PetscFunctionBeginUser;
  PetscCall(VecGetOwnershipRange(g, &rstart, nullptr));
  PetscCall(VecGetArrayRead(g, &a));
  for (PetscInt i : solid.ConstrainedDofs()) m = PetscMax(m, PetscAbsScalar(a[i - rstart]));
  PetscCall(VecRestoreArrayRead(g, &a));
  PetscCallMPI(MPI_Allreduce(&m, gmax, 1, MPIU_REAL, MPI_MAX, solid.Comm()));
  PetscFunctionReturn(0);
}

// Newmark, displacement form (Bathe, Finite Element Procedures, Table 9.3):
//   K_eff u_{n+1} = F_{n+1} + M (a0 u_n + a2 v_n + a3 a_n) + C (a1 u_n + a4 v_n + a5 a_n),
//   a_{n+1} = a0 (u_{n+1} - u_n) - a2 v_n - a3 a_n,  v_{n+1} = v_n + Δt [(1-γ) a_n + γ a_{n+1}],
//   a0 = 1/(βΔt²), a1 = γ/(βΔt), a2 = 1/(βΔt), a3 = 1/(2β) - 1, a4 = γ/β - 1, a5 = Δt (γ/β - 2)/2.
class NewmarkIntegrator : public TimeIntegrator {
 public:
  NewmarkIntegrator(ElasticSolid &solid, const NewmarkParameters &p, Vec load) : TimeIntegrator(solid, p, load) {}
  ~NewmarkIntegrator() override {
    (void)KSPDestroy(&ksp_);
    (void)MatDestroy(&Keff_);
    (void)MatDestroy(&D_);
    (void)VecDestroy(&rhs_);
    (void)VecDestroy(&uold_);
  }

  PetscErrorCode Setup() {
    const PetscReal b = p_.beta, g = p_.gamma, dt = p_.dt;
    PetscFunctionBeginUser;
    c_[0] = 1 / (b * dt * dt);
    c_[1] = g / (b * dt);
    c_[2] = 1 / (b * dt);
    c_[3] = 1 / (2 * b) - 1;
    c_[4] = g / b - 1;
    c_[5] = dt * (g / b - 2) / 2;
    // K_eff = (1 + a1 b) K + (a0 + a1 a) M with C = a M + b K: once, for every step.
    PetscCall(MatDuplicate(solid_.Stiffness(), MAT_COPY_VALUES, &Keff_));
    PetscCall(AssembleOperator());
    PetscCall(solid_.CreateSolver(Keff_, 1e-10, "fem_", &ksp_, true));
    // An iterative solve starts from u_n (close to u_{n+1}); a direct one (preonly) takes none.
    PetscBool direct;
    PetscCall(PetscObjectTypeCompare((PetscObject)ksp_, KSPPREONLY, &direct));
    if (!direct) PetscCall(KSPSetInitialGuessNonzero(ksp_, PETSC_TRUE));
    PetscCall(solid_.CreateVector(&rhs_));
    PetscCall(solid_.CreateVector(&uold_));
    PetscFunctionReturn(0);
  }

  PetscErrorCode Initialize(Vec u0, Vec v0) override {
    Mat Mc;
    KSP mksp;
    PC pc;
    KSPConvergedReason reason;
    PetscFunctionBeginUser;
    PetscCall(StateVectors(u0, v0));
    PetscCall(InitialConstrainedState());
    PetscReal umax;
    PetscCall(ConstrainedMax(solid_, u_, &umax));
    lift_ = HasPrescribedDisplacement() || umax > 0;
    // a(0) = M⁻¹ (F - C v - K u) on the free dofs (consistent mass: CG + Jacobi converges in a few
    // dozen iterations, the mass matrix being well conditioned).
    PetscCall(CurrentForce(rhs_));
    PetscCall(MatMult(solid_.Stiffness(), u_, work_));
    PetscCall(VecAXPY(rhs_, -1.0, work_));
    PetscCall(AddDampingForce(v_, -1.0, rhs_));
    PetscCall(solid_.ZeroConstrained(rhs_));
    PetscCall(MatDuplicate(solid_.Mass(), MAT_COPY_VALUES, &Mc));
    PetscCall(solid_.ConstrainOperator(Mc));
    PetscCall(KSPCreate(solid_.Comm(), &mksp));
    PetscCall(KSPSetOptionsPrefix(mksp, "fem_mass_"));
    PetscCall(KSPSetOperators(mksp, Mc, Mc));
    PetscCall(KSPSetType(mksp, KSPCG));
    PetscCall(KSPGetPC(mksp, &pc));
    PetscCall(PCSetType(pc, PCJACOBI));
    PetscCall(KSPSetTolerances(mksp, 1e-13, 0.0, PETSC_DEFAULT, 2000));
    PetscCall(KSPSetFromOptions(mksp));
    PetscCall(KSPSolve(mksp, rhs_, a_));
    PetscCall(KSPGetConvergedReason(mksp, &reason));
    PetscCheck(reason > 0, solid_.Comm(), PETSC_ERR_NOT_CONVERGED,
               "initial acceleration solve (M a = F - K u) did not converge: %s", KSPConvergedReasons[reason]);
    PetscCall(KSPDestroy(&mksp));
    PetscCall(MatDestroy(&Mc));
    PetscCall(ClearExternalForce());
    PetscFunctionReturn(0);
  }

  PetscErrorCode SetImplicitStiffness(Mat D) override {
    PetscFunctionBeginUser;
    if (!D) {
      PetscCall(MatDestroy(&D_));
    } else if (!D_) {
      PetscCall(MatDuplicate(D, MAT_COPY_VALUES, &D_));
    } else {
      PetscCall(MatCopy(D, D_, SAME_NONZERO_PATTERN));
    }
    PetscCall(AssembleOperator());
    // Same pattern: the factorisation's symbolic part is kept, the numeric one redone.
    PetscCall(KSPSetOperators(ksp_, Keff_, Keff_));
    PetscFunctionReturn(0);
  }

  PetscErrorCode Step() override {
    KSPConvergedReason reason;
    PetscFunctionBeginUser;
    PetscCall(CurrentForce(rhs_));
    if (D_) PetscCall(MatMultAdd(D_, u_, rhs_, rhs_));  // the implicit spring's D u_n
    // M (a0 u + a2 v + a3 a)
    PetscCall(VecAXPBYPCZ(work_, c_[0], c_[2], 0.0, u_, v_));
    PetscCall(VecAXPY(work_, c_[3], a_));
    PetscCall(MatMultAdd(solid_.Mass(), work_, rhs_, rhs_));
    // C (a1 u + a4 v + a5 a)
    if (p_.rayleigh_mass != 0 || p_.rayleigh_stiffness != 0) {
      PetscCall(VecAXPBYPCZ(work_, c_[1], c_[4], 0.0, u_, v_));
      PetscCall(VecAXPY(work_, c_[5], a_));
      PetscCall(AddDampingForce(work_, 1.0, rhs_));
    }
    // Lifting of u_c = g(t_{n+1}): rhs -= K_eff g_c (g_c: g on the constrained dofs, 0 elsewhere;
    // K_eff unconstrained, applied as (1 + a1 b) K + (a0 + a1 a) M), then rhs_c = g. Skipped while
    // the constrained dofs hold an initial displacement of zero (clamps): the lift vanishes.
    PetscCall(PrescribedTarget());
    lift_ = lift_ || HasPrescribedDisplacement();
    if (lift_) {
      PetscCall(VecZeroEntries(work_));
      PetscCall(solid_.SetConstrained(work_, target_));
      PetscCall(MatMult(solid_.Stiffness(), work_, work2_));
      PetscCall(VecAXPY(rhs_, -(1 + c_[1] * p_.rayleigh_stiffness), work2_));
      PetscCall(MatMult(solid_.Mass(), work_, work2_));
      PetscCall(VecAXPY(rhs_, -(c_[0] + c_[1] * p_.rayleigh_mass), work2_));
      if (D_) {
        PetscCall(MatMult(D_, work_, work2_));
        PetscCall(VecAXPY(rhs_, -1.0, work2_));
      }
    }
    PetscCall(solid_.SetConstrained(rhs_, target_));
    PetscCall(VecCopy(u_, uold_));
    PetscCall(KSPSolve(ksp_, rhs_, u_));
    PetscCall(KSPGetConvergedReason(ksp_, &reason));
    PetscCheck(reason > 0, solid_.Comm(), PETSC_ERR_NOT_CONVERGED,
               "Newmark step %" PetscInt_FMT " solve did not converge: %s", steps_ + 1, KSPConvergedReasons[reason]);
    // The unit rows give u_c = g up to the solver tolerance; exactly g, so that a_c below is not
    // a0 (= 1/(βΔt²)) times the solver's residual.
    PetscCall(solid_.SetConstrained(u_, target_));
    // a_{n+1} into work_, then v and a (on every dof: at the constrained ones these are the
    // prescribed motion's Newmark velocity and acceleration, zero for a fixed one).
    PetscCall(VecWAXPY(work_, -1.0, uold_, u_));
    PetscCall(VecScale(work_, c_[0]));
    PetscCall(VecAXPBYPCZ(work_, -c_[2], -c_[3], 1.0, v_, a_));
    PetscCall(VecAXPBYPCZ(v_, p_.dt * (1 - p_.gamma), p_.dt * p_.gamma, 1.0, a_, work_));
    PetscCall(VecCopy(work_, a_));
    PetscCall(ClearExternalForce());
    ++steps_;
    time_ += p_.dt;
    if (steps_ % 100 == 0) PetscCall(CheckFinite(u_, "displacement", steps_));
    PetscFunctionReturn(0);
  }

  PetscErrorCode ReactionForce(Vec R) override {
    PetscFunctionBeginUser;
    PetscCall(MatMult(solid_.Mass(), a_, R));
    PetscCall(MatMultAdd(solid_.Stiffness(), u_, R, R));
    PetscCall(AddDampingForce(v_, 1.0, R));
    if (load_) PetscCall(VecAXPY(R, -1.0, load_));
    PetscCall(KeepConstrained(R));
    PetscFunctionReturn(0);
  }

 private:
  // Keff_ := (1 + a1 b) K + (a0 + a1 a) M (+ D), constrained.
  PetscErrorCode AssembleOperator() {
    PetscFunctionBeginUser;
    PetscCall(MatCopy(solid_.Stiffness(), Keff_, SAME_NONZERO_PATTERN));
    PetscCall(MatScale(Keff_, 1 + c_[1] * p_.rayleigh_stiffness));
    PetscCall(MatAXPY(Keff_, c_[0] + c_[1] * p_.rayleigh_mass, solid_.Mass(), SAME_NONZERO_PATTERN));
    if (D_) PetscCall(MatAXPY(Keff_, 1.0, D_, SUBSET_NONZERO_PATTERN));
    PetscCall(solid_.ConstrainOperator(Keff_));
    PetscFunctionReturn(0);
  }

  // out += s C x, C = a M + b K.
  PetscErrorCode AddDampingForce(Vec x, PetscReal s, Vec out) {
    PetscFunctionBeginUser;
    if (p_.rayleigh_mass != 0) {
      PetscCall(MatMult(solid_.Mass(), x, work2_));
      PetscCall(VecAXPY(out, s * p_.rayleigh_mass, work2_));
    }
    if (p_.rayleigh_stiffness != 0) {
      PetscCall(MatMult(solid_.Stiffness(), x, work2_));
      PetscCall(VecAXPY(out, s * p_.rayleigh_stiffness, work2_));
    }
    PetscFunctionReturn(0);
  }

  PetscReal c_[6] = {0, 0, 0, 0, 0, 0};
  Mat Keff_ = nullptr, D_ = nullptr;
  KSP ksp_ = nullptr;
  Vec rhs_ = nullptr, uold_ = nullptr;
  bool lift_ = false;  // a prescribed or a non-zero held displacement: lift every step
};

// Central difference (β = 0) with the lumped mass M_L and Rayleigh damping a M_L + b K:
//   u_{n+1} = u_n + Δt v_n + ½Δt² a_n,  ṽ = v_n + (1-γ)Δt a_n,
//   (1 + γΔt a) M_L a_{n+1} = F_{n+1} - K (u_{n+1} + b ṽ) - a M_L ṽ,  v_{n+1} = ṽ + γΔt a_{n+1}.
// The mass term is implicit (diagonal); the stiffness term takes the predicted velocity ṽ, so that
// one product with K serves both, and lowers the critical step to (2/ω)(√(1+ξ²) - ξ), ξ = bω/2
// (γ = ½; Belytschko, Liu & Moran, Nonlinear Finite Elements, §6.2).
class CentralDifferenceIntegrator : public TimeIntegrator {
 public:
  CentralDifferenceIntegrator(ElasticSolid &solid, const NewmarkParameters &p, Vec load)
      : TimeIntegrator(solid, p, load) {}
  ~CentralDifferenceIntegrator() override {
    (void)VecDestroy(&inv_mass_);
    (void)VecDestroy(&aux_);
    (void)product_.Release();
    (void)MatDestroy(&K_);
  }

  PetscErrorCode Setup(PetscReal dt_crit) {
    PetscFunctionBeginUser;
    dt_crit_ = dt_crit;
    // The step's one product with K, in the format that makes it cheapest: symmetric 3x3 blocks
    // (SBAIJ) hold a sixth of AIJ's index data and half its values (-fem_explicit_mat_type). On one
    // rank the product is the step's own loop over SBAIJ's arrays, the update fused into it
    // (fem/upper_block_product.h: the same sums, 3.4x faster than MatMult here); -fem_explicit_fused
    // false keeps PETSc's MatMult and a separate pass (the same numbers).
    char type[64] = MATSBAIJ;
    PetscBool fused = PETSC_TRUE, simd = PETSC_TRUE;
    PetscCall(PetscOptionsGetString(nullptr, nullptr, "-fem_explicit_mat_type", type, sizeof(type), nullptr));
    PetscCall(PetscOptionsGetBool(nullptr, nullptr, "-fem_explicit_fused", &fused, nullptr));
    PetscCall(PetscOptionsGetBool(nullptr, nullptr, "-fem_explicit_simd", &simd, nullptr));
    PetscCall(MatConvert(solid_.Stiffness(), type, MAT_INITIAL_MATRIX, &K_));
    if (fused) PetscCall(product_.Setup(K_, simd, &fused_));
    PetscCall(solid_.CreateVector(&inv_mass_));
    PetscCall(VecCopy(solid_.LumpedMass(), inv_mass_));
    PetscCall(VecReciprocal(inv_mass_));
    PetscCall(solid_.ZeroConstrained(inv_mass_));
    PetscFunctionReturn(0);
  }

  PetscErrorCode Initialize(Vec u0, Vec v0) override {
    PetscFunctionBeginUser;
    PetscCall(StateVectors(u0, v0));
    if (!aux_) PetscCall(solid_.CreateVector(&aux_));
    PetscCall(InitialConstrainedState());
    PetscCall(Accelerations(v_, false));
    PetscFunctionReturn(0);
  }

  PetscErrorCode Step() override {
    PetscFunctionBeginUser;
    PetscCall(PrescribedTarget());
    PetscCall(Predict());
    PetscCall(Accelerations(v_, true));
    ++steps_;
    time_ += p_.dt;
    // Instability grows geometrically: watch the energy every 20 steps.
    if (steps_ % 20 == 0) PetscCall(WatchEnergy());
    PetscFunctionReturn(0);
  }

 private:
  // One pass over the arrays: u_{n+1} = u_n + Δt v_n + ½Δt² a_n and ṽ = v_n + (1-γ)Δt a_n (into v_).
  // Constrained dofs first take the acceleration over the step that brings u_n to g(t_{n+1}),
  // a_c = 2 (g - u_n - Δt v_n) / Δt² (zero for a held displacement at rest); the lumped mass does
  // not couple it to the free dofs, which see g through K u only. Then u_c := g exactly.
  PetscErrorCode Predict() {
    const PetscReal dt = p_.dt, half = 0.5 * dt * dt, c = (1 - p_.gamma) * dt;
    PetscInt rstart, n;
    PetscScalar *u, *v, *a;
    const PetscScalar *g;
    PetscFunctionBeginUser;
    PetscCall(VecGetOwnershipRange(u_, &rstart, nullptr));
    PetscCall(VecGetLocalSize(u_, &n));
    PetscCall(VecGetArray(u_, &u));
    PetscCall(VecGetArray(v_, &v));
    PetscCall(VecGetArray(a_, &a));
    PetscCall(VecGetArrayRead(target_, &g));
    const auto &con = solid_.ConstrainedDofs();
    acon_.resize(con.size());
    for (size_t k = 0; k < con.size(); ++k) {
      const PetscInt j = con[k] - rstart;
      a[j] = 2 * (g[j] - u[j] - dt * v[j]) / (dt * dt);
      acon_[k] = a[j];
    }
    for (PetscInt i = 0; i < n; ++i) {
      u[i] = dt * v[i] + half * a[i] + u[i];
      v[i] += c * a[i];
    }
    for (PetscInt i : con) u[i - rstart] = g[i - rstart];  // exactly g, not g up to rounding
    PetscCall(VecRestoreArrayRead(target_, &g));
    PetscCall(VecRestoreArray(a_, &a));
    PetscCall(VecRestoreArray(v_, &v));
    PetscCall(VecRestoreArray(u_, &u));
    PetscFunctionReturn(0);
  }

  // The arrays of the step's update (Accelerations); Get/Restore them around it.
  struct StepArrays {
    PetscScalar *a = nullptr, *f = nullptr, *v = nullptr, *ku = nullptr;
    const PetscScalar *load = nullptr, *ml = nullptr, *im = nullptr;
  };
  PetscErrorCode GetStepArrays(Vec vtilde, StepArrays *s) {
    PetscFunctionBeginUser;
    PetscCall(VecGetArray(a_, &s->a));
    PetscCall(VecGetArray(solid_.ExternalForce(), &s->f));
    PetscCall(VecGetArray(vtilde, &s->v));
    PetscCall(VecGetArray(aux_, &s->ku));
    if (load_) PetscCall(VecGetArrayRead(load_, &s->load));
    PetscCall(VecGetArrayRead(solid_.LumpedMass(), &s->ml));
    PetscCall(VecGetArrayRead(inv_mass_, &s->im));
    PetscFunctionReturn(0);
  }
  PetscErrorCode RestoreStepArrays(Vec vtilde, StepArrays *s) {
    PetscFunctionBeginUser;
    PetscCall(VecRestoreArrayRead(inv_mass_, &s->im));
    PetscCall(VecRestoreArrayRead(solid_.LumpedMass(), &s->ml));
    if (load_) PetscCall(VecRestoreArrayRead(load_, &s->load));
    PetscCall(VecRestoreArray(aux_, &s->ku));
    PetscCall(VecRestoreArray(vtilde, &s->v));
    PetscCall(VecRestoreArray(solid_.ExternalForce(), &s->f));
    PetscCall(VecRestoreArray(a_, &s->a));
    PetscFunctionReturn(0);
  }

  // a = (F - K (u + b ṽ) - a_R M_L ṽ) / ((1 + γΔt a_R) M_L) on the free dofs, the step's a_c on the
  // constrained ones; with `correct`, v := ṽ + γΔt a. One product with K and one pass over the
  // arrays (fused into the product on one rank), which also clears the external force for the next
  // step.
  PetscErrorCode Accelerations(Vec vtilde, bool correct) {
    const PetscReal ar = p_.rayleigh_mass, scale = 1.0 / (1 + p_.gamma * p_.dt * ar), gdt = p_.gamma * p_.dt;
    Vec ext = solid_.ExternalForce(), x = u_;
    PetscInt rstart, n;
    StepArrays s;
    PetscFunctionBeginUser;
    // Forces added from any rank (SolidSurface::AddNodalForces) reach their owners here.
    PetscCall(VecAssemblyBegin(ext));
    PetscCall(VecAssemblyEnd(ext));
    if (p_.rayleigh_stiffness != 0) {
      PetscCall(VecWAXPY(work2_, p_.rayleigh_stiffness, vtilde, u_));  // u + b ṽ: one product with K
      x = work2_;
    }
    if (!fused_) PetscCall(MatMult(K_, x, aux_));
    PetscCall(VecGetOwnershipRange(a_, &rstart, nullptr));
    PetscCall(VecGetLocalSize(a_, &n));
    PetscCall(GetStepArrays(vtilde, &s));
    auto update = [&](PetscInt i) {
      PetscScalar r = (s.load ? s.f[i] + s.load[i] : s.f[i]) - s.ku[i];
      if (ar != 0) r += -ar * (s.ml[i] * s.v[i]);
      s.a[i] = r * s.im[i] * scale;  // zero on the constrained dofs (im = 0 there)
      s.f[i] = 0;
      if (correct) s.v[i] += gdt * s.a[i];
    };
    if (fused_) {
      const PetscScalar *xa;
      PetscCall(VecGetArrayRead(x, &xa));
      product_.Apply(xa, s.ku, [&](PetscInt b) {
        update(3 * b);
        update(3 * b + 1);
        update(3 * b + 2);
      });
      PetscCall(VecRestoreArrayRead(x, &xa));
    } else {
      for (PetscInt i = 0; i < n; ++i) update(i);
    }
    // Constrained dofs: the step's acceleration carries over (zero before the first step).
    const auto &con = solid_.ConstrainedDofs();
    for (size_t k = 0; k < acon_.size(); ++k) {
      const PetscInt j = con[k] - rstart;
      s.a[j] = acon_[k];
      if (correct) s.v[j] += gdt * s.a[j];
    }
    PetscCall(RestoreStepArrays(vtilde, &s));
    PetscFunctionReturn(0);
  }

  // The energy ½vᵀM_L v + ½uᵀKu must not grow 100-fold in 20 steps. K u_{n+1} is the step's own
  // product when b = 0 (aux_); with the lumped mass, the kinetic part needs no product.
  PetscErrorCode WatchEnergy() {
    PetscReal ek = 0, es;
    PetscInt n;
    const PetscScalar *v, *ml;
    PetscScalar d;
    PetscFunctionBeginUser;
    PetscCall(CheckFinite(u_, "displacement", steps_));
    PetscCall(VecGetLocalSize(v_, &n));
    PetscCall(VecGetArrayRead(v_, &v));
    PetscCall(VecGetArrayRead(solid_.LumpedMass(), &ml));
    for (PetscInt i = 0; i < n; ++i) ek += PetscRealPart(ml[i] * v[i] * v[i]);
    PetscCall(VecRestoreArrayRead(solid_.LumpedMass(), &ml));
    PetscCall(VecRestoreArrayRead(v_, &v));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ek, 1, MPIU_REAL, MPIU_SUM, solid_.Comm()));
    if (p_.rayleigh_stiffness != 0) PetscCall(MatMult(K_, u_, aux_));
    PetscCall(VecDot(u_, aux_, &d));
    es = 0.5 * PetscRealPart(d);
    const PetscReal e = 0.5 * ek + es;
    PetscCheck(!(emax_ > 0 && e > 100 * emax_), solid_.Comm(), PETSC_ERR_FP,
               "central difference unstable at step %" PetscInt_FMT
               ": the energy grew %.3g-fold in 20 steps "
               "(dt = %g s, estimated critical dt = %g s); reduce the time step or use -newmark_beta 0.25",
               steps_, (double)(e / emax_), (double)p_.dt, (double)dt_crit_);
    emax_ = PetscMax(emax_, e);
    PetscFunctionReturn(0);
  }

 public:
  // R = M_L a + a_R M_L v + K (u + b v) - F at the constrained dofs.
  PetscErrorCode ReactionForce(Vec R) override {
    PetscFunctionBeginUser;
    PetscCall(VecPointwiseMult(R, solid_.LumpedMass(), a_));
    if (p_.rayleigh_mass != 0) {
      PetscCall(VecPointwiseMult(work2_, solid_.LumpedMass(), v_));
      PetscCall(VecAXPY(R, p_.rayleigh_mass, work2_));
    }
    PetscCall(VecWAXPY(work2_, p_.rayleigh_stiffness, v_, u_));
    PetscCall(MatMultAdd(solid_.Stiffness(), work2_, R, R));
    if (load_) PetscCall(VecAXPY(R, -1.0, load_));
    PetscCall(KeepConstrained(R));
    PetscFunctionReturn(0);
  }

 private:
  std::vector<PetscScalar> acon_;  // constrained accelerations of the current step
  Vec inv_mass_ = nullptr, aux_ = nullptr;
  Mat K_ = nullptr;            // the stiffness in the step's format
  UpperBlockProduct product_;  // K_'s product fused with the update (one rank, SBAIJ)
  bool fused_ = false;
  PetscReal dt_crit_ = 0, emax_ = 0;
};

}  // namespace

PetscErrorCode RandomFreeStart(const ElasticSolid &solid, unsigned long seed, Vec x) {
  PetscRandom rnd;
  PetscFunctionBeginUser;
  PetscCall(PetscRandomCreate(solid.Comm(), &rnd));
  PetscCall(PetscRandomSetSeed(rnd, seed));
  PetscCall(PetscRandomSeed(rnd));
  PetscCall(VecSetRandom(x, rnd));
  PetscCall(PetscRandomDestroy(&rnd));
  PetscCall(solid.ZeroConstrained(x));
  PetscCall(VecNormalize(x, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode EstimateMaxFrequency(const ElasticSolid &solid, PetscReal *omega_max) {
  Vec x, y, isqrt;
  PetscReal lambda = 0;
  bool cached;
  PetscFunctionBeginUser;
  PetscCall(solid.CachedMaxFrequency(omega_max, &cached));
  if (cached) PetscFunctionReturn(0);
  PetscCall(solid.CreateVector(&x));
  PetscCall(solid.CreateVector(&y));
  PetscCall(solid.CreateVector(&isqrt));
  PetscCall(VecCopy(solid.LumpedMass(), isqrt));
  PetscCall(VecSqrtAbs(isqrt));
  PetscCall(VecReciprocal(isqrt));
  PetscCall(RandomFreeStart(solid, 20260101, x));
  for (int it = 0; it < 500; ++it) {
    PetscCall(VecPointwiseMult(y, x, isqrt));
    PetscCall(MatMult(solid.Stiffness(), y, x));
    PetscCall(VecPointwiseMult(x, x, isqrt));
    PetscCall(solid.ZeroConstrained(x));
    PetscReal nrm;
    PetscCall(VecNorm(x, NORM_2, &nrm));
    // With x_k normalised, ‖S x_k‖ → λ_max from below for symmetric positive S.
    const PetscReal next = nrm;
    PetscCall(VecScale(x, 1.0 / nrm));
    const bool done = it > 20 && std::abs(next - lambda) < 1e-7 * next;
    lambda = next;
    if (done) break;
  }
  *omega_max = std::sqrt(lambda);
  PetscCall(solid.SetCachedMaxFrequency(*omega_max));
  PetscCall(VecDestroy(&x));
  PetscCall(VecDestroy(&y));
  PetscCall(VecDestroy(&isqrt));
  PetscFunctionReturn(0);
}

PetscReal CentralDifferenceCriticalStep(PetscReal omega_max, PetscReal b) {
  const PetscReal xi = 0.5 * b * omega_max;
  return 2.0 / omega_max * (std::sqrt(1 + xi * xi) - xi);
}

// Unconditional stability needs 2β ≥ γ ≥ ½ (docs/references.md, Solid); below it the highest mesh
// modes grow unless ω_max Δt ≤ Ω_crit = 1/√(γ/2 − β) (undamped; docs/references.md, Studies).
static PetscErrorCode CheckConditionalNewmark(const ElasticSolid &solid, const NewmarkParameters &p) {
  MPI_Comm comm = solid.Comm();
  PetscFunctionBeginUser;
  const double limit = 1.0 / std::sqrt(p.gamma / 2 - p.beta);
  PetscCheck(p.allow_conditional, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Newmark beta = %g < gamma/2 = %g is only conditionally stable (omega_max dt <= 1/sqrt(gamma/2 - beta) "
             "= %g); use beta >= (gamma + 1/2)^2/4 = %g, or -newmark_allow_conditional to run it",
             (double)p.beta, (double)(p.gamma / 2), limit, (double)((p.gamma + 0.5) * (p.gamma + 0.5) / 4));
  PetscReal omega;  // of the consistent mass, which the implicit step uses
  PetscCall(EstimateMaxFrequencyConsistent(solid, &omega));
  PetscCall(PetscPrintf(comm,
                        "FE Newmark beta = %g < gamma/2 (conditionally stable): omega_max dt = %g, limit "
                        "1/sqrt(gamma/2 - beta) = %g (critical dt = %g s)\n",
                        (double)p.beta, (double)(omega * p.dt), limit, (double)(limit / omega)));
  if (omega * p.dt > limit)
    PetscCall(PetscPrintf(comm, "WARNING: the FE step is beyond the conditional stability limit: expect growth\n"));
  PetscFunctionReturn(0);
}

PetscErrorCode CreateIntegrator(ElasticSolid &solid, const NewmarkParameters &p, Vec load,
                                std::unique_ptr<TimeIntegrator> *integrator) {
  MPI_Comm comm = solid.Comm();
  PetscFunctionBeginUser;
  PetscCheck(p.dt > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "time step dt = %g must be positive", (double)p.dt);
  PetscCheck(p.gamma >= 0.5, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Newmark gamma = %g < 1/2 amplifies every mode (unstable); use gamma >= 0.5", (double)p.gamma);
  if (p.beta > 0) {
    if (2 * p.beta < p.gamma) PetscCall(CheckConditionalNewmark(solid, p));
    auto nm = std::make_unique<NewmarkIntegrator>(solid, p, load);
    PetscCall(nm->Setup());
    *integrator = std::move(nm);
    PetscFunctionReturn(0);
  }
  PetscCheck(p.rayleigh_stiffness >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "stiffness-proportional damping b = %g < 0 amplifies every mode; use b >= 0",
             (double)p.rayleigh_stiffness);
  PetscReal omega;
  PetscCall(EstimateMaxFrequency(solid, &omega));
  // Central difference: stable for Δt ω_max < 2 (undamped), lowered by stiffness damping; γ > ½
  // lowers the limit further.
  const PetscReal dt_crit = CentralDifferenceCriticalStep(omega, p.rayleigh_stiffness);
  PetscCall(PetscPrintf(comm, "FE central difference: estimated omega_max = %g rad/s, critical dt = %g s, dt = %g s\n",
                        (double)omega, (double)dt_crit, (double)p.dt));
  PetscCheck(p.dt < dt_crit, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "central difference (beta = 0) with dt = %g s is beyond its critical time step %g s ((2/omega_max) "
             "(sqrt(1 + xi^2) - xi), omega_max = %g rad/s, xi = b omega_max / 2 = %g); it would blow up. Use dt < %g "
             "s, less stiffness damping or an implicit Newmark (beta = 0.25)",
             (double)p.dt, (double)dt_crit, (double)omega, (double)(0.5 * p.rayleigh_stiffness * omega),
             (double)dt_crit);
  auto cd = std::make_unique<CentralDifferenceIntegrator>(solid, p, load);
  PetscCall(cd->Setup(dt_crit));
  *integrator = std::move(cd);
  PetscFunctionReturn(0);
}

}  // namespace lbfe::fem
