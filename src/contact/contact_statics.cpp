#include "contact/contact_statics.h"

#include <cmath>
#include <vector>

namespace lbfe::contact {

PetscErrorCode ReadStaticsOptions(OptionsBlock &opts, StaticsParameters *p) {
  PetscBool monitor = p->monitor ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(opts.Real("-contact_statics_rtol",
                      "static contact solve: converged when the update is below this "
                      "fraction of the displacement",
                      &p->rtol, 0, 1, true));
  PetscCall(opts.Int("-contact_statics_max_it", "static contact solve: iteration limit", &p->max_iterations, 1));
  PetscCall(opts.Int("-contact_statics_anderson", "static contact solve: Anderson mixing depth (0: none)",
                     &p->anderson_depth, 0, 50));
  PetscCall(opts.Int("-contact_statics_refresh", "static contact solve: iterations between tangent refreshes",
                     &p->refresh_interval, 1));
  PetscCall(opts.Int("-contact_statics_newton_it",
                     "static contact solve: the first iterations that refresh the tangent every time",
                     &p->newton_iterations, 0));
  PetscCall(opts.Real("-contact_statics_tangent_scale", "static contact solve: the spring D over the lumped tangent",
                      &p->tangent_scale, 0, 100));
  PetscCall(opts.Bool("-contact_statics_monitor", "print every iteration of the static contact solve", &monitor));
  p->monitor = monitor;
  PetscFunctionReturn(0);
}

ContactStatics::~ContactStatics() {
  (void)KSPDestroy(&ksp_);
  (void)MatDestroy(&A_);
  (void)MatDestroy(&Ac_);
  for (Vec *v : {&fc_, &rhs_, &lift_, &work_, &G_, &f_, &Gprev_, &fprev_}) (void)VecDestroy(v);
  ClearHistory();
}

PetscErrorCode ContactStatics::Setup(fem::ElasticSolid &solid, fem::SolidSurface &surface, SolidContact &contact,
                                     const StaticsParameters &p) {
  PetscFunctionBeginUser;
  solid_ = &solid;
  surface_ = &surface;
  contact_ = &contact;
  p_ = p;
  for (Vec *v : {&fc_, &rhs_, &lift_, &work_}) PetscCall(solid.CreateVector(v));
  PetscFunctionReturn(0);
}

// K + s D at the contact state of u, its lifting vector A u_c and its constrained factorisation.
// The pattern never changes (the tangent's blocks are the stiffness's diagonal blocks), so after
// the first time only the numerical factorisation is redone (MUMPS Cholesky: PETSc's own AIJ
// Cholesky took 0.75 s a factorisation on a 6k-dof Hertz mesh).
PetscErrorCode ContactStatics::Factor(Vec u) {
  PetscFunctionBeginUser;
  if (!A_) {
    PetscCall(MatDuplicate(solid_->Stiffness(), MAT_COPY_VALUES, &A_));
    PetscCall(MatDuplicate(solid_->Stiffness(), MAT_COPY_VALUES, &Ac_));
  } else {
    PetscCall(MatCopy(solid_->Stiffness(), A_, SAME_NONZERO_PATTERN));
  }
  PetscCall(contact_->AddTangent(A_, p_.tangent_scale));
  // A small multiple of K's diagonal keeps K + D non-singular while a body is held by contact
  // alone (its rigid mode); it does not move the fixed point.
  PetscCall(MatGetDiagonal(solid_->Stiffness(), work_));
  PetscCall(VecScale(work_, p_.regularisation));
  PetscCall(MatDiagonalSet(A_, work_, ADD_VALUES));
  PetscCall(VecZeroEntries(work_));
  PetscCall(solid_->SetConstrained(work_, u));
  PetscCall(MatMult(A_, work_, lift_));
  PetscCall(MatCopy(A_, Ac_, SAME_NONZERO_PATTERN));
  PetscCall(solid_->ConstrainOperator(Ac_));
  if (!ksp_) {
    PC pc;
    PetscCall(KSPCreate(solid_->Comm(), &ksp_));
    PetscCall(KSPSetOptionsPrefix(ksp_, "contact_statics_"));
    PetscCall(KSPSetType(ksp_, KSPPREONLY));
    PetscCall(KSPGetPC(ksp_, &pc));
    PetscCall(PCSetType(pc, PCCHOLESKY));
    PetscCall(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
    PetscCall(KSPSetFromOptions(ksp_));
  }
  PetscCall(MatSetOption(Ac_, MAT_SPD, PETSC_TRUE));
  PetscCall(KSPSetOperators(ksp_, Ac_, Ac_));
  PetscFunctionReturn(0);
}

PetscErrorCode ContactStatics::Residual(Vec F, Vec u, Vec fc, PetscReal *r) {
  PetscReal nr, nf, nF;
  PetscFunctionBeginUser;
  PetscCall(MatMult(solid_->Stiffness(), u, work_));
  PetscCall(VecAXPY(work_, -1.0, F));
  PetscCall(VecAXPY(work_, -1.0, fc));
  PetscCall(solid_->ZeroConstrained(work_));
  PetscCall(VecNorm(work_, NORM_2, &nr));
  PetscCall(VecNorm(fc, NORM_2, &nf));
  PetscCall(VecNorm(F, NORM_2, &nF));
  *r = nr / PetscMax(PetscMax(nf, nF), PETSC_SMALL);
  PetscFunctionReturn(0);
}

// G(u) = (K + D)^-1 (F + F_c(u) + D u - A u_c), the prescribed values on constrained dofs.
PetscErrorCode ContactStatics::Map(Vec F, Vec u, Vec G) {
  KSPConvergedReason reason;
  PetscFunctionBeginUser;
  PetscCall(MatMult(A_, u, rhs_));  // D u = A u - K u
  PetscCall(MatMult(solid_->Stiffness(), u, work_));
  PetscCall(VecAXPY(rhs_, -1.0, work_));
  PetscCall(VecAXPBYPCZ(rhs_, 1.0, 1.0, 1.0, F, fc_));
  PetscCall(VecAXPY(rhs_, -1.0, lift_));
  PetscCall(solid_->SetConstrained(rhs_, u));
  PetscCall(KSPSolve(ksp_, rhs_, G));
  PetscCall(KSPGetConvergedReason(ksp_, &reason));
  PetscCheck(reason > 0, solid_->Comm(), PETSC_ERR_NOT_CONVERGED, "static contact solve: the linear solve failed (%s)",
             KSPConvergedReasons[reason]);
  PetscFunctionReturn(0);
}

// Anderson mixing over the last m steps (Walker & Ni, SIAM J. Numer. Anal. 49, 2011): with
// f_k = G(u_k) - u_k, u_{k+1} = G(u_k) - sum_i gamma_i dG_i, gamma minimising |f_k - sum gamma_i df_i|.
// The splitting alone contracts slowly where the lumped tangent over-stiffens a mode (two bodies
// in contact moving together); the mixing removes those few slow modes.
PetscErrorCode ContactStatics::Mix(Vec G, Vec f, Vec u) {
  PetscFunctionBeginUser;
  const PetscInt m = static_cast<PetscInt>(dG_.size());
  PetscCall(VecCopy(G, u));
  if (m == 0) PetscFunctionReturn(0);
  std::vector<PetscScalar> H(m * m), b(m);
  for (PetscInt i = 0; i < m; ++i) {
    PetscCall(VecMDot(df_[i], m, df_.data(), &H[i * m]));
    PetscCall(VecDot(f, df_[i], &b[i]));
  }
  double trace = 0;
  for (PetscInt i = 0; i < m; ++i) trace += PetscRealPart(H[i * m + i]);
  for (PetscInt i = 0; i < m; ++i) H[i * m + i] += 1e-10 * trace / m;
  // Gaussian elimination with partial pivoting on the small normal equations.
  std::vector<PetscScalar> g(b);
  for (PetscInt c = 0; c < m; ++c) {
    PetscInt piv = c;
    for (PetscInt r = c + 1; r < m; ++r)
      if (std::abs(H[r * m + c]) > std::abs(H[piv * m + c])) piv = r;
    for (PetscInt k = 0; k < m; ++k) std::swap(H[c * m + k], H[piv * m + k]);
    std::swap(g[c], g[piv]);
    for (PetscInt r = c + 1; r < m; ++r) {
      const PetscScalar l = H[r * m + c] / H[c * m + c];
      for (PetscInt k = c; k < m; ++k) H[r * m + k] -= l * H[c * m + k];
      g[r] -= l * g[c];
    }
  }
  for (PetscInt c = m - 1; c >= 0; --c) {
    for (PetscInt k = c + 1; k < m; ++k) g[c] -= H[c * m + k] * g[k];
    g[c] /= H[c * m + c];
  }
  for (PetscInt i = 0; i < m; ++i) PetscCall(VecAXPY(u, -g[i], dG_[i]));
  PetscFunctionReturn(0);
}

void ContactStatics::ClearHistory() {
  for (Vec &v : dG_) (void)VecDestroy(&v);
  for (Vec &v : df_) (void)VecDestroy(&v);
  dG_.clear();
  df_.clear();
  have_previous_ = false;
}

PetscErrorCode ContactStatics::Solve(Vec F, Vec u, StaticsReport *report) {
  PetscFunctionBeginUser;
  *report = StaticsReport{};
  auto evaluate = [&](Vec x) -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscCall(surface_->Update(x, nullptr));
    PetscCall(VecZeroEntries(fc_));
    PetscCall(contact_->Apply(fc_, false));
    PetscFunctionReturn(0);
  };
  if (!G_) {
    for (Vec *v : {&G_, &f_, &Gprev_, &fprev_}) PetscCall(solid_->CreateVector(v));
  }
  ClearHistory();
  PetscCall(evaluate(u));
  for (PetscInt it = 0; it < p_.max_iterations; ++it) {
    if (it < p_.newton_iterations || it % p_.refresh_interval == 0) {
      PetscCall(Factor(u));
      ++report->factorizations;
      ClearHistory();  // the map changed
    }
    PetscCall(Map(F, u, G_));
    PetscCall(VecWAXPY(f_, -1.0, u, G_));
    PetscReal du, un;
    PetscCall(VecNorm(f_, NORM_INFINITY, &du));
    PetscCall(VecNorm(G_, NORM_INFINITY, &un));
    PetscCheck(std::isfinite(du), solid_->Comm(), PETSC_ERR_FP,
               "static contact solve diverged at iteration %" PetscInt_FMT
               " (non-finite displacement); the contact is too stiff for the load: lower -contact_amplitude or raise "
               "-contact_sigma",
               it + 1);
    if (have_previous_ && p_.anderson_depth > 0) {
      Vec dG, df;
      PetscCall(VecDuplicate(G_, &dG));
      PetscCall(VecDuplicate(f_, &df));
      PetscCall(VecWAXPY(dG, -1.0, Gprev_, G_));
      PetscCall(VecWAXPY(df, -1.0, fprev_, f_));
      dG_.push_back(dG);
      df_.push_back(df);
      if (static_cast<PetscInt>(dG_.size()) > p_.anderson_depth) {
        PetscCall(VecDestroy(&dG_.front()));
        PetscCall(VecDestroy(&df_.front()));
        dG_.erase(dG_.begin());
        df_.erase(df_.begin());
      }
    }
    PetscCall(VecCopy(G_, Gprev_));
    PetscCall(VecCopy(f_, fprev_));
    have_previous_ = true;
    PetscCall(Mix(G_, f_, u));
    PetscCall(evaluate(u));
    report->iterations = it + 1;
    report->change = du / PetscMax(un, PETSC_SMALL);
    if (p_.monitor)
      PetscCall(PetscPrintf(solid_->Comm(),
                            "  contact statics %3" PetscInt_FMT
                            ": change %.3e, max |u| %.4e, min gap %.4e, %" PetscInt_FMT
                            " probes in contact, max traction %.4e\n",
                            it + 1, (double)report->change, (double)un, contact_->Totals().min_gap,
                            contact_->Totals().active, contact_->Totals().max_traction));
    if (report->change <= p_.rtol) {
      report->converged = true;
      break;
    }
  }
  PetscCall(Residual(F, u, fc_, &report->residual));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::contact
