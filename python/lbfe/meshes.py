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
``column``      the fibre stack of a compression column, one laterally periodic s x s cell (C++
                scene ``compression``): ``--d --s --layers --arrangement inline|staggered [--z0 Z]
                [--layer-ratio r]``. The layers of ``stack`` (stack_fibre_axes with one fibre per
                layer: layer l at height z0 + (l + 1/2) d, even layers along x at y = o_l, odd along
                y at x = o_l), but each fibre spans exactly one period along its axis,
                [a0, a0 + s] with a0 = lbfe.geometry.column_span_start(arrangement, s) = 0 (inline)
                or s/4 (staggered), so both end faces lie on mirror planes of the stack (derivation
                in lbfe.geometry's docstring: the mirror planes perpendicular to x are x = k s/2
                inline and x = s/4 + k s/2 staggered, the same in y). Always swept (below): end b's
                ring is end a's translated by s along the axis, node for node, so the lattice can
                join the two ends periodically. Each fibre is split by its vertical mid-plane (the
                plane of its axis and z): its section is two half-disks sharing the vertical
                diameter, so the mesh has nodes and triangles on that plane (group ``midplane_K``,
                internal faces, for a mirror condition u . n = 0); the two halves are one body.
                The layer count is rounded to an even number (at least 2) so that the mid-span
                crossing has a node ring; the crossings with the neighbouring layers are on the
                top and bottom lines of the mid-plane, where the section has nodes. Each fibre is
                meshed in a gmsh model of its own and copied into the output (discrete entities),
                so touching fibres share no nodes (_build_column says why that is needed).
                Element size: default 10 across (h = d / 10). d = 1, s = 2, 4 staggered layers at
                10 across: 121500 tets, 0.8 s.
