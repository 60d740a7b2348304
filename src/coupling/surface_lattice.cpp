#include "coupling/surface_lattice.h"

#include <algorithm>
#include <cmath>

namespace lbfe::coupling {
namespace {
// A placed triangle's vertices at surface s (tri: its triangle, shift: its image's), as
// SurfaceLattice::Sync sets them (the same sums), without moving it: a drift reads no more.
std::array<Vec3, 3> ImageVertices(const TriangleSurface &s, PetscInt tri, const Vec3 &shift) {
  const auto &tv = s.tri[tri];
  std::array<Vec3, 3> p;
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 3; ++a) p[k][a] = s.x[tv[k]][a] + shift[a];
  return p;
}

// std::ceil / std::floor as integers, inline (without SSE4.1 the library calls cost more than the
// rest of a per-triangle loop); exact for |x| < 2^62.
inline int64_t CeilToInt(double x) {
  const auto i = static_cast<int64_t>(x);  // truncates towards zero
  return i + (static_cast<double>(i) < x);
}
inline int64_t FloorToInt(double x) {
  const auto i = static_cast<int64_t>(x);
  return i - (static_cast<double>(i) > x);
}
// Bounding box of triangle t of s.
void TriangleBounds(const TriangleSurface &s, size_t t, Vec3 *lo, Vec3 *hi) {
  const Vec3 &x0 = s.x[s.tri[t][0]], &x1 = s.x[s.tri[t][1]], &x2 = s.x[s.tri[t][2]];
  for (int a = 0; a < 3; ++a) {
    (*lo)[a] = std::min({x0[a], x1[a], x2[a]});
    (*hi)[a] = std::max({x0[a], x1[a], x2[a]});
  }
}

// Crossings closer than this to a link's end (in link lengths) still count as on the link: they come
// from nodes lying on the surface to rounding.
constexpr double kEndTolerance = 1e-9;
// q is kept away from 0 so that interpolated bounce-back never divides by it.
constexpr double kMinQ = 1e-6;

// Top-left rule: an edge function that is exactly zero counts as inside for exactly one of the two
// directions of the edge. It is the symbolic perturbation of the query point by (-eps, eps^2) in the
// projected (u, w) plane, so it is consistent across all triangles seen along the same line, and
// a line through a shared edge or vertex of a non-folded fan hits exactly one triangle.
inline bool OwnsZeroEdge(double du, double dw) {
  return dw > 0 || (dw == 0 && du > 0);
}

// Closest point of triangle (a, b, c) to p, as barycentric weights (Ericson, Real-Time Collision
// Detection, 5.1.5).
Vec3 ClosestPointWeights(const Vec3 &p, const Vec3 &a, const Vec3 &b, const Vec3 &c) {
  auto sub = [](const Vec3 &x, const Vec3 &y) { return Vec3{x[0] - y[0], x[1] - y[1], x[2] - y[2]}; };
  auto dot = [](const Vec3 &x, const Vec3 &y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

Vec3 Combine(const std::array<Vec3, 3> &p, const Vec3 &w) {
  Vec3 r;
  for (int a = 0; a < 3; ++a) r[a] = w[0] * p[0][a] + w[1] * p[1][a] + w[2] * p[2][a];
  return r;
}

double Distance2(const Vec3 &a, const Vec3 &b) {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return s;
}

}  // namespace

namespace {

// The projection frame of a line direction d: a = the unit axis e_ka normal to d, b = d x a, so that
// (a, b, d) is right-handed; dd = |d|^2.
struct LineFrame {
  int ka;
  int b[3];
  double dd;
};

LineFrame MakeFrame(const int d[3]) {
  LineFrame f;
  int nonzero = 0;
  f.ka = -1;
  for (int k = 0; k < 3; ++k) nonzero += d[k] != 0;
  for (int k = 0; k < 3 && f.ka < 0; ++k)
    if (nonzero == 1 ? d[(k + 2) % 3] != 0 : d[k] == 0) f.ka = k;
  int a[3] = {0, 0, 0};
  a[f.ka] = 1;
  f.b[0] = d[1] * a[2] - d[2] * a[1];
  f.b[1] = d[2] * a[0] - d[0] * a[2];
  f.b[2] = d[0] * a[1] - d[1] * a[0];
  f.dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  return f;
}

// Frames of the D3Q19 directions (index 0 unused).
struct DirectionFrames {
  LineFrame f[kQ];
  DirectionFrames() {
    for (int i = 1; i < kQ; ++i) f[i] = MakeFrame(kVelocity[i]);
  }
};
const DirectionFrames kFrames;

// CrossLine in a given frame. When it returns false and `clearance` is given, *clearance is a lower
// bound on the distance between the line and the triangle (0 when there is none to give): the
// projected distance of the line to the line of an edge the line passes outside of (the projection
// along d does not increase distances).
inline __attribute__((always_inline)) bool CrossLineInFrame(const Vec3 &o, const int d[3], const LineFrame &f,
                                                            const std::array<Vec3, 3> &p, double *t, Vec3 *w,
                                                            double *clearance) {
  // Every vertex gets its projected coordinates (u, v) = (a.P, b.P) and its coordinate along the line
  // s = d.P/|d|^2 with P = p - o, computed the same way whichever triangle it belongs to.
  const int ka = f.ka;
  const int *b = f.b;
  double u[3], v[3];
  for (int k = 0; k < 3; ++k) {
    const double P[3] = {p[k][0] - o[0], p[k][1] - o[1], p[k][2] - o[2]};
    u[k] = P[ka];
    v[k] = b[0] * P[0] + b[1] * P[1] + b[2] * P[2];
  }
  // Edge functions of the origin: E_k belongs to the edge opposite vertex k, from vertex k+1 to k+2.
  // E(p, q) = u_p v_q - v_p u_q is exactly antisymmetric in floating point (this file is compiled
  // without FMA contraction), which makes shared edges consistent.
  double E[3];
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double A = u[i] * v[j], B = v[i] * u[j];
    E[k] = A - B;
  }
  if (clearance) *clearance = 0;
  const double det = E[0] + E[1] + E[2];
  if (det == 0) return false;
  const double sgn = det > 0 ? 1.0 : -1.0;
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    const double e = sgn * E[k];
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    if (e < 0) {
      inside = false;
      if (!clearance) return false;
      // |E_k| / |d| is the cross product in orthonormal coordinates (v carries a factor |d|).
      const double du = u[j] - u[i], dv = v[j] - v[i];
      const double len = std::sqrt(du * du + dv * dv / f.dd);
      if (len > 0) *clearance = std::max(*clearance, -e / (std::sqrt(f.dd) * len));
      continue;
    }
    if (e == 0 && !OwnsZeroEdge(sgn * (u[j] - u[i]), sgn * (v[j] - v[i]))) {
      inside = false;
      if (!clearance) return false;
    }
  }
  if (!inside) return false;
  double s[3];
  for (int k = 0; k < 3; ++k) {
    const double P[3] = {p[k][0] - o[0], p[k][1] - o[1], p[k][2] - o[2]};
    const double dp = d[0] * P[0] + d[1] * P[1] + d[2] * P[2];
    s[k] = f.dd == 1 ? dp : f.dd == 2 ? 0.5 * dp : dp / f.dd;  // x / 2 == 0.5 x exactly
  }
  *w = {E[0] / det, E[1] / det, E[2] / det};
  *t = (*w)[0] * s[0] + (*w)[1] * s[1] + (*w)[2] * s[2];
  return true;
}

}  // namespace

bool CrossLine(const Vec3 &o, const int d[3], const std::array<Vec3, 3> &p, double *t, Vec3 *w) {
  return CrossLineInFrame(o, d, MakeFrame(d), p, t, w, nullptr);
}

