#include "contact/surface_contact.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace lbfe::contact {

namespace {

Vec3 Sub(const Vec3 &a, const Vec3 &b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 Add(const Vec3 &a, const Vec3 &b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3 Cross(const Vec3 &a, const Vec3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double Dot(const Vec3 &a, const Vec3 &b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double Norm(const Vec3 &a) {
  return std::sqrt(Dot(a, a));
}

// The longest edge of triangle (x0, x1, x2): one square root (the same value as the largest of the
// three norms, sqrt being monotone and correctly rounded).
double MaxEdge(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2) {
  const Vec3 a = Sub(x1, x0), b = Sub(x2, x1), c = Sub(x0, x2);
  return std::sqrt(std::max({Dot(a, a), Dot(b, b), Dot(c, c)}));
}

// The nearest of a probe's candidates (positions items[begin..end) in rays) hit by the ray from p
// along the facing direction within [-depth, reach]: its position in rays (-1: none), the gap and
// the hit's barycentric weights. A free function, so that the compiler may inline it.
template <class Rays>
PetscInt NearestHitOf(const Rays &rays, const PetscInt *items, PetscInt begin, PetscInt end, const Vec3 &p,
                      double reach, double depth, double *gap, Vec3 *weights) {
  double best = PETSC_MAX_REAL;
  PetscInt hit = -1;
  for (PetscInt j = begin; j < end; ++j) {
    const PetscInt k = items[j];
    const auto &r = rays[k];
    if (r.item < 0) continue;
    const Vec3 tv = Sub(p, r.a);
    const double s = Dot(tv, r.R);
    if (s < -depth || s > reach || s >= best) continue;
    const double u = Dot(tv, r.P);
    if (u < 0 || u > 1) continue;
    const double w = Dot(tv, r.Q);
    if (w < 0 || u + w > 1) continue;
    best = s;
    hit = k;
    *weights = {1 - u - w, u, w};
  }
  *gap = best;
  return hit;
}

void AddOuter(std::array<double, 6> *k, double s, const Vec3 &n) {
  (*k)[0] += s * n[0] * n[0];
  (*k)[1] += s * n[1] * n[1];
  (*k)[2] += s * n[2] * n[2];
  (*k)[3] += s * n[0] * n[1];
  (*k)[4] += s * n[1] * n[2];
  (*k)[5] += s * n[2] * n[0];
}

// Barycentric weights of the centroids of the n x n sub-triangles of a triangle, n <=
// SurfaceContact::kMaxSubdivisions (the callers check it: the cache holds at most ~1.1e5 weights).
const std::vector<Vec3> &ProbeWeights(PetscInt n) {
  static std::vector<std::vector<Vec3>> cache(SurfaceContact::kMaxSubdivisions + 1);
  std::vector<Vec3> &w = cache[std::clamp<PetscInt>(n, 0, SurfaceContact::kMaxSubdivisions)];
  if (!w.empty() || n <= 0) return w;
  for (PetscInt i = 0; i < n; ++i)
    for (PetscInt j = 0; i + j < n; ++j) {
      const double a = (i + 1.0 / 3) / n, b = (j + 1.0 / 3) / n;
      w.push_back({1 - a - b, a, b});
      if (i + j + 2 <= n) {
        const double c = (i + 2.0 / 3) / n, d = (j + 2.0 / 3) / n;
        w.push_back({1 - c - d, c, d});
      }
    }
  return w;
}

// A probe at barycentric weights w of triangle v: position (Position), velocity and mean
// curvature there (Motion, only for probes in reach).
struct ProbePoint {
  Vec3 x{0, 0, 0}, v{0, 0, 0};
  double curvature = 0;
};
Vec3 Position(const ContactGeometry &g, const std::array<PetscInt, 3> &v, const Vec3 &w) {
  Vec3 x{0, 0, 0};
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 3; ++a) x[a] += w[k] * g.x[v[k]][a];
  return x;
}
// Velocity and curvature at the probe (its position `x` given).
ProbePoint Motion(const ContactGeometry &g, const std::array<PetscInt, 3> &v, const Vec3 &w, const Vec3 &x) {
  ProbePoint p;
  p.x = x;
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 3; ++a) p.v[a] += w[k] * g.v[v[k]][a];
  if (!g.curvature.empty())
    for (int k = 0; k < 3; ++k) p.curvature += w[k] * g.curvature[v[k]];
  return p;
}

}  // namespace

std::vector<double> MeanCurvature(const ContactGeometry &g) {
  const size_t nv = g.x.size();
  std::vector<double> area(nv, 0), sum(nv, 0);
  // Edge (min, max) -> the triangles on it.
  std::map<std::pair<PetscInt, PetscInt>, std::vector<PetscInt>> edges;
  std::vector<Vec3> normal(g.tri.size());
  for (size_t t = 0; t < g.tri.size(); ++t) {
    const auto &v = g.tri[t];
    const Vec3 n = Cross(Sub(g.x[v[1]], g.x[v[0]]), Sub(g.x[v[2]], g.x[v[0]]));
    const double a = 0.5 * Norm(n);
    normal[t] = n;
    for (int k = 0; k < 3; ++k) {
      area[v[k]] += a / 3;
      const PetscInt p = v[k], q = v[(k + 1) % 3];
      edges[{std::min(p, q), std::max(p, q)}].push_back(static_cast<PetscInt>(t));
    }
  }
  for (const auto &[e, ts] : edges) {
    if (ts.size() != 2) continue;
    const Vec3 &n0 = normal[ts[0]], &n1 = normal[ts[1]];
    const double c = Dot(n0, n1) / (Norm(n0) * Norm(n1));
    double theta = std::acos(std::clamp(c, -1.0, 1.0));
    // Convex (> 0) when the far vertex of triangle 1 lies below triangle 0's plane.
    PetscInt far = -1;
    for (PetscInt k : g.tri[ts[1]])
      if (k != e.first && k != e.second) far = k;
    if (far >= 0 && Dot(n0, Sub(g.x[far], g.x[e.first])) > 0) theta = -theta;
    const double len = Norm(Sub(g.x[e.second], g.x[e.first]));
    sum[e.first] += theta * len;
    sum[e.second] += theta * len;
  }
  std::vector<double> h(nv, 0);
  for (size_t i = 0; i < nv; ++i)
    if (area[i] > 0) h[i] = sum[i] / (4 * area[i]);
  return h;
}

PetscErrorCode SurfaceContact::Setup(MPI_Comm comm, const ContactSetup &setup) {
  PetscFunctionBeginUser;
  comm_ = comm;
  setup_ = setup;
  layout_x_.clear();  // the next Evaluate lays out afresh
  PetscCheck(setup.probe_spacing > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "contact probe spacing %g must be positive",
             setup.probe_spacing);
  PetscCheck(setup.depth > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "contact search depth %g must be positive", setup.depth);
  PetscCheck(setup.law.amplitude == 0 || setup.law.sigma > 0, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "contact repulsion decay length %g must be positive", setup.law.sigma);
  for (const Plane &p : setup.planes)
    PetscCheck(std::fabs(Norm(p.normal) - 1) < 1e-12, comm, PETSC_ERR_ARG_WRONG,
               "contact plane normal (%g, %g, %g) is not a unit vector", p.normal[0], p.normal[1], p.normal[2]);
  PetscFunctionReturn(0);
}

PetscInt SurfaceContact::Subdivisions(double edge) const {
  const double n = std::ceil(edge / setup_.probe_spacing - 1e-9);
  if (!(n <= kMaxSubdivisions)) return kMaxSubdivisions + 1;  // also an edge of inf or NaN
  return std::max<PetscInt>(1, static_cast<PetscInt>(n));
}

// Every probing and target triangle finite and at most kMaxSubdivisions probes per edge (checked
// at each layout: until the next one no edge grows by more than the slack).
PetscErrorCode SurfaceContact::CheckSurface(const ContactGeometry &g) const {
  PetscFunctionBeginUser;
  for (size_t t = 0; t < g.tri.size(); ++t) {
    if (!g.probe[t] && !g.target[t]) continue;
    const auto &v = g.tri[t];
    const Vec3 &x0 = g.x[v[0]], &x1 = g.x[v[1]], &x2 = g.x[v[2]];
    for (PetscInt k : v)
      PetscCheck(std::isfinite(g.x[k][0]) && std::isfinite(g.x[k][1]) && std::isfinite(g.x[k][2]), PETSC_COMM_SELF,
                 PETSC_ERR_FP,
                 "contact: vertex %" PetscInt_FMT " of triangle %zu (body %" PetscInt_FMT
                 ") is at (%g, %g, %g): the solid has diverged (reduce the time step)",
                 k, t, g.body[t], g.x[k][0], g.x[k][1], g.x[k][2]);
    const double edge = std::max({Norm(Sub(x1, x0)), Norm(Sub(x2, x1)), Norm(Sub(x0, x2))});
    PetscCheck(Subdivisions(edge) <= kMaxSubdivisions, PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
               "contact: triangle %zu (body %" PetscInt_FMT ") has an edge %g long, more than %" PetscInt_FMT
               " probe spacings of %g: the surface has diverged (reduce the time step) or the contact probe "
               "spacing (-contact_probe_spacing) is far below the mesh size",
               t, g.body[t], edge, kMaxSubdivisions, setup_.probe_spacing);
  }
  PetscFunctionReturn(0);
}

PetscInt SurfaceContact::ProbeSubdivisions(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, double twice_area,
                                           double *area) const {
  const PetscInt ns = Subdivisions(MaxEdge(x0, x1, x2));
  *area = 0.5 * twice_area / static_cast<double>(ns * ns);
  return ns;
}

void SurfaceContact::BuildGrid(const ContactGeometry &g) {
  targets_.clear();
  std::vector<Vec3> shifts{{0, 0, 0}};
  for (int a = 0; a < 3; ++a) {
    if (setup_.period[a] <= 0) continue;
    const size_t n = shifts.size();
    for (size_t i = 0; i < n; ++i)
      for (int m : {-1, 1}) {
        Vec3 s = shifts[i];
        s[a] += m * setup_.period[a];
        shifts.push_back(s);
      }
  }
  double extent = 0;
  Vec3 lo{PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL}, hi{PETSC_MIN_REAL, PETSC_MIN_REAL, PETSC_MIN_REAL};
  for (size_t t = 0; t < g.tri.size(); ++t) {
    if (!g.target[t]) continue;
    for (int a = 0; a < 3; ++a) {
      double l = PETSC_MAX_REAL, h = PETSC_MIN_REAL;
      for (PetscInt k : g.tri[t]) {
        l = std::min(l, g.x[k][a]);
        h = std::max(h, g.x[k][a]);
      }
      extent = std::max(extent, h - l);
      lo[a] = std::min(lo[a], l);
      hi[a] = std::max(hi[a], h);
    }
    for (const Vec3 &s : shifts) targets_.push_back({static_cast<PetscInt>(t), s});
  }
  cell_begin_.assign(1, 0);
  cell_items_.clear();
  grid_n_ = {0, 0, 0};
  if (targets_.empty()) return;
  for (int a = 0; a < 3; ++a) {
    lo[a] -= setup_.period[a];
    hi[a] += setup_.period[a];
  }
  cell_ = std::max({extent, setup_.law.Reach() + setup_.depth, 1e-300});
  // At most a few cells per target, so that an empty grid costs nothing.
  for (;;) {
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / cell_) + 1;
    if (cells <= 8.0 * targets_.size() + 64) break;
    cell_ *= 1.5;
  }
  grid_lo_ = lo;
  for (int a = 0; a < 3; ++a) grid_n_[a] = static_cast<PetscInt>(std::floor((hi[a] - lo[a]) / cell_)) + 1;
  const PetscInt ncell = grid_n_[0] * grid_n_[1] * grid_n_[2];
  std::vector<PetscInt> count(ncell + 1, 0);
  auto cells_of = [&](const Target &tg, auto &&visit) {
    PetscInt clo[3], chi[3];
    for (int a = 0; a < 3; ++a) {
      double l = PETSC_MAX_REAL, h = PETSC_MIN_REAL;
      for (PetscInt k : g.tri[tg.tri]) {
        l = std::min(l, g.x[k][a] + tg.shift[a]);
        h = std::max(h, g.x[k][a] + tg.shift[a]);
      }
      clo[a] = std::clamp<PetscInt>(static_cast<PetscInt>(std::floor((l - grid_lo_[a]) / cell_)), 0, grid_n_[a] - 1);
      chi[a] = std::clamp<PetscInt>(static_cast<PetscInt>(std::floor((h - grid_lo_[a]) / cell_)), 0, grid_n_[a] - 1);
    }
    for (PetscInt z = clo[2]; z <= chi[2]; ++z)
      for (PetscInt y = clo[1]; y <= chi[1]; ++y)
        for (PetscInt x = clo[0]; x <= chi[0]; ++x) visit((z * grid_n_[1] + y) * grid_n_[0] + x);
  };
  for (const Target &tg : targets_) cells_of(tg, [&](PetscInt c) { ++count[c + 1]; });
  for (PetscInt c = 0; c < ncell; ++c) count[c + 1] += count[c];
  cell_begin_ = count;
  cell_items_.resize(count[ncell]);
  for (size_t i = 0; i < targets_.size(); ++i)
    cells_of(targets_[i], [&](PetscInt c) { cell_items_[count[c]++] = static_cast<PetscInt>(i); });
  stamp_.assign(targets_.size(), 0);
  stamp_value_ = 0;
}

void SurfaceContact::Candidates(const Vec3 &lo, const Vec3 &hi, std::vector<PetscInt> *out) {
  out->clear();
  if (targets_.empty()) return;
  PetscInt clo[3], chi[3];
  for (int a = 0; a < 3; ++a) {
    clo[a] = static_cast<PetscInt>(std::floor((lo[a] - grid_lo_[a]) / cell_));
    chi[a] = static_cast<PetscInt>(std::floor((hi[a] - grid_lo_[a]) / cell_));
    if (chi[a] < 0 || clo[a] >= grid_n_[a]) return;
    clo[a] = std::max<PetscInt>(clo[a], 0);
    chi[a] = std::min<PetscInt>(chi[a], grid_n_[a] - 1);
  }
  ++stamp_value_;
  for (PetscInt z = clo[2]; z <= chi[2]; ++z)
    for (PetscInt y = clo[1]; y <= chi[1]; ++y)
      for (PetscInt x = clo[0]; x <= chi[0]; ++x) {
        const PetscInt c = (z * grid_n_[1] + y) * grid_n_[0] + x;
        for (PetscInt i = cell_begin_[c]; i < cell_begin_[c + 1]; ++i) {
          const PetscInt item = cell_items_[i];
          if (stamp_[item] == stamp_value_) continue;
          stamp_[item] = stamp_value_;
          out->push_back(item);
        }
      }
  std::sort(out->begin(), out->end());  // a fixed order: results do not depend on the grid
}

// The candidates hold while no vertex has moved more than half the slack since they were found
// (two surfaces then have closed by at most the slack) and every live triangle still has the
// probes it had (its subdivisions follow its edge lengths).
// Computes the live triangles' current normals (LiveNormals) on the way.
bool SurfaceContact::LayoutStale(const ContactGeometry &g) {
  if (layout_x_.size() != g.x.size() || layout_tris_ != g.tri.size()) return true;
  const double limit = 0.25 * Slack() * Slack();
  for (size_t i = 0; i < g.x.size(); ++i) {
    const Vec3 d = Sub(g.x[i], layout_x_[i]);
    if (!(Dot(d, d) <= limit)) return true;  // a NaN position too (CheckSurface refuses it)
  }
  LiveNormals(g);
  const double turn = 0.5 * Slack() / RayLength();
  for (size_t i = 0; i < live_.size(); ++i) {
    const LiveTriangle &lt = live_[i];
    const auto &v = g.tri[lt.tri];
    const Vec3 &x0 = g.x[v[0]], &x1 = g.x[v[1]], &x2 = g.x[v[2]];
    const Vec3 a = Sub(x1, x0), b = Sub(x2, x1), c = Sub(x0, x2);
    const double e2 = std::max({Dot(a, a), Dot(b, b), Dot(c, c)});
    if (!(e2 > lt.same_lo2 && e2 < lt.same_hi2) && Subdivisions(std::sqrt(e2)) != lt.ns) return true;
    if (Dot(lt.normal, lt.normal) == 0) continue;
    const Vec3 &nn = live_cross_[i].nn;
    const double len = live_cross_[i].len;
    if (len <= 0) return true;
    const Vec3 d{nn[0] / len - lt.normal[0], nn[1] / len - lt.normal[1], nn[2] / len - lt.normal[2]};
    if (Dot(d, d) > turn * turn) return true;
  }
  return false;
}

// Each live triangle's (x1 - x0) x (x2 - x0) and its length, at g.
void SurfaceContact::LiveNormals(const ContactGeometry &g) {
  live_cross_.resize(live_.size());
  for (size_t i = 0; i < live_.size(); ++i) {
    const auto &v = g.tri[live_[i].tri];
    const Vec3 &x0 = g.x[v[0]], &x1 = g.x[v[1]], &x2 = g.x[v[2]];
    live_cross_[i].nn = Cross(Sub(x1, x0), Sub(x2, x0));
    live_cross_[i].len = Norm(live_cross_[i].nn);
  }
}

// Each candidate target placed (its image's first vertex a and edges e1, e2, and e1 x e2), at g:
// once per target and step, not once per probing triangle that lists it.
void SurfaceContact::PlaceItems(const ContactGeometry &g) {
  item_geom_.resize(used_items_.size());
  for (size_t i = 0; i < used_items_.size(); ++i) {
    const PetscInt item = used_items_[i];
    const auto &u = g.tri[targets_[item].tri];
    const Vec3 &sh = targets_[item].shift;
    ItemGeometry &ig = item_geom_[i];
    ig.a = Add(g.x[u[0]], sh);
    ig.e1 = Sub(Add(g.x[u[1]], sh), ig.a);
    ig.e2 = Sub(Add(g.x[u[2]], sh), ig.a);
    ig.N = Cross(ig.e1, ig.e2);
  }
}

// Whether a plane has moved by more than half the slack, turned, or come or gone since the
// plane layout.
bool SurfaceContact::PlanesMoved() const {
  if (layout_planes_.size() != setup_.planes.size()) return true;
  for (size_t i = 0; i < layout_planes_.size(); ++i) {
    const Plane &p = setup_.planes[i], &q = layout_planes_[i];
    if (p.normal != q.normal || std::fabs(p.offset - q.offset) > 0.5 * Slack()) return true;
  }
  return false;
}

// Targets placed and binned, and each probing triangle's candidates: the targets of other bodies
// whose boxes meet its box grown by the ray length and 1.5 slack (found through the bins), then
// per probe those that meet its ray's box (LayoutProbes).
void SurfaceContact::Layout(const ContactGeometry &g) {
  box_.resize(g.tri.size());
  for (size_t t = 0; t < g.tri.size(); ++t) {
    const auto &v = g.tri[t];
    for (int a = 0; a < 3; ++a) {
      box_[t][a] = std::min({g.x[v[0]][a], g.x[v[1]][a], g.x[v[2]][a]});
      box_[t][3 + a] = std::max({g.x[v[0]][a], g.x[v[1]][a], g.x[v[2]][a]});
    }
  }
  BuildGrid(g);
  const double grow = RayLength() + 1.5 * Slack();
  live_.clear();
  live_items_.clear();
  live_probes_.clear();
  probe_items_.clear();
  std::vector<PetscInt> items;
  for (size_t t = 0; t < g.tri.size(); ++t) {
    if (!g.probe[t]) continue;
    Vec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = box_[t][a] - grow;
      hi[a] = box_[t][3 + a] + grow;
    }
    Candidates(lo, hi, &scratch_);
    items.clear();
    for (PetscInt item : scratch_) {
      const PetscInt b = targets_[item].tri;
      if (g.body[b] == g.body[t]) continue;
      // The bins are coarse: keep the targets whose own box meets.
      const Vec3 &sh = targets_[item].shift;
      bool meets = true;
      for (int a = 0; a < 3 && meets; ++a) meets = box_[b][a] + sh[a] <= hi[a] && box_[b][3 + a] + sh[a] >= lo[a];
      if (meets) items.push_back(item);
    }
    if (!items.empty()) LayoutProbes(g, static_cast<PetscInt>(t), items);
  }
  std::vector<char> used(g.tri.size(), 0);
  used_targets_.clear();
  for (PetscInt item : live_items_)
    if (!used[targets_[item].tri]) used[targets_[item].tri] = 1, used_targets_.push_back(targets_[item].tri);
  std::vector<PetscInt> slot(targets_.size(), -1);
  used_items_.clear();
  item_slot_.resize(live_items_.size());
  for (size_t i = 0; i < live_items_.size(); ++i) {
    const PetscInt item = live_items_[i];
    if (slot[item] < 0) slot[item] = static_cast<PetscInt>(used_items_.size()), used_items_.push_back(item);
    item_slot_[i] = slot[item];
  }
  normal_.resize(g.tri.size());
  layout_x_ = g.x;
  layout_tris_ = g.tri.size();
  ++layouts_;
  (void)PetscInfo(nullptr,
                  "contact layout %" PetscInt_FMT
                  ": %zu live triangles, %zu live probes, %zu probe candidates, %zu "
                  "triangle candidates, %zu targets\n",
                  layouts_, live_.size(), live_probes_.size(), probe_items_.size(), live_items_.size(),
                  used_targets_.size());
}

