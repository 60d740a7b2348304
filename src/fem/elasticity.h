// Linear elasticity on P1 (default) or P2 tetrahedra over a distributed DMPlex (docs/references.md,
// Solid; docs/fem.md for P2).
//
// Dofs: 3 per node (x, y, z displacement, m), no constraint dofs in the section, so the global
// vector of every rank holds 3 entries per owned node and node block ids are stable. P1: the nodes
// are the vertices. P2 (10-node tetrahedra, straight-sided): the vertices and the edges' midpoints,
// both plex points carrying 3 dofs in the section; a node's block id is then that of a vertex or
// an edge point, and everything that takes "vertex ids" (surface, loads, output) takes node ids.
// Dirichlet conditions are applied to operators with MatZeroRowsColumns (unit diagonal, symmetric,
// so CG, GAMG and Cholesky still apply) and to right-hand sides by lifting; K and M themselves stay
// unconstrained, so energies ½uᵀKu and ½vᵀMv are those of the whole body.
#pragma once

#include <petscdmplex.h>
#include <petscksp.h>

#include <array>
#include <functional>
#include <vector>

namespace lbfe::fem {

struct Material {
  PetscReal E = 1.0;    // Young's modulus (Pa)
  PetscReal nu = 0.3;   // Poisson ratio
  PetscReal rho = 1.0;  // density (kg/m^3)
  PetscReal Lambda() const { return E * nu / ((1 + nu) * (1 - 2 * nu)); }
  PetscReal Mu() const { return E / (2 * (1 + nu)); }
};

// Symmetric stress or strain tensor: xx, yy, zz, xy, yz, zx (tensor, not engineering, shear strain).
using SymTensor = std::array<PetscReal, 6>;

PetscReal VonMises(const SymTensor &s);

class ElasticSolid {
 public:
  ElasticSolid() = default;
  ~ElasticSolid();
  ElasticSolid(const ElasticSolid &) = delete;
  ElasticSolid &operator=(const ElasticSolid &) = delete;

  // Takes ownership of the distributed mesh; builds the dof layout, assembles K, consistent M and
  // lumped M (P1: row sums; P2: scaled diagonal) with MATPREALLOCATOR preallocation. `order`: 1
  // (linear tetrahedra) or 2 (quadratic).
  PetscErrorCode Setup(DM dm, const Material &material, PetscInt order = 1);
  // P2 only, before Setup: the midside nodes of the edges of the faces tagged `face_tag` are moved
  // by `project` (given the edge midpoint, it returns the point on the true boundary), and the cells
  // and faces that hold them become curved (isoparametric, integrated by quadrature; docs/fem.md).
  // Call once per curved surface (e.g. one per sphere).
  void SetCurvedBoundary(PetscInt face_tag, std::function<void(PetscReal x[3])> project) {
    curved_.push_back({face_tag, std::move(project)});
  }

  // Fixes the displacement components marked in `fixed` on every vertex of the faces tagged
  // `face_tag` (clamp: all three; symmetry plane normal to axis a: component a only, u·n = 0).
  // Collective; call before creating solvers or integrators.
  PetscErrorCode AddDirichlet(PetscInt face_tag, const std::array<bool, 3> &fixed);
  // Constrained global dof indices owned by this rank (sorted).
  const std::vector<PetscInt> &ConstrainedDofs() const { return constrained_; }

  // Load vectors (N per dof): F += ∫ N t dA over the faces tagged `face_tag` (traction t in Pa),
  // F += ∫ N f dV (body force f in N/m^3). Collective.
  PetscErrorCode AddTraction(PetscInt face_tag, const PetscReal t[3], Vec F) const;
  PetscErrorCode AddBodyForce(const PetscReal f[3], Vec F) const;
  // F += a total force (N) on body `body` (Cell Sets tag 1 + body) spread over its vertices in
  // proportion to their lumped mass from that body's cells: the load of the uniform body force
  // force / V_body. Collective.
  PetscErrorCode AddBodyLoad(PetscInt body, const PetscReal force[3], Vec F) const;
  // Mass-weighted mean displacement of body `body` (= its volume mean for uniform ρ; the lumped
  // and the consistent mass give the same for P1). Collective.
  PetscErrorCode BodyAverage(PetscInt body, Vec u, PetscReal mean[3]) const;
  // Volume of body `body` (m^3, collective); its mass is ρ times it.
  PetscErrorCode BodyVolume(PetscInt body, PetscReal *volume) const;