PetscErrorCode SurfaceLattice::Setup(const LatticeBox &box, PetscInt halo) {
  PetscFunctionBeginUser;
  PetscCheck(halo >= 2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "SurfaceLattice halo %" PetscInt_FMT " is too thin: at least 2 nodes are needed", halo);
  for (int a = 0; a < 3; ++a) {
    PetscCheck(box.n[a] > 0 && box.lo[a] >= 0 && box.hi[a] <= box.n[a] && box.lo[a] < box.hi[a], PETSC_COMM_SELF,
               PETSC_ERR_ARG_OUTOFRANGE,
               "SurfaceLattice axis %d: owned nodes [%" PetscInt_FMT ", %" PetscInt_FMT
               ") must be a non-empty part of "
               "[0, %" PetscInt_FMT ")",
               a, box.lo[a], box.hi[a], box.n[a]);
  }
  box_ = box;
  halo_ = halo;
  for (int a = 0; a < 3; ++a) {
    origin_[a] = box.lo[a] - halo;
    dim_[a] = box.hi[a] - box.lo[a] + 2 * halo;
  }
  const size_t count = static_cast<size_t>(dim_[0]) * dim_[1] * dim_[2];
  state_.assign(count, kFluid);
  near_.assign(count, 0);
  near_list_.clear();
  swept_.clear();
  bin_begin_.assign(count, 0);
  bin_count_.assign(count, 0);
  bin_touched_.clear();
  seconds_ = UpdateSeconds{};
  exact_evaluations_ = 0;
  built_ = false;
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceLattice::SetLinkTolerance(double tolerance) {
  PetscFunctionBeginUser;
  // Beyond kSlack the kept weights would be off by more than a twentieth of a triangle of size 2.
  PetscCheck(tolerance >= 0 && tolerance <= kSlack, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "link re-evaluation tolerance %g lattice spacings: allowed 0 (exact) to %g", tolerance, kSlack);
  link_tolerance_ = tolerance;
  // Crossings kept under another tolerance are evaluated again at the next Update.
  std::fill(tri_reset_.begin(), tri_reset_.end(), 1);
  PetscFunctionReturn(0);
}

Index3 SurfaceLattice::Global(PetscInt rx, PetscInt ry, PetscInt rz) const {
  Index3 g{origin_[0] + rx, origin_[1] + ry, origin_[2] + rz};
  for (int a = 0; a < 3; ++a)
    if (box_.periodic[a]) g[a] = ((g[a] % box_.n[a]) + box_.n[a]) % box_.n[a];
  return g;
}

bool SurfaceLattice::Owned(PetscInt rx, PetscInt ry, PetscInt rz) const {
  const PetscInt r[3] = {rx, ry, rz};
  for (int a = 0; a < 3; ++a)
    if (r[a] < halo_ || r[a] >= dim_[a] - halo_) return false;
  return true;
}

PetscInt SurfaceLattice::BodyAt(const Index3 &g) const {
  PetscInt r[3];
  for (int a = 0; a < 3; ++a) {
    r[a] = g[a] - origin_[a];
    if (box_.periodic[a]) {
      if (r[a] < 0) r[a] += box_.n[a];
      if (r[a] >= dim_[a]) r[a] -= box_.n[a];
    }
    if (r[a] < 0 || r[a] >= dim_[a]) return kUnknown;
  }
  return state_[Linear(r[0], r[1], r[2])];
}

PetscInt SurfaceLattice::OwnedSolidCount() const {
  PetscInt count = 0;
  for (PetscInt rz = halo_; rz < dim_[2] - halo_; ++rz)
    for (PetscInt ry = halo_; ry < dim_[1] - halo_; ++ry)
      for (PetscInt rx = halo_; rx < dim_[0] - halo_; ++rx) count += state_[Linear(rx, ry, rz)] >= 0;
  return count;
}

PetscErrorCode SurfaceLattice::Place(const TriangleSurface &s, bool whole_bodies) {
  PetscFunctionBeginUser;
  const size_t nt = s.tri.size();
  PetscCheck(s.body.size() == nt, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "TriangleSurface: %zu triangles but %zu body ids",
             nt, s.body.size());
  placed_.clear();
  placed_tri_.clear();
  placed_body_.clear();
  place_first_.assign(nt, 0);
  place_images_.resize(nt);
  // The shifts m * n of the periodic images in the range (mlo, mhi) (ImageRange).
  auto images = [&](const PetscInt mlo[3], const PetscInt mhi[3], std::vector<Vec3> *shifts) {
    shifts->clear();
    for (PetscInt mz = mlo[2]; mz <= mhi[2]; ++mz)
      for (PetscInt my = mlo[1]; my <= mhi[1]; ++my)
        for (PetscInt mx = mlo[0]; mx <= mhi[0]; ++mx)
          shifts->push_back({static_cast<double>(mx * box_.n[0]), static_cast<double>(my * box_.n[1]),
                             static_cast<double>(mz * box_.n[2])});
  };
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      PetscCheck(s.tri[t][k] >= 0 && static_cast<size_t>(s.tri[t][k]) < s.x.size(), PETSC_COMM_SELF,
                 PETSC_ERR_ARG_OUTOFRANGE, "TriangleSurface: triangle %zu refers to vertex %" PetscInt_FMT " of %zu", t,
                 s.tri[t][k], s.x.size());
  std::vector<Vec3> shifts;
  auto place = [&](PetscInt t, const std::vector<Vec3> &sh) {
    for (const Vec3 &shift : sh) {
      Placed pl;
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) pl.p[k][a] = s.x[s.tri[t][k]][a] + shift[a];
      pl.shift = shift;
      pl.tri = t;
      pl.body = s.body[t];
      placed_.push_back(pl);
    }
  };
  ++epoch_;
  if (whole_bodies) {
    // Insideness by parity needs each body image complete, not only its triangles in the region.
    PetscInt nb = 0;
    for (PetscInt b : s.body) {
      PetscCheck(b >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
                 "TriangleSurface: body id %" PetscInt_FMT " is negative; bodies are numbered from 0", b);
      nb = std::max(nb, b + 1);
    }
    std::vector<Vec3> blo(nb, Vec3{PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL}),
        bhi(nb, Vec3{PETSC_MIN_REAL, PETSC_MIN_REAL, PETSC_MIN_REAL});
    for (size_t t = 0; t < nt; ++t) {
      Vec3 lo, hi;
      TriangleBounds(s, t, &lo, &hi);
      for (int a = 0; a < 3; ++a) {
        blo[s.body[t]][a] = std::min(blo[s.body[t]][a], lo[a]);
        bhi[s.body[t]][a] = std::max(bhi[s.body[t]][a], hi[a]);
      }
    }
    std::vector<std::vector<Vec3>> body_shifts(nb);
    for (PetscInt b = 0; b < nb; ++b)
      if (blo[b][0] <= bhi[b][0]) {
        PetscInt mlo[3], mhi[3];
        ImageRange(blo[b], bhi[b], mlo, mhi);
        images(mlo, mhi, &body_shifts[b]);
      }
    for (size_t t = 0; t < nt; ++t) place(t, body_shifts[s.body[t]]);
  } else {
    for (size_t t = 0; t < nt; ++t) {
      Vec3 lo, hi;
      TriangleBounds(s, t, &lo, &hi);
      PetscInt *m = place_images_[t].data();
      ImageRange(lo, hi, m, m + 3);
      place_first_[t] = static_cast<PetscInt>(placed_.size());
      images(m, m + 3, &shifts);
      place(t, shifts);
    }
    // What PlaceAgain needs to recognise the same triangles.
    placed_tri_ = s.tri;
    placed_body_ = s.body;
    placed_topology_ = s.topology;
  }
  ForgetTriangleBounds();
  synced_.assign(placed_.size(), epoch_);  // with Geometry(), which every caller runs next
  surface_ = &s;
  image_slack_ = 0;
  PetscFunctionReturn(0);
}

void SurfaceLattice::AxisImageRange(int a, double lo, double hi, PetscInt *mlo, PetscInt *mhi) const {
  // Region of interest in coordinates: the region's nodes plus one spacing (a link's reach).
  const double rlo = origin_[a] - 1.0, rhi = origin_[a] + dim_[a] + 1.0;
  if (box_.periodic[a]) {
    const double L = static_cast<double>(box_.n[a]);
    *mlo = static_cast<PetscInt>(std::ceil((rlo - hi) / L));
    *mhi = static_cast<PetscInt>(std::floor((rhi - lo) / L));
  } else {
    *mlo = 0;
    *mhi = (hi >= rlo && lo <= rhi) ? 0 : -1;
  }
}

void SurfaceLattice::ImageRange(const Vec3 &lo, const Vec3 &hi, PetscInt mlo[3], PetscInt mhi[3]) const {
  for (int a = 0; a < 3; ++a) AxisImageRange(a, lo[a], hi[a], &mlo[a], &mhi[a]);
}

bool SurfaceLattice::SameImages(const Vec3 &lo, const Vec3 &hi, const std::array<PetscInt, 6> &m) const {
  for (int a = 0; a < 3; ++a) {
    if (box_.periodic[a]) {
      // ceil((rlo - hi) / L) = mlo and floor((rhi - lo) / L) = mhi are certain when the numerators
      // lie inside the integer's interval by a margin far above the quotient's rounding; near an
      // end (rare) the range is computed.
      const double rlo = origin_[a] - 1.0, rhi = origin_[a] + dim_[a] + 1.0;
      const double L = static_cast<double>(box_.n[a]), e = 1e-9 * L;
      const double x = rlo - hi[a], y = rhi - lo[a];
      const double mlo = static_cast<double>(m[a]), mhi = static_cast<double>(m[3 + a]);
      if (x > (mlo - 1) * L + e && x <= mlo * L - e && y >= mhi * L + e && y < (mhi + 1) * L - e) continue;
    }
    PetscInt mlo, mhi;
    AxisImageRange(a, lo[a], hi[a], &mlo, &mhi);
    if (mlo != m[a] || mhi != m[3 + a]) return false;
  }
  return true;
}

