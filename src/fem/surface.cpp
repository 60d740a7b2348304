#include "fem/surface.h"

#include <petscdmplex.h>
#include <petscsf.h>

#include <algorithm>
#include <map>

#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "fem/newmark.h"

namespace lbfe::fem {

SolidSurface::~SolidSurface() {
  (void)VecScatterDestroy(&gather_);
  (void)VecDestroy(&local_);
}

PetscErrorCode SolidSurface::Build(ElasticSolid &solid) {
  DM dm = solid.Dm();
  DMLabel facesets;
  PetscInt cstart, cend, vstart, vend;
  PetscMPIInt rank;
  std::map<PetscInt, PetscInt> point_of;  // global vertex id -> local DMPlex point
  PetscFunctionBeginUser;
  comm_ = solid.Comm();
  solid_ = &solid;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  PetscCall(DMPlexGetHeightStratum(dm, 0, &cstart, &cend));
  PetscCall(DMPlexGetDepthStratum(dm, 0, &vstart, &vend));
  PetscCall(DMGetLabel(dm, kFaceSets, &facesets));
  // True boundary faces: one cell over all ranks. A face on a partition interface has one local
  // cell on each side, so sum the local support sizes over the point SF (leaves into roots, then
  // back), which DMPlexMarkBoundaryFaces in 3.18 does not do for the owning side.
  PetscInt pstart, pend, fstart, fend;
  PetscSF sf;
  PetscCall(DMPlexGetChart(dm, &pstart, &pend));
  PetscCall(DMPlexGetHeightStratum(dm, 1, &fstart, &fend));
  std::vector<PetscInt> local(pend - pstart, 0), total;
  for (PetscInt f = fstart; f < fend; ++f) PetscCall(DMPlexGetSupportSize(dm, f, &local[f - pstart]));
  total = local;
  PetscCall(DMGetPointSF(dm, &sf));
  PetscCall(PetscSFReduceBegin(sf, MPIU_INT, local.data(), total.data(), MPI_SUM));
  PetscCall(PetscSFReduceEnd(sf, MPIU_INT, local.data(), total.data(), MPI_SUM));
  std::vector<PetscInt> shared(total);
  PetscCall(PetscSFBcastBegin(sf, MPIU_INT, total.data(), shared.data(), MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(sf, MPIU_INT, total.data(), shared.data(), MPI_REPLACE));
  std::vector<PetscInt> boundary_faces;
  for (PetscInt f = fstart; f < fend; ++f)
    if (shared[f - pstart] == 1 && local[f - pstart] == 1) boundary_faces.push_back(f);
  const PetscInt nf = (PetscInt)boundary_faces.size();
  const PetscInt *faces = boundary_faces.data();
  triangles_.clear();
  for (PetscInt i = 0; i < nf; ++i) {
    const PetscInt f = faces[i];
    const PetscInt *support;
    PetscInt ns, *closure = nullptr, ncl, fv[3], k = 0, opposite = -1;
    PetscCall(DMPlexGetSupportSize(dm, f, &ns));
    PetscCheck(ns == 1, PETSC_COMM_SELF, PETSC_ERR_PLIB, "boundary face %" PetscInt_FMT " has %" PetscInt_FMT " cells",
               f, ns);
    PetscCall(DMPlexGetSupport(dm, f, &support));
    PetscCall(DMPlexGetTransitiveClosure(dm, f, PETSC_TRUE, &ncl, &closure));
    for (PetscInt j = 0; j < ncl; ++j)
      if (closure[2 * j] >= vstart && closure[2 * j] < vend && k < 3) fv[k++] = closure[2 * j];
    PetscCall(DMPlexRestoreTransitiveClosure(dm, f, PETSC_TRUE, &ncl, &closure));
    PetscCall(DMPlexGetTransitiveClosure(dm, support[0], PETSC_TRUE, &ncl, &closure));
    for (PetscInt j = 0; j < ncl; ++j) {
      const PetscInt p = closure[2 * j];
      if (p >= vstart && p < vend && p != fv[0] && p != fv[1] && p != fv[2]) opposite = p;
    }
    PetscCall(DMPlexRestoreTransitiveClosure(dm, support[0], PETSC_TRUE, &ncl, &closure));
    // Outward: the normal points away from the tet's fourth vertex.
    PetscReal x[4][3];
    for (int a = 0; a < 3; ++a) PetscCall(solid.VertexPosition(fv[a], x[a]));
    PetscCall(solid.VertexPosition(opposite, x[3]));
    PetscReal e1[3], e2[3], e3[3];
    for (int d = 0; d < 3; ++d) {
      e1[d] = x[1][d] - x[0][d];
      e2[d] = x[2][d] - x[0][d];
      e3[d] = x[3][d] - x[0][d];
    }
    const PetscReal n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
    if (n[0] * e3[0] + n[1] * e3[1] + n[2] * e3[2] > 0) std::swap(fv[1], fv[2]);
    SurfaceTriangle t;
    for (int a = 0; a < 3; ++a) {
      PetscCall(solid.VertexIds(fv[a], &t.v[a], nullptr));
      point_of[t.v[a]] = fv[a];
    }
    t.body = solid.CellBody(support[0] - cstart);
    t.face_tag = -1;
    if (facesets) PetscCall(DMLabelGetValue(facesets, f, &t.face_tag));
    t.owner = rank;
    if (solid.Order() == 2)
      PetscCall(AddSubTriangles(solid, f, fv, t, &point_of));
    else
      triangles_.push_back(t);
  }
  // Vertices used by this rank's triangles (std::map: sorted by global id), and the scatter of
  // their 3 dofs from the global solution layout.
  vertices_.clear();
  X_.clear();
  std::vector<PetscInt> dofs;
  for (const auto &[g, p] : point_of) {
    PetscReal x[3];
    PetscCall(solid.VertexPosition(p, x));
    vertices_.push_back(g);
    X_.insert(X_.end(), x, x + 3);
    for (int d = 0; d < 3; ++d) dofs.push_back(3 * g + d);
  }
  u_.assign(X_.size(), 0.0);
  v_.assign(X_.size(), 0.0);
  // On one rank every dof is owned: Update copies through the index list (the scatter's PetscSF
  // packing cost more than the copy itself in the demo's profile).
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  direct_.clear();
  if (size == 1) direct_ = dofs;
  IS from;
  PetscCall(ISCreateGeneral(PETSC_COMM_SELF, (PetscInt)dofs.size(), dofs.data(), PETSC_COPY_VALUES, &from));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, (PetscInt)dofs.size(), &local_));
  PetscCall(VecScatterCreate(solid.Coordinates(), from, local_, nullptr, &gather_));
  PetscCall(ISDestroy(&from));
  PetscFunctionReturn(0);
}

