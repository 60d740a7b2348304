// Contact between the triangulated surfaces of several bodies and rigid planes, by surface probes
// (docs/contact.md). Each contact triangle carries probes: the centroids of its n x n sub-triangles
// (n chosen so that they are at most `probe_spacing` apart), each standing for area / n^2. A probe at
// p on body A with outward normal n_A casts a ray along n_A; the first surface of another body that
// faces it (n_B . n_A < 0) within [-depth, reach] gives the gap s (negative: interpenetration) and
// the hit point q = p + s n_A. The traction law (law.h) at s, with the approach speed
// (v_A(p) - v_B(q)) . n_A and the curvature sum at p and q, gives a force f = p a n_A, applied as
// -f at p (spread over A's vertices with p's barycentric weights) and +f at q (over B's).
// Body pairs are probed both ways, each probe counting half, so that the result does not depend on
// which body is called A. Since p and q lie on one line along f, every probe's pair of forces has
// zero net force and zero net torque: contact conserves momentum and angular momentum to round-off.
// A plane (n . x = offset, bodies on the side n . x > offset) is probed from the bodies only:
// s = n . p - offset, force +p a n on the body, the reaction on the plane.
//
// Periodic axes (period L > 0): targets are also placed at their images shifted by -L, 0, +L.
// Nothing here communicates: a rank evaluates the probes of the triangles marked `probe` against
// every triangle marked `target`, so a caller that probes each triangle on exactly one rank and
// gives every rank all targets gets every contact exactly once.
#pragma once

#include <petscsys.h>

#include <algorithm>
#include <array>
#include <vector>

#include "contact/law.h"

namespace lbfe::contact {

using Vec3 = std::array<double, 3>;

struct Plane {
  Vec3 normal{0, 0, 1};  // unit, pointing to the side the bodies are on
  double offset = 0;     // plane: normal . x = offset
  Vec3 velocity{0, 0, 0};
};

// The surfaces as contact sees them, in the caller's units (lengths, velocities).
struct ContactGeometry {
  std::vector<Vec3> x, v;                    // current vertex positions and velocities
  std::vector<std::array<PetscInt, 3>> tri;  // vertex indices, oriented so that (x1-x0)x(x2-x0) points out
  std::vector<PetscInt> body;                // body id per triangle
  std::vector<char> probe;                   // per triangle: carries probes on this rank
  std::vector<char> target;                  // per triangle: can be hit by other bodies' probes
  std::vector<double> curvature;             // per vertex: mean curvature (empty: 0)
};

// Per-vertex mean curvature of a closed or open triangulated surface (1/length): the discrete
// Steiner form H_v = (1/(4 A_v)) sum_{edges e at v} theta_e |e|, theta_e the signed dihedral angle
// (> 0 convex), A_v a third of the area of the triangles at v. Edges with one triangle are skipped.
std::vector<double> MeanCurvature(const ContactGeometry &g);

struct ContactResult {
  std::vector<Vec3> force;                       // per vertex of the geometry
  std::vector<std::array<double, 6>> stiffness;  // per vertex: lumped tangent K_c (xx yy zz xy yz zx)
  std::vector<Vec3> plane_force;                 // force of the bodies on each plane
  double min_gap = PETSC_MAX_REAL;               // smallest gap found (reach when none)
  double max_traction = 0;
  PetscInt active = 0;  // probes within reach
  PetscInt probes = 0;  // probes evaluated
};

struct ContactSetup {
  ContactLaw law;
  std::vector<Plane> planes;
  Vec3 period{0, 0, 0};      // per axis, 0: not periodic
  double probe_spacing = 1;  // largest distance between probes
  double depth = 1;          // how far behind the surface an interpenetrating partner is still found
  bool body_contact = true;  // probe body pairs (false: planes only)
};

class SurfaceContact {
 public:
  PetscErrorCode Setup(MPI_Comm comm, const ContactSetup &setup);
  // Forces (and, with `tangent`, the lumped tangent stiffness) at the current geometry. Local.
  PetscErrorCode Evaluate(const ContactGeometry &g, ContactResult *out, bool tangent = false);
  const ContactSetup &Parameters() const { return setup_; }
  // Moves plane i (a plate under prescribed motion or load).
  void SetPlane(size_t i, const Plane &p) { setup_.planes[i] = p; }
  void SetLaw(const ContactLaw &law) { setup_.law = law; }
  // The most probes per triangle edge: more means a diverged surface (a triangle stretched far
  // beyond its mesh size) or a probe spacing far below the mesh's; Evaluate refuses it.
  static constexpr PetscInt kMaxSubdivisions = 64;
  // Probes per triangle edge (n) for a triangle whose longest edge is `edge` (kMaxSubdivisions + 1
  // for anything beyond, an infinite or NaN edge too).
  PetscInt Subdivisions(double edge) const;
  // The same for triangle (x0, x1, x2) of twice the given area, and the area each probe stands for.
  PetscInt ProbeSubdivisions(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, double twice_area, double *area) const;
  // Candidate layouts built since Setup (a measure of the reuse).
  PetscInt Layouts() const { return layouts_; }