bool SurfaceLattice::PlaceAgain(const TriangleSurface &s, double motion, bool *holds) {
  const size_t nt = s.tri.size();
  if (placed_tri_.size() != nt || s.body.size() != nt || layout_.size() != placed_.size()) return false;
  // The same numbered connectivity needs no comparison (nor a range check: Place checked it).
  if (s.topology == 0 || s.topology != placed_topology_) {
    if (s.tri != placed_tri_ || s.body != placed_body_) return false;
    for (const auto &t : s.tri)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<size_t>(t[k]) >= s.x.size()) return false;  // Place reports it
  }
  // The same triangles, each with the same images: the same placed sequence as the last Place, which
  // is the layout's (every Update ends with the layout matching it). Positions, geometry and the
  // layout test in one pass.
  bool near_layout = true;
  // Every vertex within kSlack of its layout position by the bound (Euclidean, so along every axis):
  // the layout holds without a test.
  const bool certain = bounds_ && LayoutBound(motion) < kSlack - kBoundMargin;
  ++epoch_;
  surface_ = &s;
  // And no triangle's box can have moved far enough to change its images: every placed triangle
  // keeps its place in the sequence and is moved when it is read (Sync).
  if (certain && motion_total_ + motion - image_at_ < image_slack_ - kBoundMargin) {
    ++lazy_placements_;
    *holds = true;
    return true;
  }
  double slack = PETSC_MAX_REAL;
  const size_t np = placed_.size();
  for (size_t t = 0; t < nt; ++t) {
    const Vec3 &x0 = s.x[s.tri[t][0]], &x1 = s.x[s.tri[t][1]], &x2 = s.x[s.tri[t][2]];
    Vec3 lo, hi;
    TriangleBounds(s, t, &lo, &hi);
    if (!SameImages(lo, hi, place_images_[t])) return false;
    if (bounds_) slack = std::min(slack, ImageSlack(lo, hi, place_images_[t]));
    const size_t end = t + 1 < nt ? static_cast<size_t>(place_first_[t + 1]) : np;
    for (size_t i = static_cast<size_t>(place_first_[t]); i < end; ++i) {
      Placed &pl = placed_[i];
      for (int a = 0; a < 3; ++a) {
        pl.p[0][a] = x0[a] + pl.shift[a];
        pl.p[1][a] = x1[a] + pl.shift[a];
        pl.p[2][a] = x2[a] + pl.shift[a];
      }
      SetGeometry(&pl);
      synced_[i] = epoch_;
      near_layout = near_layout && (certain || WithinSlack(pl, layout_[i]));
    }
  }
  image_slack_ = bounds_ ? slack : 0.0;
  image_at_ = motion_total_ + motion;
  *holds = near_layout;
  return true;
}

double SurfaceLattice::ImageSlack(const Vec3 &lo, const Vec3 &hi, const std::array<PetscInt, 6> &m) const {
  // AxisImageRange's decisions: ceil((rlo - hi) / L) and floor((rhi - lo) / L) on a periodic axis
  // (unchanged while the numerators stay inside their integer's interval), whether the box meets
  // [rlo, rhi] on another; less a margin for the quotient's rounding.
  double slack = PETSC_MAX_REAL;
  for (int a = 0; a < 3; ++a) {
    const double rlo = origin_[a] - 1.0, rhi = origin_[a] + dim_[a] + 1.0;
    if (box_.periodic[a]) {
      const double L = static_cast<double>(box_.n[a]), e = 1e-9 * L;
      const double x = rlo - hi[a], y = rhi - lo[a];
      const double mlo = static_cast<double>(m[a]), mhi = static_cast<double>(m[3 + a]);
      slack = std::min({slack, x - (mlo - 1) * L - e, mlo * L - x - e, y - mhi * L - e, (mhi + 1) * L - y - e});
    } else if (m[3 + a] >= 0) {
      slack = std::min({slack, hi[a] - rlo, rhi - lo[a]});
    } else {
      slack = std::min(slack, std::max(rlo - hi[a], lo[a] - rhi));
    }
  }
  return std::max(0.0, slack);
}

void SurfaceLattice::SetGeometry(Placed *t) {
  Placed &pl = *t;
  for (int a = 0; a < 3; ++a) {
    pl.lo[a] = std::min({pl.p[0][a], pl.p[1][a], pl.p[2][a]});
    pl.hi[a] = std::max({pl.p[0][a], pl.p[1][a], pl.p[2][a]});
  }
  const Vec3 e1{pl.p[1][0] - pl.p[0][0], pl.p[1][1] - pl.p[0][1], pl.p[1][2] - pl.p[0][2]};
  const Vec3 e2{pl.p[2][0] - pl.p[0][0], pl.p[2][1] - pl.p[0][1], pl.p[2][2] - pl.p[0][2]};
  pl.n = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  pl.d = pl.n[0] * pl.p[0][0] + pl.n[1] * pl.p[0][1] + pl.n[2] * pl.p[0][2];
}

void SurfaceLattice::Geometry() {
  for (Placed &pl : placed_) SetGeometry(&pl);
}

double SurfaceLattice::LayoutDeviation() const {
  double d2 = 0;
  for (size_t t = 0; t < placed_.size(); ++t)
    for (int k = 0; k < 3; ++k) d2 = std::max(d2, Distance2(placed_[t].p[k], layout_[t].p[k]));
  return std::sqrt(d2);
}

bool SurfaceLattice::LayoutHolds() const {
  if (placed_.size() != layout_.size()) return false;
  for (size_t t = 0; t < placed_.size(); ++t) {
    const Placed &pl = placed_[t];
    if (pl.tri != layout_[t].tri || pl.shift != layout_[t].shift || !WithinSlack(pl, layout_[t])) return false;
  }
  return true;
}

void SurfaceLattice::Layout() {
  ++layout_builds_;
  layout_ = placed_;
  // Dated before the Update's motion is added (a larger bound, never a wrong one).
  layout_dev_ = 0;
  layout_at_ = motion_total_;
  BinLayout();
  // Every link is collected and searched afresh: the triangles' references start here.
  tri_reference_.resize(placed_.size());
  for (size_t t = 0; t < placed_.size(); ++t) tri_reference_[t] = placed_[t].p;
  tri_drift_.assign(placed_.size(), 0.0);
  // Exact at the current positions; dated before this Update's motion (a larger bound, never a wrong one).
  tri_drift_at_.assign(placed_.size(), motion_total_);
  tri_reset_.assign(placed_.size(), 0);
  tri_fresh_.assign(placed_.size(), 1);
}

void SurfaceLattice::BinLayout() {
  // Bin r holds every triangle whose grown box [lo - kSlack, hi + kSlack] meets [x_r - 1, x_r + 1]^3
  // (closed), x_r the position of node r: the reach of every link from r, so one bin serves all of a
  // node's links for as long as the layout holds.
  for (PetscInt r : bin_touched_) bin_count_[r] = 0;
  bin_touched_.clear();
  auto range = [&](size_t t, PetscInt lo[3], PetscInt hi[3]) {
    for (int a = 0; a < 3; ++a) {
      const double glo = layout_[t].lo[a] - kSlack, ghi = layout_[t].hi[a] + kSlack;
      lo[a] = std::max<PetscInt>(0, static_cast<PetscInt>(std::ceil(glo - origin_[a] - 1.5 - 1e-9)));
      hi[a] = std::min<PetscInt>(dim_[a] - 1, static_cast<PetscInt>(std::floor(ghi - origin_[a] + 0.5 + 1e-9)));
    }
  };
  PetscInt lo[3], hi[3];
  for (size_t t = 0; t < placed_.size(); ++t) {
    range(t, lo, hi);
    for (PetscInt z = lo[2]; z <= hi[2]; ++z)
      for (PetscInt y = lo[1]; y <= hi[1]; ++y)
        for (PetscInt x = lo[0]; x <= hi[0]; ++x) {
          const PetscInt r = Linear(x, y, z);
          if (bin_count_[r]++ == 0) bin_touched_.push_back(r);
        }
  }
  PetscInt total = 0;
  for (PetscInt r : bin_touched_) {
    bin_begin_[r] = total;
    total += bin_count_[r];
    bin_count_[r] = 0;
  }
  bin_items_.resize(total);
  for (size_t t = 0; t < placed_.size(); ++t) {
    range(t, lo, hi);
    for (PetscInt z = lo[2]; z <= hi[2]; ++z)
      for (PetscInt y = lo[1]; y <= hi[1]; ++y)
        for (PetscInt x = lo[0]; x <= hi[0]; ++x) {
          const PetscInt r = Linear(x, y, z);
          bin_items_[bin_begin_[r] + bin_count_[r]++] = static_cast<PetscInt>(t);
        }
  }
  stamp_.assign(placed_.size(), 0);
  stamp_value_ = 0;

  // Near flags, for the grown boxes: bit 0 within 0.6 of a triangle's box (the surface, having moved
  // at most 0.5, may have swept the node); bit 1 within 1.05 (a link from the node may reach the
  // triangle). near_list_ is sorted, so links and flipped nodes come in region order.
  for (PetscInt r : near_list_) near_[r] = 0;
  near_list_.clear();
  for (size_t t = 0; t < placed_.size(); ++t) {
    double in_lo[3], in_hi[3];
    for (int a = 0; a < 3; ++a) {
      const double mn = layout_[t].lo[a] - kSlack - origin_[a] - 0.5, mx = layout_[t].hi[a] + kSlack - origin_[a] - 0.5;
      lo[a] = std::max<PetscInt>(0, static_cast<PetscInt>(std::ceil(mn - 1.05)));
      hi[a] = std::min<PetscInt>(dim_[a] - 1, static_cast<PetscInt>(std::floor(mx + 1.05)));
      in_lo[a] = mn - 0.6;
      in_hi[a] = mx + 0.6;
    }
    for (PetscInt z = lo[2]; z <= hi[2]; ++z)
      for (PetscInt y = lo[1]; y <= hi[1]; ++y)
        for (PetscInt x = lo[0]; x <= hi[0]; ++x) {
          const PetscInt r = Linear(x, y, z);
          const bool band =
              x >= in_lo[0] && x <= in_hi[0] && y >= in_lo[1] && y <= in_hi[1] && z >= in_lo[2] && z <= in_hi[2];
          if (!near_[r]) near_list_.push_back(r);
          near_[r] |= band ? 3u : 2u;
        }
  }
  std::sort(near_list_.begin(), near_list_.end());
  set_.cand_begin.clear();
}

