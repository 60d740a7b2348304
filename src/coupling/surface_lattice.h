// The solid surface on the lattice: cut links, solid nodes, covered and uncovered nodes.
//
// The surface is a set of triangles (the boundary facets of the FE mesh at X + u) in lattice units,
// each belonging to one closed body. A SurfaceLattice covers the lattice nodes a rank owns plus a
// halo, and from the triangles near it finds
//   - which nodes are inside a body (solid, with the body's id) and which are fluid;
//   - every D3Q19 link from an owned fluid node into a solid node: the crossing fraction q, the
//     triangle crossed and the barycentric weights of the crossing point (docs/references.md, Coupling);
//   - when the surface has moved, the owned nodes it covered (fluid -> solid) and uncovered.
//
// Robustness: every crossing is decided by one watertight predicate (2-D edge functions in the plane
// normal to the link, with a top-left rule for exact zeros), so a link through an edge or vertex
// shared by two triangles is cut exactly once, whatever the triangles' orientation. Insideness is
// the parity of crossings per body (so touching or overlapping bodies do not spoil each other), and
// periodic axes are handled by placing shifted images of the triangles.
//
// Cost: the initial Build classifies the region by one column scan. Update re-classifies only the
// nodes the surface can have swept: with every vertex moved by at most m, each surface point moved
// by at most m along a segment, so a node farther than m from every current triangle (box grown by
// m, and plane distance) was never touched and keeps its state. The swept nodes get their state from
// a nearby node outside that band (old state) and the parity of crossings between the two. The rest
// of the lattice is not visited; a surface creeping by 1e-4 per step re-classifies only the few nodes
// within 1e-4 of it.
// Reuse while the surface moves little: the voxel bins, the near flags and each link's candidate
// triangles are built for the triangles' boxes grown by kSlack, and a candidate is dropped only when
// its plane is more than kSlack |n|_1 from both ends of the link, so they stay supersets of what the
// current triangles need until some vertex has moved more than kSlack (along any axis) from where it
// was at layout time (or the placed triangles change); only then are they rebuilt. The link set is
// re-collected only when a node state changed. Each link's q and weights follow the surface (the
// weights move u_b and the force spreading with it): a full search over its few candidates, with the
// same filters in the same triangle order as a fresh Build, records how far the candidates it did not
// cross are from the link; while the surface has moved less than that since, only the crossed
// triangle is tested again, and while that triangle's vertices have moved less than the link
// tolerance since the crossing was computed, not even that (the crossing is kept; see
// SetLinkTolerance for the error this admits; ReEvaluated lists the links that were not kept).
// With tolerance 0 every link is re-intersected every Update and the result is that of a fresh
// Build, bit for bit. Which links exist never depends on the tolerance. The interpolated boundary
// (-lbm_boundary interpolated) takes each link's q; half-way bounce-back ignores it.
// Per-triangle bounds (SetTriangleBounds) skip the per-step passes over every placed triangle
// while the motion since a measurement cannot have changed what they would find: the swept-node
// band visits a triangle only once it may have come as near a node as its clearance allowed, a
// triangle's drift is computed only when its bound reaches the link tolerance (or a link reads it),
// and while the layout's and the periodic images' bounds hold the placed triangles are moved to
// the current surface only when read (Sync). The results are the same to the bit.
#pragma once

#include <petscsys.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "lbm/d3q19.h"