PetscErrorCode SolidSurface::AddSubTriangles(ElasticSolid &solid, PetscInt face, const PetscInt fv[3],
                                             const SurfaceTriangle &t, std::map<PetscInt, PetscInt> *point_of) {
  PetscInt e[3], mid[3];  // mid[k]: node id of the midpoint of corners k and k+1 (mod 3)
  PetscFunctionBeginUser;
  PetscCall(solid.FaceEdges(face, e));
  for (int k = 0; k < 3; ++k) {
    const PetscInt *cone;
    PetscCall(DMPlexGetCone(solid.Dm(), e[k], &cone));
    for (int a = 0; a < 3; ++a) {
      const PetscInt b = (a + 1) % 3;
      if ((cone[0] == fv[a] && cone[1] == fv[b]) || (cone[0] == fv[b] && cone[1] == fv[a])) {
        PetscCall(solid.VertexIds(e[k], &mid[a], nullptr));
        (*point_of)[mid[a]] = e[k];
      }
    }
  }
  // Corners 0, 1, 2 and midpoints m01, m12, m20: three corner triangles and the middle one, all
  // oriented like the face.
  const PetscInt c0 = t.v[0], c1 = t.v[1], c2 = t.v[2];
  const std::array<std::array<PetscInt, 3>, 4> sub = {
      {{c0, mid[0], mid[2]}, {mid[0], c1, mid[1]}, {mid[2], mid[1], c2}, {mid[0], mid[1], mid[2]}}};
  for (const auto &v : sub) {
    SurfaceTriangle s = t;
    s.v = v;
    triangles_.push_back(s);
  }
  PetscFunctionReturn(0);
}

PetscInt SolidSurface::LocalIndex(PetscInt g) const {
  auto it = std::lower_bound(vertices_.begin(), vertices_.end(), g);
  return it != vertices_.end() && *it == g ? (PetscInt)(it - vertices_.begin()) : -1;
}

PetscErrorCode SolidSurface::Update(const TimeIntegrator &integrator) {
  PetscFunctionBeginUser;
  PetscCall(Update(integrator.Displacement(), integrator.Velocity()));
  PetscFunctionReturn(0);
}

