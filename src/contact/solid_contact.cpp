#include "contact/solid_contact.h"

#include <algorithm>
#include <cmath>

namespace lbfe::contact {

SolidContact::~SolidContact() {
  (void)VecScatterDestroy(&to_all_);
  (void)VecDestroy(&all_u_);
  (void)VecDestroy(&all_v_);
}

PetscErrorCode SolidContact::Setup(fem::SolidSurface &surface, const ContactSetup &setup,
                                   std::function<bool(PetscInt)> takes_part) {
  PetscFunctionBeginUser;
  surface_ = &surface;
  takes_part_ = std::move(takes_part);
  comm_ = surface.Comm();
  PetscCallMPI(MPI_Comm_rank(comm_, &rank_));
  PetscCall(contact_.Setup(comm_, setup));
  PetscCall(GatherTopology());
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

// The whole surface once (SolidSurface::GatherAll): triangles, bodies, flags, reference positions,
// and where each rank's surface vertices go in it (for Gather).
PetscErrorCode SolidContact::GatherTopology() {
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCall(surface_->GatherAll(&snapshot_));
  const size_t nv = snapshot_.vertices.size(), nt = snapshot_.triangles.size();
  auto index_of = [&](PetscInt g) {
    return static_cast<PetscInt>(std::lower_bound(snapshot_.vertices.begin(), snapshot_.vertices.end(), g) -
                                 snapshot_.vertices.begin());
  };
  geometry_.x.resize(nv);
  geometry_.v.resize(nv);
  geometry_.tri.resize(nt);
  geometry_.body.resize(nt);
  geometry_.probe.resize(nt);
  geometry_.target.resize(nt);
  vertex_body_.assign(nv, 0);
  for (size_t t = 0; t < nt; ++t) {
    const auto &st = snapshot_.triangles[t];
    for (int k = 0; k < 3; ++k) geometry_.tri[t][k] = index_of(st.v[k]);
    geometry_.body[t] = st.body;
    for (int k = 0; k < 3; ++k) vertex_body_[geometry_.tri[t][k]] = st.body;
    nbodies_ = std::max(nbodies_, st.body + 1);
    const bool part = !takes_part_ || takes_part_(st.face_tag);
    geometry_.target[t] = part;
    geometry_.probe[t] = part && st.owner == rank_;
  }
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  const std::vector<PetscInt> &mine = surface_->Vertices();
  const PetscMPIInt n = static_cast<PetscMPIInt>(mine.size());
  std::vector<PetscMPIInt> nverts(size);
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, nverts.data(), 1, MPI_INT, comm_));
  std::vector<PetscMPIInt> vdispls(size, 0);
  for (int r = 1; r < size; ++r) vdispls[r] = vdispls[r - 1] + nverts[r - 1];
  std::vector<PetscInt> ids(vdispls[size - 1] + nverts[size - 1]);
  PetscCallMPI(MPI_Allgatherv(mine.data(), n, MPIU_INT, ids.data(), nverts.data(), vdispls.data(), MPIU_INT, comm_));
  gathered_index_.resize(ids.size());
  for (size_t j = 0; j < ids.size(); ++j) gathered_index_[j] = index_of(ids[j]);
  counts_.resize(size);
  displs_.resize(size);
  for (int r = 0; r < size; ++r) counts_[r] = 6 * nverts[r], displs_[r] = 6 * vdispls[r];
  send_.resize(6 * mine.size());
  received_.resize(6 * ids.size());
  PetscFunctionReturn(0);
}

// Every rank's surface displacements and velocities (as of the surface's last Update) into the
// whole surface's positions X + u and velocities: one collective of 6 values per vertex.
PetscErrorCode SolidContact::Gather() {
  PetscFunctionBeginUser;
  const std::vector<double> &u = surface_->Displacements(), &v = surface_->Velocities();
  for (size_t i = 0; i < surface_->Vertices().size(); ++i)
    for (int a = 0; a < 3; ++a) {
      send_[6 * i + a] = u[3 * i + a];
      send_[6 * i + 3 + a] = v[3 * i + a];
    }
  if (counts_.size() == 1) {
    received_ = send_;
  } else {
    PetscCallMPI(MPI_Allgatherv(send_.data(), (PetscMPIInt)send_.size(), MPI_DOUBLE, received_.data(), counts_.data(),
                                displs_.data(), MPI_DOUBLE, comm_));
  }
  for (size_t j = 0; j < gathered_index_.size(); ++j) {
    const PetscInt i = gathered_index_[j];
    for (int a = 0; a < 3; ++a) {
      geometry_.x[i][a] = snapshot_.X[3 * i + a] + received_[6 * j + a];
      geometry_.v[i][a] = received_[6 * j + 3 + a];
    }
  }
  PetscFunctionReturn(0);
}

