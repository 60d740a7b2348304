"""Model micro-structures, mirroring src/geometry/microstructure.h exactly (lattice or any units).

Orthogonal fibre stacks: layers of parallel cylinders of diameter d, in-layer spacing s >= d.
Layer l (l = 0, 1, ...) has its axes at z_l = z0 + (l + 1/2) d (layer pitch d: successive layers
touch at their crossings); even layers run along x (spaced in y), odd layers along y (spaced in x).
Fibre j of a layer sits at in-plane offset o_l + j s with

* inline:    o_l = s/2 for every layer;
* staggered: o_l = s/4 for l = 0, 1 (mod 4) and 3s/4 for l = 2, 3 (mod 4), so every second layer of
  one orientation is shifted by s/2.

Smallest periodic cell: s x s in-plane, 2d (inline) or 4d (staggered) through-plane. The along-axis
coordinate of a fibre centre is the middle of the in-plane period (fibres_per_layer * s).
Porosity n = 1 - pi d / (4 s) (minimum 1 - pi/4 at s = d).

Mirror symmetry (column cells, lbfe.meshes kind ``column``): reflecting x -> 2a - x keeps every
x-fibre (it is unbounded along x) and maps the y-fibres of layer l, at x = o_l + j s, onto
x = 2a - o_l - j s; these are fibres of the same layer exactly when 2a - 2 o_l is a multiple of s,
i.e. a = o_l + k s/2. For inline (o_l = s/2) that is a = k s/2 for every layer; for staggered
(o_l = s/4 or 3s/4) a = s/4 + k s/2 for every layer (3s/4 = s/4 + s/2). So the planes
perpendicular to x (and, by the same argument, to y) at ``stack_mirror_planes(arrangement, s)``
(+ multiples of s) are mirror planes of the whole stack. Where a = o_l (mod s) for some layer
(staggered: both planes; inline: a = s/2) the plane x = a is the vertical mid-plane (axis and z)
of those y-fibres and cuts every x-fibre square across through its crossings with them; the inline
plane x = 0 lies half-way between crossings.
A column fibre spans one period [a0, a0 + s] along its axis with a0 = ``column_span_start``:
0 for inline (its crossings at s/2 mid-span, end faces between crossings), s/4 for staggered (its
ends on the crossings at s/4 and 5s/4, the other crossing at 3s/4 mid-span). Both ends and the
fibre's own vertical mid-plane (the plane of its axis and z, at its in-plane offset o_l) are then
mirror planes, which is what lets the FE column carry a mirror condition there.

Simple cubic spheres: side L, radius a, c = (4/3) pi a^3 / L^3 <= pi/6.
Square cylinder array: side L, radius a, c = pi a^2 / L^2 <= pi/4.

`python -m lbfe.geometry stack --d D --s S --layers N --arrangement A [--fibres-per-layer M]
[--z0 Z]` prints the fibre axes as JSON, and `python -m lbfe.geometry cell-porosity --d D --s S
--arrangement A` the unit cell's lattice porosity (tests/unit/test_geometry_python.cpp compares
both with the C++ generator).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass

ARRANGEMENTS = ("inline", "staggered")
MIN_STACK_POROSITY = 1.0 - math.pi / 4.0
MAX_SPHERE_FRACTION = math.pi / 6.0
MAX_CYLINDER_FRACTION = math.pi / 4.0


@dataclass(frozen=True)
class FibreAxis:
    """A stack fibre: axis along x (direction 0) or y (direction 1) through `centre`."""

    layer: int
    direction: int
    centre: tuple[float, float, float]


def check_stack(d: float, s: float, layers: int, arrangement: str, fibres_per_layer: int = 1) -> None:
    """Raises ValueError naming the bad value (same rules as CheckStackParams)."""
    if not (d > 0 and math.isfinite(d)):
        raise ValueError(f"fibre diameter d = {d} must be positive")
    if not (s >= d and math.isfinite(s)):
        raise ValueError(f"fibre spacing s = {s} is below the diameter d = {d}: fibres of a layer would "
                         "overlap (need s >= d)")
    if layers < 1:
        raise ValueError(f"number of layers {layers} must be >= 1")
    if fibres_per_layer < 1:
        raise ValueError(f"fibres per layer {fibres_per_layer} must be >= 1")
    if arrangement not in ARRANGEMENTS:
        raise ValueError(f"fibre arrangement '{arrangement}' unknown: use inline or staggered")


def period_layers(arrangement: str) -> int:
    return 2 if arrangement == "inline" else 4


def layer_offset(arrangement: str, s: float, layer: int) -> float:
    if arrangement == "inline":
        return 0.5 * s
    return 0.25 * s if layer % 4 < 2 else 0.75 * s


def stack_fibre_axes(d: float, s: float, layers: int, arrangement: str, fibres_per_layer: int = 1,
                     z0: float = 0.0) -> list[FibreAxis]:
    check_stack(d, s, layers, arrangement, fibres_per_layer)
    period = fibres_per_layer * s
    axes = []
    for layer in range(layers):
        direction = layer % 2
        offset = layer_offset(arrangement, s, layer)
        for j in range(fibres_per_layer):
            c = [0.0, 0.0, z0 + (layer + 0.5) * d]
            c[direction] = 0.5 * period
            c[1 - direction] = offset + j * s
            axes.append(FibreAxis(layer, direction, (c[0], c[1], c[2])))
    return axes


def stack_mirror_planes(arrangement: str, s: float) -> tuple[float, float]:
    """Positions a in [0, s) of the stack's mirror planes perpendicular to x (the same for y):
    a = o_l + k s/2 for every layer l (module docstring): (0, s/2) inline, (s/4, 3s/4) staggered."""
    if arrangement not in ARRANGEMENTS:
        raise ValueError(f"fibre arrangement '{arrangement}' unknown: use inline or staggered")
    return (0.0, 0.5 * s) if arrangement == "inline" else (0.25 * s, 0.75 * s)


def column_span_start(arrangement: str, s: float) -> float:
    """Along-axis start a0 of a column fibre, which spans [a0, a0 + s] with both end faces on mirror
    planes of the stack: 0 for inline, s/4 for staggered (module docstring)."""
    return stack_mirror_planes(arrangement, s)[0]


def stack_unit_cell(d: float, s: float, arrangement: str) -> tuple[tuple[float, float, float], list[FibreAxis]]:
    """(cell lengths, fibre axes) of the smallest periodic cell, as BuildStackUnitCell."""
    n = period_layers(arrangement)
    return (s, s, n * d), stack_fibre_axes(d, s, n, arrangement, 1, 0.0)


SURFACE_TOLERANCE = 1e-9  # as kSurfaceTolerance in shapes.h: a point on the surface is solid


def stack_cell_lattice_porosity(d: float, s: float, arrangement: str) -> float:
    """Fraction of the cell-centred nodes (x = i + 1/2) of the periodic unit cell in no fibre, as
    LatticePorosity(BuildStackUnitCell(...)); s and the through-plane period must be whole numbers."""
    import numpy as np
    (lx, ly, lz), axes = stack_unit_cell(d, s, arrangement)
    n = [round(v) for v in (lx, ly, lz)]
    if any(abs(v - m) > 1e-9 or m < 1 for v, m in zip((lx, ly, lz), n)):
        raise ValueError(f"cell {lx} x {ly} x {lz} is not a whole number of lattice nodes")
    period = np.array([lx, ly, lz])
    x = [np.arange(m) + 0.5 for m in n]
    solid = np.zeros(n, dtype=bool)
    r = 0.5 * d + SURFACE_TOLERANCE
    for f in axes:
        across = 1 - f.direction
        da = x[across] - f.centre[across]
        da -= np.round(da / period[across]) * period[across]  # nearest periodic image
        dz = x[2] - f.centre[2]
        dz -= np.round(dz / period[2]) * period[2]
        disk = da[:, None] ** 2 + dz[None, :] ** 2 <= r * r  # (across, z)
        solid |= disk[None, :, :] if f.direction == 0 else disk[:, None, :]
    return 1.0 - solid.mean()


def stack_porosity(d: float, s: float) -> float:
    return 1.0 - math.pi * d / (4.0 * s)


def _check_stack_porosity(porosity: float) -> None:
    if not (MIN_STACK_POROSITY - 1e-14 <= porosity < 1):
        raise ValueError(f"porosity {porosity} out of range for an orthogonal stack: need "
                         f"1 - pi/4 = {MIN_STACK_POROSITY:.4f} <= n < 1")


def stack_spacing_for_porosity(d: float, porosity: float) -> float:
    if d <= 0:
        raise ValueError(f"fibre diameter d = {d} must be positive")
    _check_stack_porosity(porosity)
    return max(d, math.pi * d / (4.0 * (1.0 - porosity)))


def stack_diameter_for_porosity(s: float, porosity: float) -> float:
    if s <= 0:
        raise ValueError(f"fibre spacing s = {s} must be positive")
    _check_stack_porosity(porosity)
    return min(s, 4.0 * s * (1.0 - porosity) / math.pi)


def _check_fraction(c: float, cmax: float, what: str) -> None:
    if not (0 < c <= cmax + 1e-14):
        raise ValueError(f"{what} solid fraction c = {c} out of range: need 0 < c <= {cmax:.4f}")


def simple_cubic_radius(side: float, c: float) -> float:
    _check_fraction(c, MAX_SPHERE_FRACTION, "sphere")
    return side * (3.0 * c / (4.0 * math.pi)) ** (1.0 / 3.0)


def simple_cubic_side(radius: float, c: float) -> float:
    _check_fraction(c, MAX_SPHERE_FRACTION, "sphere")
    return radius * (4.0 * math.pi / (3.0 * c)) ** (1.0 / 3.0)


def square_array_radius(side: float, c: float) -> float:
    _check_fraction(c, MAX_CYLINDER_FRACTION, "cylinder")
    return side * math.sqrt(c / math.pi)


def square_array_side(radius: float, c: float) -> float:
    _check_fraction(c, MAX_CYLINDER_FRACTION, "cylinder")
    return radius * math.sqrt(math.pi / c)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lbfe.geometry", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="kind", required=True)
    st = sub.add_parser("stack", help="print the fibre axes of an orthogonal stack as JSON")
    st.add_argument("--d", type=float, required=True)
    st.add_argument("--s", type=float, required=True)
    st.add_argument("--layers", type=int, required=True)
    st.add_argument("--arrangement", choices=ARRANGEMENTS, required=True)
    st.add_argument("--fibres-per-layer", type=int, default=1)
    st.add_argument("--z0", type=float, default=0.0)
    cp = sub.add_parser("cell-porosity", help="print the lattice porosity of the stack unit cell as JSON")
    cp.add_argument("--d", type=float, required=True)
    cp.add_argument("--s", type=float, required=True)
    cp.add_argument("--arrangement", choices=ARRANGEMENTS, required=True)
    args = parser.parse_args(argv)
    try:
        if args.kind == "cell-porosity":
            out = {"lattice_porosity": stack_cell_lattice_porosity(args.d, args.s, args.arrangement),
                   "porosity": stack_porosity(args.d, args.s)}
        else:
            axes = stack_fibre_axes(args.d, args.s, args.layers, args.arrangement, args.fibres_per_layer, args.z0)
            out = {"porosity": stack_porosity(args.d, args.s),
                   "period_layers": period_layers(args.arrangement),
                   "fibres": [{"layer": f.layer, "direction": f.direction, "centre": list(f.centre)} for f in axes]}
    except ValueError as e:
        print(f"lbfe.geometry: error: {e}", file=sys.stderr)
        return 2
    json.dump(out, sys.stdout, indent=None)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