// Whether target `item` (at the layout) comes within `margin` of the line through p along the unit
// vector n, seen along n: the probe's point must lie inside the projected triangle with each edge
// moved out by the margin (a superset of the points within the margin of it). An edge-on
// projection passes.
bool SurfaceContact::NearLine(const ContactGeometry &g, PetscInt item, const Vec3 &p, const Vec3 &n,
                              double margin) const {
  const Vec3 helper = std::fabs(n[0]) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 e1 = Cross(n, helper);
  const double l1 = Norm(e1);
  for (double &c : e1) c /= l1;
  const Vec3 e2 = Cross(n, e1);
  const auto &u = g.tri[targets_[item].tri];
  const Vec3 &sh = targets_[item].shift;
  double P[3][2];
  for (int k = 0; k < 3; ++k) {
    const Vec3 d = Sub(Add(g.x[u[k]], sh), p);
    P[k][0] = Dot(d, e1);
    P[k][1] = Dot(d, e2);
  }
  const double area = (P[1][0] - P[0][0]) * (P[2][1] - P[0][1]) - (P[1][1] - P[0][1]) * (P[2][0] - P[0][0]);
  if (std::fabs(area) <= 1e-12 * (margin * margin + 1e-300)) return true;
  const double sign = area > 0 ? 1.0 : -1.0;
  for (int k = 0; k < 3; ++k) {
    const double *a = P[k], *b = P[(k + 1) % 3];
    const double ex = b[0] - a[0], ey = b[1] - a[1], len = std::sqrt(ex * ex + ey * ey);
    if (len <= 0) continue;
    // Signed distance of the origin (the probe) from the edge's line, > 0 on the inner side.
    const double dist = sign * (ex * (-a[1]) - ey * (-a[0])) / len;
    if (dist < -margin) return false;
  }
  return true;
}