``sphere``      ``--diameter D [--centre X Y Z | --centres X Y Z [X Y Z ...]] [--cut x|y|z ...]
                [--refine-at X Y Z ... --refine-size H [--refine-radius R] [--refine-growth G]]``.
                Several centres give several bodies (K in the order given; they may touch, not
                overlap). ``--cut x`` keeps the half x >= centre_x of every sphere (with
                ``--cut-toward X Y Z``: the half on that point's side, so two touching spheres keep
                their facing halves) (an OCC
                intersection with a box), likewise y and z; the cut faces are ``symmetry_x`` /
                ``_y`` / ``_z`` (all bodies' in one group), the remaining curved surface
                ``lateral_K``. ``--refine-at`` (repeatable) refines around points, through a gmsh
                Distance + Threshold background field: size H within distance R of the nearest
                point (default R = 0), then growing linearly with slope G (default 0.3: neighbouring
                elements differ by ~30 %) to the global h, reached at R + (h - H) / G. Hertz mesh
                (D = 1, 10 across, H = 0.01 within R = 0.15 of the poles, quarter sphere):
                22745 tets in 1 s (meshes/README.md).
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
in exactly one 2-D group (the only internal triangles in a group are those of ``midplane_K``):

==============  ===========  ==========================================================
name            tag          what
==============  ===========  ==========================================================
``body_K``      1 + K        volume of body K (K = 0 .. nbodies - 1; one per fibre/sphere)
``lateral_K``   1001 + K     curved surface of body K (a sphere's whole surface)
``end_a_K``     2001 + K     fibre end at the low axial coordinate
``end_b_K``     3001 + K     fibre end at the high axial coordinate
``clamp``       101          cantilever only: its end a (instead of 2001)
``tip``         102          cantilever only: its end b (instead of 3001)
``midplane_K``  4001 + K     column only: the fibre's internal vertical mid-plane (triangles with
                             a tet on each side; not boundary faces)
``symmetry_x``  11           sphere with --cut x: the cut faces (x = centre_x), all bodies'
``symmetry_y``  12           likewise --cut y (y = centre_y)
``symmetry_z``  13           likewise --cut z (z = centre_z)
``face_x0`` ..  21 .. 26     cube only: faces x = 0, x = A, y = 0, y = A, z = 0, z = A
==============  ===========  ==========================================================

Output is MSH 4.1 ASCII by default (``--format 2.2`` for the older one); PETSc 3.18's
DMPlexCreateGmshFromFile reads both and turns the tags into "Cell Sets" and "Face Sets".
Meshing is deterministic: one thread, fixed random seed, fixed algorithms (same input, same file).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
from dataclasses import dataclass, field

from . import geometry

BODY_TAG = 1
LATERAL_TAG = 1001
END_A_TAG = 2001
END_B_TAG = 3001
MIDPLANE_TAG = 4001
SYMMETRY_TAGS = {"x": 11, "y": 12, "z": 13}
CLAMP_TAG = 101
TIP_TAG = 102
CUBE_FACE_TAGS = {"face_x0": 21, "face_x1": 22, "face_y0": 23, "face_y1": 24, "face_z0": 25, "face_z1": 26}
KINDS = ("fibre", "cantilever", "stack", "column", "sphere", "cube")
COLUMN_ELEMENTS_ACROSS = 10  # column default: h = d / 10
REFINE_GROWTH = 0.3          # sphere --refine-growth default: size slope dh/dr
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
    refine_points: list[tuple[float, float, float]] = field(default_factory=list)  # sphere refinement
    refine_size: float = 0.0            # size H at the refine points ...
    refine_radius: float = 0.0          # ... held within this distance of them ...
    refine_growth: float = REFINE_GROWTH  # ... then growing with this slope to `size`
    cuts: tuple[str, ...] = ()          # sphere symmetry cuts: "x", "y", "z" (keep >= centre)
    cut_toward: tuple[float, float, float] | None = None  # keep the half toward this point instead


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


def column_fibres(d: float, s: float, layers: int, arrangement: str, z0: float = 0.0,
                  gap: float = 0.0) -> list[Fibre]:
    """The column's fibres: the axes of stack_fibre_axes (one fibre per layer), each spanning
    [a0, a0 + s] along its axis, a0 = geometry.column_span_start(arrangement, s); with a layer gap
    g, layer l is raised by l g (pitch d + g: the contact law's onset gap between touching layers)."""
    try:
        axes = geometry.stack_fibre_axes(d, s, layers, arrangement, 1, z0)
        a0 = geometry.column_span_start(arrangement, s)
    except ValueError as e:
        raise MeshError(str(e)) from e
    fibres = []
    for f in axes:
        axis = (1.0, 0.0, 0.0) if f.direction == 0 else (0.0, 1.0, 0.0)
        start = list(f.centre)
        start[f.direction] = a0
        start[2] += f.layer * gap
        fibres.append(Fibre(tuple(start), axis, d, s))
    return fibres


def column_layers(length: float, size: float, layer_ratio: float) -> int:
    """Axial layers of a column fibre: round(L / (r h)) rounded to an even number, at least 2, so
    that the mid-span plane (a crossing) is a node plane."""
    return max(2, 2 * int(round(length / (2.0 * layer_ratio * size))))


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


def _column_fibre_volume(f: Fibre, size: float, layer_ratio: float) -> list[int]:
    """Two half-cylinders sharing the fibre's vertical mid-plane: the end-a section is two
    half-disks (split along the vertical diameter), meshed in triangles of size h and extruded
    together along the axis (column_layers layers), so they share the extruded diameter, whose
    triangles lie on the mid-plane with a tet on either side. Returns the two volume tags."""
    import gmsh
    occ = gmsh.model.occ
    if abs(f.axis[2]) > 1e-14:
        raise MeshError(f"column fibre axis {f.axis} is not horizontal")
    r = 0.5 * f.diameter
    across = (-f.axis[1], f.axis[0], 0.0)  # horizontal, perpendicular to the axis
    up = (0.0, 0.0, 1.0)

    def point(u, v):
        return occ.addPoint(*(c + r * (u * a + v * b) for c, a, b in zip(f.start, across, up)))

    centre = occ.addPoint(*f.start)
    bottom, side_p, top, side_m = point(0, -1), point(1, 0), point(0, 1), point(-1, 0)
    arcs = [occ.addCircleArc(p, centre, q) for p, q in ((bottom, side_p), (side_p, top), (top, side_m),
                                                        (side_m, bottom))]
    diameter = occ.addLine(bottom, top)
    halves = [occ.addPlaneSurface([occ.addCurveLoop([arcs[0], arcs[1], -diameter])]),
              occ.addPlaneSurface([occ.addCurveLoop([arcs[2], arcs[3], diameter])])]
    occ.remove([(0, centre)])
    made = occ.extrude([(2, h) for h in halves], *(a * f.length for a in f.axis),
                       numElements=[column_layers(f.length, size, layer_ratio)], heights=[1.0], recombine=False)
    return [t for d, t in made if d == 3]


def _column_fibre_groups(k: int, f: Fibre, vols: list[int]) -> list[tuple[int, int, str, list[int]]]:
    """(dim, tag, name, entities) of fibre k's physical groups, from its two half-cylinders."""
    import gmsh
    occ = gmsh.model.occ
    if len(vols) != 2:
        raise MeshError(f"column fibre {k}: extruding its two half-disks gave volumes {vols}")
    faces = [{s for _, s in gmsh.model.getBoundary([(3, v)], oriented=False)} for v in vols]
    midplane = sorted(faces[0] & faces[1])
    lateral, end_a, end_b = [], [], []
    for s in sorted(faces[0] ^ faces[1]):
        if gmsh.model.getType(2, s) != "Plane":
            lateral.append(s)
            continue
        t = _dot([c - o for c, o in zip(occ.getCenterOfMass(2, s), f.start)], f.axis)
        (end_a if t < 0.5 * f.length else end_b).append(s)
    if len(midplane) != 1 or len(end_a) != 2 or len(end_b) != 2 or len(lateral) != 4:
        raise MeshError(f"column fibre {k}: faces not identified (mid-plane {midplane}, ends {end_a} "
                        f"{end_b}, lateral {lateral})")
    return [(3, BODY_TAG + k, f"body_{k}", vols), (2, LATERAL_TAG + k, f"lateral_{k}", lateral),
            (2, END_A_TAG + k, f"end_a_{k}", end_a), (2, END_B_TAG + k, f"end_b_{k}", end_b),
            (2, MIDPLANE_TAG + k, f"midplane_{k}", midplane)]


def _snapshot_mesh() -> list[tuple]:
    """Every entity of the current model with its boundary, nodes and elements."""
    import gmsh
    out = []
    for dim, tag in gmsh.model.getEntities():
        boundary = [t for _, t in gmsh.model.getBoundary([(dim, tag)], combined=False)] if dim > 0 else []
        node_tags, coords, _ = gmsh.model.mesh.getNodes(dim, tag)
        types, elem_tags, elem_nodes = gmsh.model.mesh.getElements(dim, tag)
        out.append((dim, tag, boundary, node_tags, coords, types, elem_tags, elem_nodes))
    return out


def _build_column(spec: MeshSpec) -> None:
    """Meshes each fibre in a model of its own and copies the meshes into one discrete model (the
    current one on return, meshed, with its physical groups). Not one model for all: gmsh's split
    of extruded prisms into tets (SubdivideExtrudedMesh) looks nodes up by position across every
    extruded volume of the model, and the fibres of neighbouring layers have a node each at their
    crossing point (top or bottom of the vertical diameter): one fibre's tets would take the other
    fibre's node there, gluing the bodies and leaving its own mid-plane triangles unused."""
    import gmsh
    parts = []
    for k, f in enumerate(spec.fibres):
        gmsh.model.add(f"{spec.kind}_fibre_{k}")
        vols = _column_fibre_volume(f, spec.size, spec.layer_ratio)
        gmsh.model.occ.synchronize()
        groups = _column_fibre_groups(k, f, vols)
        gmsh.model.mesh.generate(3)
        parts.append((_snapshot_mesh(), groups))
        gmsh.model.remove()
    gmsh.model.add(spec.kind)
    entity_offset, node_offset, element_offset = [0, 0, 0, 0], 0, 0
    for entities, groups in parts:
        def tag_of(dim, t):
            return int(math.copysign(abs(t) + entity_offset[dim], t))

        for dim, tag, boundary, *_ in entities:
            gmsh.model.addDiscreteEntity(dim, tag_of(dim, tag), [tag_of(dim - 1, b) for b in boundary])
        for dim, tag, _, node_tags, coords, *_ in entities:
            if len(node_tags):
                gmsh.model.mesh.addNodes(dim, tag_of(dim, tag), [int(n) + node_offset for n in node_tags], coords)
        for dim, tag, _, _, _, types, elem_tags, elem_nodes in entities:
            for ty, et, en in zip(types, elem_tags, elem_nodes):
                gmsh.model.mesh.addElementsByType(tag_of(dim, tag), int(ty), [int(e) + element_offset for e in et],
                                                  [int(n) + node_offset for n in en])
        for dim, tag, name, members in groups:
            _group(dim, [tag_of(dim, m) for m in members], tag, name)
        for dim, tag, *_ in entities:
            entity_offset[dim] = max(entity_offset[dim], tag_of(dim, tag))
        node_offset = max([node_offset] + [int(n) + node_offset for e in entities for n in e[3]])
        element_offset = max([element_offset] + [int(x) + element_offset for e in entities for et in e[6] for x in et])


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


def _build_spheres(spec: MeshSpec) -> list[tuple[int, int]]:
    """Builds the spheres and their groups; returns the helper entities (the refine points) to
    remove once meshed."""
    import gmsh
    occ = gmsh.model.occ
    if not spec.cuts and not spec.refine_points:  # the plain sphere (meshes/sphere_n8.msh), unchanged
        volumes = [occ.addSphere(*c, 0.5 * d) for c, d in spec.spheres]
        occ.synchronize()
        for k, v in enumerate(volumes):
            surfaces = [s for _, s in gmsh.model.getBoundary([(3, v)], oriented=False)]
            _group(3, [v], BODY_TAG + k, f"body_{k}")
            _group(2, surfaces, LATERAL_TAG + k, f"lateral_{k}")
        return []
    cut_axes = ["xyz".index(c) for c in spec.cuts]
    volumes = []
    for k, (c, d) in enumerate(spec.spheres):
        v = occ.addSphere(*c, 0.5 * d)
        if cut_axes:  # keep x >= c_x (...): intersect with a box beyond the sphere on the other sides
            m = d  # the box reaches a radius past the sphere
            lo = [ci - m for ci in c]
            ext = [2.0 * m] * 3
            for a in cut_axes:
                high = spec.cut_toward is None or spec.cut_toward[a] >= c[a]
                lo[a], ext[a] = (c[a], m) if high else (c[a] - m, m)
            out, _ = occ.intersect([(3, v)], [(3, occ.addBox(*lo, *ext))])
            cut = [t for dim, t in out if dim == 3]
            if len(cut) != 1:
                raise MeshError(f"sphere {k}: cutting it gave volumes {cut}")
            v = cut[0]
        volumes.append(v)
    points = [occ.addPoint(*p) for p in spec.refine_points]  # free points, for the Distance field only
    occ.synchronize()
    symmetry: dict[str, list[int]] = {axis: [] for axis in spec.cuts}
    for k, (v, (c, d)) in enumerate(zip(volumes, spec.spheres)):
        lateral = []
        for _, s in gmsh.model.getBoundary([(3, v)], oriented=False):
            if gmsh.model.getType(2, s) != "Plane":
                lateral.append(s)
                continue
            box = occ.getBoundingBox(2, s)  # OCC pads it by ~1e-7
            flat = [a for a in cut_axes
                    if box[a + 3] - box[a] < 1e-5 * d and abs(0.5 * (box[a] + box[a + 3]) - c[a]) < 1e-5 * d]
            if len(flat) != 1:
                raise MeshError(f"sphere {k}: plane face {s} (bounding box {box}) is on no cut plane")
            symmetry["xyz"[flat[0]]].append(s)
        if not lateral:
            raise MeshError(f"sphere {k}: no curved surface left after the cuts")
        _group(3, [v], BODY_TAG + k, f"body_{k}")
        _group(2, lateral, LATERAL_TAG + k, f"lateral_{k}")
    for axis in spec.cuts:
        _group(2, symmetry[axis], SYMMETRY_TAGS[axis], f"symmetry_{axis}")
    if points:
        field_ = gmsh.model.mesh.field
        distance = field_.add("Distance")
        field_.setNumbers(distance, "PointsList", points)
        threshold = field_.add("Threshold")
        field_.setNumber(threshold, "InField", distance)
        field_.setNumber(threshold, "SizeMin", spec.refine_size)
        field_.setNumber(threshold, "SizeMax", spec.size)
        field_.setNumber(threshold, "DistMin", spec.refine_radius)
        field_.setNumber(threshold, "DistMax", spec.refine_radius + (spec.size - spec.refine_size) / spec.refine_growth)
        field_.setAsBackgroundMesh(threshold)
        gmsh.option.setNumber("Mesh.MeshSizeMin", spec.refine_size)
    return [(0, p) for p in points]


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

    return dataclasses.replace(
        spec, size=f(spec.size),
        fibres=[Fibre(tuple(map(f, fb.start)), fb.axis, f(fb.diameter), f(fb.length)) for fb in spec.fibres],
        spheres=[(tuple(map(f, centre)), f(d)) for centre, d in spec.spheres], cube_side=f(spec.cube_side),
        refine_points=[tuple(map(f, p)) for p in spec.refine_points], refine_size=f(spec.refine_size),
        refine_radius=f(spec.refine_radius))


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
        helpers = []
        if spec.kind in ("fibre", "cantilever", "stack"):
            _build_fibres(spec)
        elif spec.kind == "column":
            _build_column(spec)
        elif spec.kind == "sphere":
            helpers = _build_spheres(spec)
        else:
            _build_cube(spec)
        if spec.kind != "column":  # the column is meshed fibre by fibre (_build_column)
            gmsh.model.mesh.generate(3)
        if helpers:  # not part of any body: neither their entities nor their nodes go to the file
            gmsh.model.removeEntities(helpers)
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


def _sphere_centres(args: argparse.Namespace) -> list[tuple[float, float, float]]:
    if args.centres is None:
        return [tuple(args.centre) if args.centre is not None else (0.0, 0.0, 0.0)]
    if args.centre is not None:
        raise MeshError("give either --centre or --centres, not both")
    if len(args.centres) % 3:
        raise MeshError(f"--centres takes X Y Z triples: {len(args.centres)} numbers given")
    return [tuple(args.centres[i:i + 3]) for i in range(0, len(args.centres), 3)]


def sphere_spec(args: argparse.Namespace) -> MeshSpec:
    """Spheres of one diameter at the given centres, optionally cut and locally refined."""
    _positive("--diameter", args.diameter)
    centres = _sphere_centres(args)
    d = args.diameter
    for i in range(len(centres)):
        for j in range(i):
            gap = math.dist(centres[i], centres[j])
            if gap < d * (1 - 1e-12):
                raise MeshError(f"spheres {j} and {i} overlap: centres {gap} apart, diameter {d}")
    h = element_size(d, args.elements_across, args.lfea, args.dx)
    cuts = tuple(a for a in "xyz" if a in (args.cut or []))
    points = [tuple(p) for p in (args.refine_at or [])]
    if points:
        if args.refine_size is None:
            raise MeshError("--refine-at needs --refine-size H (the element size at the points)")
        if not (args.refine_size > 0 and args.refine_size < h):
            raise MeshError(f"--refine-size {args.refine_size} must be positive and below the global element "
                            f"size h = {h}")
        if not (args.refine_radius >= 0 and math.isfinite(args.refine_radius)):
            raise MeshError(f"--refine-radius {args.refine_radius} must be >= 0")
        if not (args.refine_growth > 0 and math.isfinite(args.refine_growth)):
            raise MeshError(f"--refine-growth {args.refine_growth} must be positive")
    elif args.refine_size is not None:
        raise MeshError("--refine-size needs at least one --refine-at X Y Z")
    toward = tuple(args.cut_toward) if args.cut_toward else None
    if toward is not None and not cuts:
        raise MeshError("--cut-toward needs at least one --cut")
    if not points:
        return MeshSpec("sphere", h, spheres=[(c, d) for c in centres], cuts=cuts, cut_toward=toward)
    return MeshSpec("sphere", h, spheres=[(c, d) for c in centres], cuts=cuts, cut_toward=toward,
                    refine_points=points, refine_size=args.refine_size, refine_radius=args.refine_radius,
                    refine_growth=args.refine_growth)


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
    if kind == "column":
        if not (args.layer_gap >= 0 and math.isfinite(args.layer_gap)):
            raise MeshError(f"--layer-gap {args.layer_gap} must be >= 0")
        fibres = column_fibres(args.d, args.s, args.layers, args.arrangement, args.z0, args.layer_gap)
        across = args.elements_across
        if across is None and args.lfea is None and args.dx is None:
            across = COLUMN_ELEMENTS_ACROSS
        return MeshSpec(kind, element_size(args.d, across, args.lfea, args.dx), fibres=fibres, mesher="swept",
                        layer_ratio=_layer_ratio(args))
    if kind == "sphere":
        return sphere_spec(args)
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
    sp = sub.add_parser("column", allow_abbrev=False,
                        help="compression-column fibre stack, one periodic s x s cell, fibres split by their "
                        "vertical mid-plane (lbfe.geometry positions)")
    common(sp)
    sp.add_argument("--d", type=float, required=True, help="fibre diameter")
    sp.add_argument("--s", type=float, required=True, help="in-layer spacing (>= d) = lateral period")
    sp.add_argument("--layers", type=int, required=True)
    sp.add_argument("--arrangement", choices=geometry.ARRANGEMENTS, required=True)
    sp.add_argument("--z0", type=float, default=0.0, help="bottom of the stack (layer l at z0 + (l + 1/2) d)")
    sp.add_argument("--layer-ratio", type=float, default=0.4,
                    help="axial layer thickness over h (default 0.4; layer count rounded to even)")
    sp.add_argument("--layer-gap", type=float, default=0.0,
                    help="gap between successive layers (pitch d + gap; default 0: touching)")
    sp = sub.add_parser("sphere", allow_abbrev=False, help="one or more spheres, optionally cut and refined")
    common(sp)
    sp.add_argument("--diameter", type=float, required=True)
    sp.add_argument("--centre", type=float, nargs=3, help="centre (default the origin)")
    sp.add_argument("--centres", type=float, nargs="+", metavar="X Y Z",
                    help="several spheres: X Y Z triples (body K = K-th triple)")
    sp.add_argument("--cut", action="append", choices=("x", "y", "z"),
                    help="keep the half x >= centre_x (y, z); the cut face is symmetry_x (11, 12, 13); repeatable")
    sp.add_argument("--cut-toward", type=float, nargs=3, metavar=("X", "Y", "Z"),
                    help="each sphere keeps, of every cut, the half on the side of this point (two spheres "
                         "touching at it keep their facing halves)")
    sp.add_argument("--refine-at", type=float, nargs=3, action="append", metavar=("X", "Y", "Z"),
                    help="refine around this point (repeatable)")
    sp.add_argument("--refine-size", type=float, help="element size H at the refine points")
    sp.add_argument("--refine-radius", type=float, default=0.0,
                    help="the size stays H within this distance of the points (default 0)")
    sp.add_argument("--refine-growth", type=float, default=REFINE_GROWTH,
                    help=f"slope dh/dr of the size beyond --refine-radius, up to h (default {REFINE_GROWTH})")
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
