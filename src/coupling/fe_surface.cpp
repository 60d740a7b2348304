#include "coupling/fe_surface.h"

namespace lbfe::coupling {

namespace {

PetscErrorCode SourceTopology(const fem::SolidSurface &surface, const MeshPlacement &place, SourceSurface *out) {
  PetscFunctionBeginUser;
  const auto &ids = surface.Vertices();
  out->tri.clear();
  out->body.clear();
  for (const auto &t : surface.Triangles()) {
    if (place.wetted && !place.wetted(t.face_tag)) continue;
    out->tri.push_back(t.v);
    out->body.push_back(t.body);
  }
  // The vertices the wetted triangles use (all of them when every triangle is wetted).
  auto &keep = out->origin;
  keep.clear();
  if (place.wetted) {
    std::vector<char> used(ids.size(), 0);
    for (const auto &t : out->tri)
      for (PetscInt g : t) used[surface.LocalIndex(g)] = 1;
    for (size_t j = 0; j < ids.size(); ++j)
      if (used[j]) keep.push_back(j);
  } else {
    keep.resize(ids.size());
    for (size_t j = 0; j < ids.size(); ++j) keep[j] = j;
  }
  out->vertex.resize(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) out->vertex[i] = ids[keep[i]];
  // A new number for every topology worked out (unique in the process: SourceSurface::topology).
  static uint64_t next_topology = 0;
  out->topology = ++next_topology;
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode SourceFromSolid(const fem::SolidSurface &surface, const MeshPlacement &place, SourceSurface *out) {
  PetscFunctionBeginUser;
  const auto &ids = surface.Vertices();
  const auto &X = surface.ReferencePositions();
  const auto &u = surface.Displacements();
  const auto &v = surface.Velocities();
  PetscCheck(X.size() == 3 * ids.size() && u.size() == X.size() && v.size() == X.size(), PETSC_COMM_SELF,
             PETSC_ERR_ORDER,
             "SolidSurface has %zu vertices but %zu/%zu/%zu position values: call Build and Update first", ids.size(),
             X.size(), u.size(), v.size());
  // The wetted triangles and the vertices they use: the surface's topology is fixed after its
  // Build, so this is worked out on the first call only.
  if (out->origin.empty() || out->origin.size() != out->vertex.size()) PetscCall(SourceTopology(surface, place, out));
  const auto &keep = out->origin;
  out->x.resize(keep.size());
  out->v.resize(keep.size());
  const double to_lu_velocity = place.units.ToLatticeVelocity(1.0);
  for (size_t i = 0; i < keep.size(); ++i) {
    const size_t j = keep[i];
    for (int a = 0; a < 3; ++a) {
      out->x[i][a] = place.units.ToLatticeLength(X[3 * j + a] + u[3 * j + a]) + place.offset[a];
      out->v[i][a] = v[3 * j + a] * to_lu_velocity;
    }
  }
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