// Triangle t as a live triangle: of its candidate `items`, those of each probe whose box meets
// the box of the probe's ray (from -depth to +reach along the normal) grown by 1.5 slack and that
// come within 1.5 slack of the ray's line seen along it (NearLine), at the layout. While the layout holds every point
// of the ray has moved by at most the slack (half of it the probe's, the rest the normal's turn) and every target point
// by at most half of it, so no probe can hit a target it does not list. A degenerate triangle lists all within the ray
// length.
void SurfaceContact::LayoutProbes(const ContactGeometry &g, PetscInt t, const std::vector<PetscInt> &items) {
  const auto &v = g.tri[t];
  const Vec3 &x0 = g.x[v[0]], &x1 = g.x[v[1]], &x2 = g.x[v[2]];
  const double reach = setup_.law.Reach(), depth = setup_.depth, grow = 1.5 * Slack();
  LiveTriangle lt;
  lt.tri = t;
  lt.ns = Subdivisions(MaxEdge(x0, x1, x2));
  // Subdivisions(e) = ns for (ns - 1 + 1e-9) spacing < e <= (ns + 1e-9) spacing (ns = 1: from 0).
  const double sp = setup_.probe_spacing;
  const double lo = lt.ns > 1 ? (lt.ns - 1 + 1e-9) * sp * (1 + 1e-12) : 0.0, hi = (lt.ns + 1e-9) * sp * (1 - 1e-12);
  lt.same_lo2 = lo * lo;
  lt.same_hi2 = hi * hi;
  const Vec3 nn = Cross(Sub(x1, x0), Sub(x2, x0));
  const double len = Norm(nn);
  lt.normal = len > 0 ? Vec3{nn[0] / len, nn[1] / len, nn[2] / len} : Vec3{0, 0, 0};
  Vec3 ray_lo, ray_hi;  // the ray's extent about its probe
  for (int a = 0; a < 3; ++a) {
    ray_lo[a] = len > 0 ? std::min(-depth * lt.normal[a], reach * lt.normal[a]) - grow : -RayLength() - grow;
    ray_hi[a] = len > 0 ? std::max(-depth * lt.normal[a], reach * lt.normal[a]) + grow : RayLength() + grow;
  }
  const size_t probes_begin = probe_items_.size();
  lt.probe_begin = static_cast<PetscInt>(live_probes_.size());
  const std::vector<Vec3> &weights = ProbeWeights(lt.ns);
  for (size_t k = 0; k < weights.size(); ++k) {
    const Vec3 px = Position(g, v, weights[k]);
    LiveProbe lp{static_cast<PetscInt>(k), static_cast<PetscInt>(probe_items_.size()), 0};
    for (size_t j = 0; j < items.size(); ++j) {
      const PetscInt b = targets_[items[j]].tri;
      const Vec3 &sh = targets_[items[j]].shift;
      bool meets = true;
      for (int a = 0; a < 3 && meets; ++a)
        meets = box_[b][a] + sh[a] <= px[a] + ray_hi[a] && box_[b][3 + a] + sh[a] >= px[a] + ray_lo[a];
      if (meets && len > 0) meets = NearLine(g, items[j], px, lt.normal, grow);
      if (meets) probe_items_.push_back(static_cast<PetscInt>(j));
    }
    lp.end = static_cast<PetscInt>(probe_items_.size());
    if (lp.end > lp.begin) live_probes_.push_back(lp);
  }
  lt.probe_end = static_cast<PetscInt>(live_probes_.size());
  if (lt.probe_end == lt.probe_begin) return;
  // The triangle keeps only the items some probe lists (ascending), renumbered.
  std::vector<PetscInt> position(items.size(), -1);
  for (size_t j = probes_begin; j < probe_items_.size(); ++j) position[probe_items_[j]] = 0;
  lt.item_begin = static_cast<PetscInt>(live_items_.size());
  for (size_t j = 0; j < items.size(); ++j)
    if (position[j] == 0) {
      position[j] = static_cast<PetscInt>(live_items_.size()) - lt.item_begin;
      live_items_.push_back(items[j]);
    }
  lt.item_end = static_cast<PetscInt>(live_items_.size());
  for (size_t j = probes_begin; j < probe_items_.size(); ++j) probe_items_[j] = position[probe_items_[j]];
  live_.push_back(lt);
}