// The whole surface's positions X + u and velocities v from vectors of the solid's layout (one
// scatter each to every rank, of the contact surface's vertices only).
PetscErrorCode SolidContact::GatherFrom(Vec u, Vec v) {
  PetscFunctionBeginUser;
  const size_t nv = snapshot_.vertices.size();
  if (!to_all_) {
    IS from;
    PetscCall(ISCreateBlock(PETSC_COMM_SELF, 3, (PetscInt)nv, snapshot_.vertices.data(), PETSC_COPY_VALUES, &from));
    PetscCall(VecCreateSeq(PETSC_COMM_SELF, 3 * (PetscInt)nv, &all_u_));
    PetscCall(VecDuplicate(all_u_, &all_v_));
    PetscCall(VecScatterCreate(u, from, all_u_, nullptr, &to_all_));
    PetscCall(ISDestroy(&from));
  }
  PetscCall(VecScatterBegin(to_all_, u, all_u_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(to_all_, u, all_u_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterBegin(to_all_, v, all_v_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(to_all_, v, all_v_, INSERT_VALUES, SCATTER_FORWARD));
  const PetscScalar *pu, *pv;
  PetscCall(VecGetArrayRead(all_u_, &pu));
  PetscCall(VecGetArrayRead(all_v_, &pv));
  for (size_t i = 0; i < nv; ++i)
    for (int a = 0; a < 3; ++a) {
      geometry_.x[i][a] = snapshot_.X[3 * i + a] + PetscRealPart(pu[3 * i + a]);
      geometry_.v[i][a] = PetscRealPart(pv[3 * i + a]);
    }
  PetscCall(VecRestoreArrayRead(all_u_, &pu));
  PetscCall(VecRestoreArrayRead(all_v_, &pv));
  PetscFunctionReturn(0);
}

PetscErrorCode SolidContact::Apply(Vec force, bool to_solid) {
  const double t0 = MPI_Wtime();
  PetscFunctionBeginUser;
  PetscCall(Gather());
  PetscCall(Evaluate(force, to_solid, true));
  seconds_ += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode SolidContact::ApplyAt(Vec u, Vec v, bool tangent, Vec force, bool to_solid) {
  const double t0 = MPI_Wtime();
  PetscFunctionBeginUser;
  PetscCall(GatherFrom(u, v));
  PetscCall(Evaluate(force, to_solid, tangent));
  seconds_ += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

// The forces at the gathered geometry, into the solid (and `force`), and their totals.
PetscErrorCode SolidContact::Evaluate(Vec force, bool to_solid, bool tangent) {
  PetscFunctionBeginUser;
  PetscCall(contact_.Evaluate(geometry_, &result_, tangent));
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
    PetscCall(VecSetValuesBlocked(force, (PetscInt)ids_.size(), ids_.data(), forces_.data(), ADD_VALUES));
    PetscCall(VecAssemblyBegin(force));
    PetscCall(VecAssemblyEnd(force));
  }
  PetscCall(SumTotals());
  PetscFunctionReturn(0);
}

// Plane and body forces, smallest gap, largest traction and probe counts over all ranks (one
// reduction of each kind).
PetscErrorCode SolidContact::SumTotals() {
  PetscFunctionBeginUser;
  const size_t np = result_.plane_force.size();
  PetscInt nb = nbodies_;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &nb, 1, MPIU_INT, MPI_MAX, comm_));
  sums_.assign(3 * (np + nb), 0.0);
  for (size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) sums_[3 * p + a] = result_.plane_force[p][a];
  for (size_t i = 0; i < result_.force.size(); ++i)
    for (int a = 0; a < 3; ++a) sums_[3 * (np + vertex_body_[i]) + a] += result_.force[i][a];
  if (!sums_.empty())
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, sums_.data(), (int)sums_.size(), MPI_DOUBLE, MPI_SUM, comm_));
  totals_.plane_force.assign(np, Vec3{0, 0, 0});
  for (size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) totals_.plane_force[p][a] = sums_[3 * p + a];
  totals_.body_force.assign(nb, Vec3{0, 0, 0});
  for (PetscInt b = 0; b < nb; ++b)
    for (int a = 0; a < 3; ++a) totals_.body_force[b][a] = sums_[3 * (np + b) + a];
  double mm[2] = {result_.min_gap, -result_.max_traction};
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, mm, 2, MPI_DOUBLE, MPI_MIN, comm_));
  totals_.min_gap = mm[0];
  totals_.max_traction = -mm[1];
  PetscInt counts[2] = {result_.active, result_.probes};
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPIU_INT, MPI_SUM, comm_));
  totals_.active = counts[0];
  totals_.probes = counts[1];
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
