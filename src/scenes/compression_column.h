// The pieces of the compression column (scene `compression`, docs/compression.md): the stack's
// periodic cell and its FE fibres with their symmetry conditions, the load, the dry (static)
// compression, and the lattice observables of the consolidating column. Lattice units throughout.
//
// Geometry: -layers N layers of the orthogonal stack (src/geometry/microstructure.h), one fibre per
// layer in the s x s periodic cell, layer l's axis at z = g + (l + 1/2) d + l g (g: the contact
// law's onset gap, so that at zero load every crossing and the bottom wall sit where the repulsion
// starts). Each fibre spans one period along its axis with its end faces on mirror-symmetry planes
// through the crossings (python/lbfe/meshes.py `column`): they get u . axis = 0; the vertical plane
// through its axis is a mirror plane of the whole periodic structure too, so its normal
// displacement is zero there (the internal group midplane_K), which also removes the fibre's
// lateral rigid mode. The fluid sees the lateral surfaces only; the lattice closes each fibre's
// open tube with its periodic images.
// Column height H = N (d + g): the top of the top layer above the bottom wall.
#pragma once

#include <string>

#include "fem/elasticity.h"
#include "fem/mesh.h"
#include "geometry/microstructure.h"
#include "lbm/lattice.h"

namespace lbfe::scenes {

inline constexpr PetscInt kLateralTag = 1001, kEndATag = 2001, kEndBTag = 3001, kMidplaneTag = 4001;

struct ColumnGeometry {
  geom::Arrangement arrangement = geom::Arrangement::Staggered;
  PetscInt layers = 4;
  double d = 8;         // fibre diameter (lu)
  double s = 0;         // in-layer spacing = lateral period (whole nodes)
  double gap = 0;       // onset gap between layers and to the wall
  double porosity = 0;  // 1 - pi d / (4 s) with the rounded s
  double Height() const { return layers * (d + gap); }
};

// s = pi d / (4 (1 - n)) rounded to whole nodes; errors when the rounded cell's porosity is more
// than 0.01 from the one asked for, naming the diameter that would give it.
PetscErrorCode ColumnGeometryFor(MPI_Comm comm, geom::Arrangement a, double porosity, double d, PetscInt layers,
                                 double gap, ColumnGeometry *g);

// The FE element size of the column's fibres (lattice units) and the elements across a fibre.
struct ColumnMesh {
  double element = 2;          // h (lu)
  double elements_across = 4;  // N = d / h
};

// h = d / elements_across when elements_across > 0 (at least 2: linear tetrahedra need two across a
// fibre to bend it at all), else h = l_fea. A saturated column (`coupled`) hands the fibres' surface
// triangles to the LB-FE coupling, which moves the lattice's wall links with the velocity
// interpolated linearly over each triangle and spreads their forces back the same way; it is built
// for triangles of l_fea = 2 lattice spacings and warns beyond +-50 % of that (coupling/
// element_size.h). Triangles coarser than 3 spacings leave lattice nodes between surface nodes whose
// wall the linear triangle cannot follow; finer than 1 spacing, a surface node gets about one wall
// link or none (D3Q19 cuts a few links per lattice spacing squared of wall), so the fluid force on
// the surface turns into node-to-node noise. A given -elements_across whose h falls outside [1, 3]
// spacings is refused for a saturated run, naming the N that fit. The dry column has no coupling and
// takes any N >= 2.
PetscErrorCode ColumnMeshFor(MPI_Comm comm, double d, double elements_across, double l_fea, bool coupled,
                             ColumnMesh *mesh);

// Meshes the column (lbfe.meshes column, element size l_fea lattice spacings on the section, axial
// layers layer_ratio l_fea thick), loads it and applies the symmetry conditions. `mesh` is the path
// to write it to.
PetscErrorCode BuildColumnSolid(MPI_Comm comm, const ColumnGeometry &g, const fem::Material &material, double l_fea,
                                double layer_ratio, const std::string &mesh, fem::Partitioner partitioner,
                                fem::ElasticSolid *solid);

// The applied stress sigma0 over the cell (force sigma0 s^2 down) on the top layer's fibre, spread
// like its weight (a uniform traction on the top layer, docs/references.md, Consolidation's loaded drained surface).
PetscErrorCode AddColumnLoad(const fem::ElasticSolid &solid, const ColumnGeometry &g, double sigma0, Vec F);

// Mean z displacement of each layer's fibre (collective); [layers - 1] is the loaded top.
PetscErrorCode LayerDisplacements(const fem::ElasticSolid &solid, const ColumnGeometry &g, Vec u,
                                  std::vector<double> *uz);

// The column's fluid observables (collective): the pore pressure (rho - rho_top)/3 at the bottom
// wall's node layer, rho_top the mean density of the top node layer (the drained reservoir), and
// the superficial velocity through the plane at node layer k_flux.
PetscErrorCode ColumnFluid(const lbm::LatticeFluid &fluid, PetscInt k_flux, double *bottom_pressure, double *flux);

}  // namespace lbfe::scenes