namespace lbfe::coupling {

using Vec3 = std::array<double, 3>;
using Index3 = std::array<PetscInt, 3>;

// D3Q19 velocities: the lattice's one table (lbm/d3q19.h): 0 rest, 1-6 (±1,0,0)-type, 7-18
// (±1,±1,0)-type.
constexpr int kQ = lbm::kQ;
inline constexpr const auto &kVelocity = lbm::kC;

// A triangulated surface in lattice units (the FE boundary at its current position).
struct TriangleSurface {
  std::vector<Vec3> x;                       // vertex positions (unwrapped: may lie outside [0, n])
  std::vector<Vec3> v;                       // vertex velocities (lattice units per step)
  std::vector<std::array<PetscInt, 3>> tri;  // vertex indices (orientation not required)
  std::vector<PetscInt> body;                // body id >= 0 per triangle; each body's surface is closed
  // A number that changes whenever tri or body change, so that a consumer can tell they did not
  // without comparing them; 0 (the default, for surfaces built by hand): unknown, compare.
  // SurfaceExchange::Route numbers every connectivity it produces.
  uint64_t topology = 0;
};

// The lattice and the part of it this rank owns.
struct LatticeBox {
  Index3 n{0, 0, 0};  // nodes per axis; the domain spans [0, n]
  std::array<bool, 3> periodic{false, false, false};
  Index3 lo{0, 0, 0}, hi{0, 0, 0};  // owned nodes [lo, hi), global indices
};

// A link from fluid node `node` along c_dir into the solid. Its crossing point, in the coordinates of
// the triangle's vertices (the torque arm), is sum_k w_k x_k (LinkPoint in transfer.h).
struct CutLink {
  Index3 node;   // fluid node, global index in [0, n)
  int dir;       // D3Q19 direction pointing into the solid
  double q;      // crossing at node + q c_dir, q in (0, 1]
  PetscInt tri;  // triangle crossed (index into the TriangleSurface)
  Vec3 w;        // barycentric weights of the crossing on the triangle's vertices (sum 1)
  PetscInt body;
};

// A node whose state changed in the last Update, with the surface point closest to it.
struct FlippedNode {
  Index3 node;    // global index in [0, n)
  PetscInt body;  // the body that covered it (covered) or left it (uncovered)
  PetscInt tri;
  Vec3 w;      // barycentric weights of the closest surface point
  Vec3 point;  // that point, in the triangle's vertex coordinates
};

class SurfaceLattice {
 public:
  // halo: nodes beyond the owned block whose state is kept (>= 2; wider helps the local inside test
  // near rank boundaries).
  PetscErrorCode Setup(const LatticeBox &box, PetscInt halo = 5);
  // Classifies every node of the region from scratch. `s` must hold every triangle of every body
  // whose extent reaches the region (used once, at start).
  PetscErrorCode Build(const TriangleSurface &s);
  // After the surface moved: re-classifies the nodes it can have swept, records covered and
  // uncovered owned nodes, and rebuilds the cut links. `motion` bounds every vertex's displacement
  // (Euclidean, lattice spacings) since the last Build or Update; at most half a spacing. `s` needs
  // only the triangles that reach the region.
  PetscErrorCode Update(const TriangleSurface &s, double motion = 0.5);
  // Re-evaluation tolerance (lattice spacings, >= 0) for the crossings of the cut links. A link's q,
  // weights and crossed triangle are kept from the last exact evaluation while no vertex of that
  // triangle has moved more than `tolerance` (Euclidean) since; its crossing point is the kept
  // weights at the current vertices (so u_b, force spreading and the torque arm use one point, and
  // the transfer still conserves force and torque exactly). Error bound: the kept point
  // X = sum w_k p_k lies in the current triangle's plane within `tolerance` of the link, so it is at
  // most tol (1 + 1/|cos a|) from the exact crossing (a: angle between link and triangle normal) and
  // each weight is off by at most that over the triangle's altitude h_k at vertex k,
  //   |w_k - w_k,exact| <= tol (1 + 1/|cos a|) / h_k   (~ tolerance / triangle size),
  // measured on the kept triangle (extended beyond its edges when the exact crossing has slid onto a
  // neighbour); q is off by at most tol / (|cos a| |c_i|). 0: every link exact, every Update.
  PetscErrorCode SetLinkTolerance(double tolerance);
  double LinkTolerance() const { return link_tolerance_; }
  static constexpr double kDefaultLinkTolerance = 1e-3;