void SurfaceLattice::DriftFromReference() {
  const double tol2 = link_tolerance_ * link_tolerance_;
  for (size_t t = 0; t < placed_.size(); ++t) {
    // Below the tolerance by the bound: not fresh, and its drift is computed only where it is read.
    if (bounds_ && !tri_reset_[t] && DriftBound(t) <= link_tolerance_ - kBoundMargin) {
      tri_fresh_[t] = 0;
      continue;
    }
    const std::array<Vec3, 3> p =
        synced_[t] == epoch_ ? placed_[t].p : ImageVertices(*surface_, placed_[t].tri, placed_[t].shift);
    auto &ref = tri_reference_[t];
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 = std::max(d2, Distance2(p[k], ref[k]));
    ++drift_evaluations_;
    tri_fresh_[t] = tri_reset_[t] || d2 > tol2;
    if (tri_fresh_[t]) {
      ref = p;
      d2 = 0;
      tri_reset_[t] = 0;
    }
    tri_drift_[t] = std::sqrt(d2);
    tri_drift_at_[t] = motion_total_;
  }
}

double SurfaceLattice::ExactDrift(size_t t) {
  // The same arithmetic as DriftFromReference (the same value, to the bit); never past the tolerance
  // here: DriftFromReference re-referenced every triangle its bound could not keep below it.
  const std::array<Vec3, 3> p =
      synced_[t] == epoch_ ? placed_[t].p : ImageVertices(*surface_, placed_[t].tri, placed_[t].shift);
  const auto &ref = tri_reference_[t];
  double d2 = 0;
  for (int k = 0; k < 3; ++k) d2 = std::max(d2, Distance2(p[k], ref[k]));
  ++drift_evaluations_;
  tri_drift_at_[t] = motion_total_;
  return tri_drift_[t] = std::sqrt(d2);
}

void SurfaceLattice::ForgetTriangleBounds() {
  const size_t n = placed_.size();
  tri_drift_.resize(n, 0.0);
  tri_drift_at_.assign(n, -PETSC_MAX_REAL);
  sweep_clear_.assign(n, 0.0);
  sweep_at_.assign(n, 0.0);
}

double SurfaceLattice::SweepClearance(const Placed &pl) const {
  // Over the region nodes within kClearanceReach of the triangle's box (the others are farther): the
  // larger of the distance to the triangle's plane and to its box, each at most the distance to the
  // triangle.
  const double reach = kClearanceReach;
  const double nn = std::sqrt(pl.n[0] * pl.n[0] + pl.n[1] * pl.n[1] + pl.n[2] * pl.n[2]);
  if (!(nn > 0)) return 0.0;  // degenerate: no plane bound, visited every Update
  PetscInt lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max<PetscInt>(0, static_cast<PetscInt>(CeilToInt(pl.lo[a] - reach - origin_[a] - 0.5)));
    hi[a] = std::min<PetscInt>(dim_[a] - 1, static_cast<PetscInt>(FloorToInt(pl.hi[a] + reach - origin_[a] - 0.5)));
    if (lo[a] > hi[a]) return reach;
  }
  double best = reach;
  for (PetscInt z = lo[2]; z <= hi[2]; ++z)
    for (PetscInt y = lo[1]; y <= hi[1]; ++y)
      for (PetscInt x = lo[0]; x <= hi[0]; ++x) {
        const Vec3 o = Position(x, y, z);
        const double plane = std::fabs(pl.n[0] * o[0] + pl.n[1] * o[1] + pl.n[2] * o[2] - pl.d) / nn;
        double box2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double out = std::max({0.0, pl.lo[a] - o[a], o[a] - pl.hi[a]});
          box2 += out * out;
        }
        best = std::min(best, std::max(plane, std::sqrt(box2)));
      }
  return best;
}

void SurfaceLattice::Gather(const PetscInt *nodes, int count, const Vec3 &lo, const Vec3 &hi,
                            std::vector<PetscInt> *placed) const {
  placed->clear();
  ++stamp_value_;
  for (int i = 0; i < count; ++i)
    for (PetscInt k = bin_begin_[nodes[i]], e = k + bin_count_[nodes[i]]; k < e; ++k) {
      const PetscInt t = bin_items_[k];
      if (stamp_[t] == stamp_value_) continue;
      stamp_[t] = stamp_value_;
      Sync(t);
      const Placed &pl = placed_[t];
      if (pl.hi[0] < lo[0] || pl.lo[0] > hi[0] || pl.hi[1] < lo[1] || pl.lo[1] > hi[1] || pl.hi[2] < lo[2] ||
          pl.lo[2] > hi[2])
        continue;
      placed->push_back(t);
    }
}

