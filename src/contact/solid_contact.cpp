#include "contact/solid_contact.h"

#include <algorithm>
#include <cmath>

namespace lbfe::contact {

PetscErrorCode SolidContact::Setup(fem::SolidSurface &surface, const ContactSetup &setup,
                                   std::function<bool(PetscInt)> takes_part) {
  PetscFunctionBeginUser;
  surface_ = &surface;
  takes_part_ = std::move(takes_part);
  comm_ = surface.Comm();
  PetscCallMPI(MPI_Comm_rank(comm_, &rank_));
  PetscCall(contact_.Setup(comm_, setup));
  PetscCall(Gather());
  // Curvature of the reference surface (small strain: it changes little).
  ContactGeometry reference = geometry_;
  for (size_t i = 0; i < snapshot_.vertices.size(); ++i)
    for (int a = 0; a < 3; ++a) reference.x[i][a] = snapshot_.X[3 * i + a];
  // Only contact triangles shape the curvature.
  ContactGeometry part = reference;
  part.tri.clear();
  for (size_t t = 0; t < reference.tri.size(); ++t)
    if (reference.target[t]) part.tri.push_back(reference.tri[t]);
  geometry_.curvature = MeanCurvature(part);
  max_curvature_ = 0;
  for (double h : geometry_.curvature) max_curvature_ = std::max(max_curvature_, h);
  PetscFunctionReturn(0);
}

PetscErrorCode SolidContact::Gather() {
  PetscFunctionBeginUser;
  PetscCall(surface_->GatherAll(&snapshot_));
  const size_t nv = snapshot_.vertices.size();
  geometry_.x.resize(nv);
  geometry_.v.resize(nv);
  for (size_t i = 0; i < nv; ++i)
    for (int a = 0; a < 3; ++a) {
      geometry_.x[i][a] = snapshot_.X[3 * i + a] + snapshot_.u[3 * i + a];
      geometry_.v[i][a] = snapshot_.v[3 * i + a];
    }
  const size_t nt = snapshot_.triangles.size();
  if (geometry_.tri.size() != nt) {
    geometry_.tri.resize(nt);
    geometry_.body.resize(nt);
    geometry_.probe.resize(nt);
    geometry_.target.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
      const auto &st = snapshot_.triangles[t];
      for (int k = 0; k < 3; ++k) {
        auto it = std::lower_bound(snapshot_.vertices.begin(), snapshot_.vertices.end(), st.v[k]);
        geometry_.tri[t][k] = static_cast<PetscInt>(it - snapshot_.vertices.begin());
      }
      geometry_.body[t] = st.body;
      if (vertex_body_.size() != nv) vertex_body_.assign(nv, 0);
      for (int k = 0; k < 3; ++k) vertex_body_[geometry_.tri[t][k]] = st.body;
      nbodies_ = std::max(nbodies_, st.body + 1);
      const bool part = !takes_part_ || takes_part_(st.face_tag);
      geometry_.target[t] = part;
      geometry_.probe[t] = part && st.owner == rank_;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SolidContact::Apply(Vec force, bool to_solid) {
  const double t0 = MPI_Wtime();
  PetscFunctionBeginUser;
  PetscCall(Gather());
  PetscCall(contact_.Evaluate(geometry_, &result_, true));
  ids_.clear();
  forces_.clear();
  for (size_t i = 0; i < result_.force.size(); ++i) {
    const Vec3 &f = result_.force[i];
    if (f[0] == 0 && f[1] == 0 && f[2] == 0) continue;
    ids_.push_back(snapshot_.vertices[i]);
    forces_.insert(forces_.end(), f.begin(), f.end());
  }
  if (to_solid) PetscCall(surface_->AddNodalForces(ids_, forces_));
  if (force) {
    std::vector<PetscScalar> vals(forces_.begin(), forces_.end());
    PetscCall(VecSetValuesBlocked(force, (PetscInt)ids_.size(), ids_.data(), vals.data(), ADD_VALUES));
    PetscCall(VecAssemblyBegin(force));
    PetscCall(VecAssemblyEnd(force));
  }
  const size_t np = result_.plane_force.size();
  totals_.plane_force.assign(np, Vec3{0, 0, 0});
  std::vector<double> sums(3 * np);
  for (size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) sums[3 * p + a] = result_.plane_force[p][a];
  if (np) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums.data(), (int)sums.size(), MPI_DOUBLE, MPI_SUM, comm_));
  for (size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) totals_.plane_force[p][a] = sums[3 * p + a];
  std::vector<double> bf(3 * nbodies_, 0.0);
  for (size_t i = 0; i < result_.force.size(); ++i)
    for (int a = 0; a < 3; ++a) bf[3 * vertex_body_[i] + a] += result_.force[i][a];
  PetscInt nb = nbodies_;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &nb, 1, MPIU_INT, MPI_MAX, comm_));
  bf.resize(3 * nb, 0.0);
  if (nb) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, bf.data(), (int)bf.size(), MPI_DOUBLE, MPI_SUM, comm_));
  totals_.body_force.assign(nb, Vec3{0, 0, 0});
  for (PetscInt b = 0; b < nb; ++b)
    for (int a = 0; a < 3; ++a) totals_.body_force[b][a] = bf[3 * b + a];
  double mm[2] = {result_.min_gap, -result_.max_traction};
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, mm, 2, MPI_DOUBLE, MPI_MIN, comm_));
  totals_.min_gap = mm[0];
  totals_.max_traction = -mm[1];
  PetscInt counts[2] = {result_.active, result_.probes};
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPIU_INT, MPI_SUM, comm_));
  totals_.active = counts[0];
  totals_.probes = counts[1];
  seconds_ += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode SolidContact::AddTangent(Mat A, double scale) const {
  PetscFunctionBeginUser;
  for (size_t i = 0; i < result_.stiffness.size(); ++i) {
    const auto &k = result_.stiffness[i];
    if (k[0] == 0 && k[1] == 0 && k[2] == 0) continue;
    const PetscInt g = snapshot_.vertices[i];
    const PetscInt idx[3] = {3 * g, 3 * g + 1, 3 * g + 2};
    PetscScalar block[9] = {k[0], k[3], k[5], k[3], k[1], k[4], k[5], k[4], k[2]};
    for (auto &b : block) b *= scale;
    PetscCall(MatSetValues(A, 3, idx, 3, idx, block, ADD_VALUES));
  }
  PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(0);
}