// The (probing triangle, plane) pairs whose lowest vertex lies within the reach and 1.5 slack of
// the plane: while the vertices stay within half the slack of their layout positions and the plane
// within half the slack of its position now, no other pair can come within reach.
void SurfaceContact::LayoutPlanes(const ContactGeometry &g) {
  near_.clear();
  // Laid out again when a plane has moved (PlanesMoved), the vertices may still move by a whole
  // slack from where they are now (half of it either way from their layout positions) and the
  // plane by half of it: 1.5 slack.
  const double limit = setup_.law.Reach() + 1.5 * Slack();
  for (size_t t = 0; t < g.tri.size(); ++t) {
    if (!g.probe[t]) continue;
    const auto &v = g.tri[t];
    for (size_t ip = 0; ip < setup_.planes.size(); ++ip) {
      const Plane &pl = setup_.planes[ip];
      const double lowest =
          std::min({Dot(pl.normal, g.x[v[0]]), Dot(pl.normal, g.x[v[1]]), Dot(pl.normal, g.x[v[2]])}) - pl.offset;
      if (lowest <= limit) near_.push_back({static_cast<PetscInt>(t), ip});
    }
  }
  layout_planes_ = setup_.planes;
}

// The facing targets among the live triangle's candidates as ray targets (rays_, one per item,
// item -1 where it does not face or the rays run parallel to it): for a fixed direction d the
// ray-triangle test's quantities (Möller & Trumbore 1997) reduce to three dot products with the offset o - a per probe,
//   u = (o - a) . (d x e2) / det,  v = (o - a) . (e1 x d) / det,  t = (o - a) . (e1 x e2) / det,
// det = e1 . (d x e2), so P, Q, R are worked out once per triangle pair, not once per probe.
void SurfaceContact::FacingTargets(const ContactGeometry &g, const LiveTriangle &lt, const Vec3 &n) {
  rays_.resize(lt.item_end - lt.item_begin);
  for (PetscInt i = lt.item_begin; i < lt.item_end; ++i) {
    RayTarget &r = rays_[i - lt.item_begin];
    const PetscInt item = live_items_[i], b = targets_[item].tri;
    r.item = -1;
    if (Dot(normal_[b], n) >= 0) continue;
    const ItemGeometry &ig = item_geom_[item_slot_[i]];
    r.a = ig.a;
    const Vec3 pv = Cross(n, ig.e2);
    const double det = Dot(ig.e1, pv);
    if (std::fabs(det) < 1e-300) continue;  // the ray is parallel to it
    const double inv = 1.0 / det;
    const Vec3 q = Cross(ig.e1, n);
    for (int a = 0; a < 3; ++a) {
      r.P[a] = pv[a] * inv;
      r.Q[a] = q[a] * inv;
      r.R[a] = ig.N[a] * inv;
    }
    r.item = item;
  }
}