PetscErrorCode SolidSurface::Update(Vec u, Vec v) {
  PetscFunctionBeginUser;
  PetscCheck(gather_, comm_, PETSC_ERR_ORDER, "SolidSurface::Update before Build");
  const Vec src[2] = {u, v};
  std::vector<double> *dst[2] = {&u_, &v_};
  if (!v) std::fill(v_.begin(), v_.end(), 0.0);
  for (int k = 0; k < (v ? 2 : 1); ++k) {
    const PetscScalar *a;
    if (!direct_.empty()) {
      PetscInt rstart;
      PetscCall(VecGetOwnershipRange(src[k], &rstart, nullptr));
      PetscCall(VecGetArrayRead(src[k], &a));
      double *out = dst[k]->data();
      for (size_t i = 0; i < direct_.size(); ++i) out[i] = PetscRealPart(a[direct_[i] - rstart]);
      PetscCall(VecRestoreArrayRead(src[k], &a));
      continue;
    }
    PetscCall(VecScatterBegin(gather_, src[k], local_, INSERT_VALUES, SCATTER_FORWARD));
    PetscCall(VecScatterEnd(gather_, src[k], local_, INSERT_VALUES, SCATTER_FORWARD));
    PetscCall(VecGetArrayRead(local_, &a));
    for (size_t i = 0; i < dst[k]->size(); ++i) (*dst[k])[i] = PetscRealPart(a[i]);
    PetscCall(VecRestoreArrayRead(local_, &a));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SolidSurface::AddNodalForces(const std::vector<PetscInt> &ids, const std::vector<double> &forces) {
  PetscFunctionBeginUser;
  PetscCheck(solid_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "SolidSurface::AddNodalForces before Build");
  PetscCheck(forces.size() == 3 * ids.size(), PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "AddNodalForces: %zu force values for %zu vertices; give 3 per vertex", forces.size(), ids.size());
  const PetscInt n = solid_->NumGlobalDofs() / 3;
  for (PetscInt g : ids)
    PetscCheck(g >= 0 && g < n, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "AddNodalForces: vertex id %" PetscInt_FMT " outside 0 .. %" PetscInt_FMT, g, n - 1);
#if defined(PETSC_USE_COMPLEX) || !defined(PETSC_USE_REAL_DOUBLE)
  std::vector<PetscScalar> vals(forces.begin(), forces.end());
  PetscCall(VecSetValuesBlocked(solid_->ExternalForce(), (PetscInt)ids.size(), ids.data(), vals.data(), ADD_VALUES));
#else  // PetscScalar is double: no copy
  PetscCall(VecSetValuesBlocked(solid_->ExternalForce(), (PetscInt)ids.size(), ids.data(), forces.data(), ADD_VALUES));
#endif
  PetscFunctionReturn(0);
}

PetscErrorCode SolidSurface::GatherAll(SurfaceSnapshot *all) const {
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  // Triangles as 6 integers each, vertices as id + 9 reals (X, u, v).
  std::vector<PetscInt> tri;
  for (const auto &t : triangles_)
    tri.insert(tri.end(), {t.v[0], t.v[1], t.v[2], t.body, t.face_tag, (PetscInt)t.owner});
  std::vector<PetscInt> ids(vertices_);
  std::vector<double> val;
  for (size_t i = 0; i < vertices_.size(); ++i)
    for (const auto *arr : {&X_, &u_, &v_}) val.insert(val.end(), arr->begin() + 3 * i, arr->begin() + 3 * i + 3);
  auto gather = [&](auto &local, auto mpi_type, auto *out) -> PetscErrorCode {
    PetscMPIInt n = (PetscMPIInt)local.size();
    std::vector<PetscMPIInt> counts(size), displs(size, 0);
    PetscFunctionBeginUser;
    PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_));
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    out->resize(displs[size - 1] + counts[size - 1]);
    PetscCallMPI(MPI_Allgatherv(local.data(), n, mpi_type, out->data(), counts.data(), displs.data(), mpi_type, comm_));
    PetscFunctionReturn(0);
  };
  std::vector<PetscInt> alltri, allids;
  std::vector<double> allval;
  PetscCall(gather(tri, MPIU_INT, &alltri));
  PetscCall(gather(ids, MPIU_INT, &allids));
  PetscCall(gather(val, MPI_DOUBLE, &allval));
  all->triangles.clear();
  for (size_t i = 0; i + 5 < alltri.size(); i += 6)
    all->triangles.push_back(
        {{alltri[i], alltri[i + 1], alltri[i + 2]}, alltri[i + 3], alltri[i + 4], (PetscMPIInt)alltri[i + 5]});
  // A vertex shared by triangles of two ranks arrives twice with the same values: keep one.
  std::map<PetscInt, size_t> first;
  for (size_t i = 0; i < allids.size(); ++i) first.emplace(allids[i], i);
  all->vertices.clear();
  all->X.clear();
  all->u.clear();
  all->v.clear();
  for (const auto &[g, i] : first) {
    all->vertices.push_back(g);
    const double *p = &allval[9 * i];
    all->X.insert(all->X.end(), p, p + 3);
    all->u.insert(all->u.end(), p + 3, p + 6);
    all->v.insert(all->v.end(), p + 6, p + 9);
  }
  PetscFunctionReturn(0);
}

}  // namespace lbfe::fem
