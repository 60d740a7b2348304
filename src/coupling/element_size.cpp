#include "coupling/element_size.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace lbfe::coupling {

PetscErrorCode SurfaceEdgeStats(MPI_Comm comm, const TriangleSurface &s, EdgeStats *stats) {
  PetscFunctionBeginUser;
  std::set<std::pair<PetscInt, PetscInt>> edges;
  for (const auto &t : s.tri)
    for (int k = 0; k < 3; ++k) edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
  double sum = 0, mn = PETSC_MAX_REAL, mx = 0;
  for (const auto &e : edges) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += (s.x[e.first][a] - s.x[e.second][a]) * (s.x[e.first][a] - s.x[e.second][a]);
    const double d = std::sqrt(d2);
    sum += d;
    mn = std::min(mn, d);
    mx = std::max(mx, d);
  }
  double in[2] = {sum, static_cast<double>(edges.size())}, out[2];
  PetscCallMPI(MPI_Allreduce(in, out, 2, MPI_DOUBLE, MPI_SUM, comm));
  PetscCallMPI(MPI_Allreduce(&mn, &stats->min, 1, MPI_DOUBLE, MPI_MIN, comm));
  PetscCallMPI(MPI_Allreduce(&mx, &stats->max, 1, MPI_DOUBLE, MPI_MAX, comm));
  stats->edges = static_cast<PetscInt>(out[1]);
  PetscCheck(stats->edges > 0, comm, PETSC_ERR_ARG_WRONG, "the coupled surface has no triangles");
  stats->mean = out[0] / out[1];
  PetscFunctionReturn(0);
}

PetscErrorCode CheckElementSize(MPI_Comm comm, const EdgeStats &stats, double l_fea, double tolerance, bool *warned) {
  PetscFunctionBeginUser;
  *warned = std::fabs(stats.mean / l_fea - 1.0) > tolerance;
  if (*warned)
    PetscCall(PetscPrintf(comm,
                          "WARNING: surface edges are %.3g lattice spacings on average (min %.3g, max %.3g), far from "
                          "l_fea = %g: regenerate the mesh with element size l_fea * dx for accurate coupling\n",
                          stats.mean, stats.min, stats.max, l_fea));
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