// The live triangle's probes at g, its normal's cross product `cross` (LiveNormals). Its
// subdivisions are those of the layout (LayoutStale checked them this step), so the probes and
// their areas are those of ProbeSubdivisions.
void SurfaceContact::ProbeTriangle(const ContactGeometry &g, const LiveTriangle &lt, const LiveCross &cross,
                                   ContactResult *out, bool tangent) {
  const auto &v = g.tri[lt.tri];
  const Vec3 &nn = cross.nn;
  const double twice_area = cross.len;
  if (twice_area <= 0) return;
  const Vec3 n{nn[0] / twice_area, nn[1] / twice_area, nn[2] / twice_area};
  FacingTargets(g, lt, n);
  const PetscInt ns = lt.ns;
  const double area = 0.5 * twice_area / static_cast<double>(ns * ns);
  const std::vector<Vec3> &weights = ProbeWeights(ns);
  const ContactLaw law = setup_.law;  // a local copy: its constants stay in registers
  const double reach = law.Reach(), depth = setup_.depth;
  // The triangle's vertices, velocities and curvatures, read once (the probes' sums are those of
  // Position and Motion, term by term).
  const bool curved = !g.curvature.empty();
  Vec3 X[3], V[3];
  double C[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    X[k] = g.x[v[k]];
    V[k] = g.v[v[k]];
    if (curved) C[k] = g.curvature[v[k]];
  }
  double min_gap = out->min_gap, max_traction = out->max_traction;
  PetscInt probes = 0, active = 0;
  for (PetscInt ip = lt.probe_begin; ip < lt.probe_end; ++ip) {
    const LiveProbe &lp = live_probes_[ip];
    const Vec3 &w = weights[lp.weight];
    Vec3 px{0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) px[a] += w[k] * X[k][a];
    ++probes;
    double best;
    Vec3 hw;
    const PetscInt k = NearestHitOf(rays_, probe_items_.data(), lp.begin, lp.end, px, reach, depth, &best, &hw);
    if (k < 0) continue;
    ProbePoint pp;
    pp.x = px;
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) pp.v[a] += w[j] * V[j][a];
    if (curved)
      for (int j = 0; j < 3; ++j) pp.curvature += w[j] * C[j];
    const auto &u = g.tri[targets_[rays_[k].item].tri];
    Vec3 vb{0, 0, 0};
    double curv_b = 0;
    for (int j = 0; j < 3; ++j) {
      for (int a = 0; a < 3; ++a) vb[a] += hw[j] * g.v[u[j]][a];
      if (curved) curv_b += hw[j] * g.curvature[u[j]];
    }
    const double approach = Dot(Sub(pp.v, vb), n);
    const double traction = law.Traction(best, approach, std::max(pp.curvature + curv_b, 0.0));
    min_gap = std::min(min_gap, best);
    max_traction = std::max(max_traction, traction);
    ++active;
    // Each body pair is probed from both sides: half each.
    const double f = 0.5 * traction * area;
    for (int j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) {
        out->force[v[j]][a] -= w[j] * f * n[a];
        out->force[u[j]][a] += hw[j] * f * n[a];
      }
    if (tangent) {
      const double kc = 0.5 * law.TangentStiffness(best) * area;
      for (int j = 0; j < 3; ++j) {
        AddOuter(&out->stiffness[v[j]], w[j] * kc, n);
        AddOuter(&out->stiffness[u[j]], hw[j] * kc, n);
      }
    }
  }
  out->min_gap = min_gap;
  out->max_traction = max_traction;
  out->probes += probes;
  out->active += active;
}

