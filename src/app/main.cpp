// lbfe: lattice Boltzmann fluid + finite element solid for saturated fibrous media.
//   lbfe -help                       the scenes and the common options
//   lbfe -scene NAME -help           the options of one scene
//   lbfe -scene NAME [options]       run it; results in -output DIR (default runs/out/NAME)
#include <petscsys.h>

#include "scenes/scene.h"

static const char help[] =
    "lbfe: lattice Boltzmann (D3Q19) fluid coupled to finite element (P1 tetrahedra) solids.\n"
    "Usage: lbfe -scene NAME [options]   |   lbfe -help   |   lbfe -scene NAME -help\n\n";

int main(int argc, char **argv) {
  int status = 0;
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  PetscErrorCode ierr = lbfe::RunApplication(PETSC_COMM_WORLD, &status);
  if (ierr) status = 1;
  PetscCall(PetscFinalize());
  return status;
}
