#include "contact/implicit_contact.h"

namespace lbfe::contact {

ImplicitContact::~ImplicitContact() {
  (void)MatDestroy(&D_);
}

PetscErrorCode ImplicitContact::Setup(fem::ElasticSolid &solid, fem::TimeIntegrator &integrator, SolidContact &contact,
                                      PetscInt interval, double scale) {
  PetscFunctionBeginUser;
  integrator_ = &integrator;
  contact_ = &contact;
  interval_ = interval;
  scale_ = scale;
  PetscCheck(interval >= 1, solid.Comm(), PETSC_ERR_ARG_OUTOFRANGE, "contact tangent interval %" PetscInt_FMT " < 1",
             interval);
  PetscCall(MatDuplicate(solid.Stiffness(), MAT_DO_NOT_COPY_VALUES, &D_));
  PetscFunctionReturn(0);
}

PetscErrorCode ImplicitContact::NeedsRefresh(bool *refresh) {
  PetscFunctionBeginUser;
  const auto &k = contact_->Result().stiffness;
  int local = used_.size() != k.size();
  double now_sum = 0, used_sum = 0;
  for (size_t i = 0; i < k.size() && !local; ++i) {
    const double tr = k[i][0] + k[i][1] + k[i][2];
    now_sum += tr;
    used_sum += used_[i];
    if (tr > 0.75 * scale_ * used_[i] + 1e-300) local = 1;
  }
  if (!local && now_sum < 0.25 * used_sum) local = 1;
  int any = 0;
  PetscCallMPI(MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_LOR, PetscObjectComm((PetscObject)D_)));
  *refresh = any;
  PetscFunctionReturn(0);
}

PetscErrorCode ImplicitContact::BeforeStep() {
  PetscFunctionBeginUser;
  PetscCall(contact_->Apply());
  if (calls_++ % interval_ != 0) PetscFunctionReturn(0);
  bool refresh = true;
  if (refreshes_ > 0) PetscCall(NeedsRefresh(&refresh));
  if (!refresh) PetscFunctionReturn(0);
  const auto &k = contact_->Result().stiffness;
  used_.resize(k.size());
  for (size_t i = 0; i < k.size(); ++i) used_[i] = k[i][0] + k[i][1] + k[i][2];
  PetscCall(MatZeroEntries(D_));
  PetscCall(contact_->AddTangent(D_, scale_));
  PetscCall(integrator_->SetImplicitStiffness(D_));
  ++refreshes_;
  PetscFunctionReturn(0);
}

}  // namespace lbfe::contact