void SurfaceContact::ProbePlane(const ContactGeometry &g, PetscInt t, size_t ip, ContactResult *out, bool tangent) {
  const auto &v = g.tri[t];
  const Vec3 &x0 = g.x[v[0]], &x1 = g.x[v[1]], &x2 = g.x[v[2]];
  const Vec3 nn = Cross(Sub(x1, x0), Sub(x2, x0));
  const double twice_area = Norm(nn);
  if (twice_area <= 0) return;
  const ContactLaw law = setup_.law;  // a local copy: its constants stay in registers
  const double reach = law.Reach();
  const Plane &pl = setup_.planes[ip];
  if (Dot(nn, pl.normal) >= 0) return;  // faces away from the plane
  const double lowest = std::min({Dot(pl.normal, x0), Dot(pl.normal, x1), Dot(pl.normal, x2)}) - pl.offset;
  if (lowest > reach) return;
  double area;
  const PetscInt ns = ProbeSubdivisions(x0, x1, x2, twice_area, &area);
  if (ns > kMaxSubdivisions) {
    too_fine_ = t;
    return;
  }
  for (const Vec3 &w : ProbeWeights(ns)) {
    const Vec3 px = Position(g, v, w);
    ++out->probes;
    const double s = Dot(pl.normal, px) - pl.offset;
    if (s > reach) continue;
    const ProbePoint pp = Motion(g, v, w, px);
    const double approach = -Dot(Sub(pp.v, pl.velocity), pl.normal);
    const double traction = law.Traction(s, approach, std::max(pp.curvature, 0.0));
    out->min_gap = std::min(out->min_gap, s);
    out->max_traction = std::max(out->max_traction, traction);
    ++out->active;
    const double f = traction * area;
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) out->force[v[k]][a] += w[k] * f * pl.normal[a];
    for (int a = 0; a < 3; ++a) out->plane_force[ip][a] -= f * pl.normal[a];
    if (tangent) {
      const double kc = law.TangentStiffness(s) * area;
      for (int k = 0; k < 3; ++k) AddOuter(&out->stiffness[v[k]], w[k] * kc, pl.normal);
    }
  }
}

