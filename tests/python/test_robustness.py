"""Bad input and faults end a run on every rank with a message and summary.json `failed`, never a hang
(issue 16): a degenerate or tangled mesh, an unwritable output directory, ..."""

import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

import numpy as np
import pytest

from conftest import ROOT

CUBE = os.path.join(ROOT, "meshes", "cube.msh")


def read_msh41(path):
    """Lines of an ASCII MSH 4.1 file, node coordinates by tag (with their line numbers) and the tets."""
    lines = open(path).read().split("\n")
    nodes, tets = {}, []
    i = lines.index("$Nodes") + 1
    nblocks = int(lines[i].split()[0])
    i += 1
    for _ in range(nblocks):
        n = int(lines[i].split()[3])
        tags = [int(t) for t in lines[i + 1:i + 1 + n]]
        for k, t in enumerate(tags):
            line = i + 1 + n + k
            nodes[t] = (line, np.array([float(v) for v in lines[line].split()[:3]]))
        i += 1 + 2 * n
    i = lines.index("$Elements") + 1
    nblocks = int(lines[i].split()[0])
    i += 1
    for _ in range(nblocks):
        _, _, etype, n = (int(v) for v in lines[i].split())
        for k in range(n):
            if etype == 4:
                tets.append((i + 1 + k, [int(v) for v in lines[i + 1 + k].split()[1:5]]))
        i += 1 + n
    return lines, nodes, tets


def signed_volume(x):
    return np.dot(x[1] - x[0], np.cross(x[2] - x[0], x[3] - x[0])) / 6.0


def degenerate_cube(path):
    """cube.msh with one node of its first tetrahedron repeated (the tet collapses to a triangle)."""
    lines, _, tets = read_msh41(CUBE)
    line, nd = tets[0]
    tag = lines[line].split()[0]
    lines[line] = f"{tag} {nd[0]} {nd[0]} {nd[2]} {nd[3]}"
    open(path, "w").write("\n".join(lines))