  const std::vector<CutLink> &Links() const { return set_.links; }
  // The links whose q, triangle or weights the last Build or Update computed (ascending indices into
  // Links()); every other link has the values it had before. When LinkListChanged(), indices refer to
  // the new list and a caller keeping per-link copies takes them all again.
  const std::vector<PetscInt> &ReEvaluated() const { return evaluated_; }
  const std::vector<FlippedNode> &Covered() const { return covered_; }
  const std::vector<FlippedNode> &Uncovered() const { return uncovered_; }
  // Body id at a global node index inside the region (wrapped or not), -1 for fluid.
  PetscInt BodyAt(const Index3 &g) const;
  // Number of owned solid nodes.
  PetscInt OwnedSolidCount() const;
  // Nodes re-classified in the last Update (a measure of the local work).
  PetscInt LastReclassified() const { return reclassified_; }
  // Bin/flag layouts built and link sets collected since Setup (a measure of the reuse).
  PetscInt LayoutBuilds() const { return layout_builds_; }
  PetscInt LinkCollections() const { return link_collections_; }
  // Partial re-collections (links next to flipped nodes only), links searched over all their
  // candidates and crossings computed exactly (searched or re-tested), since Setup.
  PetscInt PartialCollections() const { return partial_collections_; }
  PetscInt FullSearches() const { return full_searches_; }
  // Links that crossed no triangle and took the nearest point of their body (a periodic seam).
  PetscInt SeamLinks() const { return seam_links_; }
  PetscInt ExactEvaluations() const { return exact_evaluations_; }
  // Per-triangle bounds that let an Update skip a placed triangle (on by default): a triangle whose
  // lower bound on the distance to every region node, minus the motion bounds given to Update since
  // it was measured, is still positive cannot have swept a node and is not visited by the swept-node
  // band; a triangle whose drift, plus those motion bounds since it was computed, is still below the
  // link tolerance cannot have passed it and its drift is not computed again (it is computed exactly
  // wherever a link's decision or record needs it). Either skip changes no result: the node states,
  // flips, links, crossings and ReEvaluated() are those of `false` (every triangle every Update), to
  // the bit; only the work differs. For tests.
  void SetTriangleBounds(bool on) { bounds_ = on; }
  // Placed triangles visited by the swept-node band, and exact triangle drifts computed, since Setup.
  PetscInt SweptTriangles() const { return swept_triangles_; }
  PetscInt DriftEvaluations() const { return drift_evaluations_; }
  // Updates that left every placed triangle where it was until read (the layout's and the images'
  // bounds held).
  PetscInt LazyPlacements() const { return lazy_placements_; }
  // Whether the last Update changed the link list (which links, in which order), so that only the
  // link velocities need handing on when it did not.
  bool LinkListChanged() const { return link_list_changed_; }
  // Seconds spent in Update since Setup: placing the triangles and (when needed) the layout; the node
  // states and flipped nodes; the link set and its crossings.
  struct UpdateSeconds {
    double place = 0, classify = 0, links = 0;
  };
  const UpdateSeconds &Seconds() const { return seconds_; }
  // How far (lattice spacings) a triangle's bounding box may move before the layout is rebuilt.
  static constexpr double kSlack = 0.1;
  const LatticeBox &Box() const { return box_; }
  // What a restart on the same ranks needs to continue bit for bit (coupling/coupling_state.h): the
  // layout the kept crossings were found under, each placed triangle's reference position and reset
  // flag, and each link's crossing and search state, flattened.
  void SaveKept(std::vector<double> *out) const;
  // After Build, with the triangles `s` of the run that saved it (the same routing): places them,
  // puts the saved layout, references and links back (*restored), or, when they do not match (other
  // triangles, other links), lays the triangles out afresh (the crossings exact at `s`).
  PetscErrorCode RestoreKept(const TriangleSurface &s, const std::vector<double> &in, bool *restored);

