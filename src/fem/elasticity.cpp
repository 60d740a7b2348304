#include "fem/elasticity.h"

#include <petscsf.h>

#include <cmath>
#include <set>
#include <utility>

#include "core/collective.h"
#include "fem/mesh.h"

namespace lbfe::fem {

namespace {
// -log_view events for the setup phases.
PetscLogEvent ev_tables = 0, ev_prealloc = 0, ev_assemble = 0;
PetscErrorCode RegisterEvents() {
  PetscClassId id;
  PetscFunctionBeginUser;
  if (ev_tables) PetscFunctionReturn(0);
  PetscCall(PetscClassIdRegister("lbfe FE", &id));
  PetscCall(PetscLogEventRegister("FEMeshTables", id, &ev_tables));
  PetscCall(PetscLogEventRegister("FEPreallocate", id, &ev_prealloc));
  PetscCall(PetscLogEventRegister("FEAssembleKM", id, &ev_assemble));
  PetscFunctionReturn(0);
}
}  // namespace

PetscReal VonMises(const SymTensor &s) {
  const PetscReal d0 = s[0] - s[1], d1 = s[1] - s[2], d2 = s[2] - s[0];
  return std::sqrt(0.5 * (d0 * d0 + d1 * d1 + d2 * d2) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

ElasticSolid::~ElasticSolid() {
  (void)KSPDestroy(&static_ksp_);
  (void)MatDestroy(&K_);
  (void)MatDestroy(&M_);
  (void)MatDestroy(&Kc_);
  (void)VecDestroy(&ML_);
  (void)VecDestroy(&X_);
  (void)VecDestroy(&Fext_);
  (void)VecDestroy(&mask_);
  (void)VecDestroy(&local_);
  (void)DMDestroy(&dm_);
}

PetscErrorCode ElasticSolid::Setup(DM dm, const Material &material, PetscInt order) {
  PetscSection section;
  PetscInt pstart, pend;
  PetscFunctionBeginUser;
  dm_ = dm;
  material_ = material;
  PetscCheck(order == 1 || order == 2, Comm(), PETSC_ERR_ARG_OUTOFRANGE,
             "FE order %" PetscInt_FMT " is not available: give -fem_order 1 (linear) or 2 (quadratic tetrahedra)",
             order);
  order_ = order;
  // 1. Dof layout: 3 displacement components on every vertex (P2: and every edge).
  PetscCall(DMPlexGetDepthStratum(dm_, 0, &vstart_, &vend_));
  PetscCall(DMPlexGetDepthStratum(dm_, 1, &estart_, &eend_));
  PetscCall(DMPlexGetChart(dm_, &pstart, &pend));
  PetscCall(PetscSectionCreate(PetscObjectComm((PetscObject)dm_), &section));
  PetscCall(PetscSectionSetChart(section, pstart, pend));
  for (PetscInt v = vstart_; v < vend_; ++v) PetscCall(PetscSectionSetDof(section, v, 3));
  if (order_ == 2)
    for (PetscInt e = estart_; e < eend_; ++e) PetscCall(PetscSectionSetDof(section, e, 3));
  PetscCall(PetscSectionSetUp(section));
  PetscCall(DMSetLocalSection(dm_, section));
  PetscCall(PetscSectionDestroy(&section));
  PetscCall(DMCreateLocalVector(dm_, &local_));
  if (order_ == 2 && !curved_.empty()) PetscCall(MarkCurvedEdgesP2());
  // 2. Cell tables, then the operators.
  PetscCall(RegisterEvents());
  PetscCall(PetscLogEventBegin(ev_tables, 0, 0, 0, 0));
  PetscCall(BuildTables());
  if (order_ == 2) PetscCall(AgreeOnError(Comm(), BuildNodeTablesP2()));  // a folded cell: on its rank only
  PetscCall(PetscLogEventEnd(ev_tables, 0, 0, 0, 0));
  PetscCall(Assemble());
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::VertexIds(PetscInt point, PetscInt *global, PetscInt *local_offset) const {
  PetscSection ls, gs;
  PetscInt goff;
  PetscFunctionBeginUser;
  PetscCall(DMGetLocalSection(dm_, &ls));
  PetscCall(DMGetGlobalSection(dm_, &gs));
  PetscCall(PetscSectionGetOffset(gs, point, &goff));
  // Non-owned points carry -(offset + 1) in the global section.
  *global = (goff < 0 ? -(goff + 1) : goff) / 3;
  if (local_offset) PetscCall(PetscSectionGetOffset(ls, point, local_offset));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::VertexPosition(PetscInt point, PetscReal x[3]) const {
  Vec coords;
  PetscSection cs;
  const PetscScalar *a;
  PetscInt off;
  PetscFunctionBeginUser;
  if (point >= estart_ && point < eend_ && !edge_curved_.empty() && edge_curved_[point - estart_]) {
    for (int d = 0; d < 3; ++d) x[d] = edge_pos_[3 * (point - estart_) + d];
    PetscFunctionReturn(0);
  }
  if (point >= estart_ && point < eend_) {
    // An edge: the midpoint of its two vertices.
    const PetscInt *cone;
    PetscReal x0[3], x1[3];
    PetscCall(DMPlexGetCone(dm_, point, &cone));
    PetscCall(VertexPosition(cone[0], x0));
    PetscCall(VertexPosition(cone[1], x1));
    for (int d = 0; d < 3; ++d) x[d] = 0.5 * (x0[d] + x1[d]);
    PetscFunctionReturn(0);
  }
  PetscCall(DMGetCoordinatesLocal(dm_, &coords));
  PetscCall(DMGetCoordinateSection(dm_, &cs));
  PetscCall(PetscSectionGetOffset(cs, point, &off));
  PetscCall(VecGetArrayRead(coords, &a));
  for (int d = 0; d < 3; ++d) x[d] = PetscRealPart(a[off + d]);
  PetscCall(VecRestoreArrayRead(coords, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::FaceVertices(PetscInt face, PetscInt v[3]) const {
  PetscInt *closure = nullptr, n, k = 0;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetTransitiveClosure(dm_, face, PETSC_TRUE, &n, &closure));
  for (PetscInt i = 0; i < n; ++i)
    if (closure[2 * i] >= vstart_ && closure[2 * i] < vend_ && k < 3) v[k++] = closure[2 * i];
  PetscCall(DMPlexRestoreTransitiveClosure(dm_, face, PETSC_TRUE, &n, &closure));
  PetscCheck(k == 3, PETSC_COMM_SELF, PETSC_ERR_PLIB, "face %" PetscInt_FMT " has %" PetscInt_FMT " vertices, not 3",
             face, k);
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::FaceEdges(PetscInt face, PetscInt e[3]) const {
  const PetscInt *cone;
  PetscInt n;
  PetscFunctionBeginUser;
  PetscCall(DMPlexGetConeSize(dm_, face, &n));
  PetscCheck(n == 3, PETSC_COMM_SELF, PETSC_ERR_PLIB, "face %" PetscInt_FMT " has %" PetscInt_FMT " edges, not 3", face,
             n);
  PetscCall(DMPlexGetCone(dm_, face, &cone));
  for (int k = 0; k < 3; ++k) e[k] = cone[k];
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::OwnedFaces(PetscInt face_tag, std::vector<PetscInt> *faces) const {
  DMLabel label;
  IS is = nullptr;
  PetscSF sf;
  PetscInt pstart, pend, nroots, nleaves, nf = 0;
  const PetscInt *leaves, *pts;
  PetscFunctionBeginUser;
  faces->clear();
  PetscCall(DMGetLabel(dm_, kFaceSets, &label));
  if (label) PetscCall(DMLabelGetStratumIS(label, face_tag, &is));
  if (!is) PetscFunctionReturn(0);
  // Leaves of the point SF are the points another rank owns.
  PetscCall(DMPlexGetChart(dm_, &pstart, &pend));
  std::vector<char> remote(pend - pstart, 0);
  PetscCall(DMGetPointSF(dm_, &sf));
  PetscCall(PetscSFGetGraph(sf, &nroots, &nleaves, &leaves, nullptr));
  for (PetscInt l = 0; nroots >= 0 && l < nleaves; ++l) remote[(leaves ? leaves[l] : l) - pstart] = 1;
  PetscCall(ISGetLocalSize(is, &nf));
  PetscCall(ISGetIndices(is, &pts));
  for (PetscInt f = 0; f < nf; ++f)
    if (!remote[pts[f] - pstart]) faces->push_back(pts[f]);
  PetscCall(ISRestoreIndices(is, &pts));
  PetscCall(ISDestroy(&is));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::CheckBody(PetscInt body) const {
  PetscFunctionBeginUser;
  PetscCheck(body >= 0 && body < nbodies_, Comm(), PETSC_ERR_ARG_OUTOFRANGE,
             "body %" PetscInt_FMT " does not exist: the mesh has bodies 0..%" PetscInt_FMT
             " (Cell Sets tags 1..%" PetscInt_FMT ")",
             body, nbodies_ - 1, nbodies_);
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::BodyVolume(PetscInt body, PetscReal *volume) const {
  PetscReal v = 0;
  PetscFunctionBeginUser;
  PetscCall(CheckBody(body));
  for (PetscInt c = 0; c < ncells_; ++c)
    if (cell_body_[c] == body) v += cell_volume_[c];
  PetscCallMPI(MPI_Allreduce(&v, volume, 1, MPIU_REAL, MPI_SUM, Comm()));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::AddBodyLoad(PetscInt body, const PetscReal force[3], Vec F) const {
  PetscReal volume;
  PetscFunctionBeginUser;
  PetscCall(BodyVolume(body, &volume));
  PetscCheck(volume > 0, Comm(), PETSC_ERR_ARG_WRONG, "body %" PetscInt_FMT " has no cells to load", body);
  // Uniform f = force / V_body: ∫ N_a f dV = f V_c / 4 at each vertex of each of the body's cells,
  // i.e. force times the vertex's share ρ V_c / 4 of the body's mass (P2: ∫ N_a, docs/fem.md).
  if (order_ == 2) {
    PetscCall(AddBodyForceP2(force, 1.0 / volume, body, F));
    PetscFunctionReturn(0);
  }
  for (PetscInt c = 0; c < ncells_; ++c) {
    if (cell_body_[c] != body) continue;
    PetscScalar val[12];
    const PetscReal w = cell_volume_[c] / (4.0 * volume);
    for (int a = 0; a < 4; ++a)
      for (int d = 0; d < 3; ++d) val[3 * a + d] = force[d] * w;
    PetscCall(VecSetValuesBlocked(F, 4, &cell_vertex_[4 * c], val, ADD_VALUES));
  }
  PetscCall(VecAssemblyBegin(F));
  PetscCall(VecAssemblyEnd(F));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::BodyAverage(PetscInt body, Vec u, PetscReal mean[3]) const {
  const PetscScalar *a;
  PetscReal sum[4] = {0, 0, 0, 0}, tot[4];
  PetscFunctionBeginUser;
  PetscCall(CheckBody(body));
  PetscCall(DMGlobalToLocal(dm_, u, INSERT_VALUES, local_));
  PetscCall(VecGetArrayRead(local_, &a));
  // Σ_c Σ_a (ρ V_c / 4) u_a / Σ_c ρ V_c over the body's cells (ρ cancels); P2: Σ_a ∫ N_a u_a.
  if (order_ == 2) PetscCall(BodySumP2(body, a, sum));
  for (PetscInt c = 0; c < ncells_ && order_ == 1; ++c) {
    if (cell_body_[c] != body) continue;
    const PetscReal w = cell_volume_[c] / 4.0;
    for (int k = 0; k < 4; ++k) {
      const PetscInt off = cell_offset_[4 * c + k];
      for (int d = 0; d < 3; ++d) sum[d] += w * PetscRealPart(a[off + d]);
    }
    sum[3] += cell_volume_[c];
  }
  PetscCall(VecRestoreArrayRead(local_, &a));
  PetscCallMPI(MPI_Allreduce(sum, tot, 4, MPIU_REAL, MPI_SUM, Comm()));
  PetscCheck(tot[3] > 0, Comm(), PETSC_ERR_ARG_WRONG, "body %" PetscInt_FMT " has no cells to average over", body);
  for (int d = 0; d < 3; ++d) mean[d] = tot[d] / tot[3];
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::BuildTables() {
  PetscInt cstart, cend, maxbody = -1;
  PetscSection gs;
  Vec coords;
  MPI_Comm comm = Comm();
  PetscFunctionBeginUser;
  // Collective on first use: made here, before the cell checks that may fail on some ranks only.
  PetscCall(DMGetGlobalSection(dm_, &gs));
  PetscCall(DMGetCoordinatesLocal(dm_, &coords));
  PetscCall(DMPlexGetHeightStratum(dm_, 0, &cstart, &cend));
  ncells_ = cend - cstart;
  cell_vertex_.resize(4 * ncells_);
  cell_offset_.resize(4 * ncells_);
  cell_body_.assign(ncells_, 0);
  cell_grad_.resize(12 * ncells_);
  cell_volume_.resize(ncells_);
  // A bad cell is found by the rank that holds it: not PetscCall, every rank raises it.
  PetscCall(AgreeOnError(comm, FillCellTables(cstart, &maxbody)));
  PetscCallMPI(MPI_Allreduce(&maxbody, &nbodies_, 1, MPIU_INT, MPI_MAX, comm));
  nbodies_ += 1;
  PetscFunctionReturn(0);
}

// P1 gradients: J = [X1-X0, X2-X0, X3-X0] (columns), grad N_a = row a of J^-1 (a = 1..3),
// grad N_0 = -(sum of the others); volume |det J| / 6. False when det J = 0.
static bool P1Gradients(const PetscReal X[4][3], PetscReal g[12], PetscReal *volume) {
  PetscReal J[3][3], Ji[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J[i][j] = X[j + 1][i] - X[0][i];
  const PetscReal det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                        J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                        J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
  if (!(std::abs(det) > 0)) return false;
  Ji[0][0] = (J[1][1] * J[2][2] - J[1][2] * J[2][1]) / det;
  Ji[0][1] = (J[0][2] * J[2][1] - J[0][1] * J[2][2]) / det;
  Ji[0][2] = (J[0][1] * J[1][2] - J[0][2] * J[1][1]) / det;
  Ji[1][0] = (J[1][2] * J[2][0] - J[1][0] * J[2][2]) / det;
  Ji[1][1] = (J[0][0] * J[2][2] - J[0][2] * J[2][0]) / det;
  Ji[1][2] = (J[0][2] * J[1][0] - J[0][0] * J[1][2]) / det;
  Ji[2][0] = (J[1][0] * J[2][1] - J[1][1] * J[2][0]) / det;
  Ji[2][1] = (J[0][1] * J[2][0] - J[0][0] * J[2][1]) / det;
  Ji[2][2] = (J[0][0] * J[1][1] - J[0][1] * J[1][0]) / det;
  for (int d = 0; d < 3; ++d) {
    g[d] = -(Ji[0][d] + Ji[1][d] + Ji[2][d]);
    for (int a = 1; a < 4; ++a) g[3 * a + d] = Ji[a - 1][d];
  }
  *volume = std::abs(det) / 6.0;
  return true;
}

PetscErrorCode ElasticSolid::FillCellTables(PetscInt cstart, PetscInt *maxbody) {
  DMLabel cellsets;
  PetscFunctionBeginUser;
  PetscCall(DMGetLabel(dm_, kCellSets, &cellsets));
  for (PetscInt c = 0; c < ncells_; ++c) {
    PetscInt *closure = nullptr, n, k = 0, pts[4];
    PetscCall(DMPlexGetTransitiveClosure(dm_, cstart + c, PETSC_TRUE, &n, &closure));
    for (PetscInt i = 0; i < n; ++i)
      if (closure[2 * i] >= vstart_ && closure[2 * i] < vend_ && k < 4) pts[k++] = closure[2 * i];
    PetscCall(DMPlexRestoreTransitiveClosure(dm_, cstart + c, PETSC_TRUE, &n, &closure));
    PetscCheck(k == 4, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
               "cell %" PetscInt_FMT " has %" PetscInt_FMT " vertices, not 4", c, k);
    // Vertices in ascending global id: the expanded dof indices of each element row are then
    // sorted, which MatSetValues_SeqAIJ's row search exploits.
    PetscInt ids[4];
    for (int a = 0; a < 4; ++a) PetscCall(VertexIds(pts[a], &ids[a], nullptr));
    for (int a = 1; a < 4; ++a)
      for (int b = a; b > 0 && ids[b] < ids[b - 1]; --b) {
        std::swap(ids[b], ids[b - 1]);
        std::swap(pts[b], pts[b - 1]);
      }
    PetscReal X[4][3];
    for (int a = 0; a < 4; ++a) {
      PetscCall(VertexIds(pts[a], &cell_vertex_[4 * c + a], &cell_offset_[4 * c + a]));
      PetscCall(VertexPosition(pts[a], X[a]));
    }
    PetscCheck(P1Gradients(X, &cell_grad_[12 * c], &cell_volume_[c]), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
               "cell %" PetscInt_FMT " is degenerate (zero volume)", c);
    PetscInt tag = 1;
    if (cellsets) PetscCall(DMLabelGetValue(cellsets, cstart + c, &tag));
    cell_body_[c] = tag > 0 ? tag - 1 : 0;
    *maxbody = PetscMax(*maxbody, cell_body_[c]);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::Assemble() {
  Mat pre;
  PetscInt nlocal;
  const PetscReal lam = material_.Lambda(), mu = material_.Mu(), rho = material_.rho;
  MPI_Comm comm = Comm();
  PetscFunctionBeginUser;
  PetscCall(DMCreateGlobalVector(dm_, &X_));
  PetscCall(VecSetBlockSize(X_, 3));
  PetscCall(VecGetLocalSize(X_, &nlocal));
  PetscCall(VecGetSize(X_, &nglobal_));
  PetscCall(VecDuplicate(X_, &ML_));
  PetscCall(VecDuplicate(X_, &Fext_));
  PetscCall(VecDuplicate(X_, &mask_));
  PetscCall(VecZeroEntries(Fext_));
  PetscCall(VecZeroEntries(mask_));
  // 1. Reference coordinates in the dof layout (owned vertices): the rigid-body modes are built on it.
  {
    PetscSection gs;
    PetscScalar *x;
    PetscInt rstart;
    PetscCall(DMGetGlobalSection(dm_, &gs));
    PetscCall(VecGetOwnershipRange(X_, &rstart, nullptr));
    PetscCall(VecGetArray(X_, &x));
    for (PetscInt v = vstart_; v < vend_; ++v) {
      PetscInt goff;
      PetscCall(PetscSectionGetOffset(gs, v, &goff));
      if (goff < 0) continue;
      PetscReal p[3];
      PetscCall(VertexPosition(v, p));
      for (int d = 0; d < 3; ++d) x[goff - rstart + d] = p[d];
    }
    if (order_ == 2) PetscCall(FillEdgeCoordinatesP2(x, rstart));
    PetscCall(VecRestoreArray(X_, &x));
  }
  // 2. Sparsity from the cell connectivity (MATPREALLOCATOR: much faster than DMCreateMatrix).
  PetscCall(PetscLogEventBegin(ev_prealloc, 0, 0, 0, 0));
  PetscCall(MatCreate(comm, &K_));
  PetscCall(MatSetSizes(K_, nlocal, nlocal, nglobal_, nglobal_));
  PetscCall(MatSetBlockSize(K_, 3));
  // Assembled as BAIJ (one search per 3x3 block instead of per entry), converted to AIJ for the
  // solvers (GAMG and MUMPS Cholesky take AIJ).
  PetscCall(MatSetType(K_, MATBAIJ));
  PetscCall(MatCreate(comm, &pre));
  PetscCall(MatSetSizes(pre, nlocal, nlocal, nglobal_, nglobal_));
  PetscCall(MatSetBlockSize(pre, 3));
  PetscCall(MatSetType(pre, MATPREALLOCATOR));
  PetscCall(MatSetUp(pre));
  if (order_ == 2)
    PetscCall(PreallocateP2(pre));
  else {
    PetscScalar zero[144] = {0};
    for (PetscInt c = 0; c < ncells_; ++c)
      PetscCall(MatSetValuesBlocked(pre, 4, &cell_vertex_[4 * c], 4, &cell_vertex_[4 * c], zero, ADD_VALUES));
  }
  PetscCall(MatAssemblyBegin(pre, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(pre, MAT_FINAL_ASSEMBLY));
  PetscCall(MatPreallocatorPreallocate(pre, PETSC_TRUE, K_));
  PetscCall(MatDestroy(&pre));
  PetscCall(MatSetOption(K_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatDuplicate(K_, MAT_DO_NOT_COPY_VALUES, &M_));
  PetscCall(PetscLogEventEnd(ev_prealloc, 0, 0, 0, 0));
  PetscCall(PetscLogEventBegin(ev_assemble, 0, 0, 0, 0));
  // 3. Element matrices (12 x 12, dof 3a+i = component i of vertex a):
  //    K_e = V [λ ∂_i N_a ∂_j N_b + μ ∂_j N_a ∂_i N_b + μ δ_ij ∇N_a·∇N_b],
  //    consistent M_e = ρ V (1 + δ_ab) / 20 δ_ij (Zienkiewicz & Taylor, linear tetrahedron).
  //    P2: 30 x 30, p2::ElementStiffness / ElementMass.
  if (order_ == 2) PetscCall(AssembleElementsP2());
  for (PetscInt c = 0; c < ncells_ && order_ == 1; ++c) {
    const PetscReal *g = &cell_grad_[12 * c], V = cell_volume_[c];
    PetscScalar ke[144], me[144];
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const PetscReal gg = g[3 * a] * g[3 * b] + g[3 * a + 1] * g[3 * b + 1] + g[3 * a + 2] * g[3 * b + 2];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) {
            const int r = 3 * a + i, s = 3 * b + j;
            ke[12 * r + s] =
                V * (lam * g[3 * a + i] * g[3 * b + j] + mu * g[3 * a + j] * g[3 * b + i] + (i == j ? mu * gg : 0.0));
            me[12 * r + s] = i == j ? rho * V * (a == b ? 2.0 : 1.0) / 20.0 : 0.0;
          }
      }
    PetscCall(MatSetValuesBlocked(K_, 4, &cell_vertex_[4 * c], 4, &cell_vertex_[4 * c], ke, ADD_VALUES));
    PetscCall(MatSetValuesBlocked(M_, 4, &cell_vertex_[4 * c], 4, &cell_vertex_[4 * c], me, ADD_VALUES));
  }
  PetscCall(MatAssemblyBegin(K_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyBegin(M_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(K_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(M_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatConvert(K_, MATAIJ, MAT_INPLACE_MATRIX, &K_));
  PetscCall(MatConvert(M_, MATAIJ, MAT_INPLACE_MATRIX, &M_));
  PetscCall(MatSetOption(K_, MAT_SPD, PETSC_TRUE));
  PetscCall(MatSetOption(M_, MAT_SPD, PETSC_TRUE));
  // 4. Lumped mass: row sums of the consistent mass (ρV/4 per vertex and component); P2 assembled
  //    from the scaled diagonal in AssembleElementsP2.
  if (order_ == 1) PetscCall(MatGetRowSum(M_, ML_));
  PetscCall(PetscLogEventEnd(ev_assemble, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::AddDirichlet(PetscInt face_tag, const std::array<bool, 3> &fixed) {
  DMLabel faces;
  PetscInt n = 0, rstart, rend;
  IS is = nullptr;
  const PetscInt *pts = nullptr;
  PetscFunctionBeginUser;
  PetscCall(CountTagged(dm_, 2, face_tag, &n));
  PetscCheck(n > 0, Comm(), PETSC_ERR_ARG_WRONG,
             "Dirichlet condition on face tag %" PetscInt_FMT ": the mesh has no faces with that tag", face_tag);
  // A vertex of a tagged face may be owned by a rank that holds none of those faces: mark from the
  // faces' ranks into a global mask, then read back the owned entries.
  PetscCall(DMGetLabel(dm_, kFaceSets, &faces));
  PetscCall(DMLabelGetStratumIS(faces, face_tag, &is));
  PetscInt nf = 0;
  if (is) {
    PetscCall(ISGetLocalSize(is, &nf));
    PetscCall(ISGetIndices(is, &pts));
  }
  for (PetscInt f = 0; f < nf; ++f) {
    PetscInt v[3];
    PetscCall(FaceVertices(pts[f], v));
    for (int k = 0; k < 3; ++k) {
      PetscInt g;
      PetscCall(VertexIds(v[k], &g, nullptr));
      for (int d = 0; d < 3; ++d)
        if (fixed[d]) PetscCall(VecSetValue(mask_, 3 * g + d, 1.0, INSERT_VALUES));
    }
    if (order_ == 2) {
      // The face's midside nodes too.
      PetscInt e[3];
      PetscCall(FaceEdges(pts[f], e));
      for (int k = 0; k < 3; ++k) {
        PetscInt g;
        PetscCall(VertexIds(e[k], &g, nullptr));
        for (int d = 0; d < 3; ++d)
          if (fixed[d]) PetscCall(VecSetValue(mask_, 3 * g + d, 1.0, INSERT_VALUES));
      }
    }
  }
  if (is) {
    PetscCall(ISRestoreIndices(is, &pts));
    PetscCall(ISDestroy(&is));
  }
  PetscCall(VecAssemblyBegin(mask_));
  PetscCall(VecAssemblyEnd(mask_));
  const PetscScalar *m;
  PetscCall(VecGetOwnershipRange(mask_, &rstart, &rend));
  PetscCall(VecGetArrayRead(mask_, &m));
  constrained_.clear();
  for (PetscInt i = rstart; i < rend; ++i)
    if (PetscRealPart(m[i - rstart]) != 0) constrained_.push_back(i);
  PetscCall(VecRestoreArrayRead(mask_, &m));
  omega_cache_.set = false;  // a new Dirichlet set (on every rank: collective)
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::AddTraction(PetscInt face_tag, const PetscReal t[3], Vec F) const {
  std::vector<PetscInt> faces;
  PetscFunctionBeginUser;
  PetscCall(OwnedFaces(face_tag, &faces));
  const PetscInt nf = (PetscInt)faces.size(), *pts = faces.data();
  // Constant traction on a linear triangle: ∫ N_a t dA = t A / 3 at each vertex. On a 6-node
  // triangle (P2) the corners' ∫ N_a dA is 0 and each midside node's A / 3.
  for (PetscInt f = 0; f < nf; ++f) {
    PetscInt v[3], g[3];
    PetscReal x[3][3];
    for (int k = 0; k < 3; ++k) x[k][0] = 0;
    PetscCall(FaceVertices(pts[f], v));
    for (int k = 0; k < 3; ++k) {
      PetscCall(VertexIds(v[k], &g[k], nullptr));
      PetscCall(VertexPosition(v[k], x[k]));
    }
    if (order_ == 2) {
      PetscInt ids[6], offs[6];
      PetscReal w[6], m[3];
      bool curved;
      PetscCall(CurvedFaceP2(pts[f], 0, ids, offs, w, m, &curved));
      if (curved) {  // a curved face: t ∫ N_a dA at all 6 nodes
        PetscScalar val6[18];
        for (int k = 0; k < 6; ++k)
          for (int d = 0; d < 3; ++d) val6[3 * k + d] = t[d] * w[k];
        PetscCall(VecSetValuesBlocked(F, 6, ids, val6, ADD_VALUES));
        continue;
      }
      PetscInt e[3];
      PetscCall(FaceEdges(pts[f], e));
      for (int k = 0; k < 3; ++k) PetscCall(VertexIds(e[k], &g[k], nullptr));
    }
    const PetscReal e1[3] = {x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]};
    const PetscReal e2[3] = {x[2][0] - x[0][0], x[2][1] - x[0][1], x[2][2] - x[0][2]};
    const PetscReal n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
    const PetscReal area = 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    PetscScalar val[9];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) val[3 * k + d] = t[d] * area / 3.0;
    PetscCall(VecSetValuesBlocked(F, 3, g, val, ADD_VALUES));
  }
  PetscCall(VecAssemblyBegin(F));
  PetscCall(VecAssemblyEnd(F));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::AddBodyForce(const PetscReal f[3], Vec F) const {
  PetscFunctionBeginUser;
  // Constant body force on a linear tetrahedron: ∫ N_a f dV = f V / 4 at each vertex.
  if (order_ == 2) {
    PetscCall(AddBodyForceP2(f, 1.0, -1, F));
    PetscFunctionReturn(0);
  }
  for (PetscInt c = 0; c < ncells_; ++c) {
    PetscScalar val[12];
    for (int a = 0; a < 4; ++a)
      for (int d = 0; d < 3; ++d) val[3 * a + d] = f[d] * cell_volume_[c] / 4.0;
    PetscCall(VecSetValuesBlocked(F, 4, &cell_vertex_[4 * c], val, ADD_VALUES));
  }
  PetscCall(VecAssemblyBegin(F));
  PetscCall(VecAssemblyEnd(F));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::CreateVector(Vec *v) const {
  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(X_, v));
  PetscCall(VecZeroEntries(*v));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::SetConstrained(Vec v, Vec prescribed) const {
  PetscInt rstart;
  PetscScalar *a;
  const PetscScalar *p = nullptr;
  PetscFunctionBeginUser;
  PetscCall(VecGetOwnershipRange(v, &rstart, nullptr));
  PetscCall(VecGetArray(v, &a));
  if (prescribed) PetscCall(VecGetArrayRead(prescribed, &p));
  for (PetscInt i : constrained_) a[i - rstart] = p ? p[i - rstart] : 0.0;
  if (prescribed) PetscCall(VecRestoreArrayRead(prescribed, &p));
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::ZeroConstrained(Vec v) const {
  PetscFunctionBeginUser;
  PetscCall(SetConstrained(v, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::CachedMaxFrequency(PetscReal *omega, bool *valid) const {
  PetscFunctionBeginUser;
  // The same on every rank: AddDirichlet (collective) clears it.
  *valid = omega_cache_.set;
  if (*valid) *omega = omega_cache_.omega;
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::SetCachedMaxFrequency(PetscReal omega) const {
  PetscFunctionBeginUser;
  omega_cache_.omega = omega;
  omega_cache_.set = true;
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::ConstrainOperator(Mat A) const {
  PetscFunctionBeginUser;
  PetscCall(MatZeroRowsColumns(A, (PetscInt)constrained_.size(), constrained_.data(), 1.0, nullptr, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::CreateSolver(Mat A, PetscReal rtol, const char *prefix, KSP *ksp, bool repeated) const {
  MatNullSpace rigid;
  PC pc;
  PetscFunctionBeginUser;
  // The 6 rigid-body modes of the coordinate field; GAMG restricts them to each aggregate, so they
  // span every body's own rigid modes when the mesh holds several disconnected fibres.
  PetscCall(MatNullSpaceCreateRigidBody(X_, &rigid));
  PetscCall(MatSetNearNullSpace(A, rigid));
  PetscCall(MatNullSpaceDestroy(&rigid));
  PetscCall(MatSetOption(A, MAT_SPD, PETSC_TRUE));
  PetscCall(KSPCreate(Comm(), ksp));
  PetscCall(KSPSetOptionsPrefix(*ksp, prefix));
  PetscCall(KSPSetOperators(*ksp, A, A));
  PetscCall(KSPGetPC(*ksp, &pc));
  PetscInt dofs;
  PetscCall(MatGetSize(A, &dofs, nullptr));
  if (repeated && dofs <= kDirectMaxDofs) {
    // Factor once, then two triangular solves a step: at the fibre-in-flow benchmark (7.7k dofs)
    // 3.5 ms a step against 12.3 for CG + GAMG to 1e-10.
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(Comm(), &size));
    PetscCall(KSPSetType(*ksp, KSPPREONLY));
    PetscCall(PCSetType(pc, PCCHOLESKY));
    PetscCall(PCFactorSetMatSolverType(pc, size > 1 ? MATSOLVERMUMPS : MATSOLVERPETSC));
    if (size == 1) PetscCall(PCFactorSetMatOrderingType(pc, MATORDERINGND));
  } else {
    PetscCall(KSPSetType(*ksp, KSPCG));
    PetscCall(PCSetType(pc, PCGAMG));
  }
  PetscCall(KSPSetTolerances(*ksp, rtol, 0.0, PETSC_DEFAULT, 2000));
  PetscCall(KSPSetFromOptions(*ksp));
  PetscCall(KSPSetUp(*ksp));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::SolveStatic(Vec F, Vec u, PetscReal rtol) {
  Vec ud, rhs;
  KSPConvergedReason reason;
  PetscFunctionBeginUser;
  if (!static_ksp_) {
    PetscCall(MatDuplicate(K_, MAT_COPY_VALUES, &Kc_));
    PetscCall(ConstrainOperator(Kc_));
    PetscCall(CreateSolver(Kc_, rtol, "fem_", &static_ksp_));
  }
  // Lifting: K_ff u_f = F_f - K_fc u_c, with u_c the prescribed values.
  PetscCall(CreateVector(&ud));
  PetscCall(SetConstrained(ud, u));
  PetscCall(VecDuplicate(F, &rhs));
  PetscCall(MatMult(K_, ud, rhs));
  PetscCall(VecAYPX(rhs, -1.0, F));
  PetscCall(SetConstrained(rhs, ud));
  PetscCall(KSPSolve(static_ksp_, rhs, u));
  PetscCall(KSPGetConvergedReason(static_ksp_, &reason));
  PetscCheck(reason > 0, Comm(), PETSC_ERR_NOT_CONVERGED,
             "static FE solve did not converge (%s); try -fem_ksp_max_it or a direct solver "
             "(-fem_ksp_type preonly -fem_pc_type cholesky -fem_pc_factor_mat_solver_type mumps)",
             KSPConvergedReasons[reason]);
  PetscCall(VecDestroy(&ud));
  PetscCall(VecDestroy(&rhs));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::StrainEnergy(Vec u, PetscReal *e) const {
  Vec Ku;
  PetscScalar d;
  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(u, &Ku));
  PetscCall(MatMult(K_, u, Ku));
  PetscCall(VecDot(u, Ku, &d));
  *e = 0.5 * PetscRealPart(d);
  PetscCall(VecDestroy(&Ku));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::KineticEnergy(Vec v, PetscReal *e) const {
  Vec Mv;
  PetscScalar d;
  PetscFunctionBeginUser;
  PetscCall(VecDuplicate(v, &Mv));
  PetscCall(MatMult(M_, v, Mv));
  PetscCall(VecDot(v, Mv, &d));
  *e = 0.5 * PetscRealPart(d);
  PetscCall(VecDestroy(&Mv));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::CellStrainStress(Vec u, std::vector<SymTensor> *strain,
                                              std::vector<SymTensor> *stress) const {
  const PetscScalar *a;
  const PetscReal lam = material_.Lambda(), mu = material_.Mu();
  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocal(dm_, u, INSERT_VALUES, local_));
  PetscCall(VecGetArrayRead(local_, &a));
  if (strain) strain->resize(ncells_);
  if (stress) stress->resize(ncells_);
  for (PetscInt c = 0; c < ncells_; ++c) {
    // ε = sym(Σ_a u_a ⊗ ∇N_a), σ = λ tr(ε) I + 2μ ε.
    PetscReal G[3][3] = {{0}};
    const PetscReal *g = &cell_grad_[12 * c];
    if (order_ == 2) PetscCall(CellGradientP2(c, a, G));  // at the centroid: the cell mean
    for (int k = 0; k < 4 && order_ == 1; ++k) {
      const PetscInt off = cell_offset_[4 * c + k];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) G[i][j] += PetscRealPart(a[off + i]) * g[3 * k + j];
    }
    const SymTensor e = {
        G[0][0], G[1][1], G[2][2], 0.5 * (G[0][1] + G[1][0]), 0.5 * (G[1][2] + G[2][1]), 0.5 * (G[2][0] + G[0][2])};
    const PetscReal tr = e[0] + e[1] + e[2];
    if (strain) (*strain)[c] = e;
    if (stress)
      (*stress)[c] = {lam * tr + 2 * mu * e[0],
                      lam * tr + 2 * mu * e[1],
                      lam * tr + 2 * mu * e[2],
                      2 * mu * e[3],
                      2 * mu * e[4],
                      2 * mu * e[5]};
  }
  PetscCall(VecRestoreArrayRead(local_, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::FaceAverage(PetscInt face_tag, Vec u, PetscReal mean[3]) const {
  std::vector<PetscInt> faces;
  const PetscScalar *a;
  PetscReal sum[4] = {0, 0, 0, 0}, tot[4];
  PetscFunctionBeginUser;
  PetscCall(DMGlobalToLocal(dm_, u, INSERT_VALUES, local_));
  PetscCall(VecGetArrayRead(local_, &a));
  PetscCall(OwnedFaces(face_tag, &faces));
  const PetscInt nf = (PetscInt)faces.size(), *pts = faces.data();
  for (PetscInt f = 0; f < nf; ++f) {
    PetscInt v[3], off[3], g;
    PetscReal x[3][3];
    PetscCall(FaceVertices(pts[f], v));
    for (int k = 0; k < 3; ++k) {
      PetscCall(VertexIds(v[k], &g, &off[k]));
      PetscCall(VertexPosition(v[k], x[k]));
    }
    if (order_ == 2) {
      PetscInt ids[6], offs[6];
      PetscReal w[6], m[3];
      bool curved;
      PetscCall(CurvedFaceP2(pts[f], 0, ids, offs, w, m, &curved));
      if (curved) {
        for (int k = 0; k < 6; ++k)
          for (int d = 0; d < 3; ++d) sum[d] += w[k] * PetscRealPart(a[offs[k] + d]);
        sum[3] += m[0];
        continue;
      }
      // 6-node triangle: ∫ u dA = A/3 Σ of the midside values (corner weights are 0).
      PetscInt e[3];
      PetscCall(FaceEdges(pts[f], e));
      for (int k = 0; k < 3; ++k) PetscCall(VertexIds(e[k], &g, &off[k]));
    }
    const PetscReal e1[3] = {x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]};
    const PetscReal e2[3] = {x[2][0] - x[0][0], x[2][1] - x[0][1], x[2][2] - x[0][2]};
    const PetscReal n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
    const PetscReal area = 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int d = 0; d < 3; ++d) sum[d] += area * PetscRealPart(a[off[0] + d] + a[off[1] + d] + a[off[2] + d]) / 3.0;
    sum[3] += area;
  }
  PetscCall(VecRestoreArrayRead(local_, &a));
  PetscCallMPI(MPI_Allreduce(sum, tot, 4, MPIU_REAL, MPI_SUM, Comm()));
  PetscCheck(tot[3] > 0, Comm(), PETSC_ERR_ARG_WRONG, "no faces with tag %" PetscInt_FMT " to average over", face_tag);
  for (int d = 0; d < 3; ++d) mean[d] = tot[d] / tot[3];
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::FaceArea(PetscInt face_tag, PetscReal *area) const {
  std::vector<PetscInt> faces;
  PetscReal a = 0;
  PetscFunctionBeginUser;
  PetscCall(OwnedFaces(face_tag, &faces));
  for (PetscInt f : faces) {
    PetscReal vol;
    if (order_ == 2) {
      PetscInt ids[6], offs[6];
      PetscReal w[6], m[3];
      bool curved;
      PetscCall(CurvedFaceP2(f, 0, ids, offs, w, m, &curved));
      if (curved) {
        a += m[0];
        continue;
      }
    }
    PetscCall(DMPlexComputeCellGeometryFVM(dm_, f, &vol, nullptr, nullptr));
    a += vol;
  }
  PetscCallMPI(MPI_Allreduce(&a, area, 1, MPIU_REAL, MPI_SUM, Comm()));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::FaceMoments(PetscInt face_tag, int axis, PetscReal m[3]) const {
  std::vector<PetscInt> faces;
  PetscReal s[3] = {0, 0, 0};
  PetscFunctionBeginUser;
  PetscCall(OwnedFaces(face_tag, &faces));
  for (PetscInt f : faces) {
    PetscInt v[3];
    PetscReal x[3][3], z[3];
    if (order_ == 2) {
      PetscInt ids[6], offs[6];
      PetscReal w[6], m6[3];
      bool curved;
      PetscCall(CurvedFaceP2(f, axis, ids, offs, w, m6, &curved));
      if (curved) {
        for (int k = 0; k < 3; ++k) s[k] += m6[k];
        continue;
      }
    }
    PetscCall(FaceVertices(f, v));
    for (int k = 0; k < 3; ++k) {
      PetscCall(VertexPosition(v[k], x[k]));
      z[k] = x[k][axis];
    }
    const PetscReal e1[3] = {x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]};
    const PetscReal e2[3] = {x[2][0] - x[0][0], x[2][1] - x[0][1], x[2][2] - x[0][2]};
    const PetscReal n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
    const PetscReal area = 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    // Linear triangle: ∫ z dA = A z̄, ∫ z² dA = (A/6)(z0² + z1² + z2² + z0 z1 + z1 z2 + z2 z0).
    s[0] += area;
    s[1] += area * (z[0] + z[1] + z[2]) / 3;
    s[2] += area / 6 * (z[0] * z[0] + z[1] * z[1] + z[2] * z[2] + z[0] * z[1] + z[1] * z[2] + z[2] * z[0]);
  }
  PetscCallMPI(MPI_Allreduce(s, m, 3, MPIU_REAL, MPI_SUM, Comm()));
  PetscFunctionReturn(0);
}

PetscErrorCode ElasticSolid::Volume(PetscReal *volume) const {
  PetscReal v = 0;
  PetscFunctionBeginUser;
  for (PetscReal c : cell_volume_) v += c;
  PetscCallMPI(MPI_Allreduce(&v, volume, 1, MPIU_REAL, MPI_SUM, Comm()));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::fem
