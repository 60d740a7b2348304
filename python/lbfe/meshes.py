"""Tetrahedral meshes for the FE solid, made with the gmsh 4.8 Python API.

Run as ``/usr/bin/python3 -m lbfe.meshes KIND [options] -o FILE.msh`` (PYTHONPATH=python).

Kinds
-----
``fibre``       straight cylinder: ``--d D --length L [--start X Y Z] [--axis AX AY AZ]``; end a is the
                disk centred at ``start`` (the low axial coordinate), end b at ``start + L axis``.
``cantilever``  the same fibre, one clamped end (defaults: d = 1, L = 10, along +x from the origin).
``stack``       orthogonal fibre stack, positions from lbfe.geometry.stack_fibre_axes:
                ``--d --s --layers --arrangement inline|staggered [--fibres-per-layer M] [--length L]
                [--z0 Z]`` (the C++ BuildStackColumn's z0);
                finite fibres of length L (default M s) centred along their axis at M s / 2; each fibre
                is its own volume (touching fibres share no nodes).
``sphere``      ``--diameter D [--centre X Y Z]``.
``cube``        ``--side A`` cube [0, A]^3, unstructured (Delaunay) tets, for the FE patch test.

Element size: ``--elements-across N`` gives h = d / N (sphere: D / N, cube: A / N; 10-12 across a
fibre diameter is the rule for linear tets in bending), or ``--lfea L --dx DX`` gives h = L DX (the
FE/lattice size ratio, l_fea = 2 in the coupled method). "N elements across" means: the target edge
length on the fibre's cross-section (and on every surface) is d / N.

Fibre volume mesh (fibre, cantilever, stack: ``--mesher``):
``delaunay`` (default) gmsh's Delaunay volume: h holds on the surface, its interior comes out
                coarser (mean tet edge 1.18-1.30 h, meshes/README.md).
``swept``       the end-a section meshed in triangles of size h, extruded in round(L / (r h)) layers
                (``--layer-ratio r``, default 0.4), each prism split into 3 tets: the section size h
                holds through the whole volume. The cantilever scene uses it (layers 0.4 h): the tip
                deflection of a clamped L/d = 10 beam is 1.88 % below Timoshenko at 12 across, against
                2.9 % on the Delaunay mesh (meshes/README.md).
Units are those of the numbers given: metres for physical runs, lattice units with ``--dx 1``; the
file carries no unit.

Physical group contract (tests/python/test_meshes.py checks it; the FEM and coupling code find
bodies and faces by these tags). Every tet is in exactly one 3-D group and every boundary triangle
in exactly one 2-D group:

==============  ===========  ==========================================================
name            tag          what
==============  ===========  ==========================================================
``body_K``      1 + K        volume of body K (K = 0 .. nbodies - 1; one per fibre/sphere)
``lateral_K``   1001 + K     curved surface of body K (a sphere's whole surface)
``end_a_K``     2001 + K     fibre end at the low axial coordinate
``end_b_K``     3001 + K     fibre end at the high axial coordinate
``clamp``       101          cantilever only: its end a (instead of 2001)
``tip``         102          cantilever only: its end b (instead of 3001)
``face_x0`` ..  21 .. 26     cube only: faces x = 0, x = A, y = 0, y = A, z = 0, z = A
==============  ===========  ==========================================================

Output is MSH 4.1 ASCII by default (``--format 2.2`` for the older one); PETSc 3.18's
DMPlexCreateGmshFromFile reads both and turns the tags into "Cell Sets" and "Face Sets".
Meshing is deterministic: one thread, fixed random seed, fixed algorithms (same input, same file).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import dataclass, field

from . import geometry

BODY_TAG = 1
LATERAL_TAG = 1001
END_A_TAG = 2001
END_B_TAG = 3001
CLAMP_TAG = 101
TIP_TAG = 102
CUBE_FACE_TAGS = {"face_x0": 21, "face_x1": 22, "face_y0": 23, "face_y1": 24, "face_z0": 25, "face_z1": 26}
KINDS = ("fibre", "cantilever", "stack", "sphere", "cube")
MESHERS = ("swept", "delaunay")


class MeshError(ValueError):
    """Bad mesh parameters (the message names the value and what is allowed)."""


@dataclass
class Fibre:
    start: tuple[float, float, float]  # centre of end a
    axis: tuple[float, float, float]   # unit vector from end a to end b
    diameter: float
    length: float


@dataclass
class MeshSpec:
    kind: str
    size: float                         # target element size h
    fibres: list[Fibre] = field(default_factory=list)
    spheres: list[tuple[tuple[float, float, float], float]] = field(default_factory=list)  # centre, diameter
    cube_side: float = 0.0
    mesher: str = "delaunay"            # fibres: "delaunay" or "swept" (extruded section)
    layer_ratio: float = 0.4            # swept: layer thickness / h


def element_size(reference: float, elements_across: float | None, lfea: float | None, dx: float | None) -> float:
    """h = reference / N, or h = l_fea dx; exactly one of the two must be given."""
    if elements_across is not None and (lfea is not None or dx is not None):
        raise MeshError("give either --elements-across or --lfea with --dx, not both")
    if elements_across is not None:
        if not elements_across >= 1:
            raise MeshError(f"--elements-across {elements_across} must be >= 1")
        return reference / elements_across
    if lfea is None or dx is None:
        raise MeshError("element size missing: give --elements-across N, or --lfea L with --dx DX")
    if not (lfea > 0 and dx > 0):
        raise MeshError(f"--lfea {lfea} and --dx {dx} must both be positive")
    h = lfea * dx
    if h > reference:
        raise MeshError(f"element size l_fea dx = {h} exceeds the body size {reference}: refine")
    return h


def _unit(v) -> tuple[float, float, float]:
    n = math.sqrt(sum(c * c for c in v))
    if not n > 0:
        raise MeshError(f"axis {tuple(v)} has zero length")
    return tuple(c / n for c in v)


def _positive(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise MeshError(f"{name} = {value} must be positive")


def fibre_spec(d: float, length: float, start=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0)) -> Fibre:
    _positive("--d", d)
    _positive("--length", length)
    return Fibre(tuple(float(c) for c in start), _unit(axis), float(d), float(length))


def stack_fibres(d: float, s: float, layers: int, arrangement: str, fibres_per_layer: int = 1,
                 length: float | None = None, z0: float = 0.0) -> list[Fibre]:
    """Finite fibres on the axes of lbfe.geometry.stack_fibre_axes, centred along their axis."""
    try:
        axes = geometry.stack_fibre_axes(d, s, layers, arrangement, fibres_per_layer, z0)
    except ValueError as e:
        raise MeshError(str(e)) from e
    if length is None:
        length = fibres_per_layer * s
    _positive("--length", length)
    fibres = []
    for f in axes:
        axis = (1.0, 0.0, 0.0) if f.direction == 0 else (0.0, 1.0, 0.0)
        start = tuple(c - 0.5 * length * a for c, a in zip(f.centre, axis))
        fibres.append(Fibre(start, axis, d, length))
    return fibres


def _setup_gmsh(size: float) -> None:
    import gmsh
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.Verbosity", 1)
    gmsh.option.setNumber("General.NumThreads", 1)
    gmsh.option.setNumber("Mesh.MaxNumThreads1D", 1)
    gmsh.option.setNumber("Mesh.MaxNumThreads2D", 1)
    gmsh.option.setNumber("Mesh.MaxNumThreads3D", 1)
    gmsh.option.setNumber("Mesh.RandomSeed", 1)
    gmsh.option.setNumber("Mesh.Algorithm", 6)    # Frontal-Delaunay surfaces
    gmsh.option.setNumber("Mesh.Algorithm3D", 1)  # Delaunay volumes
    gmsh.option.setNumber("Mesh.MeshSizeMin", size)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.Optimize", 1)
    gmsh.option.setNumber("Mesh.ElementOrder", 1)
    gmsh.option.setNumber("Mesh.SaveAll", 0)
    gmsh.option.setNumber("Mesh.Binary", 0)


def _dot(a, b) -> float:
    return sum(x * y for x, y in zip(a, b))


def _group(dim: int, tags: list[int], tag: int, name: str) -> None:
    import gmsh
    gmsh.model.addPhysicalGroup(dim, tags, tag)
    gmsh.model.setPhysicalName(dim, tag, name)


def _rotation_to(axis) -> tuple[tuple[float, float, float], float] | None:
    """Axis and angle of the rotation taking +z onto `axis` (None: already +z)."""
    ax, ay, az = axis
    if az > 1 - 1e-14:
        return None
    if az < -1 + 1e-14:
        return (1.0, 0.0, 0.0), math.pi
    return (-ay, ax, 0.0), math.acos(max(-1.0, min(1.0, az)))


def _fibre_volume(f: Fibre, size: float, mesher: str, layer_ratio: float) -> list[tuple[int, int]]:
    """The fibre's volume and surfaces; with mesher "swept" its end-a disk is meshed in triangles of
    size h and extruded in round(L / (r h)) layers of equal thickness (r = layer_ratio), each prism
    split into 3 tets (gmsh's consistent split of extruded prisms), so the interior has the section
    size h everywhere (no coarser Delaunay core)."""
    import gmsh
    occ = gmsh.model.occ
    L = f.length
    if mesher == "delaunay":
        return [(3, occ.addCylinder(*f.start, *(a * L for a in f.axis), 0.5 * f.diameter))]
    disk = occ.addDisk(0, 0, 0, 0.5 * f.diameter, 0.5 * f.diameter)
    rot = _rotation_to(f.axis)
    if rot is not None:
        occ.rotate([(2, disk)], 0, 0, 0, *rot[0], rot[1])
    occ.translate([(2, disk)], *f.start)
    layers = max(1, int(round(L / (layer_ratio * size))))
    return occ.extrude([(2, disk)], *(a * L for a in f.axis), numElements=[layers], heights=[1.0],
                       recombine=False)


def _build_fibres(spec: MeshSpec) -> None:
    import gmsh
    occ = gmsh.model.occ
    volumes = []
    for f in spec.fibres:
        made = _fibre_volume(f, spec.size, spec.mesher, spec.layer_ratio)
        volumes.append(next(t for d, t in made if d == 3))
    occ.synchronize()
    for k, (v, f) in enumerate(zip(volumes, spec.fibres)):
        lateral, end_a, end_b = [], [], []
        for _, s in gmsh.model.getBoundary([(3, v)], oriented=False):
            if gmsh.model.getType(2, s) != "Plane":
                lateral.append(s)
                continue
            com = occ.getCenterOfMass(2, s)
            t = _dot([c - o for c, o in zip(com, f.start)], f.axis)
            (end_a if t < 0.5 * f.length else end_b).append(s)
        if len(end_a) != 1 or len(end_b) != 1 or not lateral:
            raise MeshError(f"fibre {k}: could not identify its two ends and lateral surface")
        _group(3, [v], BODY_TAG + k, f"body_{k}")
        _group(2, lateral, LATERAL_TAG + k, f"lateral_{k}")
        if spec.kind == "cantilever":
            _group(2, end_a, CLAMP_TAG, "clamp")
            _group(2, end_b, TIP_TAG, "tip")
        else:
            _group(2, end_a, END_A_TAG + k, f"end_a_{k}")
            _group(2, end_b, END_B_TAG + k, f"end_b_{k}")


def _build_spheres(spec: MeshSpec) -> None:
    import gmsh
    occ = gmsh.model.occ
    volumes = [occ.addSphere(*c, 0.5 * d) for c, d in spec.spheres]
    occ.synchronize()
    for k, v in enumerate(volumes):
        surfaces = [s for _, s in gmsh.model.getBoundary([(3, v)], oriented=False)]
        _group(3, [v], BODY_TAG + k, f"body_{k}")
        _group(2, surfaces, LATERAL_TAG + k, f"lateral_{k}")


def _build_cube(spec: MeshSpec) -> None:
    import gmsh
    occ = gmsh.model.occ
    a = spec.cube_side
    v = occ.addBox(0, 0, 0, a, a, a)
    occ.synchronize()
    faces: dict[str, list[int]] = {name: [] for name in CUBE_FACE_TAGS}
    for _, s in gmsh.model.getBoundary([(3, v)], oriented=False):
        com = occ.getCenterOfMass(2, s)
        for axis, letter in enumerate("xyz"):
            if abs(com[axis]) < 1e-9 * a:
                faces[f"face_{letter}0"].append(s)
            elif abs(com[axis] - a) < 1e-9 * a:
                faces[f"face_{letter}1"].append(s)
    if any(len(f) != 1 for f in faces.values()):
        raise MeshError(f"cube faces not identified: {faces}")
    _group(3, [v], BODY_TAG, "body_0")
    for name, tag in CUBE_FACE_TAGS.items():
        _group(2, faces[name], tag, name)


def reference_length(spec: MeshSpec) -> float:
    """The body size the geometry is built in units of (first fibre's or sphere's diameter, cube side)."""
    if spec.fibres:
        return spec.fibres[0].diameter
    if spec.spheres:
        return spec.spheres[0][1]
    return spec.cube_side


def scaled(spec: MeshSpec, factor: float) -> MeshSpec:
    """`spec` with every length multiplied by `factor`, rounded to 12 significant digits so that
    1e-4 m / 1e-5 m is 10, not 10.000000000000002 (which would add a segment along a length that
    is a whole number of elements)."""
    def f(x):
        return float(f"{x * factor:.12g}")

    return MeshSpec(spec.kind, f(spec.size),
                    [Fibre(tuple(map(f, fb.start)), fb.axis, f(fb.diameter), f(fb.length)) for fb in spec.fibres],
                    [(tuple(map(f, centre)), f(d)) for centre, d in spec.spheres],
                    f(spec.cube_side), spec.mesher, spec.layer_ratio)


def write_mesh(spec: MeshSpec, path: str, msh_format: str = "4.1") -> dict:
    """Meshes `spec` into `path` (written atomically); returns counts {"tets", "nodes", "triangles"}.

    The geometry is built and meshed in units of reference_length(spec) and scaled on output, so
    the mesh does not depend on the unit (OpenCASCADE's tolerances are absolute: a 10 um fibre built
    in metres would mesh differently from the same fibre in lattice units)."""
    import gmsh
    if msh_format not in ("4.1", "2.2"):
        raise MeshError(f"--format {msh_format} unknown: use 4.1 or 2.2")
    _positive("element size", spec.size)
    unit = reference_length(spec)
    _positive("body size", unit)
    spec = scaled(spec, 1.0 / unit)
    gmsh.initialize(readConfigFiles=False)
    try:
        _setup_gmsh(spec.size)
        gmsh.option.setNumber("Mesh.MshFileVersion", float(msh_format))
        gmsh.option.setNumber("Mesh.ScalingFactor", unit)
        gmsh.model.add(spec.kind)
        if spec.kind in ("fibre", "cantilever", "stack"):
            _build_fibres(spec)
        elif spec.kind == "sphere":
            _build_spheres(spec)
        else:
            _build_cube(spec)
        gmsh.model.mesh.generate(3)
        _, tets, _ = gmsh.model.mesh.getElements(3)
        _, tris, _ = gmsh.model.mesh.getElements(2)
        nodes, _, _ = gmsh.model.mesh.getNodes()
        counts = {"tets": int(sum(len(t) for t in tets)), "triangles": int(sum(len(t) for t in tris)),
                  "nodes": int(len(nodes))}
        if counts["tets"] == 0:
            raise MeshError("gmsh produced no tetrahedra")
        directory = os.path.dirname(os.path.abspath(path))
        os.makedirs(directory, exist_ok=True)
        tmp = os.path.join(directory, f".{os.path.basename(path)}.tmp{os.getpid()}.msh")
        gmsh.write(tmp)
        os.replace(tmp, path)
        return counts
    finally:
        gmsh.finalize()


def _layer_ratio(args: argparse.Namespace) -> float:
    r = args.layer_ratio
    if not (math.isfinite(r) and 0 < r <= 4):
        raise MeshError(f"--layer-ratio {r} must be in (0, 4] (swept layer thickness over h)")
    return r


def spec_from_args(args: argparse.Namespace) -> MeshSpec:
    kind = args.kind
    if kind in ("fibre", "cantilever"):
        f = fibre_spec(args.d, args.length, args.start, args.axis)
        return MeshSpec(kind, element_size(f.diameter, args.elements_across, args.lfea, args.dx), fibres=[f],
                        mesher=args.mesher, layer_ratio=_layer_ratio(args))
    if kind == "stack":
        fibres = stack_fibres(args.d, args.s, args.layers, args.arrangement, args.fibres_per_layer, args.length,
                              args.z0)
        return MeshSpec(kind, element_size(args.d, args.elements_across, args.lfea, args.dx), fibres=fibres,
                        mesher=args.mesher, layer_ratio=_layer_ratio(args))
    if kind == "sphere":
        _positive("--diameter", args.diameter)
        return MeshSpec(kind, element_size(args.diameter, args.elements_across, args.lfea, args.dx),
                        spheres=[(tuple(args.centre), args.diameter)])
    _positive("--side", args.side)
    return MeshSpec(kind, element_size(args.side, args.elements_across, args.lfea, args.dx), cube_side=args.side)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m lbfe.meshes", allow_abbrev=False,
                                description="gmsh tet meshes for lbfe (see the "
                                "module docstring for the physical-group contract)")
    sub = p.add_subparsers(dest="kind", required=True)

    def fibre_mesher(sp, default):
        sp.add_argument("--mesher", choices=MESHERS, default=default,
                        help="swept: section triangles of size h extruded in layers of h; "
                        f"delaunay: gmsh's unstructured volume mesh (default {default})")
        sp.add_argument("--layer-ratio", type=float, default=0.4,
                        help="swept: axial layer thickness over h (default 0.4: P1 tets lock less "
                        "in bending with thinner layers)")

    def common(sp):
        sp.add_argument("-o", "--output", required=True, help="output .msh file")
        sp.add_argument("--elements-across", type=float, help="h = (diameter or side) / N")
        sp.add_argument("--lfea", type=float, help="h = lfea * dx (FE size over lattice spacing)")
        sp.add_argument("--dx", type=float, help="lattice spacing, with --lfea")
        sp.add_argument("--format", default="4.1", choices=("4.1", "2.2"), help="MSH version (ASCII)")

    for kind, length in (("fibre", None), ("cantilever", 10.0)):
        sp = sub.add_parser(kind, allow_abbrev=False, help=f"a straight {'clamped ' if kind == 'cantilever' else ''}cylinder")
        common(sp)
        sp.add_argument("--d", type=float, default=1.0 if length else None, required=length is None,
                        help="diameter")
        sp.add_argument("--length", type=float, default=length, required=length is None, help="length")
        sp.add_argument("--start", type=float, nargs=3, default=(0.0, 0.0, 0.0), help="centre of end a")
        sp.add_argument("--axis", type=float, nargs=3, default=(1.0, 0.0, 0.0), help="direction end a -> end b")
        fibre_mesher(sp, "delaunay")
    sp = sub.add_parser("stack", allow_abbrev=False, help="orthogonal stack of finite fibres (lbfe.geometry positions)")
    common(sp)
    sp.add_argument("--d", type=float, required=True, help="fibre diameter")
    sp.add_argument("--s", type=float, required=True, help="in-layer spacing (>= d)")
    sp.add_argument("--layers", type=int, required=True)
    sp.add_argument("--arrangement", choices=geometry.ARRANGEMENTS, required=True)
    sp.add_argument("--fibres-per-layer", type=int, default=2)
    sp.add_argument("--length", type=float, help="fibre length (default fibres-per-layer * s)")
    sp.add_argument("--z0", type=float, default=0.0, help="bottom of the stack (layer l at z0 + (l + 1/2) d)")
    fibre_mesher(sp, "delaunay")
    sp = sub.add_parser("sphere", allow_abbrev=False, help="a sphere")
    common(sp)
    sp.add_argument("--diameter", type=float, required=True)
    sp.add_argument("--centre", type=float, nargs=3, default=(0.0, 0.0, 0.0))
    sp = sub.add_parser("cube", allow_abbrev=False, help="unstructured cube [0, side]^3 with its 6 faces tagged")
    common(sp)
    sp.add_argument("--side", type=float, default=1.0)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        spec = spec_from_args(args)
        counts = write_mesh(spec, args.output, args.format)
    except MeshError as e:
        print(f"lbfe.meshes: error: {e}", file=sys.stderr)
        return 2
    print(f"lbfe.meshes: {args.kind}: {counts['tets']} tets, {counts['nodes']} nodes, {counts['triangles']} "
          f"boundary triangles, h = {spec.size:.6g} -> {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
