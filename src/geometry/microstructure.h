// Model micro-structures (docs/references.md, Micro-structures), in lattice units. python/lbfe/geometry.py mirrors
// every position here exactly (tests/unit/test_geometry_python.cpp fails if they diverge).
//
// Orthogonal fibre stacks: layers of parallel cylinders of diameter d, in-layer spacing s >= d.
// Layer l (l = 0, 1, ...) has its axes at height z_l = z0 + (l + 1/2) d (layer pitch d: successive
// layers touch along their crossing points); even layers run along x (spaced in y), odd layers along
// y (spaced in x). Fibre j of a layer sits at in-plane offset o_l + j s, with
//   inline:    o_l = s/2 for every layer (same-orientation layers stacked directly);
//   staggered: o_l = s/4 for layers l = 0, 1 (mod 4) and 3s/4 for l = 2, 3 (mod 4), so every
//              second layer of one orientation is shifted by s/2 and loads land mid-span.
// Smallest periodic cell: in-plane s x s (one fibre per layer), through-plane 2d for inline (one
// x-layer and one y-layer repeat) and 4d for staggered (the shift repeats every second layer of
// each orientation, i.e. every fourth layer). Each fibre is unbounded along its axis.
// Porosity of either, exact: n = 1 - (2 pi d^2 s / 4) / (2 d s^2) = 1 - pi d / (4 s); minimum
// 1 - pi/4 = 0.2146 at s = d (fibres of one layer touch).
//
// Simple cubic spheres: cubic cell of side L with one sphere of radius a at its centre,
// solid fraction c = (4/3) pi a^3 / L^3 <= pi/6 (spheres touch).
// Square cylinder array (transverse flow): square cell of side L with one cylinder of radius a
// along z at its centre, unbounded, in a periodic slab of given thickness; c = pi a^2 / L^2 <= pi/4.
#pragma once

#include <petscsys.h>

#include <memory>
#include <string>
#include <vector>

#include "geometry/shapes.h"

namespace lbfe::geom {

enum class Arrangement { Inline, Staggered };
// "inline" / "staggered" (the names used by options, meshes.py and geometry.py).
const char *ArrangementName(Arrangement a);
PetscErrorCode ParseArrangement(MPI_Comm comm, const std::string &name, Arrangement *a);

struct StackParams {
  double diameter = 0;  // d, lattice units
  double spacing = 0;   // s >= d, lattice units
  int layers = 0;       // number of layers (>= 1)
  Arrangement arrangement = Arrangement::Staggered;
  int fibres_per_layer = 1;  // in-plane period = fibres_per_layer * s
};

// One fibre of a stack: its axis runs along x (direction 0) or y (direction 1) through `centre`;
// the along-axis coordinate of centre is the middle of the in-plane period.
struct FibreAxis {
  int layer = 0;
  int direction = 0;
  Point centre{0, 0, 0};
};

// Errors naming the bad value: d > 0, s >= d (no overlap in a layer), layers >= 1, fibres >= 1.
PetscErrorCode CheckStackParams(MPI_Comm comm, const StackParams &p);
// Layers in the smallest periodic cell: 2 (inline) or 4 (staggered).
int StackPeriodLayers(Arrangement a);
// In-plane offset o_l of layer l (see the header comment).
double LayerOffset(Arrangement a, double spacing, int layer);
// All fibre axes of the stack, layer by layer, fibre j in increasing in-plane offset.
std::vector<FibreAxis> StackFibreAxes(const StackParams &p, double z0 = 0.0);

// n = 1 - pi d / (4 s), and its inversions.
double StackPorosity(double diameter, double spacing);
PetscErrorCode StackSpacingForPorosity(MPI_Comm comm, double diameter, double porosity, double *spacing);
PetscErrorCode StackDiameterForPorosity(MPI_Comm comm, double spacing, double porosity, double *diameter);

// Smallest periodic cell [0, s]^2 x [0, period d], periodic on all axes (p.layers and
// p.fibres_per_layer are ignored).
PetscErrorCode BuildStackUnitCell(MPI_Comm comm, double diameter, double spacing, Arrangement a,
                                  std::unique_ptr<Assembly> *cell);
// A finite column for compression: p.layers layers from z0, in a domain of the given height,
// periodic in x and y with period p.fibres_per_layer * s, not periodic in z.
PetscErrorCode BuildStackColumn(MPI_Comm comm, const StackParams &p, double z0, double height,
                                std::unique_ptr<Assembly> *column);

// Sphere radius a = L (3c / (4 pi))^(1/3) for a cell of side L, and the side for a radius.
PetscErrorCode SimpleCubicRadius(MPI_Comm comm, double side, double solid_fraction, double *radius);
PetscErrorCode SimpleCubicSide(MPI_Comm comm, double radius, double solid_fraction, double *side);
PetscErrorCode BuildSimpleCubicCell(MPI_Comm comm, double side, double solid_fraction, std::unique_ptr<Assembly> *cell);
// The lattice cell of a simple cubic array for a sphere of the given diameter: the side L is the
// nearest whole number of nodes (at least min_side), and the radius then follows from c.
PetscErrorCode SimpleCubicLatticeCell(MPI_Comm comm, double diameter, double solid_fraction, PetscInt min_side,
                                      PetscInt *side, double *radius);

// Cylinder radius a = L sqrt(c / pi), and the side for a radius.
PetscErrorCode SquareArrayRadius(MPI_Comm comm, double side, double solid_fraction, double *radius);
PetscErrorCode SquareArraySide(MPI_Comm comm, double radius, double solid_fraction, double *side);
// Cell [0, L]^2 x [0, thickness], periodic on all axes.
PetscErrorCode BuildSquareArrayCell(MPI_Comm comm, double side, double solid_fraction, double thickness,
                                    std::unique_ptr<Assembly> *cell);

}  // namespace lbfe::geom