PetscErrorCode SolidContact::MinMassPerArea(Vec lumped_mass, double *mass_per_area) const {
  const size_t nv = snapshot_.vertices.size();
  std::vector<PetscInt> dofs(nv);
  Vec local;
  VecScatter sc;
  IS from;
  PetscFunctionBeginUser;
  for (size_t i = 0; i < nv; ++i) dofs[i] = 3 * snapshot_.vertices[i];
  PetscCall(ISCreateGeneral(PETSC_COMM_SELF, (PetscInt)nv, dofs.data(), PETSC_COPY_VALUES, &from));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, (PetscInt)nv, &local));
  PetscCall(VecScatterCreate(lumped_mass, from, local, nullptr, &sc));
  PetscCall(VecScatterBegin(sc, lumped_mass, local, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, lumped_mass, local, INSERT_VALUES, SCATTER_FORWARD));
  std::vector<double> area(nv, 0);
  for (size_t t = 0; t < geometry_.tri.size(); ++t) {
    if (!geometry_.target[t]) continue;
    const auto &v = geometry_.tri[t];
    Vec3 e1, e2;
    for (int a = 0; a < 3; ++a) {
      e1[a] = geometry_.x[v[1]][a] - geometry_.x[v[0]][a];
      e2[a] = geometry_.x[v[2]][a] - geometry_.x[v[0]][a];
    }
    const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                 cz = e1[0] * e2[1] - e1[1] * e2[0];
    const double a = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    for (int k = 0; k < 3; ++k) area[v[k]] += a / 3;
  }
  const PetscScalar *m;
  double best = PETSC_MAX_REAL;
  PetscCall(VecGetArrayRead(local, &m));
  for (size_t i = 0; i < nv; ++i)
    if (area[i] > 0) best = std::min(best, PetscRealPart(m[i]) / area[i]);
  PetscCall(VecRestoreArrayRead(local, &m));
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(VecDestroy(&local));
  PetscCall(ISDestroy(&from));
  *mass_per_area = best;
  PetscFunctionReturn(0);
}

}  // namespace lbfe::contact
