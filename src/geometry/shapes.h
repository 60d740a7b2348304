// Analytic solid shapes in lattice units, and assemblies of them (a periodic unit cell or a box).
//
// Lattice convention (shared by lbm/, geometry/ and coupling/): node (i, j, k) sits at the cell
// centre x = (i + 1/2, j + 1/2, k + 1/2); a domain of n nodes spans [0, n] per axis, so half-way
// bounce-back walls lie exactly at 0 and n, and a periodic axis has period n.
//
// Shapes are closed sets: a point on the surface is inside (within kSurfaceTolerance, so that a
// node exactly on the contact line of two touching fibres is solid despite round-off).
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace lbfe::geom {

using Point = std::array<double, 3>;

// Distance (lattice units) within which a point counts as on the surface, hence inside.
inline constexpr double kSurfaceTolerance = 1e-9;
inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct Box {
  Point lo{0, 0, 0}, hi{0, 0, 0};
};

class Shape {
 public:
  virtual ~Shape() = default;
  // Whether p (lattice units) is inside the solid.
  virtual bool Contains(const Point &p) const = 0;
  // An axis-aligned box containing the shape (may be unbounded along a periodic axis).
  // A shape unbounded along an axis must be invariant along it (a cylinder along that axis).
  virtual Box Bounds() const = 0;
  virtual std::string Describe() const = 0;
};

class Sphere final : public Shape {
 public:
  Sphere(Point centre, double radius) : centre_(centre), radius_(radius) {}
  bool Contains(const Point &p) const override;
  Box Bounds() const override;
  std::string Describe() const override;
  const Point &Centre() const { return centre_; }
  double Radius() const { return radius_; }
  double Volume() const;

 private:
  Point centre_;
  double radius_;
};

// Circular cylinder with flat ends: centre point, axis direction (any, normalised here), radius,
// and length (kUnbounded: infinite, for a fibre running through a periodic cell).
class Cylinder final : public Shape {
 public:
  Cylinder(Point centre, Point axis, double radius, double length = kUnbounded);
  bool Contains(const Point &p) const override;
  Box Bounds() const override;
  std::string Describe() const override;
  const Point &Centre() const { return centre_; }
  const Point &Axis() const { return axis_; }
  double Radius() const { return radius_; }
  double Length() const { return length_; }
  // pi r^2 L (infinite for an unbounded cylinder).
  double Volume() const;

 private:
  Point centre_, axis_;
  double radius_, length_;
};

// Solid on the side of the plane through `origin` opposite to `normal`: (p - origin).normal <= 0.
class HalfSpace final : public Shape {
 public:
  HalfSpace(Point origin, Point normal);
  bool Contains(const Point &p) const override;
  // Bounded on one side only when the normal is along a coordinate axis.
  Box Bounds() const override;
  std::string Describe() const override;

 private:
  Point origin_, normal_;
};

// A set of solid bodies in a domain [0, L] with optional periodicity per axis. Periodic axes wrap
// point queries, so a body crossing the cell boundary is solid on both sides. BodyAt looks only at
// the bodies (and periodic images) whose bounds meet the query's bin of a uniform grid over the
// domain, so a query costs O(bodies nearby), not O(all bodies).
class Assembly {
 public:
  Assembly(Point length, std::array<bool, 3> periodic);
  void Add(std::unique_ptr<Shape> body);
  // Index of the body containing p, or -1 for fluid (periodic images included). Where bodies
  // touch or overlap, the lowest index wins, so a point is never counted twice.
  int BodyAt(const Point &p) const;
  bool Contains(const Point &p) const { return BodyAt(p) >= 0; }
  size_t Size() const { return bodies_.size(); }
  const Shape &Body(size_t i) const { return *bodies_[i]; }
  const Box &BodyBounds(size_t i) const { return bounds_[i]; }
  const Point &Length() const { return length_; }
  const std::array<bool, 3> &Periodic() const { return periodic_; }
  // One line per body.
  std::string Describe() const;

 private:
  // A body, or one periodic image of it (q = p + shift * L), that may contain points of a bin.
  struct Candidate {
    int body;
    std::array<int, 3> shift;
  };
  int BodyAtByBounds(const Point &p) const;
  size_t Bin(const std::array<int, 3> &b) const {
    return b[0] + bins_[0] * (b[1] + static_cast<size_t>(bins_[1]) * b[2]);
  }

  Point length_;
  std::array<bool, 3> periodic_;
  std::vector<std::unique_ptr<Shape>> bodies_;
  std::vector<Box> bounds_;
  std::array<int, 3> bins_;
  std::vector<std::vector<Candidate>> grid_;
};

// The periodic image shifts k = lo .. hi (empty when lo > hi) for which a point image q = p + k L
// along one axis, p in [p_lo, p_hi], may meet [lo, hi]: at most k = 0 on a non-periodic axis or an
// unbounded extent.
struct ShiftRange {
  int lo = 0, hi = -1;
};
ShiftRange ImageShifts(double p_lo, double p_hi, double lo, double hi, double length, bool periodic);

}  // namespace lbfe::geom
