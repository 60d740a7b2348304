#include "scenes/compression_column.h"

#include <cmath>
#include <sstream>

#include "coupling/lattice_coupling.h"

namespace lbfe::scenes {

PetscErrorCode ColumnGeometryFor(MPI_Comm comm, geom::Arrangement a, double porosity, double d, PetscInt layers,
                                 double gap, ColumnGeometry *g) {
  double s_exact;
  PetscFunctionBeginUser;
  PetscCheck(layers >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "-layers %" PetscInt_FMT ": a column needs at least 2 layers",
             layers);
  PetscCall(geom::StackSpacingForPorosity(comm, d, porosity, &s_exact));
  const double s = std::max(std::round(s_exact), std::ceil(d));
  const double n = geom::StackPorosity(d, s);
  // The nearest diameter whose spacing is whole at this porosity.
  const double d_whole = 4 * (1 - porosity) * std::round(s_exact) / M_PI;
  PetscCheck(std::fabs(n - porosity) <= 0.01, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-porosity %g cannot be had with -diameter_lu %g: the spacing %g rounds to %g nodes, porosity %g; use "
             "-diameter_lu %g (or a larger one)",
             porosity, d, s_exact, s, n, d_whole);
  g->arrangement = a;
  g->layers = layers;
  g->d = d;
  g->s = s;
  g->gap = gap;
  g->porosity = n;
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnMeshFor(MPI_Comm comm, double d, double elements_across, double l_fea, bool coupled,
                             ColumnMesh *mesh) {
  PetscFunctionBeginUser;
  if (elements_across <= 0) {
    mesh->element = l_fea;
    mesh->elements_across = d / l_fea;
    PetscFunctionReturn(0);
  }
  PetscCheck(elements_across >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-elements_across %g: linear tetrahedra need at least 2 across a fibre to bend it (Khan & Aidun use "
             "10-12); give -elements_across >= 2",
             elements_across);
  mesh->element = d / elements_across;
  mesh->elements_across = elements_across;
  if (!coupled) PetscFunctionReturn(0);
  // The band the coupling accepts around its element size (coupling/element_size.h).
  const coupling::CouplingParameters built_for;
  const double lo = built_for.l_fea * (1 - built_for.l_fea_tolerance),
               hi = built_for.l_fea * (1 + built_for.l_fea_tolerance);
  PetscCheck(
      mesh->element >= lo && mesh->element <= hi, comm, PETSC_ERR_ARG_OUTOFRANGE,
      "-elements_across %g at -diameter_lu %g makes FE elements of %.3g lattice spacings: the saturated run's "
      "LB-FE coupling interpolates wall velocities and link forces linearly over each surface triangle and "
      "needs triangles of %g to %g spacings (l_fea = %g within %g %%: coarser ones leave lattice nodes between "
      "their nodes, finer ones get about one wall link per node or none); give -elements_across between %.3g and %.3g, "
      "another -diameter_lu, or -fluid none",
      elements_across, d, mesh->element, lo, hi, built_for.l_fea, 100 * built_for.l_fea_tolerance, d / hi, d / lo);
  PetscFunctionReturn(0);
}

PetscErrorCode BuildColumnSolid(MPI_Comm comm, const ColumnGeometry &g, const fem::Material &material, double l_fea,
                                double layer_ratio, const std::string &mesh, fem::Partitioner partitioner,
                                fem::ElasticSolid *solid) {
  DM dm;
  PetscFunctionBeginUser;
  auto str = [](double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
  };
  PetscCall(fem::GenerateMesh(comm,
                              {"column", "--d", str(g.d), "--s", str(g.s), "--layers", std::to_string(g.layers),
                               "--arrangement", geom::ArrangementName(g.arrangement), "--lfea", str(l_fea), "--dx", "1",
                               "--z0", str(g.gap), "--layer-gap", str(g.gap), "--layer-ratio", str(layer_ratio)},
                              mesh));
  std::vector<fem::PhysicalGroup> groups;
  for (PetscInt k = 0; k < g.layers; ++k) {
    const std::string K = std::to_string(k);
    groups.push_back({3, 1 + k, "body_" + K});
    groups.push_back({2, kLateralTag + k, "lateral_" + K});
    groups.push_back({2, kEndATag + k, "end_a_" + K});
    groups.push_back({2, kEndBTag + k, "end_b_" + K});
    groups.push_back({2, kMidplaneTag + k, "midplane_" + K});
  }
  PetscCall(fem::LoadMesh(comm, mesh, groups, partitioner, &dm));
  PetscCall(solid->Setup(dm, material));
  // Mirror planes: the end faces (normal along the axis) and the vertical mid-plane (normal across).
  for (PetscInt k = 0; k < g.layers; ++k) {
    const int axis = k % 2;  // even layers along x, odd along y
    std::array<bool, 3> along{false, false, false}, across{false, false, false};
    along[axis] = true;
    across[1 - axis] = true;
    PetscCall(solid->AddDirichlet(kEndATag + k, along));
    PetscCall(solid->AddDirichlet(kEndBTag + k, along));
    PetscCall(solid->AddDirichlet(kMidplaneTag + k, across));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode AddColumnLoad(const fem::ElasticSolid &solid, const ColumnGeometry &g, double sigma0, Vec F) {
  const PetscReal force[3] = {0, 0, -sigma0 * g.s * g.s};
  PetscFunctionBeginUser;
  PetscCall(solid.AddBodyLoad(g.layers - 1, force, F));
  PetscFunctionReturn(0);
}

PetscErrorCode LayerDisplacements(const fem::ElasticSolid &solid, const ColumnGeometry &g, Vec u,
                                  std::vector<double> *uz) {
  PetscFunctionBeginUser;
  uz->resize(g.layers);
  for (PetscInt k = 0; k < g.layers; ++k) {
    PetscReal mean[3];
    PetscCall(solid.BodyAverage(k, u, mean));
    (*uz)[k] = mean[2];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ColumnFluid(const lbm::LatticeFluid &fluid, PetscInt k_flux, double *bottom_pressure, double *flux) {
  PetscInt start[3], size[3];
  PetscFunctionBeginUser;
  fluid.Ownership(start, size);
  const PetscInt *n = fluid.Size();
  // Sums: density and count at the bottom and top node layers, u_z at the flux plane.
  double local[5] = {0, 0, 0, 0, 0};
  for (PetscInt k = start[2]; k < start[2] + size[2]; ++k) {
    const int which = k == 0 ? 0 : k == n[2] - 1 ? 1 : -1;
    if (which < 0 && k != k_flux) continue;
    for (PetscInt j = start[1]; j < start[1] + size[1]; ++j)
      for (PetscInt i = start[0]; i < start[0] + size[0]; ++i) {
        if (fluid.TypeAt(i, j, k) != lbm::kFluid) continue;
        double rho, u[3];
        fluid.Macroscopic(i, j, k, &rho, u);
        if (which >= 0) {
          local[2 * which] += rho;
          local[2 * which + 1] += 1;
        }
        if (k == k_flux) local[4] += u[2];
      }
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, local, 5, MPI_DOUBLE, MPI_SUM, fluid.Comm()));
  const double rho_bottom = local[1] > 0 ? local[0] / local[1] : 1.0,
               rho_top = local[3] > 0 ? local[2] / local[3] : 1.0;
  *bottom_pressure = (rho_bottom - rho_top) / 3.0;
  *flux = local[4] / static_cast<double>(n[0] * n[1]);
  PetscFunctionReturn(0);
}

}  // namespace lbfe::scenes
