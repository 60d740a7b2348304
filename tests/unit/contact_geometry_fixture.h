// Test geometry for the contact tests: coupling::AppendIcosphere's geodesic sphere as a contact
// body (every triangle carries probes and can be hit).
#pragma once

#include "contact/surface_contact.h"
#include "coupling/synthetic_surfaces.h"

namespace lbfe::contact {

// Icosphere of radius r at c (outward triangles), `level` subdivisions, appended to g as `body`.
inline void AddIcosphere(ContactGeometry *g, double r, const Vec3 &c, int level, PetscInt body) {
  coupling::TriangleSurface s;
  coupling::AppendIcosphere(c, r, level, body, &s);
  const PetscInt base = static_cast<PetscInt>(g->x.size());
  g->x.insert(g->x.end(), s.x.begin(), s.x.end());
  g->v.insert(g->v.end(), s.v.begin(), s.v.end());
  for (const auto &tr : s.tri) g->tri.push_back({base + tr[0], base + tr[1], base + tr[2]});
  g->body.insert(g->body.end(), s.body.begin(), s.body.end());
  g->probe.resize(g->tri.size(), 1);
  g->target.resize(g->tri.size(), 1);
}

}  // namespace lbfe::contact
