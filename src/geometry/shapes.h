// Analytic solid shapes in lattice units, and assemblies of them (a periodic unit cell or a box).
//
// Lattice convention (shared by lbm/, geometry/ and coupling/): node (i, j, k) sits at the cell
// centre x = (i + 1/2, j + 1/2, k + 1/2); a domain of n nodes spans [0, n] per axis, so half-way
// bounce-back walls lie exactly at 0 and n, and a periodic axis has period n.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace lbfe::geom {

using Point = std::array<double, 3>;

struct Box {
  Point lo{0, 0, 0}, hi{0, 0, 0};
};

class Shape {
 public:
  virtual ~Shape() = default;
  // Whether p (lattice units) is inside the solid.
  virtual bool Contains(const Point &p) const = 0;
  // An axis-aligned box containing the shape (may be unbounded along a periodic axis).
  virtual Box Bounds() const = 0;
  virtual std::string Describe() const = 0;
};

// A set of solid bodies in a domain [0, L] with optional periodicity per axis. Periodic axes wrap
// point queries, so a body crossing the cell boundary is solid on both sides.
class Assembly {
 public:
  Assembly(Point length, std::array<bool, 3> periodic) : length_(length), periodic_(periodic) {}
  void Add(std::unique_ptr<Shape> body) { bodies_.push_back(std::move(body)); }
  // Index of the body containing p, or -1 for fluid (periodic images included).
  int BodyAt(const Point &p) const;
  bool Contains(const Point &p) const { return BodyAt(p) >= 0; }
  size_t Size() const { return bodies_.size(); }
  const Shape &Body(size_t i) const { return *bodies_[i]; }
  const Point &Length() const { return length_; }
  const std::array<bool, 3> &Periodic() const { return periodic_; }

 private:
  Point length_;
  std::array<bool, 3> periodic_;
  std::vector<std::unique_ptr<Shape>> bodies_;
};

}  // namespace lbfe::geom
