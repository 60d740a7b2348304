#include "contact/contact_statics.h"

namespace lbfe::contact {

ContactStatics::~ContactStatics() {
  (void)KSPDestroy(&ksp_);
  (void)MatDestroy(&A_);
  (void)MatDestroy(&Ac_);
  for (Vec *v : {&fc_, &rhs_, &lift_, &work_, &next_}) (void)VecDestroy(v);
}

PetscErrorCode ContactStatics::Setup(fem::ElasticSolid &solid, fem::SolidSurface &surface, SolidContact &contact,
                                     const StaticsParameters &p) {
  PetscFunctionBeginUser;
  solid_ = &solid;
  surface_ = &surface;
  contact_ = &contact;
  p_ = p;
  for (Vec *v : {&fc_, &rhs_, &lift_, &work_, &next_}) PetscCall(solid.CreateVector(v));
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
  ++factorizations_;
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

PetscErrorCode ContactStatics::Solve(Vec F, Vec u, StaticsReport *report) {
  KSPConvergedReason reason;
  PetscFunctionBeginUser;
  *report = StaticsReport{};
  auto evaluate = [&](Vec x) -> PetscErrorCode {
    PetscFunctionBeginUser;
    PetscCall(surface_->Update(x, nullptr));
    PetscCall(VecZeroEntries(fc_));
    PetscCall(contact_->Apply(fc_, false));
    PetscFunctionReturn(0);
  };
  PetscCall(evaluate(u));
  for (PetscInt it = 0; it < p_.max_iterations; ++it) {
    if (it < p_.newton_iterations || it % p_.refresh_interval == 0) {
      PetscCall(Factor(u));
      ++report->factorizations;
    }
    // rhs = F + F_c(u_k) + D u_k - A u_c  (D u_k = A u_k - K u_k), the prescribed values on
    // constrained rows.
    PetscCall(MatMult(A_, u, rhs_));
    PetscCall(MatMult(solid_->Stiffness(), u, work_));
    PetscCall(VecAXPY(rhs_, -1.0, work_));
    PetscCall(VecAXPBYPCZ(rhs_, 1.0, 1.0, 1.0, F, fc_));
    PetscCall(VecAXPY(rhs_, -1.0, lift_));
    PetscCall(solid_->SetConstrained(rhs_, u));
    PetscCall(KSPSolve(ksp_, rhs_, next_));
    PetscCall(KSPGetConvergedReason(ksp_, &reason));
    PetscCheck(reason > 0, solid_->Comm(), PETSC_ERR_NOT_CONVERGED, "static contact solve: the linear solve failed (%s)",
               KSPConvergedReasons[reason]);
    PetscReal du, un;
    PetscCall(VecAXPY(u, -1.0, next_));
    PetscCall(VecNorm(u, NORM_INFINITY, &du));
    PetscCall(VecCopy(next_, u));
    PetscCall(VecNorm(u, NORM_INFINITY, &un));
    PetscCheck(std::isfinite(du), solid_->Comm(), PETSC_ERR_FP,
               "static contact solve diverged at iteration %" PetscInt_FMT
               " (non-finite displacement); the contact is too stiff for the load: lower -contact_amplitude or raise "
               "-contact_sigma",
               it + 1);
    PetscCall(evaluate(u));
    report->iterations = it + 1;
    report->change = du / PetscMax(un, PETSC_SMALL);
    if (p_.monitor)
      PetscCall(PetscPrintf(solid_->Comm(),
                            "  contact statics %3" PetscInt_FMT ": change %.3e, max |u| %.4e, min gap %.4e, %" PetscInt_FMT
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