  PetscErrorCode CreateVector(Vec *v) const;
  // Sets v to the values of `prescribed` at constrained dofs and leaves the others (or zeroes them).
  PetscErrorCode SetConstrained(Vec v, Vec prescribed) const;
  PetscErrorCode ZeroConstrained(Vec v) const;
  // A := A with constrained rows and columns zeroed and unit diagonal.
  PetscErrorCode ConstrainOperator(Mat A) const;
  // KSP with prefix -fem_, set up on A. Default CG + GAMG with the rigid-body near-null space; with
  // `repeated` (one operator, a solve every time step) a sparse Cholesky factorisation, computed once
  // (PETSc's own on one rank, MUMPS on several), while the system has at most kDirectMaxDofs
  // unknowns. -fem_ksp_type / -fem_pc_type override either.
  PetscErrorCode CreateSolver(Mat A, PetscReal rtol, const char *prefix, KSP *ksp, bool repeated = false) const;
  static constexpr PetscInt kDirectMaxDofs = 200000;

  // Static solve K u = F under the Dirichlet conditions; on entry u holds the prescribed values at
  // constrained dofs (zero for a clamp). The constrained operator and its KSP are built once.
  PetscErrorCode SolveStatic(Vec F, Vec u, PetscReal rtol = 1e-10);

  PetscErrorCode StrainEnergy(Vec u, PetscReal *e) const;   // ½ uᵀ K u (J)
  PetscErrorCode KineticEnergy(Vec v, PetscReal *e) const;  // ½ vᵀ M v (J), consistent mass
  // Per local cell, in local cell order.
  PetscErrorCode CellStrainStress(Vec u, std::vector<SymTensor> *strain, std::vector<SymTensor> *stress) const;
  // Area-weighted mean of u over the faces tagged `face_tag` (collective).
  PetscErrorCode FaceAverage(PetscInt face_tag, Vec u, PetscReal mean[3]) const;
  // Sum of the areas of the faces tagged `face_tag` and of the cell volumes (collective).
  PetscErrorCode FaceArea(PetscInt face_tag, PetscReal *area) const;
  // ∫ 1, ∫ x_axis and ∫ x_axis² dA over the faces tagged `face_tag` (their flat triangles; collective).
  PetscErrorCode FaceMoments(PetscInt face_tag, int axis, PetscReal m[3]) const;
  PetscErrorCode Volume(PetscReal *volume) const;

  DM Dm() const { return dm_; }
  MPI_Comm Comm() const { return PetscObjectComm((PetscObject)dm_); }
  Mat Stiffness() const { return K_; }
  Mat Mass() const { return M_; }
  Vec LumpedMass() const { return ML_; }
  Vec Coordinates() const { return X_; }  // reference positions in the dof layout (m)
  // External nodal forces for the next time step (SolidSurface::AddNodalForces adds into it).
  Vec ExternalForce() const { return Fext_; }
  const Material &GetMaterial() const { return material_; }
  PetscInt Order() const { return order_; }
  PetscInt NumBodies() const { return nbodies_; }
  PetscInt NumLocalCells() const { return ncells_; }
  PetscInt NumGlobalDofs() const { return nglobal_; }

  // EstimateMaxFrequency's last result, kept until the next AddDirichlet (K and the lumped mass are
  // fixed from Setup on): a scene that asks for it before every integrator it builds runs the power
  // iteration once. *valid = false when there is none.
  PetscErrorCode CachedMaxFrequency(PetscReal *omega, bool *valid) const;
  PetscErrorCode SetCachedMaxFrequency(PetscReal omega) const;

  // Mesh tables, local cell c: global vertex ids (the 4 corners, also for P2), local-vector
  // offsets, body index.
  const PetscInt *CellVertices(PetscInt c) const { return &cell_vertex_[4 * c]; }
  PetscInt CellBody(PetscInt c) const { return cell_body_[c]; }
  // Global node id and local-vector offset of a vertex point of the DMPlex (P2: or an edge point).
  PetscErrorCode VertexIds(PetscInt point, PetscInt *global, PetscInt *local_offset) const;
  // Position of a vertex point (P2: of an edge point, its midpoint).
  PetscErrorCode VertexPosition(PetscInt point, PetscReal x[3]) const;
  // The 3 edge points of a triangular face (its cone).
  PetscErrorCode FaceEdges(PetscInt face, PetscInt e[3]) const;

