#include "geometry/shapes.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lbfe::geom {
namespace {

double Dot(const Point &a, const Point &b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Point Sub(const Point &a, const Point &b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Point Normalised(const Point &a) {
  const double n = std::sqrt(Dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}
std::string Str(const Point &p) {
  std::ostringstream s;
  s.precision(10);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

}  // namespace

bool Sphere::Contains(const Point &p) const {
  const Point v = Sub(p, centre_);
  const double r = radius_ + kSurfaceTolerance;
  return Dot(v, v) <= r * r;
}

Box Sphere::Bounds() const {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = centre_[a] - radius_;
    b.hi[a] = centre_[a] + radius_;
  }
  return b;
}

std::string Sphere::Describe() const {
  std::ostringstream s;
  s.precision(10);
  s << "sphere centre " << Str(centre_) << " radius " << radius_;
  return s.str();
}

double Sphere::Volume() const {
  return 4.0 / 3.0 * M_PI * radius_ * radius_ * radius_;
}

Cylinder::Cylinder(Point centre, Point axis, double radius, double length)
    : centre_(centre), axis_(Normalised(axis)), radius_(radius), length_(length) {}

bool Cylinder::Contains(const Point &p) const {
  const Point v = Sub(p, centre_);
  const double t = Dot(v, axis_);
  if (std::isfinite(length_) && std::fabs(t) > 0.5 * length_ + kSurfaceTolerance) return false;
  // Squared distance from the axis; |v|^2 - t^2 loses digits far along the axis, so use the
  // perpendicular component directly.
  const Point perp{v[0] - t * axis_[0], v[1] - t * axis_[1], v[2] - t * axis_[2]};
  const double r = radius_ + kSurfaceTolerance;
  return Dot(perp, perp) <= r * r;
}

Box Cylinder::Bounds() const {
  // Tight box of a flat-ended cylinder: along axis e_a the extent is (L/2)|n_a| + r sqrt(1 - n_a^2).
  Box b;
  for (int a = 0; a < 3; ++a) {
    const double n = std::fabs(axis_[a]);
    double half = radius_ * std::sqrt(std::max(0.0, 1.0 - n * n));
    if (n > 0) half = std::isfinite(length_) ? half + 0.5 * length_ * n : kUnbounded;
    b.lo[a] = centre_[a] - half;
    b.hi[a] = centre_[a] + half;
  }
  return b;
}

std::string Cylinder::Describe() const {
  std::ostringstream s;
  s.precision(10);
  s << "cylinder centre " << Str(centre_) << " axis " << Str(axis_) << " radius " << radius_ << " length "
    << (std::isfinite(length_) ? std::to_string(length_) : std::string("unbounded"));
  return s.str();
}

double Cylinder::Volume() const {
  return M_PI * radius_ * radius_ * length_;
}

HalfSpace::HalfSpace(Point origin, Point normal) : origin_(origin), normal_(Normalised(normal)) {}

bool HalfSpace::Contains(const Point &p) const {
  return Dot(Sub(p, origin_), normal_) <= kSurfaceTolerance;
}

Box HalfSpace::Bounds() const {
  Box b;
  b.lo = {-kUnbounded, -kUnbounded, -kUnbounded};
  b.hi = {kUnbounded, kUnbounded, kUnbounded};
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(std::fabs(normal_[a]) - 1.0) > 1e-14) continue;
    if (normal_[a] > 0)
      b.hi[a] = origin_[a];
    else
      b.lo[a] = origin_[a];
  }
  return b;
}

std::string HalfSpace::Describe() const {
  return "half-space through " + Str(origin_) + " with outward normal " + Str(normal_);
}

ShiftRange ImageShifts(double p_lo, double p_hi, double lo, double hi, double length, bool periodic) {
  const double tol = kSurfaceTolerance;
  if (!periodic || !std::isfinite(lo) || !std::isfinite(hi)) {
    if (p_hi >= lo - tol && p_lo <= hi + tol) return {0, 0};
    return {};
  }
  // q = p + k L must meet [lo, hi].
  return {static_cast<int>(std::ceil((lo - tol - p_hi) / length)),
          static_cast<int>(std::floor((hi + tol - p_lo) / length))};
}

namespace {

// Bins of about 4 lattice units, at most 64 per axis.
int BinCount(double length) {
  if (!(length > 0) || !std::isfinite(length)) return 1;
  return std::clamp(static_cast<int>(std::lround(length / 4.0)), 1, 64);
}

}  // namespace

Assembly::Assembly(Point length, std::array<bool, 3> periodic) : length_(length), periodic_(periodic) {
  for (int a = 0; a < 3; ++a) bins_[a] = BinCount(length[a]);
  grid_.resize(static_cast<size_t>(bins_[0]) * bins_[1] * bins_[2]);
}

void Assembly::Add(std::unique_ptr<Shape> body) {
  const int index = static_cast<int>(bodies_.size());
  const Box box = body->Bounds();
  bounds_.push_back(box);
  bodies_.push_back(std::move(body));
  // Each image of the body meeting the domain goes into the bins its bounds overlap.
  ShiftRange k[3];
  for (int a = 0; a < 3; ++a) {
    k[a] = ImageShifts(0.0, length_[a], box.lo[a], box.hi[a], length_[a], periodic_[a]);
    if (k[a].lo > k[a].hi) return;
  }
  auto bins = [&](int a, int shift, int *b0, int *b1) {
    const double w = length_[a] / bins_[a];
    const double lo = box.lo[a] - shift * length_[a] - kSurfaceTolerance;
    const double hi = box.hi[a] - shift * length_[a] + kSurfaceTolerance;
    *b0 = std::isfinite(lo) ? std::max(0, static_cast<int>(std::floor(lo / w))) : 0;
    *b1 = std::isfinite(hi) ? std::min(bins_[a] - 1, static_cast<int>(std::floor(hi / w))) : bins_[a] - 1;
  };
  for (int kz = k[2].lo; kz <= k[2].hi; ++kz)
    for (int ky = k[1].lo; ky <= k[1].hi; ++ky)
      for (int kx = k[0].lo; kx <= k[0].hi; ++kx) {
        int b[3][2];
        bins(0, kx, &b[0][0], &b[0][1]);
        bins(1, ky, &b[1][0], &b[1][1]);
        bins(2, kz, &b[2][0], &b[2][1]);
        for (int z = b[2][0]; z <= b[2][1]; ++z)
          for (int y = b[1][0]; y <= b[1][1]; ++y)
            for (int x = b[0][0]; x <= b[0][1]; ++x) grid_[Bin({x, y, z})].push_back({index, {kx, ky, kz}});
      }
}

int Assembly::BodyAt(const Point &p) const {
  // Wrap p into the domain on periodic axes; outside it on a walled axis, test every body.
  Point w = p;
  std::array<int, 3> wrap{0, 0, 0}, bin;
  for (int a = 0; a < 3; ++a) {
    if (periodic_[a]) {
      wrap[a] = static_cast<int>(std::floor(p[a] / length_[a]));
      w[a] = p[a] - wrap[a] * length_[a];
    } else if (p[a] < 0 || p[a] > length_[a]) {
      return BodyAtByBounds(p);
    }
    bin[a] = std::clamp(static_cast<int>(std::floor(w[a] * bins_[a] / length_[a])), 0, bins_[a] - 1);
  }
  for (const Candidate &c : grid_[Bin(bin)]) {
    const Point q{w[0] + c.shift[0] * length_[0], w[1] + c.shift[1] * length_[1], w[2] + c.shift[2] * length_[2]};
    if (bodies_[c.body]->Contains(q)) return c.body;
  }
  return -1;
}

int Assembly::BodyAtByBounds(const Point &p) const {
  for (size_t b = 0; b < bodies_.size(); ++b) {
    ShiftRange k[3];
    bool empty = false;
    for (int a = 0; a < 3 && !empty; ++a) {
      k[a] = ImageShifts(p[a], p[a], bounds_[b].lo[a], bounds_[b].hi[a], length_[a], periodic_[a]);
      empty = k[a].lo > k[a].hi;
    }
    if (empty) continue;
    for (int kx = k[0].lo; kx <= k[0].hi; ++kx)
      for (int ky = k[1].lo; ky <= k[1].hi; ++ky)
        for (int kz = k[2].lo; kz <= k[2].hi; ++kz) {
          const Point q{p[0] + kx * length_[0], p[1] + ky * length_[1], p[2] + kz * length_[2]};
          if (bodies_[b]->Contains(q)) return static_cast<int>(b);
        }
  }
  return -1;
}

std::string Assembly::Describe() const {
  std::ostringstream s;
  s.precision(10);
  s << "domain " << Str(length_) << " periodic (" << periodic_[0] << ", " << periodic_[1] << ", " << periodic_[2]
    << "), " << bodies_.size() << " bodies\n";
  for (size_t b = 0; b < bodies_.size(); ++b) s << "  body " << b << ": " << bodies_[b]->Describe() << "\n";
  return s.str();
}

}  // namespace lbfe::geom