 private:
  // The links and what is kept with each: the position of its fluid node (region coordinates) and
  // its region index; its candidate placed triangles cand_items[cand_begin[l] .. cand_begin[l + 1]);
  // from its last full search, the placed triangle it crossed (-1: search again), the smallest
  // distance of any other candidate to it, and motion_total_ then; from its last exact evaluation,
  // how far its crossed triangle then was from that triangle's reference position (drift, see
  // tri_drift_). Ordered by fluid node, then direction.
  struct LinkSet {
    std::vector<CutLink> links;
    std::vector<Vec3> origin;
    std::vector<PetscInt> source;
    std::vector<PetscInt> cand_begin{0}, cand_items;
    std::vector<PetscInt> winner;
    std::vector<double> margin, motion, drift;
    void Clear();
    // Appends link l of `from` with its candidates and search state.
    void Append(const LinkSet &from, size_t l);
  };
  struct Placed {  // a triangle, or its periodic image, near the region
    std::array<Vec3, 3> p;
    Vec3 lo, hi;  // bounding box
    Vec3 n;       // (p1 - p0) x (p2 - p0)
    double d;     // n . p0
    Vec3 shift;
    PetscInt tri, body;
  };
  static constexpr int32_t kFluid = -1, kUnknown = -2;

  PetscErrorCode Place(const TriangleSurface &s, bool whole_bodies);
  // Periodic images [mlo, mhi] (in periods per axis) of a box that meet the region plus one spacing;
  // the same along one axis.
  void ImageRange(const Vec3 &lo, const Vec3 &hi, PetscInt mlo[3], PetscInt mhi[3]) const;
  void AxisImageRange(int a, double lo, double hi, PetscInt *mlo, PetscInt *mhi) const;
  // The fast form of Place + Geometry + LayoutHolds for the same triangles as the last Place, each
  // with the same periodic images: moves the placed triangles in place. False (nothing decided) when
  // the triangles or an image changed; then *holds is whether the layout still covers them. `motion`:
  // the Update's; while the layout's bound (LayoutBound) says every vertex is within kSlack of its
  // layout position, the per-triangle slack test is skipped.
  bool PlaceAgain(const TriangleSurface &s, double motion, bool *holds);
  // Placed triangle i at the positions of the Update's surface (surface_), unless it is already: the
  // same arithmetic as PlaceAgain. PlaceAgain leaves every triangle to this when the layout's and the
  // periodic images' bounds both hold.
  void Sync(size_t i) const {
    if (synced_[i] == epoch_) return;
    Placed &pl = placed_[i];
    const auto &tv = surface_->tri[pl.tri];
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) pl.p[k][a] = surface_->x[tv[k]][a] + pl.shift[a];
    SetGeometry(&pl);
    synced_[i] = epoch_;
  }
  // How far (lattice spacings) the box of triangle t (bounds lo, hi) may move before its image range
  // m can change (0 when it is within rounding of a change).
  double ImageSlack(const Vec3 &lo, const Vec3 &hi, const std::array<PetscInt, 6> &m) const;
  // Upper bound on every placed vertex's distance from its layout position after `motion` more.
  double LayoutBound(double motion) const { return layout_dev_ + (motion_total_ + motion - layout_at_); }
  // The largest distance of a placed vertex from its layout position (the same sequence).
  double LayoutDeviation() const;
  // Whether a box [lo, hi] has the image range m (ImageRange's mlo then mhi), mostly without dividing.
  bool SameImages(const Vec3 &lo, const Vec3 &hi, const std::array<PetscInt, 6> &m) const;
  // Bounding box, normal and plane offset of a placed triangle at its current position.
  static void SetGeometry(Placed *pl);
  // Every vertex of `a` within kSlack (per axis) of the same vertex of `b`.
  static bool WithinSlack(const Placed &a, const Placed &b) {
    for (int k = 0; k < 3; ++k)
      for (int x = 0; x < 3; ++x)
        if (std::fabs(a.p[k][x] - b.p[k][x]) > kSlack) return false;
    return true;
  }
  // ... of every placed triangle.
  void Geometry();
  // Whether the layout still covers the placed triangles: the same (triangle, image) sequence, each
  // vertex within kSlack (max norm) of its position at layout time.
  bool LayoutHolds() const;
  // Bins and near flags for the current boxes grown by kSlack; near_list_ sorted.
  void Layout();
  // Its bins and near flags, from layout_.
  void BinLayout();
  // RestoreKept's steps; false when the saved state is not for these placed triangles or links.
  bool RestoreKeptLayout(const std::vector<double> &in, size_t *pos);
  bool RestoreKeptLinks(const std::vector<double> &in, size_t pos);
  PetscErrorCode ClassifyByColumns();
  // swept_: the region nodes within `motion` of a current placed triangle, sorted; marked in near_
  // with bit 2.
  void MarkSwept(double motion);
  PetscErrorCode ReclassifyNear();
  // Link set from the node states, with each link's candidate triangles (layout boxes).
  PetscErrorCode CollectLinks();
  // The same after the nodes `changed` (region indices, sorted) changed state and nothing else did:
  // only the links from those nodes and their neighbours are collected again, the others are kept
  // with their search state.
  PetscErrorCode CollectLinksNear(const std::vector<PetscInt> &changed);
  // Appends the links of owned fluid region node r (none unless it may own a link) to `out`.
  PetscErrorCode AppendLinksFrom(PetscInt r, LinkSet *out) const;
  // q, triangle and weights of every collected link at the current triangle positions. A link whose
  // other candidates all missed it by more than the surface has moved since (LinkSet::margin) tests
  // only the triangle it crossed; a new link searches all its candidates.
  PetscErrorCode EvaluateLinks();
  // Its steps: the links to evaluate (evaluated_), one candidate's crossing test, the full search of
  // one link.
  void SelectLinksToEvaluate(bool keep);
  bool TestCandidate(PetscInt c, const Vec3 &o, const Vec3 &llo, const Vec3 &lhi, CutLink *best, double *clearance,
                     bool known) const;
  PetscErrorCode SearchLink(size_t l, const Vec3 &llo, const Vec3 &lhi, bool keep);
  // tri_drift_ at the current positions; the triangles past the tolerance (or marked in tri_reset_)
  // take their current position as reference.
  void DriftFromReference();
  // The drift of placed triangle t at the current positions, computed (ExactDrift) unless it was
  // this Update; and an upper bound on it from the last computation and the motion since.
  double ExactDrift(size_t t);
  double CurrentDrift(size_t t) { return tri_drift_at_[t] == motion_total_ ? tri_drift_[t] : ExactDrift(t); }
  double DriftBound(size_t t) const { return tri_drift_[t] + (motion_total_ - tri_drift_at_[t]); }
  // A lower bound (at most kClearanceReach) on the distance from a placed triangle to every region node.
  double SweepClearance(const Placed &pl) const;
  // Every triangle's bounds unknown (after a Place: placed indices may name other triangles).
  void ForgetTriangleBounds();
  // Covered and uncovered owned nodes among swept_, whose states before the update are old_state.
  PetscErrorCode FindFlipped(const std::vector<int32_t> &old_state);
  bool ClosestOnBody(PetscInt r, PetscInt body, FlippedNode *out) const;
  void SeamCrossing(size_t l, CutLink *best);