PetscErrorCode SurfaceContact::Evaluate(const ContactGeometry &g, ContactResult *out, bool tangent) {
  PetscFunctionBeginUser;
  const size_t nt = g.tri.size();
  PetscCheck(g.body.size() == nt && g.probe.size() == nt && g.target.size() == nt, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "ContactGeometry: %zu triangles but %zu bodies, %zu probe and %zu target flags", nt, g.body.size(),
             g.probe.size(), g.target.size());
  PetscCheck(g.v.size() == g.x.size() && (g.curvature.empty() || g.curvature.size() == g.x.size()), PETSC_COMM_SELF,
             PETSC_ERR_ARG_SIZ, "ContactGeometry: %zu positions, %zu velocities, %zu curvatures", g.x.size(),
             g.v.size(), g.curvature.size());
  out->force.assign(g.x.size(), Vec3{0, 0, 0});
  out->stiffness.assign(tangent ? g.x.size() : 0, std::array<double, 6>{0, 0, 0, 0, 0, 0});
  out->plane_force.assign(setup_.planes.size(), Vec3{0, 0, 0});
  out->min_gap = PETSC_MAX_REAL;
  out->max_traction = 0;
  out->active = out->probes = 0;
  too_fine_ = -1;
  if (LayoutStale(g)) {
    PetscCall(CheckSurface(g));
    if (setup_.body_contact) {
      Layout(g);
    } else {
      layout_x_ = g.x;
      layout_tris_ = nt;
      ++layouts_;
    }
    LayoutPlanes(g);
    LiveNormals(g);
  } else if (PlanesMoved()) {
    LayoutPlanes(g);
  }
  PlaceItems(g);
  for (PetscInt b : used_targets_) {
    const auto &v = g.tri[b];
    normal_[b] = Cross(Sub(g.x[v[1]], g.x[v[0]]), Sub(g.x[v[2]], g.x[v[0]]));
  }
  // Triangle by triangle (body pairs, then planes), in the order of a full evaluation.
  size_t il = 0, in = 0;
  while (il < live_.size() || in < near_.size()) {
    const PetscInt tl = il < live_.size() ? live_[il].tri : PETSC_MAX_INT;
    const PetscInt tn = in < near_.size() ? near_[in].first : PETSC_MAX_INT;
    if (tl <= tn) {
      ProbeTriangle(g, live_[il], live_cross_[il], out, tangent);
      ++il;
    } else {
      ProbePlane(g, tn, near_[in].second, out, tangent);
      ++in;
    }
  }
  if (too_fine_ >= 0) PetscCall(CheckSurface(g));  // a triangle near a plane grew too long: say which
  PetscFunctionReturn(0);
}

}  // namespace lbfe::contact