 private:
  struct Cell {
    std::vector<PetscInt> items;  // placed targets
  };
  struct Target {
    PetscInt tri;
    Vec3 shift;
  };
  PetscErrorCode CheckSurface(const ContactGeometry &g) const;
  void BuildGrid(const ContactGeometry &g);
  bool LayoutStale(const ContactGeometry &g);
  bool PlanesMoved() const;
  void Layout(const ContactGeometry &g);
  void LayoutProbes(const ContactGeometry &g, PetscInt t, const std::vector<PetscInt> &items);
  void LayoutPlanes(const ContactGeometry &g);
  bool NearLine(const ContactGeometry &g, PetscInt item, const Vec3 &p, const Vec3 &n, double margin) const;
  // The longest ray: probes look from -depth to +reach along their normal.
  double RayLength() const { return std::max(setup_.law.Reach(), setup_.depth); }
  // How far the candidate boxes reach beyond the rays: the layout is reused while every vertex
  // (and every plane) has moved less than half of it and no live triangle's normal has turned by
  // more than Slack / (2 RayLength) (so that no ray's point has moved by more than Slack).
  double Slack() const { return 0.1 * RayLength(); }
  void Candidates(const Vec3 &lo, const Vec3 &hi, std::vector<PetscInt> *out);
  // A facing target triangle, ready for rays of one direction (FacingTargets).
  struct RayTarget {
    PetscInt item;  // index in targets_ (-1: not facing, or parallel to the rays)
    Vec3 a, P, Q, R;
  };
  // A probing triangle that has candidate targets at the layout: its subdivisions then, its
  // candidates (targets_ indices, ascending) in live_items_ and its probes that have candidates.
  struct LiveTriangle {
    PetscInt tri, ns;
    Vec3 normal;  // unit, at the layout (0: degenerate then; its probes list all within reach)
    // Squared longest edges strictly between which Subdivisions surely still gives ns (a margin
    // of 1e-12 relative on the thresholds: LayoutStale's check without a square root).
    double same_lo2, same_hi2;
    PetscInt item_begin, item_end;
    PetscInt probe_begin, probe_end;
  };
  // A probe (ProbeWeights(ns)[weight]) and its candidates, as positions in its triangle's items.
  struct LiveProbe {
    PetscInt weight, begin, end;
  };
  // A live triangle's (x1 - x0) x (x2 - x0) and its length, this step.
  struct LiveCross {
    Vec3 nn;
    double len;
  };
  // A candidate target (targets_ item) at this step: its first vertex a, edges e1, e2, N = e1 x e2.
  struct ItemGeometry {
    Vec3 a, e1, e2, N;
  };
  void LiveNormals(const ContactGeometry &g);
  void PlaceItems(const ContactGeometry &g);
  void FacingTargets(const ContactGeometry &g, const LiveTriangle &lt, const Vec3 &n);
  void ProbeTriangle(const ContactGeometry &g, const LiveTriangle &lt, const LiveCross &cross, ContactResult *out,
                     bool tangent);
  void ProbePlane(const ContactGeometry &g, PetscInt t, size_t ip, ContactResult *out, bool tangent);

  MPI_Comm comm_ = MPI_COMM_NULL;
  ContactSetup setup_;
  double cell_ = 1;
  Vec3 grid_lo_{0, 0, 0};
  std::array<PetscInt, 3> grid_n_{0, 0, 0};
  std::vector<Target> targets_;
  std::vector<PetscInt> cell_begin_, cell_items_;
  std::vector<PetscInt> stamp_;
  PetscInt stamp_value_ = 0;
  std::vector<PetscInt> scratch_;
  std::vector<RayTarget> rays_;             // per item of the triangle being probed
  std::vector<Vec3> normal_;                // per target triangle in use: (x1 - x0) x (x2 - x0)
  std::vector<std::array<double, 6>> box_;  // per triangle: its bounding box (lo, hi) at the layout
  std::vector<LiveTriangle> live_;          // ascending triangle
  std::vector<PetscInt> live_items_;
  std::vector<LiveProbe> live_probes_;
  std::vector<PetscInt> probe_items_;              // per live probe: positions in its triangle's items
  std::vector<PetscInt> used_targets_;             // the target triangles of live_items_, once each
  std::vector<PetscInt> used_items_;               // the targets_ items of live_items_, once each
  std::vector<PetscInt> item_slot_;                // per live item: its position in used_items_
  std::vector<ItemGeometry> item_geom_;            // per used item, this step (PlaceItems)
  std::vector<LiveCross> live_cross_;              // per live triangle, this step (LiveNormals)
  std::vector<std::pair<PetscInt, size_t>> near_;  // (triangle, plane) pairs within reach + slack, ascending
  std::vector<Plane> layout_planes_;               // the planes at the plane layout
  std::vector<Vec3> layout_x_;                     // vertex positions at the layout
  size_t layout_tris_ = 0;
  PetscInt layouts_ = 0;
  PetscInt too_fine_ = -1;  // a triangle near a plane with more than kMaxSubdivisions (Evaluate)
};

}  // namespace lbfe::contact
