// Scene `patch`: the displacement patch test. Every boundary vertex of an irregular tet mesh of the
// unit cube gets u = G X (G a fixed general, non-symmetric gradient); P1 elements must reproduce
// the linear field exactly, so every cell's strain equals sym(G) to solver precision.
//   lbfe -scene patch -elements_across 6
// Figure max_strain_error = max over cells and components |ε - sym G| / max |sym G|.
#include <cmath>

#include "core/options.h"
#include "fem/elasticity.h"
#include "fem/fields.h"
#include "fem/mesh.h"
#include "scenes/scene.h"

namespace lbfe {
namespace {

// A general displacement gradient: stretch, shear and rotation all present (dimensionless).
constexpr PetscReal kGradient[3][3] = {{1.0e-3, 2.0e-4, -3.0e-4}, {4.0e-4, -5.0e-4, 6.0e-4}, {-7.0e-4, 8.0e-4, 9.0e-4}};

class PatchScene : public Scene {
 public:
  PetscErrorCode ReadOptions(RunContext &ctx) override {
    PetscInt part = 0;
    PetscFunctionBeginUser;
    OptionsBlock opts(ctx.comm, "patch: uniform strain on an irregular mesh", &ctx.summary.Options());
    PetscCall(opts.Begin());
    PetscCall(opts.String("-mesh", "gmsh cube mesh (faces 21..26); empty: generate with lbfe.meshes", &mesh_));
    PetscCall(opts.Int("-elements_across", "tetrahedra across the unit cube", &elements_across_, 1, 200));
    PetscCall(opts.Real("-youngs_modulus", "Young's modulus E (Pa)", &material_.E, 0, PETSC_MAX_REAL, true));
    PetscCall(opts.Real("-poisson_ratio", "Poisson ratio", &material_.nu, -1, 0.5, true, true));
    PetscCall(opts.Choice("-fem_partitioner", "cell partitioner for the FE mesh", {"metis", "ptscotch"}, &part));
    PetscCall(opts.Real("-rtol", "relative tolerance of the static solve", &rtol_, 0, 1, true));
    PetscCall(opts.End());
    partitioner_ = part == 0 ? fem::Partitioner::Metis : fem::Partitioner::PTScotch;
    PetscFunctionReturn(0);
  }

  PetscErrorCode Run(RunContext &ctx) override {
    fem::ElasticSolid solid;
    DM dm;
    Vec u, F;
    PetscFunctionBeginUser;
    // 1. Mesh of the unit cube, all six faces under Dirichlet conditions.
    {
      ScopedTimer t(ctx.timers, Module::Setup);
      std::string path = mesh_;
      if (path.empty()) {
        path = ctx.Path("cube.msh");
        PetscCall(fem::GenerateMesh(ctx.comm, {"cube", "--side", "1", "--elements-across", std::to_string(elements_across_)},
                                    path));
      }
      std::vector<fem::PhysicalGroup> groups = {{3, 1, "body_0"}};
      const char *names[6] = {"face_x0", "face_x1", "face_y0", "face_y1", "face_z0", "face_z1"};
      for (PetscInt k = 0; k < 6; ++k) groups.push_back({2, 21 + k, names[k]});
      PetscCall(fem::LoadMesh(ctx.comm, path, groups, partitioner_, &dm));
      PetscCall(solid.Setup(dm, material_));
      for (PetscInt k = 0; k < 6; ++k) PetscCall(solid.AddDirichlet(21 + k, {true, true, true}));
      ctx.summary.Derived("mesh", path);
    }
    ctx.summary.Derived("dofs", (long long)solid.NumGlobalDofs());
    // 2. u = G X on the boundary (set everywhere; only constrained dofs are read), no load.
    PetscCall(solid.CreateVector(&u));
    PetscCall(solid.CreateVector(&F));
    {
      const PetscScalar *x;
      PetscScalar *a;
      PetscInt n;
      PetscCall(VecGetLocalSize(u, &n));
      PetscCall(VecGetArrayRead(solid.Coordinates(), &x));
      PetscCall(VecGetArray(u, &a));
      for (PetscInt i = 0; i < n; i += 3)
        for (int r = 0; r < 3; ++r) a[i + r] = kGradient[r][0] * x[i] + kGradient[r][1] * x[i + 1] + kGradient[r][2] * x[i + 2];
      PetscCall(VecRestoreArray(u, &a));
      PetscCall(VecRestoreArrayRead(solid.Coordinates(), &x));
    }
    {
      ScopedTimer t(ctx.timers, Module::FE);
      PetscCall(solid.SolveStatic(F, u, rtol_));
    }
    PetscCall(ctx.CheckOptionsUsed());
    // 3. Every cell's strain against sym(G).
    std::vector<fem::SymTensor> strain;
    PetscCall(solid.CellStrainStress(u, &strain, nullptr));
    const fem::SymTensor exact = {kGradient[0][0], kGradient[1][1], kGradient[2][2],
                                  0.5 * (kGradient[0][1] + kGradient[1][0]), 0.5 * (kGradient[1][2] + kGradient[2][1]),
                                  0.5 * (kGradient[2][0] + kGradient[0][2])};
    PetscReal scale = 0, err = 0, gerr;
    for (PetscReal e : exact) scale = PetscMax(scale, std::abs(e));
    for (const auto &e : strain)
      for (int k = 0; k < 6; ++k) err = PetscMax(err, std::abs(e[k] - exact[k]) / scale);
    PetscCallMPI(MPI_Allreduce(&err, &gerr, 1, MPIU_REAL, MPI_MAX, ctx.comm));
    PetscCheck(std::isfinite(gerr), ctx.comm, PETSC_ERR_FP, "patch test strain error is not finite");
    ctx.summary.Figure("max_strain_error", gerr);
    {
      ScopedTimer t(ctx.timers, Module::IO);
      PetscCall(fem::WriteSolidFields(solid, u, ctx.output_dir, "patch", 0, 0.0));
    }
    PetscCall(VecDestroy(&u));
    PetscCall(VecDestroy(&F));
    PetscFunctionReturn(0);
  }

 private:
  std::string mesh_;
  PetscInt elements_across_ = 6;
  fem::Material material_{1e9, 0.3, 1000.0};
  fem::Partitioner partitioner_ = fem::Partitioner::Metis;
  PetscReal rtol_ = 1e-13;
};

}  // namespace

LBFE_REGISTER_SCENE(PatchScene, "patch", "FE patch test: uniform strain reproduced on an irregular tet mesh");

}  // namespace lbfe