  PetscInt Linear(PetscInt rx, PetscInt ry, PetscInt rz) const { return (rz * dim_[1] + ry) * dim_[0] + rx; }
  Vec3 Position(PetscInt rx, PetscInt ry, PetscInt rz) const {
    return {origin_[0] + rx + 0.5, origin_[1] + ry + 0.5, origin_[2] + rz + 0.5};
  }
  Index3 Global(PetscInt rx, PetscInt ry, PetscInt rz) const;
  bool Owned(PetscInt rx, PetscInt ry, PetscInt rz) const;
  // Triangles binned in the voxels of the given region nodes, each once (uses stamp_), whose
  // bounding box meets [lo, hi].
  void Gather(const PetscInt *nodes, int count, const Vec3 &lo, const Vec3 &hi, std::vector<PetscInt> *placed) const;
  // States of a run of region nodes along z, from the state of the node below it (or above, when
  // from_below is false) and the parity of crossings of the column between them.
  void ClassifyRun(PetscInt first, PetscInt last, bool from_below, std::vector<PetscInt> *scratch,
                   std::vector<std::pair<double, PetscInt>> *crossings);

  LatticeBox box_;
  PetscInt halo_ = 0;
  Index3 origin_{0, 0, 0};  // global index of region node 0
  Index3 dim_{0, 0, 0};
  std::vector<int32_t> state_;  // body id, kFluid or kUnknown per region node
  // bit 0: within 0.6 of a layout box (a superset of any swept band); bit 1: may own a link; bit 2:
  // in swept_ (this Update).
  std::vector<uint8_t> near_;
  std::vector<PetscInt> swept_;
  std::vector<PetscInt> near_list_;  // region nodes with near_ != 0
  // Mutable: a placed triangle is moved to the current surface when it is first read in an Update
  // (Sync), and the readers include const searches.
  mutable std::vector<Placed> placed_;
  // From the last Place (not whole_bodies): its triangles and bodies, each triangle's first entry in
  // placed_ (its images follow it) and its image range (mlo, mhi).
  std::vector<std::array<PetscInt, 3>> placed_tri_;
  std::vector<PetscInt> placed_body_, place_first_;
  uint64_t placed_topology_ = 0;
  std::vector<std::array<PetscInt, 6>> place_images_;
  // Placed triangles per voxel: bin_items_[bin_begin_[r] .. bin_begin_[r] + bin_count_[r]); only the
  // voxels in bin_touched_ are non-empty (reset one by one, so binning costs O(triangles)).
  std::vector<PetscInt> bin_begin_, bin_count_, bin_items_, bin_touched_;
  mutable std::vector<PetscInt> stamp_;
  mutable PetscInt stamp_value_ = 0;
  std::vector<Placed> layout_;  // the placed triangles at layout time
  LinkSet set_, spare_;         // spare_: the buffers the next partial re-collection writes into
  double motion_total_ = 0;     // sum of the motion bounds given to Update since Setup
  // Per placed triangle (while the layout holds): the vertex positions its links' kept crossings are
  // measured from, the largest vertex distance from them now (0 for a triangle re-referenced this
  // Update), and whether to re-reference it at the next Update. A link evaluated exactly when its
  // triangle had drifted d keeps its crossing while drift + d <= tolerance, so no vertex has moved
  // more than the tolerance since its crossing was computed.
  double link_tolerance_ = kDefaultLinkTolerance;
  std::vector<std::array<Vec3, 3>> tri_reference_;
  std::vector<double> tri_drift_;
  std::vector<uint8_t> tri_reset_, tri_fresh_;
  // motion_total_ when tri_drift_ was last computed (DriftBound); per placed triangle, a lower bound
  // on its distance to every region node and motion_total_ (after the Update's motion) when it was
  // measured: the swept-node band skips the triangle while the motion since is below the bound.
  static constexpr double kClearanceReach = 0.25, kBoundMargin = 1e-9;
  std::vector<double> tri_drift_at_, sweep_clear_, sweep_at_;
  // LayoutBound's terms: a deviation from the layout measured when motion_total_ was layout_at_.
  double layout_dev_ = PETSC_MAX_REAL, layout_at_ = 0;
  // The smallest ImageSlack of the last full PlaceAgain (0: unknown) and motion_total_ then; the
  // surface of the running Update, the placement epoch and each placed triangle's (Sync).
  double image_slack_ = 0, image_at_ = 0;
  const TriangleSurface *surface_ = nullptr;
  uint64_t epoch_ = 0;
  mutable std::vector<uint64_t> synced_;
  PetscInt lazy_placements_ = 0;
  bool bounds_ = true;
  PetscInt swept_triangles_ = 0, drift_evaluations_ = 0;
  bool link_list_changed_ = true;
  std::vector<PetscInt> evaluated_;  // ReEvaluated()
  std::vector<FlippedNode> covered_, uncovered_;
  PetscInt reclassified_ = 0, layout_builds_ = 0, link_collections_ = 0, partial_collections_ = 0, full_searches_ = 0,
           exact_evaluations_ = 0, seam_links_ = 0;
  UpdateSeconds seconds_;
  bool built_ = false;
};

// Watertight crossing of the segment o + t d (t in [0, 1]) with triangle p, as t and barycentric
// weights. Exposed for tests. Returns false when the segment's line misses the triangle or lies in
// its plane; t may lie outside [0, 1] (the caller filters).
bool CrossLine(const Vec3 &o, const int d[3], const std::array<Vec3, 3> &p, double *t, Vec3 *w);

}  // namespace lbfe::coupling
