#include "geometry/shapes.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lbfe::geom {
namespace {

double Dot(const Point &a, const Point &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point Sub(const Point &a, const Point &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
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

double Sphere::Volume() const { return 4.0 / 3.0 * M_PI * radius_ * radius_ * radius_; }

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

double Cylinder::Volume() const { return M_PI * radius_ * radius_ * length_; }

HalfSpace::HalfSpace(Point origin, Point normal) : origin_(origin), normal_(Normalised(normal)) {}

bool HalfSpace::Contains(const Point &p) const { return Dot(Sub(p, origin_), normal_) <= kSurfaceTolerance; }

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

void ImageShifts(double p_lo, double p_hi, double lo, double hi, double length, bool periodic,
                 std::vector<int> *k) {
  k->clear();
  const double tol = kSurfaceTolerance;
  if (!periodic || !std::isfinite(lo) || !std::isfinite(hi)) {
    if (p_hi >= lo - tol && p_lo <= hi + tol) k->push_back(0);
    return;
  }
  // q = p + k L must meet [lo, hi].
  const int k_lo = static_cast<int>(std::ceil((lo - tol - p_hi) / length));
  const int k_hi = static_cast<int>(std::floor((hi + tol - p_lo) / length));
  for (int i = k_lo; i <= k_hi; ++i) k->push_back(i);
}

int Assembly::BodyAt(const Point &p) const {
  std::array<std::vector<int>, 3> shifts;
  for (size_t b = 0; b < bodies_.size(); ++b) {
    bool empty = false;
    for (int a = 0; a < 3 && !empty; ++a) {
      ImageShifts(p[a], p[a], bounds_[b].lo[a], bounds_[b].hi[a], length_[a], periodic_[a], &shifts[a]);
      empty = shifts[a].empty();
    }
    if (empty) continue;
    for (int kx : shifts[0])
      for (int ky : shifts[1])
        for (int kz : shifts[2]) {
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
