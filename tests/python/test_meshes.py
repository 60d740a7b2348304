"""lbfe.meshes: the physical-group contract, element size, volumes, stack positions, errors."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from lbfe import geometry, meshes

gmsh = pytest.importorskip("gmsh")
PYTHONPATH = os.path.join(os.path.dirname(__file__), "..", "..", "python")


def run_meshes(*args):
    env = dict(os.environ, PYTHONPATH=PYTHONPATH)
    return subprocess.run([sys.executable, "-m", "lbfe.meshes", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=120)


def read_mesh(path):
    """{(dim, tag): name}, node coordinates by tag, and per physical group its element node lists."""
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        names = {(d, t): gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xyz = dict(zip(tags.tolist(), coords.reshape(-1, 3)))
        groups = {}
        for dim, tag in names:
            elems = []
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                types, etags, enodes = gmsh.model.mesh.getElements(dim, entity)
                for ty, et, en in zip(types, etags, enodes):
                    npe = gmsh.model.mesh.getElementProperties(ty)[3]
                    elems.extend(zip(et.tolist(), en.reshape(-1, npe).tolist()))
            groups[(dim, tag)] = elems
        return names, xyz, groups
    finally:
        gmsh.finalize()


def check_contract(path, internal=()):
    """Every tet in exactly one 3-D group, every boundary face in exactly one 2-D group, nothing else;
    the 2-D groups tagged in `internal` (column mid-planes) hold internal faces (two tets each)."""
    names, xyz, groups = read_mesh(path)
    tets = [e for (dim, _), es in groups.items() if dim == 3 for e in es]
    tet_ids = [t for t, _ in tets]
    assert len(tet_ids) == len(set(tet_ids)), "a tet is in two 3-D groups"
    assert all(len(n) == 4 for _, n in tets)
    count = {}
    for _, n in tets:
        for face in ((n[0], n[1], n[2]), (n[0], n[1], n[3]), (n[0], n[2], n[3]), (n[1], n[2], n[3])):
            key = tuple(sorted(face))
            count[key] = count.get(key, 0) + 1
    boundary = {f for f, c in count.items() if c == 1}
    for tag in internal:
        inner = [tuple(sorted(n)) for _, n in groups[(2, tag)]]
        assert inner and all(count.get(f) == 2 for f in inner), f"group {tag}: a triangle is not internal"
    tris = [tuple(sorted(n)) for (dim, tag), es in groups.items() if dim == 2 and tag not in internal
            for _, n in es]
    assert len(tris) == len(set(tris)), "a boundary triangle is in two 2-D groups"
    assert set(tris) == boundary, (f"{len(boundary - set(tris))} boundary faces in no group, "
                                   f"{len(set(tris) - boundary)} group triangles not on the boundary")
    return names, xyz, groups


def tet_volume(xyz, n):
    a, b, c, d = (xyz[i] for i in n)
    return abs(np.dot(b - a, np.cross(c - a, d - a))) / 6.0


def mean_edge(xyz, elems):
    edges = {tuple(sorted((n[i], n[j]))) for _, n in elems for i in range(len(n)) for j in range(i + 1, len(n))}
    return float(np.mean([np.linalg.norm(xyz[a] - xyz[b]) for a, b in edges]))


def check_size(xyz, groups, h):
    """gmsh meets the size h on the surface (measured mean 0.99 h; 0.89 h on a sphere, denser near
    its poles); its Delaunay interior points land farther apart (mean over all tet edges
    1.18-1.30 h on the committed meshes)."""
    surface = [e for (dim, _), es in groups.items() if dim == 2 for e in es]
    tets = [e for (dim, _), es in groups.items() if dim == 3 for e in es]
    assert 0.85 * h < mean_edge(xyz, surface) < 1.1 * h
    assert 1.0 * h < mean_edge(xyz, tets) < 1.4 * h


def polygon_deficit(n_across):
    """Relative area lost by a circle meshed with chords of length h = d/N: 1 - sin(t)/t, t = 2/N."""
    t = 2.0 / n_across
    return 1.0 - math.sin(t) / t


def test_cantilever_groups_volume_and_size(tmp_path):
    out = tmp_path / "c.msh"
    r = run_meshes("cantilever", "--d", 1, "--length", 10, "--elements-across", 4, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    assert names == {(3, 1): "body_0", (2, 1001): "lateral_0", (2, 101): "clamp", (2, 102): "tip"}
    for tag, x in ((101, 0.0), (102, 10.0)):
        nodes = {i for _, n in groups[(2, tag)] for i in n}
        assert all(abs(xyz[i][0] - x) < 1e-9 for i in nodes)
    volume = sum(tet_volume(xyz, n) for _, n in groups[(3, 1)])
    exact = math.pi / 4 * 10
    assert volume < exact and (exact - volume) / exact < 1.5 * polygon_deficit(4), volume
    check_size(xyz, groups, 0.25)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 1), (0, 0, -1)])
def test_swept_fibre_is_extruded_section_in_layers(tmp_path, axis):
    """--mesher swept: the end-a section (triangles of size h) repeated on round(L / (r h)) planes, so the
    interior has the section size, not gmsh's coarser Delaunay core."""
    out = tmp_path / "s.msh"
    h, length, ratio = 0.25, 3.0, 0.5
    r = run_meshes("cantilever", "--d", 1, "--length", length, "--start", 1, 2, 3, "--axis", *axis,
                   "--elements-across", 4, "--mesher", "swept", "--layer-ratio", ratio, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    assert names == {(3, 1): "body_0", (2, 1001): "lateral_0", (2, 101): "clamp", (2, 102): "tip"}
    e = np.asarray(axis, float) / np.linalg.norm(axis)
    t = {i: float(np.dot(x - np.array([1.0, 2.0, 3.0]), e)) for i, x in xyz.items()}
    layers = round(length / (ratio * h))
    section = {i for _, n in groups[(2, 101)] for i in n}
    assert all(abs(t[i]) < 1e-9 for i in section)
    assert all(abs(t[i] - length) < 1e-9 for _, n in groups[(2, 102)] for i in n)
    planes = {}
    for i, ti in t.items():
        k = ti / (length / layers)
        assert abs(k - round(k)) < 1e-7, f"node {i} at t = {ti} between layers"
        planes[round(k)] = planes.get(round(k), 0) + 1
    assert planes == {k: len(section) for k in range(layers + 1)}
    assert len(groups[(3, 1)]) == 3 * layers * len(groups[(2, 101)]), "each prism split into 3 tets"
    assert 0.8 * h < mean_edge(xyz, groups[(2, 101)]) < 1.1 * h  # measured 0.85 h at 4 across
    volume = sum(tet_volume(xyz, n) for _, n in groups[(3, 1)])
    exact = math.pi / 4 * length
    assert volume < exact and (exact - volume) / exact < 1.5 * polygon_deficit(4), volume


def test_tilted_fibre_in_msh22_with_lfea_size(tmp_path):
    out = tmp_path / "f.msh"
    r = run_meshes("fibre", "--d", 2, "--length", 6, "--start", 1, 2, 3, "--axis", 0, 1, 1,
                   "--lfea", 2, "--dx", 0.25, "--format", "2.2", "-o", out)
    assert r.returncode == 0, r.stderr
    with open(out) as f:
        assert f.readline().strip() == "$MeshFormat" and f.readline().split()[0] == "2.2"
    names, xyz, groups = check_contract(out)
    assert names == {(3, 1): "body_0", (2, 1001): "lateral_0", (2, 2001): "end_a_0", (2, 3001): "end_b_0"}
    axis = np.array([0, 1, 1]) / math.sqrt(2)
    for tag, t in ((2001, 0.0), (3001, 6.0)):
        nodes = {i for _, n in groups[(2, tag)] for i in n}
        assert all(abs(np.dot(xyz[i] - np.array([1, 2, 3]), axis) - t) < 1e-7 for i in nodes)
    volume = sum(tet_volume(xyz, n) for _, n in groups[(3, 1)])
    exact = math.pi * 6
    assert abs(volume - exact) / exact < 1.5 * polygon_deficit(4)  # h = 0.5 = d/4
    check_size(xyz, groups, 0.5)


def test_cube_faces(tmp_path):
    out = tmp_path / "cube.msh"
    r = run_meshes("cube", "--side", 2, "--elements-across", 4, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    assert names[(3, 1)] == "body_0"
    for name, tag in meshes.CUBE_FACE_TAGS.items():
        assert names[(2, tag)] == name
        axis, value = "xyz".index(name[5]), 2.0 * int(name[6])
        nodes = {i for _, n in groups[(2, tag)] for i in n}
        assert nodes and all(abs(xyz[i][axis] - value) < 1e-9 for i in nodes)
    assert sum(tet_volume(xyz, n) for _, n in groups[(3, 1)]) == pytest.approx(8.0, rel=1e-12)
    check_size(xyz, groups, 0.5)


def test_sphere_volume(tmp_path):
    out = tmp_path / "s.msh"
    r = run_meshes("sphere", "--diameter", 2, "--centre", 1, 1, 1, "--elements-across", 6, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    assert names == {(3, 1): "body_0", (2, 1001): "lateral_0"}
    volume = sum(tet_volume(xyz, n) for _, n in groups[(3, 1)])
    exact = 4 / 3 * math.pi
    assert (exact - volume) / exact < 3 * polygon_deficit(6)  # curved in two directions
    check_size(xyz, groups, 2 / 6)


def test_stack_positions_match_geometry(tmp_path):
    out = tmp_path / "st.msh"
    args = dict(d=1.0, s=1.5, layers=4, arrangement="staggered", fibres_per_layer=2)
    r = run_meshes("stack", "--d", 1, "--s", 1.5, "--layers", 4, "--arrangement", "staggered",
                   "--fibres-per-layer", 2, "--length", 2.5, "--z0", 0.75, "--elements-across", 3, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    axes = geometry.stack_fibre_axes(args["d"], args["s"], args["layers"], args["arrangement"],
                                     args["fibres_per_layer"], z0=0.75)
    assert len(axes) == 8
    for k, f in enumerate(axes):
        assert names[(3, 1 + k)] == f"body_{k}"
        assert {names[(2, 1001 + k)], names[(2, 2001 + k)], names[(2, 3001 + k)]} == \
            {f"lateral_{k}", f"end_a_{k}", f"end_b_{k}"}
        nodes = np.array([xyz[i] for _, n in groups[(3, 1 + k)] for i in n])
        lo, hi = nodes.min(axis=0), nodes.max(axis=0)
        along = f.direction
        assert lo[along] == pytest.approx(f.centre[along] - 1.25, abs=1e-7)
        assert hi[along] == pytest.approx(f.centre[along] + 1.25, abs=1e-7)
        for a in (1 - along, 2):  # cross-section centred on the geometry.py axis
            assert 0.5 * (lo[a] + hi[a]) == pytest.approx(f.centre[a], abs=0.02)
            assert hi[a] - lo[a] == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("arrangement", geometry.ARRANGEMENTS)
def test_stack_mirror_planes_and_column_span(arrangement):
    """The planes x = a (a in stack_mirror_planes, + k s) map every layer's fibres (offsets o_l + j s)
    onto fibres of the same layer, so they are mirror planes of the stack; the column span starts on
    one and ends on one (s later); a plane off them is no mirror plane."""
    s = 1.7

    def mirrors(a):
        for layer in range(8):
            o = geometry.layer_offset(arrangement, s, layer)
            image = (2 * a - o) % s  # the fibre at o + j s goes to 2a - o - j s
            if min(abs(image - o % s), s - abs(image - o % s)) > 1e-12:
                return False
        return True

    planes = geometry.stack_mirror_planes(arrangement, s)
    assert planes == ((0.0, 0.5 * s) if arrangement == "inline" else (0.25 * s, 0.75 * s))
    assert all(mirrors(a + k * s) for a in planes for k in (-1, 0, 2))
    assert not any(mirrors(a) for a in (0.125 * s, 0.3 * s, planes[0] + 0.25 * s))
    a0 = geometry.column_span_start(arrangement, s)
    assert a0 == (0.0 if arrangement == "inline" else 0.25 * s)
    assert mirrors(a0) and mirrors(a0 + s)
    # each fibre's own vertical mid-plane (at its offset) is a mirror plane too
    assert all(mirrors(geometry.layer_offset(arrangement, s, layer)) for layer in range(4))


@pytest.mark.parametrize("arrangement", geometry.ARRANGEMENTS)
def test_column_fibres_split_periodic_and_placed(tmp_path, arrangement):
    """kind column: one period per fibre on the documented span, end b's ring = end a's + s (1e-12),
    the mid-plane triangles internal and on the fibre's vertical axis plane, volume pi d^2/4 s."""
    out = tmp_path / "col.msh"
    d, s, n_layers, z0, n = 1.0, 1.5, 4, 0.25, 4
    r = run_meshes("column", "--d", d, "--s", s, "--layers", n_layers, "--arrangement", arrangement,
                   "--z0", z0, "--elements-across", n, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out, internal=[4001 + k for k in range(n_layers)])
    assert names == {key: name for k in range(n_layers) for key, name in (
        ((3, 1 + k), f"body_{k}"), ((2, 1001 + k), f"lateral_{k}"), ((2, 2001 + k), f"end_a_{k}"),
        ((2, 3001 + k), f"end_b_{k}"), ((2, 4001 + k), f"midplane_{k}"))}
    body_nodes = [{i for _, e in groups[(3, 1 + k)] for i in e} for k in range(n_layers)]
    assert sum(map(len, body_nodes)) == len(set().union(*body_nodes)) == len(xyz), "bodies share nodes"
    axes = geometry.stack_fibre_axes(d, s, n_layers, arrangement, 1, z0)
    a0 = geometry.column_span_start(arrangement, s)
    layers = meshes.column_layers(s, d / n, 0.4)
    assert layers % 2 == 0
    for k, f in enumerate(axes):
        along, across = f.direction, 1 - f.direction
        nodes = lambda tag: sorted({i for _, e in groups[(2, tag)] for i in e})  # noqa: E731
        body = np.array([xyz[i] for i in {i for _, e in groups[(3, 1 + k)] for i in e}])
        assert body[:, along].min() == pytest.approx(a0, abs=1e-12)
        assert body[:, along].max() == pytest.approx(a0 + s, abs=1e-12)
        for a in (across, 2):  # section centred on the geometry.py axis, diameter d
            assert body[:, a].min() == pytest.approx(f.centre[a] - 0.5 * d, abs=1e-12)
            assert body[:, a].max() == pytest.approx(f.centre[a] + 0.5 * d, abs=1e-12)
        # node planes every s / layers along the axis, the mid-span one included
        ks = (body[:, along] - a0) / (s / layers)
        assert np.abs(ks - np.round(ks)).max() < 1e-9 and np.any(np.abs(ks - layers / 2) < 1e-9)
        ring_a = np.array([xyz[i] for i in nodes(2001 + k)])
        ring_b = np.array([xyz[i] for i in nodes(3001 + k)])
        assert np.abs(ring_a[:, along] - a0).max() < 1e-12 and np.abs(ring_b[:, along] - a0 - s).max() < 1e-12
        shifted = ring_a.copy()
        shifted[:, along] += s
        key = lambda p: np.lexsort((np.round(p[:, 2], 9), np.round(p[:, across], 9)))  # noqa: E731
        assert len(ring_a) == len(ring_b)
        assert np.abs(shifted[key(shifted)] - ring_b[key(ring_b)]).max() < 1e-12
        mid = np.array([xyz[i] for i in nodes(4001 + k)])
        assert np.abs(mid[:, across] - f.centre[across]).max() < 1e-12  # on the vertical axis plane
        assert mid[:, 2].min() == pytest.approx(f.centre[2] - 0.5 * d, abs=1e-12)
        assert mid[:, 2].max() == pytest.approx(f.centre[2] + 0.5 * d, abs=1e-12)
        assert len(groups[(2, 4001 + k)]) == 2 * n * layers  # the diameter's n segments, 2 triangles a quad
        volume = sum(tet_volume(xyz, e) for _, e in groups[(3, 1 + k)])
        exact = math.pi / 4 * d * d * s
        assert volume < exact and (exact - volume) / exact < 1.5 * polygon_deficit(n), volume


def test_hertz_quarter_sphere_refined_and_cut(tmp_path):
    """The Hertz mesh: D = 1, 10 across, H = 0.01 within 0.15 of the poles, quarter sphere. Cut faces
    on their planes, smallest edges at the poles, size h far from them, < 60k tets."""
    out = tmp_path / "hertz.msh"
    h, fine, radius = 0.1, 0.01, 0.15
    poles = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, -0.5]])
    r = run_meshes("sphere", "--diameter", 1, "--elements-across", 10, "--refine-at", 0, 0, 0.5,
                   "--refine-at", 0, 0, -0.5, "--refine-size", fine, "--refine-radius", radius,
                   "--cut", "x", "--cut", "y", "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    assert names == {(3, 1): "body_0", (2, 1001): "lateral_0", (2, 11): "symmetry_x", (2, 12): "symmetry_y"}
    tets = groups[(3, 1)]
    assert 5000 < len(tets) < 60000
    coords = np.array(list(xyz.values()))
    assert coords[:, 0].min() > -1e-12 and coords[:, 1].min() > -1e-12
    for tag, axis in ((11, 0), (12, 1)):
        on = np.array([xyz[i] for _, e in groups[(2, tag)] for i in e])
        assert np.abs(on[:, axis]).max() < 1e-12
    lateral = np.array([xyz[i] for _, e in groups[(2, 1001)] for i in e])
    assert np.abs(np.linalg.norm(lateral, axis=1) - 0.5).max() < 1e-9
    volume = sum(tet_volume(xyz, e) for _, e in tets)
    assert volume == pytest.approx(math.pi / 6 / 4, rel=0.01)
    edges = {tuple(sorted((e[i], e[j]))) for _, e in tets for i in range(4) for j in range(i + 1, 4)}
    mids = np.array([0.5 * (xyz[a] + xyz[b]) for a, b in edges])
    lengths = np.array([np.linalg.norm(xyz[a] - xyz[b]) for a, b in edges])
    dist = np.min(np.linalg.norm(mids[:, None, :] - poles[None, :, :], axis=2), axis=1)
    smallest = np.argsort(lengths)[: len(lengths) // 100]
    assert dist[smallest].max() < radius + 2 * fine  # the 1 % smallest edges all lie near a pole
    assert 0.9 * fine < lengths[dist < radius].mean() < 1.5 * fine  # measured 1.3 H (Delaunay interior)
    assert lengths[dist > radius + (h - fine) / meshes.REFINE_GROWTH].mean() > 0.7 * h


def test_two_spheres_cut_and_refined_with_lfea_size(tmp_path):
    """--centres gives one body per centre; --cut z keeps z >= each centre's z; the refinement works
    with the global size from --lfea --dx."""
    out = tmp_path / "two.msh"
    r = run_meshes("sphere", "--diameter", 2, "--centres", 0, 0, 0, 3, 0, 0, "--cut", "z",
                   "--refine-at", 0.6, 0, 0.8, "--refine-size", 0.1, "--refine-radius", 0.2, "--refine-growth", 0.5,
                   "--lfea", 2, "--dx", 0.25, "-o", out)
    assert r.returncode == 0, r.stderr
    names, xyz, groups = check_contract(out)
    assert names == {(3, 1): "body_0", (3, 2): "body_1", (2, 1001): "lateral_0", (2, 1002): "lateral_1",
                     (2, 13): "symmetry_z"}
    for k, cx in enumerate((0.0, 3.0)):
        body = np.array([xyz[i] for _, e in groups[(3, 1 + k)] for i in e])
        assert np.linalg.norm(body - [cx, 0, 0], axis=1).max() < 1 + 1e-9 and body[:, 2].min() > -1e-12
        volume = sum(tet_volume(xyz, e) for _, e in groups[(3, 1 + k)])
        exact = 2 / 3 * math.pi
        assert volume < exact and (exact - volume) / exact < 3 * polygon_deficit(4)  # h = 0.5 = D/4
    on = np.array([xyz[i] for _, e in groups[(2, 13)] for i in e])
    assert np.abs(on[:, 2]).max() < 1e-12
    def mean_edge_near(k, point, within):
        es = [(a, b) for _, e in groups[(3, 1 + k)] for a, b in ((e[0], e[1]), (e[2], e[3]))]
        near = [np.linalg.norm(xyz[a] - xyz[b]) for a, b in es
                if np.linalg.norm(0.5 * (xyz[a] + xyz[b]) - point) < within]
        return np.mean(near)
    assert mean_edge_near(0, np.array([0.6, 0, 0.8]), 0.2) < 0.2  # h = 0.5 elsewhere
    assert mean_edge_near(1, np.array([3.6, 0, 0.8]), 0.4) > 0.35


def test_deterministic(tmp_path):
    a, b = tmp_path / "a.msh", tmp_path / "b.msh"
    for out in (a, b):
        assert run_meshes("cantilever", "--elements-across", 3, "-o", out).returncode == 0
    assert a.read_bytes() == b.read_bytes()


def test_mesh_independent_of_unit(tmp_path):
    """A 10 um fibre in metres meshes exactly like the same fibre with d = 1, scaled."""
    one, metres = tmp_path / "one.msh", tmp_path / "m.msh"
    assert run_meshes("cantilever", "--d", 1, "--length", 10, "--elements-across", 3, "-o", one).returncode == 0
    assert run_meshes("cantilever", "--d", 1e-5, "--length", 1e-4, "--elements-across", 3, "-o", metres).returncode == 0
    _, xyz1, groups1 = read_mesh(one)
    _, xyzm, groupsm = read_mesh(metres)
    assert len(groups1[(3, 1)]) == len(groupsm[(3, 1)])
    assert xyz1.keys() == xyzm.keys()
    assert max(np.abs(xyz1[i] * 1e-5 - xyzm[i]).max() for i in xyz1) < 1e-15


@pytest.mark.parametrize("args, message", [
    (["stack", "--d", 2, "--s", 1, "--layers", 2, "--arrangement", "inline", "--elements-across", 4],
     "need s >= d"),
    (["cantilever", "--elements-across", 0], "must be >= 1"),
    (["cantilever", "--elements-across", 4, "--mesher", "swept", "--layer-ratio", 0], "--layer-ratio 0.0 must be"),
    (["fibre", "--d", 1, "--length", -1, "--elements-across", 4], "--length = -1.0 must be positive"),
    (["fibre", "--d", 1, "--length", 3, "--axis", 0, 0, 0, "--elements-across", 4], "zero length"),
    (["sphere", "--diameter", 1], "element size missing"),
    (["sphere", "--diameter", 1, "--lfea", 2, "--dx", 1], "exceeds the body size"),
    (["cube", "--elements-across", 4, "--lfea", 2, "--dx", 0.1], "not both"),
    (["column", "--d", 2, "--s", 1, "--layers", 2, "--arrangement", "staggered"], "need s >= d"),
    (["column", "--d", 1, "--s", 2, "--layers", 0, "--arrangement", "inline"], "must be >= 1"),
    (["sphere", "--diameter", 1, "--centres", 0, 0, 0, 0.5, 0, 0, "--elements-across", 4], "overlap"),
    (["sphere", "--diameter", 1, "--centres", 0, 0, 0, 1, "--elements-across", 4], "X Y Z triples"),
    (["sphere", "--diameter", 1, "--centre", 0, 0, 0, "--centres", 2, 0, 0, "--elements-across", 4], "not both"),
    (["sphere", "--diameter", 1, "--elements-across", 4, "--refine-size", 0.1], "needs at least one --refine-at"),
    (["sphere", "--diameter", 1, "--elements-across", 4, "--refine-at", 0, 0, 0.5], "needs --refine-size"),
    (["sphere", "--diameter", 1, "--elements-across", 4, "--refine-at", 0, 0, 0.5, "--refine-size", 0.3],
     "below the global element size"),
])
def test_bad_arguments_fail_clearly(tmp_path, args, message):
    out = tmp_path / "x.msh"
    r = run_meshes(*args, "-o", out)
    assert r.returncode != 0
    assert message in r.stderr, r.stderr
    assert not out.exists()