PetscErrorCode SurfaceLattice::ClassifyByColumns() {
  PetscFunctionBeginUser;
  // Parity along +z from below the region: node z is inside body b when an odd number of b's
  // crossings lie below it. The same predicate (CrossLine along +z) is used by Update, so the two
  // agree on every column.
  const PetscInt ncol = dim_[0] * dim_[1];
  std::vector<std::vector<std::pair<double, PetscInt>>> column(ncol);
  const int up[3] = {0, 0, 1};
  for (const Placed &pl : placed_) {
    PetscInt lo[2], hi[2];
    for (int a = 0; a < 2; ++a) {
      const double mn = std::min({pl.p[0][a], pl.p[1][a], pl.p[2][a]}) - origin_[a] - 0.5;
      const double mx = std::max({pl.p[0][a], pl.p[1][a], pl.p[2][a]}) - origin_[a] - 0.5;
      lo[a] = std::max<PetscInt>(0, static_cast<PetscInt>(std::ceil(mn - 1e-9)));
      hi[a] = std::min<PetscInt>(dim_[a] - 1, static_cast<PetscInt>(std::floor(mx + 1e-9)));
    }
    for (PetscInt y = lo[1]; y <= hi[1]; ++y)
      for (PetscInt x = lo[0]; x <= hi[0]; ++x) {
        double t;
        Vec3 w;
        if (CrossLine(Position(x, y, 0), up, pl.p, &t, &w)) column[y * dim_[0] + x].push_back({t, pl.body});
      }
  }
  std::vector<PetscInt> inside;
  for (PetscInt y = 0; y < dim_[1]; ++y)
    for (PetscInt x = 0; x < dim_[0]; ++x) {
      auto &c = column[y * dim_[0] + x];
      std::sort(c.begin(), c.end());
      inside.clear();
      size_t next = 0;
      for (PetscInt z = 0; z < dim_[2]; ++z) {
        for (; next < c.size() && c[next].first < static_cast<double>(z); ++next) {
          auto it = std::find(inside.begin(), inside.end(), c[next].second);
          if (it == inside.end())
            inside.push_back(c[next].second);
          else
            inside.erase(it);
        }
        state_[Linear(x, y, z)] = inside.empty() ? kFluid : *std::min_element(inside.begin(), inside.end());
      }
    }
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceLattice::Build(const TriangleSurface &s) {
  PetscFunctionBeginUser;
  PetscCheck(!state_.empty(), PETSC_COMM_SELF, PETSC_ERR_ORDER, "SurfaceLattice::Build called before Setup");
  PetscCall(Place(s, true));
  PetscCall(ClassifyByColumns());
  PetscCall(Place(s, false));
  Geometry();
  Layout();
  covered_.clear();
  uncovered_.clear();
  reclassified_ = 0;
  PetscCall(CollectLinks());
  PetscCall(EvaluateLinks());
  link_list_changed_ = true;
  built_ = true;
  PetscFunctionReturn(0);
}

void SurfaceLattice::ClassifyRun(PetscInt first, PetscInt last, bool from_below, std::vector<PetscInt> *tris,
                                 std::vector<std::pair<double, PetscInt>> *crossings) {
  // Column segment from the lower end (anchor below the run, or the run's first node) upwards.
  const PetscInt sz = dim_[0] * dim_[1];
  const PetscInt lower = from_below ? first - sz : first, upper = from_below ? last : last + sz;
  const PetscInt len = (upper - lower) / sz;
  PetscInt cells[64];
  int count = 0;
  for (PetscInt r = lower; r <= upper && count < 64; r += sz) cells[count++] = r;
  const PetscInt lx = lower % dim_[0], ly = (lower / dim_[0]) % dim_[1], lz = lower / sz;
  const Vec3 o = Position(lx, ly, lz);
  Gather(cells, count, o, {o[0], o[1], o[2] + static_cast<double>(len)}, tris);
  crossings->clear();
  const int up[3] = {0, 0, 1};
  for (PetscInt t : *tris) {
    double tc;
    Vec3 w;
    if (CrossLine(o, up, placed_[t].p, &tc, &w) && tc >= 0 && tc < static_cast<double>(len))
      crossings->push_back({tc, placed_[t].body});
  }
  std::sort(crossings->begin(), crossings->end());
  // Parity per body with the column scan's half-open rule: node at height m is inside b when the
  // anchor is and an even number of b's crossings lie in [anchor, m) (or [m, anchor) from above).
  std::vector<PetscInt> inside;
  auto toggle = [&](PetscInt b) {
    auto it = std::find(inside.begin(), inside.end(), b);
    if (it == inside.end())
      inside.push_back(b);
    else
      inside.erase(it);
  };
  const int32_t anchor = state_[from_below ? lower : upper];
  if (anchor >= 0) inside.push_back(anchor);
  if (from_below) {
    size_t next = 0;
    for (PetscInt m = 1; m <= len; ++m) {
      for (; next < crossings->size() && (*crossings)[next].first < static_cast<double>(m); ++next)
        toggle((*crossings)[next].second);
      state_[lower + m * sz] = inside.empty() ? kFluid : *std::min_element(inside.begin(), inside.end());
    }
  } else {
    PetscInt next = static_cast<PetscInt>(crossings->size()) - 1;
    for (PetscInt m = len - 1; m >= 0; --m) {
      for (; next >= 0 && (*crossings)[next].first >= static_cast<double>(m); --next) toggle((*crossings)[next].second);
      state_[lower + m * sz] = inside.empty() ? kFluid : *std::min_element(inside.begin(), inside.end());
    }
  }
}

PetscErrorCode SurfaceLattice::ReclassifyNear() {
  PetscFunctionBeginUser;
  // A node within reach of the moved surface takes its state from a node the surface cannot have
  // reached (unchanged state), flipped once per crossing of each body between the two (parity is
  // per body, so touching bodies do not interfere). Band nodes are taken in runs along z, anchored
  // below or above the run; a run reaching both ends of the region falls back to the nearest
  // anchor along any axis, node by node.
  const PetscInt sz = dim_[0] * dim_[1];
  std::vector<PetscInt> band;
  band.reserve(swept_.size());
  for (PetscInt r : swept_) band.push_back((r % sz) * dim_[2] + r / sz);  // column-major key
  std::sort(band.begin(), band.end());
  std::vector<PetscInt> tris, isolated;
  std::vector<std::pair<double, PetscInt>> crossings;
  for (size_t b = 0; b < band.size();) {
    size_t e = b + 1;
    while (e < band.size() && band[e] == band[e - 1] + 1 && band[e] / dim_[2] == band[b] / dim_[2]) ++e;
    const PetscInt col = band[b] / dim_[2], z0 = band[b] % dim_[2], z1 = band[e - 1] % dim_[2];
    const PetscInt first = z0 * sz + col, last = z1 * sz + col;
    if (z0 > 0 && state_[first - sz] != kUnknown && z1 - z0 < 62)
      ClassifyRun(first, last, true, &tris, &crossings);
    else if (z1 + 1 < dim_[2] && state_[last + sz] != kUnknown && z1 - z0 < 62)
      ClassifyRun(first, last, false, &tris, &crossings);
    else
      for (PetscInt z = z0; z <= z1; ++z) isolated.push_back(z * sz + col);
    b = e;
  }
  std::vector<PetscInt> cells, inside;
  const PetscInt stride[3] = {1, dim_[0], sz};
  for (PetscInt r : isolated) {
    const PetscInt c[3] = {r % dim_[0], (r / dim_[0]) % dim_[1], r / sz};
    PetscInt best = PETSC_MAX_INT, best_axis = -1, best_sign = 0;
    for (int a = 0; a < 3; ++a)
      for (int sg = -1; sg <= 1; sg += 2)
        for (PetscInt k = 1; k < best; ++k) {
          const PetscInt ca = c[a] + sg * k;
          if (ca < 0 || ca >= dim_[a]) break;
          const PetscInt q = r + sg * k * stride[a];
          if (!(near_[q] & 4u) && state_[q] != kUnknown) {
            best = k;
            best_axis = a;
            best_sign = sg;
            break;
          }
        }
    if (best_axis < 0) {
      state_[r] = kUnknown;
      continue;
    }
    const PetscInt anchor = r + best_sign * best * stride[best_axis];
    const PetscInt lower = best_sign > 0 ? r : anchor;
    cells.clear();
    for (PetscInt k = 0; k <= best; ++k) cells.push_back(lower + k * stride[best_axis]);
    int d[3] = {0, 0, 0};
    d[best_axis] = 1;
    const PetscInt lc[3] = {lower % dim_[0], (lower / dim_[0]) % dim_[1], lower / sz};
    const Vec3 o = Position(lc[0], lc[1], lc[2]);
    Vec3 end = o;
    end[best_axis] += static_cast<double>(best);
    Gather(cells.data(), static_cast<int>(cells.size()), o, end, &tris);
    inside.clear();
    if (state_[anchor] >= 0) inside.push_back(state_[anchor]);
    // Crossings in [lower, upper): the same half-open rule as the column scan.
    for (PetscInt t : tris) {
      double tc;
      Vec3 w;
      if (!CrossLine(o, d, placed_[t].p, &tc, &w) || tc < 0 || tc >= static_cast<double>(best)) continue;
      auto it = std::find(inside.begin(), inside.end(), placed_[t].body);
      if (it == inside.end())
        inside.push_back(placed_[t].body);
      else
        inside.erase(it);
    }
    state_[r] = inside.empty() ? kFluid : *std::min_element(inside.begin(), inside.end());
  }
  reclassified_ = static_cast<PetscInt>(band.size());
  PetscFunctionReturn(0);
}

void SurfaceLattice::LinkSet::Clear() {
  links.clear();
  origin.clear();
  source.clear();
  cand_begin.assign(1, 0);
  cand_items.clear();
  winner.clear();
  margin.clear();
  motion.clear();
  drift.clear();
}

void SurfaceLattice::LinkSet::Append(const LinkSet &from, size_t l) {
  links.push_back(from.links[l]);
  origin.push_back(from.origin[l]);
  source.push_back(from.source[l]);
  cand_items.insert(cand_items.end(), from.cand_items.begin() + from.cand_begin[l],
                    from.cand_items.begin() + from.cand_begin[l + 1]);
  cand_begin.push_back(static_cast<PetscInt>(cand_items.size()));
  winner.push_back(from.winner[l]);
  margin.push_back(from.margin[l]);
  motion.push_back(from.motion[l]);
  drift.push_back(from.drift[l]);
}

PetscErrorCode SurfaceLattice::AppendLinksFrom(PetscInt r, LinkSet *out) const {
  PetscFunctionBeginUser;
  if (!(near_[r] & 2u) || state_[r] != kFluid) PetscFunctionReturn(0);
  const PetscInt rx = r % dim_[0], ry = (r / dim_[0]) % dim_[1], rz = r / (dim_[0] * dim_[1]);
  if (!Owned(rx, ry, rz)) PetscFunctionReturn(0);
  const Index3 g = Global(rx, ry, rz);
  const Vec3 o = Position(rx, ry, rz);
  for (int i = 1; i < kQ; ++i) {
    const PetscInt nx = rx + kVelocity[i][0], ny = ry + kVelocity[i][1], nz = rz + kVelocity[i][2];
    const PetscInt gn[3] = {origin_[0] + nx, origin_[1] + ny, origin_[2] + nz};
    bool outside = false;
    for (int a = 0; a < 3; ++a) outside |= !box_.periodic[a] && (gn[a] < 0 || gn[a] >= box_.n[a]);
    if (outside) continue;  // a domain wall, not a body
    const int32_t b = state_[Linear(nx, ny, nz)];
    if (b == kFluid) continue;
    PetscCheck(b != kUnknown, PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "node (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
               ") next to owned fluid could not be classified: increase the SurfaceLattice halo",
               g[0], g[1], g[2]);
    out->links.push_back({g, i, PETSC_MAX_REAL, -1, {0, 0, 0}, b});
    out->origin.push_back(o);
    out->source.push_back(r);
    out->winner.push_back(-1);
    out->margin.push_back(-1.0);
    out->motion.push_back(motion_total_);
    out->drift.push_back(0.0);
    // Candidates: the triangles of body b in the node's bin that a crossing can still reach while
    // the layout holds, in bin order (increasing placed index), as a full search sees them. A
    // crossing X = sum w_k p_k (w_k >= 0) lies within kSlack (max norm) of the layout triangle's
    // point sum w_k p0_k, so within kSlack |n0|_1 of its plane n0.x = d0, and inside its box grown
    // by kSlack.
    Vec3 llo = o, lhi = o;
    for (int a = 0; a < 3; ++a) (kVelocity[i][a] > 0 ? lhi : llo)[a] += kVelocity[i][a];
    for (PetscInt k = bin_begin_[r], e = k + bin_count_[r]; k < e; ++k) {
      const PetscInt t = bin_items_[k];
      const Placed &l0 = layout_[t];
      if (l0.body != b) continue;
      if (l0.hi[0] + kSlack < llo[0] || l0.lo[0] - kSlack > lhi[0] || l0.hi[1] + kSlack < llo[1] ||
          l0.lo[1] - kSlack > lhi[1] || l0.hi[2] + kSlack < llo[2] || l0.lo[2] - kSlack > lhi[2])
        continue;
      const double n1 = std::fabs(l0.n[0]) + std::fabs(l0.n[1]) + std::fabs(l0.n[2]);
      const double so = l0.n[0] * o[0] + l0.n[1] * o[1] + l0.n[2] * o[2] - l0.d;
      const double se = so + l0.n[0] * kVelocity[i][0] + l0.n[1] * kVelocity[i][1] + l0.n[2] * kVelocity[i][2];
      // Beyond kSlack |n0|_1, a margin for rounding and for crossings kEndTolerance past the ends.
      const double reach = n1 * (kSlack + 1e-6 * (1.0 + std::fabs(o[0]) + std::fabs(o[1]) + std::fabs(o[2])));
      if ((so > reach && se > reach) || (so < -reach && se < -reach)) continue;
      out->cand_items.push_back(t);
    }
    out->cand_begin.push_back(static_cast<PetscInt>(out->cand_items.size()));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceLattice::CollectLinks() {
  PetscFunctionBeginUser;
  ++link_collections_;
  set_.Clear();
  for (PetscInt r : near_list_) PetscCall(AppendLinksFrom(r, &set_));
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceLattice::CollectLinksNear(const std::vector<PetscInt> &changed) {
  PetscFunctionBeginUser;
  ++partial_collections_;
  // A link from r along c_i depends on the states of r and r + c_i only.
  std::vector<PetscInt> sources;
  for (PetscInt r : changed) {
    const PetscInt c[3] = {r % dim_[0], (r / dim_[0]) % dim_[1], r / (dim_[0] * dim_[1])};
    for (int i = 0; i < kQ; ++i) {
      bool in = true;
      for (int a = 0; a < 3; ++a) in &= c[a] - kVelocity[i][a] >= 0 && c[a] - kVelocity[i][a] < dim_[a];
      if (in) sources.push_back(Linear(c[0] - kVelocity[i][0], c[1] - kVelocity[i][1], c[2] - kVelocity[i][2]));
    }
  }
  std::sort(sources.begin(), sources.end());
  sources.erase(std::unique(sources.begin(), sources.end()), sources.end());
  // Merge in node order: the kept links, and the affected nodes' links collected afresh.
  LinkSet &out = spare_;
  out.Clear();
  const size_t nl = set_.links.size();
  size_t l = 0;
  for (PetscInt r : sources) {
    for (; l < nl && set_.source[l] < r; ++l) out.Append(set_, l);
    for (; l < nl && set_.source[l] == r; ++l) {
    }
    PetscCall(AppendLinksFrom(r, &out));
  }
  for (; l < nl; ++l) out.Append(set_, l);
  std::swap(set_, spare_);
  PetscFunctionReturn(0);
}

// The tests one candidate goes through; true when it crosses the link before `best` (then `best` is
// updated). On a miss, *clearance is a lower bound on the distance between the link and the
// triangle (0 when there is no such bound, or when it is a crossing behind `best`). `known`: the
// triangle is the one the link crossed at its last full search, and the others are known to miss;
// the plane test is skipped (it never rejects a crossing with t in [-kEndTolerance,
// 1 + kEndTolerance]: there |so| or |se| <= kEndTolerance |n.c| <= margin).
inline __attribute__((always_inline)) bool SurfaceLattice::TestCandidate(PetscInt c, const Vec3 &o, const Vec3 &llo,
                                                                         const Vec3 &lhi, CutLink *best,
                                                                         double *clearance, bool known) const {
  Sync(c);
  const Placed &pl = placed_[c];
  const int i = best->dir;
  *clearance = 0;
  double gap = 0;
  for (int a = 0; a < 3; ++a) gap = std::max({gap, llo[a] - pl.hi[a], pl.lo[a] - lhi[a]});
  if (gap > 0) {
    *clearance = gap;
    return false;
  }
  double tc;
  Vec3 w;
  // The crossing at line coordinate t with weights w becomes the link's.
  auto take = [&](double t, const Vec3 &wt) {
    best->q = t;
    best->tri = pl.tri;
    best->w = wt;
    return true;
  };
  if (known) {
    if (!CrossLineInFrame(o, kVelocity[i], kFrames.f[i], pl.p, &tc, &w, nullptr) || tc < -kEndTolerance ||
        tc > 1 + kEndTolerance)
      return false;
    return take(tc, w);
  }
  // Both ends clearly on one side of the triangle's plane: no crossing. Only a quick reject; the
  // margin leaves every near-plane case to the watertight test.
  const double so = pl.n[0] * o[0] + pl.n[1] * o[1] + pl.n[2] * o[2] - pl.d;
  const double se = so + pl.n[0] * kVelocity[i][0] + pl.n[1] * kVelocity[i][1] + pl.n[2] * kVelocity[i][2];
  const double margin = 1e-9 * (std::fabs(pl.n[0]) + std::fabs(pl.n[1]) + std::fabs(pl.n[2])) *
                        (1.0 + std::fabs(o[0]) + std::fabs(o[1]) + std::fabs(o[2]));
  const bool one_side = (so > margin && se > margin) || (so < -margin && se < -margin);
  auto plane_clearance = [&] {
    return one_side ? std::min(std::fabs(so), std::fabs(se)) /
                          std::sqrt(pl.n[0] * pl.n[0] + pl.n[1] * pl.n[1] + pl.n[2] * pl.n[2])
                    : 0.0;
  };
  if (one_side) {
    *clearance = plane_clearance();
    return false;
  }
  if (!CrossLineInFrame(o, kVelocity[i], kFrames.f[i], pl.p, &tc, &w, clearance)) return false;
  if (tc < -kEndTolerance || tc > 1 + kEndTolerance) {
    *clearance = plane_clearance();
    return false;
  }
  if (tc >= best->q) return false;
  return take(tc, w);
}

// evaluated_: the links whose crossing is computed this Update. Reads only the per-link decision
// arrays (front to back).
void SurfaceLattice::SelectLinksToEvaluate(bool keep) {
  evaluated_.clear();
  for (size_t l = 0; l < set_.links.size(); ++l) {
    // Every other candidate was at least set_.margin from the link when it was last searched, and no
    // point of the surface has moved as far since: they still miss, and the link's crossing is on
    // the same triangle, found by the same tests as in a full search (the same result, bit for bit).
    const PetscInt t = set_.winner[l];
    const bool on_winner = t >= 0 && motion_total_ - set_.motion[l] < set_.margin[l];
    // No vertex of the crossed triangle has moved more than the tolerance since the crossing was
    // computed (drift from the reference now plus drift then): q, weights and triangle are kept (the
    // crossing point, sum w_k x_k, follows the vertices). A link that would pass the tolerance before
    // its triangle does has the triangle re-referenced at the next Update, so it is not re-tested
    // every time.
    if (on_winner && keep && !tri_fresh_[t]) {
      // The bound decides most links without the triangle's drift; where it cannot, the drift does.
      if (DriftBound(t) + set_.drift[l] <= link_tolerance_ - kBoundMargin) continue;
      if (CurrentDrift(t) + set_.drift[l] <= link_tolerance_) continue;
      tri_reset_[t] = 1;
    }
    evaluated_.push_back(static_cast<PetscInt>(l));
  }
}

// Link l over all its candidates; records the search state (winner, margin) for the next Update.
PetscErrorCode SurfaceLattice::SearchLink(size_t l, const Vec3 &llo, const Vec3 &lhi, bool keep) {
  // Below this a clearance is not trusted to decide a floating-point predicate.
  constexpr double kClearanceFloor = 1e-7;
  PetscFunctionBeginUser;
  CutLink &best = set_.links[l];
  const Vec3 &o = set_.origin[l];
  ++full_searches_;
  ++exact_evaluations_;
  best.q = PETSC_MAX_REAL;
  best.tri = -1;
  PetscInt winner = -1, crossings = 0;
  double nearest = PETSC_MAX_REAL;  // smallest clearance of the candidates that do not cross
  for (PetscInt k = set_.cand_begin[l]; k < set_.cand_begin[l + 1]; ++k) {
    double clearance;
    const bool crosses = TestCandidate(set_.cand_items[k], o, llo, lhi, &best, &clearance, false);
    if (crosses) winner = set_.cand_items[k];
    if (crosses || clearance == 0)
      ++crossings;  // a crossing (or no bound): searched again next time
    else
      nearest = std::min(nearest, clearance);
  }
  if (best.tri < 0) SeamCrossing(l, &best);
  PetscCheck(best.tri >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "link from fluid node (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
             ") along direction %d into body %d crosses none of its triangles: the body's surface is not "
             "closed (check the mesh's boundary facets)",
             best.node[0], best.node[1], best.node[2], best.dir, (int)best.body);
  best.q = std::min(1.0, std::max(kMinQ, best.q));
  set_.winner[l] = crossings == 1 ? winner : -1;
  set_.margin[l] = crossings == 1 ? nearest - kClearanceFloor : -1.0;
  set_.motion[l] = motion_total_;
  set_.drift[l] = keep && winner >= 0 ? CurrentDrift(winner) : 0.0;  // winner -1: a seam link
  PetscFunctionReturn(0);
}

PetscErrorCode SurfaceLattice::EvaluateLinks() {
  PetscFunctionBeginUser;
  const bool keep = link_tolerance_ > 0;
  if (keep) DriftFromReference();
  // Pass 1 lists the links to evaluate; pass 2 evaluates them, fetching each one's records ahead
  // (they are scattered, and after an LB sweep none is in cache).
  SelectLinksToEvaluate(keep);
  constexpr size_t kAhead = 8;
  for (size_t e = 0; e < evaluated_.size(); ++e) {
    if (e + kAhead < evaluated_.size()) {
      const PetscInt f = evaluated_[e + kAhead];
      __builtin_prefetch(&set_.links[f]);
      __builtin_prefetch(&set_.origin[f]);
      __builtin_prefetch(&set_.cand_begin[f]);
      if (set_.winner[f] >= 0) __builtin_prefetch(&placed_[set_.winner[f]]);
    }
    const size_t l = static_cast<size_t>(evaluated_[e]);
    CutLink &best = set_.links[l];
    const PetscInt t = set_.winner[l];
    const bool on_winner = t >= 0 && motion_total_ - set_.motion[l] < set_.margin[l];
    const int i = best.dir;
    const Vec3 &o = set_.origin[l];
    Vec3 llo = o, lhi = o;
    for (int a = 0; a < 3; ++a) (kVelocity[i][a] > 0 ? lhi : llo)[a] += kVelocity[i][a];
    if (on_winner) {
      // Only the triangle it crossed last time can cross it: test that one again.
      ++exact_evaluations_;
      double clearance;
      best.q = PETSC_MAX_REAL;
      if (TestCandidate(t, o, llo, lhi, &best, &clearance, true)) {
        best.q = std::min(1.0, std::max(kMinQ, best.q));
        set_.drift[l] = keep ? CurrentDrift(t) : 0.0;
        continue;
      }
    }
    PetscCall(SearchLink(l, llo, lhi, keep));
  }
  PetscFunctionReturn(0);
}

// A body whose open surface is closed by its periodic image (a fibre ending on a periodic face,
// MeshPlacement::wetted) has a seam where its end ring meets the image's: the two rings coincide at
// rest but not exactly once the ends deform, and a link through the crack between them crosses no
// triangle. Such a link takes the point of the body's candidate triangles nearest its midpoint,
// at q = 1/2; links farther than one spacing from every candidate stay an error (a hole).
void SurfaceLattice::SeamCrossing(size_t l, CutLink *best) {
  const Vec3 &o = set_.origin[l];
  Vec3 mid;
  for (int a = 0; a < 3; ++a) mid[a] = o[a] + 0.5 * kVelocity[best->dir][a];
  double nearest = 1.0;
  for (PetscInt k = set_.cand_begin[l]; k < set_.cand_begin[l + 1]; ++k) {
    Sync(set_.cand_items[k]);
    const Placed &pl = placed_[set_.cand_items[k]];
    if (pl.body != best->body) continue;
    const Vec3 w = ClosestPointWeights(mid, pl.p[0], pl.p[1], pl.p[2]);
    const double d = std::sqrt(Distance2(Combine(pl.p, w), mid));
    if (d >= nearest) continue;
    nearest = d;
    best->tri = pl.tri;
    best->w = w;
    best->q = 0.5;
  }
  if (best->tri >= 0) ++seam_links_;
}

bool SurfaceLattice::ClosestOnBody(PetscInt r, PetscInt body, FlippedNode *out) const {
  const PetscInt rx = r % dim_[0], ry = (r / dim_[0]) % dim_[1], rz = r / (dim_[0] * dim_[1]);
  std::vector<PetscInt> tris;
  const Vec3 p = Position(rx, ry, rz);
  // A flipped node is within the surface's motion (< 1) of it: its own bin reaches far enough.
  Gather(&r, 1, {p[0] - 1, p[1] - 1, p[2] - 1}, {p[0] + 1, p[1] + 1, p[2] + 1}, &tris);
  double best = PETSC_MAX_REAL;
  for (PetscInt t : tris) {
    const Placed &pl = placed_[t];
    if (pl.body != body) continue;
    const Vec3 w = ClosestPointWeights(p, pl.p[0], pl.p[1], pl.p[2]);
    const Vec3 x = Combine(pl.p, w);
    const double d2 = Distance2(x, p);
    if (d2 < best) {
      best = d2;
      out->tri = pl.tri;
      out->w = w;
      for (int a = 0; a < 3; ++a) out->point[a] = x[a] - pl.shift[a];
    }
  }
  out->body = body;
  out->node = Global(rx, ry, rz);
  return best < PETSC_MAX_REAL;
}

PetscErrorCode SurfaceLattice::FindFlipped(const std::vector<int32_t> &old_state) {
  PetscFunctionBeginUser;
  covered_.clear();
  uncovered_.clear();
  for (size_t i = 0; i < swept_.size(); ++i) {
    const PetscInt r = swept_[i];
    const int32_t before = old_state[i], after = state_[r];
    if (before == after) continue;
    const PetscInt rx = r % dim_[0], ry = (r / dim_[0]) % dim_[1], rz = r / (dim_[0] * dim_[1]);
    if (!Owned(rx, ry, rz)) continue;
    PetscCheck(after != kUnknown && before != kUnknown, PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "owned node (%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT
               ") could not be classified: increase the SurfaceLattice halo",
               origin_[0] + rx, origin_[1] + ry, origin_[2] + rz);
    FlippedNode f;
    // A node passing straight from one body to another (touching bodies) is covered by the second.
    if (after >= 0) {
      PetscCheck(ClosestOnBody(r, after, &f), PETSC_COMM_SELF, PETSC_ERR_PLIB, "covered node without nearby surface");
      covered_.push_back(f);
    }
    if (before >= 0 && after == kFluid) {
      PetscCheck(ClosestOnBody(r, before, &f), PETSC_COMM_SELF, PETSC_ERR_PLIB,
                 "uncovered node without nearby surface");
      uncovered_.push_back(f);
    }
  }
  PetscFunctionReturn(0);
}

void SurfaceLattice::MarkSwept(double motion) {
  for (PetscInt r : swept_) near_[r] &= static_cast<uint8_t>(~4u);
  swept_.clear();
  // A margin for rounding in the box and plane tests (a wider band only re-classifies more).
  const double reach = motion + 1e-6, now = motion_total_ + motion;
  for (size_t i = 0; i < placed_.size(); ++i) {
    const Placed &pl = placed_[i];
    // Every point of the triangle has moved at most now - sweep_at_ since its clearance was measured:
    // still short of every node, it swept none (and none of the nodes it would mark can have flipped).
    if (bounds_ && now - sweep_at_[i] + 1e-6 < sweep_clear_[i]) continue;
    Sync(i);
    if (bounds_) {
      sweep_clear_[i] = SweepClearance(pl);
      sweep_at_[i] = now;
    }
    ++swept_triangles_;
    PetscInt lo[3], hi[3];
    bool empty = false;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<PetscInt>(0, static_cast<PetscInt>(CeilToInt(pl.lo[a] - reach - origin_[a] - 0.5)));
      hi[a] = std::min<PetscInt>(dim_[a] - 1, static_cast<PetscInt>(FloorToInt(pl.hi[a] + reach - origin_[a] - 0.5)));
      empty |= lo[a] > hi[a];
    }
    if (empty) continue;
    const double band = reach * std::sqrt(pl.n[0] * pl.n[0] + pl.n[1] * pl.n[1] + pl.n[2] * pl.n[2]);
    for (PetscInt z = lo[2]; z <= hi[2]; ++z)
      for (PetscInt y = lo[1]; y <= hi[1]; ++y) {
        const Vec3 o = Position(lo[0], y, z);
        double dist = pl.n[0] * o[0] + pl.n[1] * o[1] + pl.n[2] * o[2] - pl.d;
        for (PetscInt x = lo[0]; x <= hi[0]; ++x, dist += pl.n[0]) {
          if (std::fabs(dist) > band) continue;
          const PetscInt r = Linear(x, y, z);
          if (near_[r] & 4u) continue;
          near_[r] |= 4u;
          swept_.push_back(r);
        }
      }
  }
  std::sort(swept_.begin(), swept_.end());
}

PetscErrorCode SurfaceLattice::Update(const TriangleSurface &s, double motion) {
  PetscFunctionBeginUser;
  PetscCheck(built_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "SurfaceLattice::Update called before Build");
  PetscCheck(motion >= 0 && motion <= 0.5, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "SurfaceLattice::Update: surface motion %g lattice spacings; allowed 0 to 0.5 per update", motion);
  double t0 = MPI_Wtime();
  bool holds = false;
  if (!PlaceAgain(s, motion, &holds)) {
    PetscCall(Place(s, false));
    Geometry();
    holds = LayoutHolds();
    // Placed indices may name other triangles than before: the layout's bound starts again here.
    layout_dev_ = holds ? LayoutDeviation() : PETSC_MAX_REAL;
    layout_at_ = motion_total_;
  }
  const bool relaid = !holds;
  if (relaid) Layout();
  double t1 = MPI_Wtime();
  seconds_.place += t1 - t0;
  MarkSwept(motion);
  std::vector<int32_t> old_state(swept_.size());
  for (size_t i = 0; i < swept_.size(); ++i) old_state[i] = state_[swept_[i]];
  PetscCall(ReclassifyNear());
  PetscCall(FindFlipped(old_state));
  // The link set depends only on the node states and the near flags: it is kept unless either changed.
  // When only node states changed, only the links next to those nodes.
  const bool recollect = relaid || set_.cand_begin.size() != set_.links.size() + 1;
  std::vector<PetscInt> changed;
  for (size_t i = 0; i < swept_.size(); ++i)
    if (old_state[i] != state_[swept_[i]]) changed.push_back(swept_[i]);
  t0 = MPI_Wtime();
  seconds_.classify += t0 - t1;
  motion_total_ += motion;
  link_list_changed_ = recollect || !changed.empty();
  if (recollect)
    PetscCall(CollectLinks());
  else if (!changed.empty())
    PetscCall(CollectLinksNear(changed));
  PetscCall(EvaluateLinks());
  seconds_.links += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

// Kept state, flattened: the placed triangles (count, then per triangle its index, image shift,
// vertices at layout time, reference vertices, reset flag), motion_total_, the links (count, then
// per link its node, direction, q, triangle, weights, body, winner, margin, motion, drift).
namespace {
constexpr size_t kPlacedValues = 23, kLinkValues = 15;
}  // namespace

void SurfaceLattice::SaveKept(std::vector<double> *out) const {
  out->clear();
  out->push_back((double)layout_.size());
  for (size_t t = 0; t < layout_.size(); ++t) {
    out->push_back((double)layout_[t].tri);
    out->insert(out->end(), layout_[t].shift.begin(), layout_[t].shift.end());
    for (const auto &p : {layout_[t].p, tri_reference_[t]})
      for (const Vec3 &x : p) out->insert(out->end(), x.begin(), x.end());
    out->push_back((double)tri_reset_[t]);
  }
  out->push_back(motion_total_);
  out->push_back((double)set_.links.size());
  for (size_t l = 0; l < set_.links.size(); ++l) {
    const CutLink &L = set_.links[l];
    out->insert(out->end(), {(double)L.node[0], (double)L.node[1], (double)L.node[2], (double)L.dir, L.q, (double)L.tri,
                             L.w[0], L.w[1], L.w[2], (double)L.body, (double)set_.winner[l], set_.margin[l],
                             set_.motion[l], set_.drift[l]});
    out->push_back(0.0);  // reserved
  }
}

bool SurfaceLattice::RestoreKeptLayout(const std::vector<double> &in, size_t *pos) {
  if (in.empty() || (size_t)in[0] != placed_.size() || in.size() < 1 + placed_.size() * kPlacedValues + 2) return false;
  const size_t n = placed_.size();
  for (size_t t = 0; t < n; ++t) {
    const double *v = &in[1 + t * kPlacedValues];
    if ((PetscInt)v[0] != placed_[t].tri || v[1] != placed_[t].shift[0] || v[2] != placed_[t].shift[1] ||
        v[3] != placed_[t].shift[2])
      return false;
  }
  layout_ = placed_;
  tri_reference_.resize(n);
  tri_reset_.assign(n, 0);
  for (size_t t = 0; t < n; ++t) {
    const double *v = &in[1 + t * kPlacedValues + 4];
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        layout_[t].p[k][a] = v[3 * k + a];
        tri_reference_[t][k][a] = v[9 + 3 * k + a];
      }
    tri_reset_[t] = v[18] != 0;
    SetGeometry(&layout_[t]);
  }
  tri_drift_.assign(n, 0.0);
  tri_drift_at_.assign(n, -PETSC_MAX_REAL);  // computed at the next Update
  tri_fresh_.assign(n, 0);
  ++layout_builds_;
  BinLayout();
  *pos = 1 + n * kPlacedValues;
  return true;
}

bool SurfaceLattice::RestoreKeptLinks(const std::vector<double> &in, size_t pos) {
  const double motion_total = in[pos];
  const size_t nl = (size_t)in[pos + 1];
  pos += 2;
  if (nl != set_.links.size() || in.size() != pos + nl * kLinkValues) return false;
  for (size_t l = 0; l < nl; ++l) {
    const double *v = &in[pos + l * kLinkValues];
    const CutLink &L = set_.links[l];
    if (v[0] != L.node[0] || v[1] != L.node[1] || v[2] != L.node[2] || (int)v[3] != L.dir || (PetscInt)v[9] != L.body)
      return false;
  }
  for (size_t l = 0; l < nl; ++l) {
    const double *v = &in[pos + l * kLinkValues];
    CutLink &L = set_.links[l];
    L.q = v[4];
    L.tri = (PetscInt)v[5];
    L.w = {v[6], v[7], v[8]};
    set_.winner[l] = (PetscInt)v[10];
    set_.margin[l] = v[11];
    set_.motion[l] = v[12];
    set_.drift[l] = v[13];
  }
  motion_total_ = motion_total;
  return true;
}

PetscErrorCode SurfaceLattice::RestoreKept(const TriangleSurface &s, const std::vector<double> &in, bool *restored) {
  PetscFunctionBeginUser;
  PetscCheck(built_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "SurfaceLattice::RestoreKept called before Build");
  PetscCall(Place(s, false));
  Geometry();
  size_t pos = 0;
  *restored = RestoreKeptLayout(in, &pos);
  if (*restored) {
    PetscCall(CollectLinks());
    *restored = RestoreKeptLinks(in, pos);
    layout_dev_ = LayoutDeviation();  // the saved layout, measured at the restored motion_total_
    layout_at_ = motion_total_;
  }
  if (!*restored) {  // a consistent fresh state for these triangles instead
    Layout();
    PetscCall(CollectLinks());
    PetscCall(EvaluateLinks());
  }
  evaluated_.resize(set_.links.size());
  for (size_t l = 0; l < evaluated_.size(); ++l) evaluated_[l] = (PetscInt)l;
  covered_.clear();
  uncovered_.clear();
  link_list_changed_ = true;
  PetscFunctionReturn(0);
}

}  // namespace lbfe::coupling
