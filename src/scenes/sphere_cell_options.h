// The options of the simple cubic sphere cell that sphere-array, fixed-sphere, settling-sphere and
// moving-sphere share, so that the same -solid_fraction and -diameter_lu build the same cell in each
// (geom::SimpleCubicLatticeCell).
#pragma once

#include <cmath>

#include "core/options.h"

namespace lbfe {

// -solid_fraction into *c (0 < c <= pi/6) and -diameter_lu into *d (>= min_diameter); the values
// passed in are the scene's defaults.
inline PetscErrorCode ReadSphereCellOptions(OptionsBlock &opts, double min_diameter, double *c, double *d) {
  PetscFunctionBeginUser;
  PetscCall(opts.Real("-solid_fraction", "sphere volume fraction c (simple cubic: c <= pi/6)", c, 0.0, M_PI / 6, true,
                      false));
  PetscCall(opts.Real("-diameter_lu", "sphere diameter in lattice units (sets the cube side)", d, min_diameter));
  PetscFunctionReturn(0);
}

}  // namespace lbfe