 private:
  PetscErrorCode BuildTables();
  // This rank's cells (local: no collective call): vertices, P1 gradients, volume, body.
  PetscErrorCode FillCellTables(PetscInt cstart, PetscInt *maxbody);
  PetscErrorCode Assemble();
  PetscErrorCode FaceVertices(PetscInt face, PetscInt v[3]) const;
  // The faces tagged `face_tag` that this rank owns (an internal face on a partition boundary is
  // held by both neighbouring ranks; sums over faces count it once).
  PetscErrorCode OwnedFaces(PetscInt face_tag, std::vector<PetscInt> *faces) const;
  PetscErrorCode CheckBody(PetscInt body) const;
  // P2 parts (elasticity_p2.cpp): 10 nodes per cell, corners as in cell_vertex_, then the edges
  // in p2::kEdges order; edge midpoints into X_; sparsity, element matrices and lumped mass.
  PetscErrorCode BuildNodeTablesP2();
  PetscErrorCode FillEdgeCoordinatesP2(PetscScalar *x, PetscInt rstart) const;
  PetscErrorCode PreallocateP2(Mat pre) const;
  PetscErrorCode AssembleElementsP2();
  PetscErrorCode AddBodyForceP2(const PetscReal f[3], PetscReal scale, PetscInt body, Vec F) const;
  PetscErrorCode BodySumP2(PetscInt body, const PetscScalar *a, PetscReal sum[4]) const;
  PetscErrorCode CellGradientP2(PetscInt c, const PetscScalar *a, PetscReal G[3][3]) const;
  PetscErrorCode MarkCurvedEdgesP2();
  // A face's 6 nodes (corners as FaceVertices, then the midside nodes of 01, 12, 20) and, when one
  // of its edges is curved, its exact weights ∫ N_a dA and moments (CurvedFace); else *curved = false.
  PetscErrorCode CurvedFaceP2(PetscInt face, int axis, PetscInt ids[6], PetscInt offs[6], PetscReal w[6],
                              PetscReal m[3], bool *curved) const;

  DM dm_ = nullptr;
  Material material_;
  PetscInt ncells_ = 0, nglobal_ = 0, nbodies_ = 0, vstart_ = 0, vend_ = 0, estart_ = 0, eend_ = 0;
  PetscInt order_ = 1;
  std::vector<PetscInt> cell_vertex_;  // 4 global vertex ids per cell
  std::vector<PetscInt> cell_offset_;  // 4 local-vector offsets per cell
  std::vector<PetscInt> cell_body_;
  std::vector<PetscInt> cell_node_;         // P2: 10 global node ids per cell
  std::vector<PetscInt> cell_node_offset_;  // P2: 10 local-vector offsets per cell
  struct CurvedBoundary {
    PetscInt tag;
    std::function<void(PetscReal x[3])> project;
  };
  std::vector<CurvedBoundary> curved_;
  std::vector<char> edge_curved_;       // P2 curved boundary: per edge point (estart_ ..)
  std::vector<PetscReal> edge_pos_;     // and its projected midside position
  std::vector<char> cell_curved_;       // per cell
  std::vector<PetscReal> cell_x_;       // curved cells: 10 node positions (30 per cell)
  std::vector<PetscReal> cell_weight_;  // curved cells: ∫ N_a dV (10 per cell)
  std::vector<PetscReal> cell_grad_;    // 4 x 3 shape-function gradients per cell (1/m)
  std::vector<PetscReal> cell_volume_;
  Mat K_ = nullptr, M_ = nullptr, Kc_ = nullptr;
  Vec ML_ = nullptr, X_ = nullptr, Fext_ = nullptr, mask_ = nullptr;
  Vec local_ = nullptr;
  KSP static_ksp_ = nullptr;
  std::vector<PetscInt> constrained_;
  struct FrequencyCache {
    PetscReal omega = 0;
    bool set = false;
  };
  mutable FrequencyCache omega_cache_;
};

}  // namespace lbfe::fem