def tangled_cube(path):
    """cube.msh with one interior node reflected through the opposite face of a tet that holds it:
    that tet turns inside out and overlaps its neighbours. Returns the number of inverted tets."""
    lines, nodes, tets = read_msh41(CUBE)
    inner = [t for t, (_, x) in nodes.items() if np.all(x > 0.05) and np.all(x < 0.95)]
    node = inner[0]
    tet = next(nd for _, nd in tets if node in nd)
    face = [nodes[t][1] for t in tet if t != node]
    normal = np.cross(face[1] - face[0], face[2] - face[0])
    normal /= np.linalg.norm(normal)
    line, x = nodes[node]
    moved = x - 2.0 * np.dot(x - face[0], normal) * normal
    lines[line] = " ".join(repr(float(v)) for v in moved)
    open(path, "w").write("\n".join(lines))
    sign = lambda nd, at: np.sign(signed_volume([at if t == node else nodes[t][1] for t in nd]))
    return sum(1 for _, nd in tets if node in nd and sign(nd, moved) != sign(nd, x))


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def test_degenerate_tet_fails_on_every_rank(run_lbfe, tmp_path):
    # Was: the rank holding the bad cell raised alone, the other waited in the next collective call.
    degenerate_cube(tmp_path / "degen.msh")
    p = run_lbfe("-scene", "patch", "-mesh", "degen.msh", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert "1 tetrahedron with a repeated node" in p.stdout and "#1 (3 distinct nodes" in p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and "repeated node" in s["error"]


def test_tangled_mesh_is_refused_with_numbers(run_lbfe, tmp_path):
    # Was: the patch test "completed" with a strain error of order 1.
    inverted = tangled_cube(tmp_path / "tangled.msh")
    assert inverted >= 1
    p = run_lbfe("-scene", "patch", "-mesh", "tangled.msh", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert f"{inverted} tetra" in p.stdout and "inverted" in p.stdout and "volume -" in p.stdout, p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and "tangled" in s["error"]


def test_the_committed_cube_passes_the_mesh_checks(run_lbfe, tmp_path):
    p = run_lbfe("-scene", "patch", "-mesh", CUBE, "-output", "out", timeout=60)
    assert p.returncode == 0, p.stdout
    assert summary(tmp_path / "out")["figures"]["max_strain_error"] < 1e-9


def _as_nobody():
    """The command prefix that runs as user nobody, or None (not root, or no setpriv)."""
    setpriv = shutil.which("setpriv")
    if os.geteuid() != 0 or setpriv is None:
        return None
    return [setpriv, "--reuid=nobody", "--regid=nogroup", "--clear-groups"]


@pytest.mark.parametrize("existing", [False, True])
def test_unwritable_output_directory_fails_on_two_ranks(lbfe_exe, existing):
    prefix = _as_nobody()
    if prefix is None:
        pytest.skip("needs root and setpriv to run lbfe as a user that cannot write the directory")
    work = tempfile.mkdtemp(prefix="lbfe-ro-", dir="/tmp")
    try:
        os.chmod(work, 0o755)  # nobody may enter it, not write in it
        out = os.path.join(work, "out")
        if existing:
            os.mkdir(out, 0o755)
        cmd = prefix + ["env", "HOME=" + work, "mpiexec", "--oversubscribe", "-n", "2", lbfe_exe,
                        "-scene", "poiseuille", "-n", "8", "-output", out]
        p = subprocess.run(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        assert p.returncode != 0
        expected = "is not writable" if existing else "Cannot create output directory"
        assert expected in p.stdout and "Choose another -output" in p.stdout, p.stdout
    finally:
        shutil.rmtree(work, ignore_errors=True)


QUICK = ["-scene", "poiseuille", "-n", "8"]


def test_overflowing_integer_option_is_refused_and_recorded(run_lbfe, tmp_path):
    # Was: 4294967496 = 2^32 + 200 silently ran 200 steps. The directory holds a completed run
    # first: the refused rerun must not leave its "completed" there.
    assert run_lbfe(*QUICK, "-output", "out").returncode == 0
    p = run_lbfe(*QUICK, "-lbm_max_steps", "4294967496", "-output", "out")
    assert p.returncode != 0
    assert "-lbm_max_steps = 4294967496 does not fit a 32-bit integer" in p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and "4294967496" in s["error"]


def test_duplicated_option_warns_and_names_the_value_used(run_lbfe, tmp_path):
    p = run_lbfe("-scene", "poiseuille", "-n", "8", "-n", "10", "-output", "out")
    assert p.returncode == 0, p.stdout
    assert "warning: -n is given 2 times (8, 10); the last, 10, is used" in p.stdout
    s = summary(tmp_path / "out")
    assert s["options"]["n"] == 10 and s["warnings"] == ["-n is given 2 times (8, 10); the last, 10, is used"]


def test_lattice_too_large_for_the_machine_is_refused_on_two_ranks(run_lbfe, tmp_path):
    # Was: std::length_error in the geometry's node index, summary.json left "running".
    p = run_lbfe("-scene", "sphere-array", "-diameter_lu", "1e9", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert "lattice (-diameter_lu) needs" in p.stdout and "GiB, this machine has" in p.stdout, p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and "needs" in s["error"] and "GiB" in s["error"]


def test_value_the_scene_changes_is_reported_given_and_used(run_lbfe, tmp_path):
    # fibre-cell rounds the spacing to whole nodes, which moves the porosity.
    p = run_lbfe("-scene", "fibre-cell", "-porosity", "0.7", "-diameter_lu", "8", "-flow", "none", "-output", "out")
    assert p.returncode == 0, p.stdout
    s = summary(tmp_path / "out")
    adj = s["adjusted"]["porosity"]
    assert adj["given"] == 0.7
    assert adj["used"] == pytest.approx(s["figures"]["porosity_exact"], rel=1e-12)
    assert adj["used"] != 0.7
    assert f"-porosity given 0.7, used {adj['used']:.6g}" in p.stdout


def test_time_series_rank_zero_cannot_open_fails_on_every_rank(run_lbfe, tmp_path):
    # Rank 0 alone opens the csv; its error left rank 1 in the next collective call (a hang).
    (tmp_path / "out" / "oscillator.csv").mkdir(parents=True)
    p = run_lbfe("-scene", "oscillator", "-elements_across", "2", "-output", "out", np=2, timeout=90)
    assert p.returncode != 0
    assert "Cannot write time series" in p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and "oscillator.csv" in s["error"]


def test_rerun_removes_the_previous_runs_fields_and_says_which(run_lbfe, tmp_path):
    assert run_lbfe("-scene", "poiseuille", "-n", "8", "-output", "out").returncode == 0
    old = sorted(f for f in os.listdir(tmp_path / "out") if f.endswith((".h5", ".xmf")))
    assert old
    (tmp_path / "out" / "cube.msh").write_text("an input the user keeps here")
    p = run_lbfe("-scene", "poiseuille", "-n", "10", "-output", "out")
    assert p.returncode == 0, p.stdout
    assert f"removed {len(old)} output file(s) of the previous run" in p.stdout and old[0] in p.stdout
    left = os.listdir(tmp_path / "out")
    assert not [f for f in left if "_n8" in f]  # nothing of the n = 8 run beside the n = 10 fields
    assert [f for f in left if "_n10" in f] and "cube.msh" in left
    assert summary(tmp_path / "out")["removed_previous_outputs"] == old


def test_a_directory_without_an_lbfe_summary_is_not_cleaned(run_lbfe, tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "data.csv").write_text("1,2\n")
    assert run_lbfe("-scene", "poiseuille", "-n", "8", "-output", "out").returncode == 0
    assert (tmp_path / "out" / "data.csv").exists()


def _report(*args):
    return subprocess.run([sys.executable, "-m", "lbfe.report", *map(str, args)], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, env=dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python")))


def test_report_on_a_missing_directory_is_one_line(tmp_path):
    p = _report(tmp_path / "nosuch")
    assert p.returncode == 1 and p.stdout == ""
    assert p.stderr.strip().count("\n") == 0 and "no such directory" in p.stderr
    (tmp_path / "empty").mkdir()
    p = _report(tmp_path / "empty")
    assert p.returncode == 1 and "summary.json: not found" in p.stderr and "Traceback" not in p.stderr


def test_report_tells_a_stale_running_from_a_live_one(run_lbfe, tmp_path):
    from lbfe.report import STALE_AFTER_S, running_state
    from lbfe.summary import load_summary

    assert run_lbfe("-scene", "poiseuille", "-n", "8", "-output", "out").returncode == 0
    path = tmp_path / "out" / "summary.json"
    data = json.loads(path.read_text())
    assert data["process"]["pid"] > 0
    # As if killed -9 while running: the process it names is gone.
    data["status"] = "running"
    path.write_text(json.dumps(data))
    s = load_summary(str(tmp_path / "out"))
    assert running_state(s, host=data["process"]["host"]).startswith("stale: its process")
    assert "stale" in _report(tmp_path / "out").stdout
    # A live process (this one) on this host.
    data["process"]["pid"] = os.getpid()
    path.write_text(json.dumps(data))
    s = load_summary(str(tmp_path / "out"))
    assert running_state(s, host=data["process"]["host"]).startswith("live")
    # Another host: only the age of the last update tells.
    now = os.path.getmtime(path)
    assert running_state(s, now=now + 10, host="elsewhere").startswith("running? last update 10 s ago")
    assert running_state(s, now=now + 2 * STALE_AFTER_S, host="elsewhere").startswith("probably stale")


def test_mesh_of_another_size_than_the_options_is_refused(run_lbfe, tmp_path):
    # Was: meshes/cantilever_n4.msh (L = 10) under the default -length 0.01 "completed" (error 99.9%).
    mesh = os.path.join(ROOT, "meshes", "cantilever_n4.msh")
    p = run_lbfe("-scene", "cantilever", "-mesh", mesh, "-output", "out", timeout=120)
    assert p.returncode != 0
    assert "does not have the size of the scene's geometry (-length along x): it spans x 10 (expected 0.01)" in p.stdout
    assert summary(tmp_path / "out")["status"] == "failed"
    p = run_lbfe("-scene", "cantilever", "-mesh", mesh, "-length", "10", "-diameter", "1", "-output", "ok", timeout=120)
    assert p.returncode == 0, p.stdout


def _edit_cube(path, edit):
    """cube.msh with edit(lines, nodes, tets) applied, written to path."""
    lines, nodes, tets = read_msh41(CUBE)
    edit(lines, nodes, tets)
    open(path, "w").write("\n".join(lines))


def _bad_coordinate(lines, nodes, tets):
    line, _ = next(iter(nodes.values()))
    lines[line] = "0.1 abc 0.3"


def _missing_node(lines, nodes, tets):
    line, nd = tets[0]
    lines[line] = f"{lines[line].split()[0]} {nd[0]} 999999 {nd[2]} {nd[3]}"


@pytest.mark.parametrize("edit, message", [
    (_bad_coordinate, "node coordinates are not three finite numbers ('0.1 abc 0.3')"),
    (_missing_node, "names node 999999, which the $Nodes section does not define"),
])
def test_malformed_msh_fails_on_two_ranks(run_lbfe, tmp_path, edit, message):
    # Was: PETSc's reader raised the bad coordinate on rank 0 alone (rank 1 hung), and crashed
    # (SEGV, summary.json "running") on the missing node.
    _edit_cube(tmp_path / "bad.msh", edit)
    p = run_lbfe("-scene", "patch", "-mesh", "bad.msh", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert message in p.stdout and "bad.msh' line " in p.stdout, p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and message in s["error"]


@pytest.mark.parametrize("scene", [
    # the geometry's whole-lattice node index (was: std::bad_alloc)
    ["-scene", "fibre-cell", "-diameter_lu", "20000"],
    # the fluid lattice itself, made by LatticeFluid::Setup for every scene
    ["-scene", "bench-lbm", "-n", "5000"],
])
def test_lattice_too_large_is_refused_in_every_scene(run_lbfe, tmp_path, scene):
    p = run_lbfe(*scene, "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert "lattice" in p.stdout and "GiB, this machine has" in p.stdout and "use fewer lattice nodes" in p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and " needs " in s["error"] and "GiB available" in s["error"]


def test_hertz_mesh_of_another_diameter_is_refused(run_lbfe, tmp_path):
    # A sphere of d = 2 cm under the default -diameter 0.01: Hertz's law of the wrong sphere.
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    subprocess.run([sys.executable, "-m", "lbfe.meshes", "sphere", "--diameter", "0.02", "--elements-across", "4",
                    "--cut", "x", "--cut", "y", "--cut", "z", "--centres", "0", "0", "0", "-o",
                    str(tmp_path / "d2.msh")], env=env, check=True, stdout=subprocess.PIPE)
    p = run_lbfe("-scene", "hertz", "-mesh", "d2.msh", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert ("does not have the size of the scene's geometry (-diameter, -geometry): it spans x 0.01 "
            "(expected 0.005)") in p.stdout, p.stdout
    assert summary(tmp_path / "out")["status"] == "failed"


def test_patch_on_a_cube_of_another_size_warns_and_completes(run_lbfe, tmp_path):
    # The patch test holds on any cube (its figures are relative): warned about, not refused.
    def double(lines, nodes, tets):
        for line, x in nodes.values():
            lines[line] = " ".join(repr(float(2 * v)) for v in x)
    _edit_cube(tmp_path / "cube2.msh", double)
    p = run_lbfe("-scene", "patch", "-mesh", "cube2.msh", "-output", "out", timeout=60)
    assert p.returncode == 0, p.stdout
    assert "warning: mesh file 'cube2.msh' does not have the size of the scene's geometry (the unit cube)" in p.stdout
    assert summary(tmp_path / "out")["figures"]["max_strain_error"] < 1e-9


@pytest.mark.parametrize("scene, index", [
    (["-scene", "poiseuille", "-n", "8"], "poiseuille_n8.xmf"),  # lattice fields
    (["-scene", "oscillator", "-elements_across", "2", "-periods", "0.2"], "oscillator.xmf"),  # mesh fields
])
def test_field_file_rank_zero_cannot_write_fails_on_every_rank(run_lbfe, tmp_path, scene, index):
    # Rank 0 alone renames the field file and rewrites its index: a directory in the way left
    # rank 1 in the barrier after it (a hang, summary.json "running").
    (tmp_path / "out" / index / "keep").mkdir(parents=True)
    p = run_lbfe(*scene, "-output", "out", np=2, timeout=90)
    assert p.returncode != 0
    assert f"to 'out/{index}': Is a directory. Move what is in the way, or choose another -output" in p.stdout
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and index in s["error"]


def test_output_path_with_quotes_runs_no_shell_command(run_lbfe, tmp_path):
    # Was: mesh generation through system() ran `touch INJECTED` from this -output.
    out = "o';touch INJECTED;'"
    p = run_lbfe("-scene", "patch", "-elements_across", "2", "-output", out, timeout=120)
    assert p.returncode == 0, p.stdout
    assert not (tmp_path / "INJECTED").exists() and not list(tmp_path.rglob("INJECTED"))
    assert (tmp_path / out / "cube.msh").exists() and summary(tmp_path / out)["status"] == "completed"


def test_mesh_without_the_scenes_groups_fails_on_two_ranks(run_lbfe, tmp_path):
    # The groups are counted over the ranks (rank 0 holds the whole mesh as read): no rank is left
    # behind; the message lists what the file has.
    mesh = os.path.join(ROOT, "meshes", "cantilever_n4.msh")
    p = run_lbfe("-scene", "patch", "-mesh", mesh, "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    s = summary(tmp_path / "out")
    assert s["status"] == "failed"
    assert "lacks the physical group(s) face_x0 (2-D tag 21)" in s["error"] and "2-D tags {101, 102, 1001}" in s["error"]


@pytest.mark.parametrize("scene", [["sphere-array"], ["cylinder-array"], ["fibre-cell"], ["fibre-in-flow"],
                                   ["lubrication"], ["lubrication", "-geometry", "sphere-sphere"]])
def test_lattice_size_beyond_an_index_is_refused(run_lbfe, tmp_path, scene):
    # Was: the side wrapped to a negative integer (sphere-array: "solid fraction c = -0.5 out of range").
    p = run_lbfe("-scene", *scene, "-diameter_lu", "1e10", "-output", "out", timeout=60)
    assert p.returncode != 0
    s = summary(tmp_path / "out")
    assert s["status"] == "failed"
    assert "nodes along an axis: more than a lattice index holds (2147483647); lower -diameter_lu" in s["error"]


_TO_BINARY = """import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
gmsh.option.setNumber("Mesh.MshFileVersion", float(sys.argv[3]))
gmsh.option.setNumber("Mesh.Binary", 1)
gmsh.write(sys.argv[2])
gmsh.finalize()
"""


def _binary_cube(path, version):
    """cube.msh as gmsh writes it in binary MSH `version`; its bytes."""
    subprocess.run([sys.executable, "-c", _TO_BINARY, CUBE, str(path), version], check=True)
    return open(path, "rb").read()


def _first_tet_node(data, version):
    """The byte offset of the second node of the first tetrahedron in a binary MSH file, and its size."""
    nodes = {1: 2, 2: 3, 4: 4, 15: 1}  # the element types gmsh writes for cube.msh
    i = data.index(b"$Elements\n") + len(b"$Elements\n")
    if version == "4.1":  # size_t header (blocks, elements, min, max); blocks (dim, entity, type, count)
        i += 32
        while True:
            _, _, etype, n = struct.unpack_from("<3iQ", data, i)
            i += 20
            if etype == 4:
                return i + 16, "<Q"
            i += n * (1 + nodes[etype]) * 8
    i = data.index(b"\n", i) + 1  # 2.2: the count line; blocks of int (type, count, tags)
    while True:
        etype, n, ntags = struct.unpack_from("<3i", data, i)
        i += 12
        if etype == 4:
            return i + 4 * (2 + ntags), "<i"
        i += n * (1 + ntags + nodes[etype]) * 4


@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_binary_mesh_is_checked_before_petsc_reads_it(run_lbfe, tmp_path, version):
    # What the check passes, PETSc reads: the binary cube runs the patch test.
    data = _binary_cube(tmp_path / "cube.msh", version)
    p = run_lbfe("-scene", "patch", "-mesh", "cube.msh", "-output", "ok", np=2, timeout=60)
    assert p.returncode == 0, p.stdout
    assert summary(tmp_path / "ok")["figures"]["max_strain_error"] < 1e-9
    # Was: PETSc's reader indexed its node map with the missing tag (a crash, summary.json "running").
    at, fmt = _first_tet_node(data, version)
    bad = bytearray(data)
    struct.pack_into(fmt, bad, at, 999999)
    (tmp_path / "badnode.msh").write_bytes(bytes(bad))
    cases = {"badnode.msh": "names node 999999, which the $Nodes section does not define"}
    (tmp_path / "cut.msh").write_bytes(data[: len(data) // 2])
    (tmp_path / "noend.msh").write_bytes(data.replace(b"$EndElements\n", b""))
    cases.update({"cut.msh": "is truncated", "noend.msh": "is truncated"})
    for name, message in cases.items():
        p = run_lbfe("-scene", "patch", "-mesh", name, "-output", name + ".out", np=2, timeout=60)
        assert p.returncode != 0
        assert message in p.stdout and f"{name}'" in p.stdout, p.stdout
        s = summary(tmp_path / (name + ".out"))
        assert s["status"] == "failed" and message in s["error"], name


def test_ascii_mesh_without_its_end_of_elements_fails_on_two_ranks(run_lbfe, tmp_path):
    (tmp_path / "noend.msh").write_text(open(CUBE).read().replace("$EndElements\n", ""))
    p = run_lbfe("-scene", "patch", "-mesh", "noend.msh", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert "mesh file 'noend.msh' is truncated" in p.stdout, p.stdout
    assert summary(tmp_path / "out")["status"] == "failed"


# The column of test_checkpoint_compression.py with its pre-runs' results given, 5 FE steps: the
# saturated run starts at once, with the explicit FE step (-fe_integrator auto).
QUICK_COLUMN = ["-scene", "compression", "-layers", "2", "-run_time", "0.01", "-preload", "0", "-permeability",
                "0.053", "-static_modulus", "0.027"]


def test_implicit_contact_options_with_the_explicit_step_are_reported(run_lbfe, tmp_path):
    p = run_lbfe(*QUICK_COLUMN, "-contact_predictor", "false", "-contact_tangent_scale", "8", "-output", "out",
                 timeout=120)
    assert p.returncode == 0, p.stdout[-3000:]
    s = summary(tmp_path / "out")
    assert s["derived"]["fe_integrator"] == "explicit"
    predictor = "-contact_predictor false given -> used: ignored with the explicit step, use -fe_integrator implicit"
    scale = ("-contact_tangent_scale 8.0 given -> used: ignored with the explicit step (the dry relaxation's "
             "contact uses it), use -fe_integrator implicit")
    assert "lbfe: warning: " + predictor in p.stdout
    assert predictor in s["warnings"] and scale in s["warnings"]
    assert not [w for w in s["warnings"] if "-contact_implicit" in w or "-contact_tangent_interval" in w]


def test_petsc_reader_failure_on_rank_zero_aborts_recorded(run_lbfe, tmp_path):
    # A boundary triangle whose nodes are no face of any tetrahedron passes the file check (it reads
    # no topology); PETSc's reader raises it on rank 0 alone, inside its collective calls. Was: a
    # hang. Now rank 0 records the error in summary.json and aborts the job.
    lines, nodes, tets = read_msh41(CUBE)
    i = lines.index("$Elements") + 2
    while int(lines[i].split()[2]) != 2:  # to the first triangle block
        i += 1 + int(lines[i].split()[3])
    tag, a, b, _ = lines[i + 1].split()
    around_a = {t for _, nd in tets if int(a) in nd for t in nd}
    far = next(t for t in nodes if t not in around_a)  # so no tetrahedron has a, b and far
    lines[i + 1] = f"{tag} {a} {b} {far}"
    (tmp_path / "facet.msh").write_text("\n".join(lines))
    p = run_lbfe("-scene", "patch", "-mesh", "facet.msh", "-output", "out", np=2, timeout=60)
    assert p.returncode != 0
    assert "Could not determine Plex facet" in p.stdout and "aborting all 2 ranks" in p.stdout, p.stdout[-3000:]
    s = summary(tmp_path / "out")
    assert s["status"] == "failed" and "PETSc's gmsh reader failed on mesh file 'facet.msh'" in s["error"]
