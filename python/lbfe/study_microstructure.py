"""The micro-structure study (issue 12): porosity, permeability and modulus of inline and staggered stacks.

For each arrangement and porosity it runs

  fibre-cell -flow through / -flow inplane      K/d^2 of the stack's periodic unit cell (rigid fibres)
  compression -fluid none                       the dry static modulus E_static/E_f: the tangent of the
                                                scene's load increment about its preload (minutes)
  compression                                   the saturated column: E_b/E_f fitted, E_avg/E_f (-compression full)

skips the runs whose summary.json says completed with the same options, and writes into the study
directory: microstructure.csv, microstructure.md (the table, the power-law fits) and PNG plots
(permeability, modulus, permeability against modulus), with the comparisons of docs/microstructure.md:
Gebart, Drummond-Tahir and Tomadakis-Robertson (lbfe.permeability_models), the analytical modulus
(lbfe.stack_modulus) and a power law E = k (1 - n)^m fitted to each arrangement (Toll's planar mats: 5).

    python3 -m lbfe.study_microstructure -dir study/micro                        # dry moduli + K, locally
    python3 -m lbfe.study_microstructure -dir study/micro -compression full -porosities 0.6,0.7
    python3 -m lbfe.study_microstructure -dir study/wet -compression full -flows '' -dry_study study/micro \
        -wet_modulus_ratio 0.045                                                 # each column's -compressibility
    python3 -m lbfe.study_microstructure -dir study/pair -diameters 6,12 -porosities 0.6073 -elements_across 3
    python3 -m lbfe.study_microstructure -dir study/micro -dry-run               # print the runs' commands
    python3 -m lbfe.study_microstructure -dir study/micro -submit slurm -time 02:00:00
    python3 -m lbfe.study microstructure ...                                     # the same, via lbfe.study

The binary: -lbfe PATH, else $LBFE, $LBFE_EXE, the checkout's build/lbfe, lbfe on PATH.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import permeability_models as pm
from . import stack_modulus as sm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
ARRANGEMENTS = ("inline", "staggered")
DEFAULT_POROSITIES = (0.45, 0.53, 0.61, 0.69, 0.77, 0.85)
# d = 9 lu is the smallest whole diameter that puts every default porosity within 0.01 of a
# whole-node spacing (compression refuses more: at d = 8, n = 0.45 and 0.53 are; 9, 12, 14, 16, 17,
# 18 give all six); see spacing_for() and check_porosities().
DEFAULT_DIAMETER = 9.0
TOLL_PLANAR_EXPONENT = 5.0
FIBRE_CELL_OPTIONS = "-lbm_boundary interpolated"
CONTACT_AMPLITUDE_DEFAULT = 0.5  # compression's -contact_amplitude default
SCENE_L_FEA = 2.0  # compression's element size (-coupling_l_fea default), lattice units
SCENE_SC, SCENE_SIGMA = 0.025, 0.005  # its -contact_sc, -contact_sigma defaults, in units of the element size
# The dry relaxation's step limit (compression's -dry_max_steps; by default 20000 steps of the implicit
# relaxation the study uses, 200000 of the explicit one) for the sparse stacks: at d = 9 lu the
# staggered n = 0.85 column (s/d = 5.2, long soft spans, slow lowest mode) did not come to rest within
# 20000 steps; the driver gives the points from this porosity up a larger budget.
DRY_MAX_STEPS_HIGH, HIGH_POROSITY = 60000, 0.8
# The largest analytical strain (lbfe.stack_modulus, secant, under sigma_p + sigma0) a point may reach at
# the study's stress: a point whose stack would strain more gets its preload and increment scaled down
# together (point_stress). The simulated stacks are 1.3-1.8 times stiffer than the analytical model at
# d = 9 lu, so 0.06 keeps their strain inside compression's small-strain limit 0.05; it leaves every
# point up to n = 0.77 at the study's stress (analytical strains 0.010-0.053) and scales the two n = 0.85
# stacks (0.061 inline, 0.185 staggered: the staggered one strained 0.102 in the scene and was refused).
STRAIN_TARGET = 0.06
CSV_NAME, TABLE_NAME = "microstructure.csv", "microstructure.md"
# user_options keys that are not the study's own (job scripts add them).
IGNORED_USER_OPTIONS = {"output", "options_file", "checkpoint_dir", "checkpoint_interval", "restart"}
RUN_KINDS = ("through", "inplane", "dry", "wet")


class StudyError(RuntimeError):
    """The study cannot go on; the message says what to change."""


# --- geometry ----------------------------------------------------------------------------------------

def spacing_for(porosity: float, d: float) -> float:
    """The scenes' in-layer spacing: pi d/(4 (1 - n)) rounded half away from zero, at least ceil(d)."""
    s_exact = math.pi * d / (4.0 * (1.0 - porosity))
    return max(math.floor(s_exact + 0.5), math.ceil(d))


def rounded_porosity(porosity: float, d: float) -> float:
    """The stack's porosity 1 - pi d/(4 s) with the whole-node spacing."""
    return 1.0 - math.pi * d / (4.0 * spacing_for(porosity, d))


def check_porosities(porosities: Sequence[float], d: float, tol: float = 0.01) -> None:
    """Refuses (as compression would) a porosity the whole-node spacing moves by more than tol."""
    bad = [(n, rounded_porosity(n, d)) for n in porosities if abs(rounded_porosity(n, d) - n) > tol]
    if bad:
        ok = [dd for dd in range(math.ceil(d), math.ceil(d) + 33)
              if all(abs(rounded_porosity(n, dd) - n) <= tol for n in porosities)]
        text = ", ".join(f"{n:g} (-> {r:.4f})" for n, r in bad)
        raise StudyError(f"-diameter_lu {d:g} cannot give porosities {text}: the spacing rounds to whole nodes; "
                         f"use -diameter_lu {ok[0] if ok else 'larger'} (the whole diameters from it up that give all: "
                         f"{', '.join(map(str, ok[:6])) or 'none within 32 of it'})")


# --- the runs ----------------------------------------------------------------------------------------

@dataclass
class Run:
    """One lbfe run of the study: its name (= its directory under DIR/runs) and options."""

    name: str
    kind: str  # through, inplane, dry, wet
    arrangement: str
    porosity: float
    options: Dict[str, str] = field(default_factory=dict)
    diameter: float = DEFAULT_DIAMETER

    def args(self) -> List[str]:
        out = []
        for k, v in self.options.items():
            out += [f"-{k}", v]
        return out


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _extra(text: str) -> Dict[str, str]:
    """'-a 1 -b 2' -> {'a': '1', 'b': '2'} (every option takes a value here)."""
    words = shlex.split(text or "")
    if len(words) % 2 or any(not w.startswith("-") for w in words[::2]):
        raise StudyError(f"extra options '{text}': give pairs '-option value'")
    return {k[1:]: v for k, v in zip(words[::2], words[1::2])}


def contact_amplitude_for(porosity: float, d: float, d_ref: float, l_fea: float = None,
                          l_ref: float = None) -> float:
    """compression's -contact_amplitude (in units of one crossing's load sigma_p s^2 over one element's
    area l_fea^2) that keeps the repulsion amplitude A of diameter d_ref's run (element size l_ref) in
    lattice (physical) units at diameter d and element size l_fea: 0.5 (s_ref/l_ref)^2 / (s/l_fea)^2, 0.5
    being the scene's default."""
    l_fea = SCENE_L_FEA if l_fea is None else l_fea
    l_ref = SCENE_L_FEA if l_ref is None else l_ref
    ref = (spacing_for(porosity, d_ref) / l_ref) ** 2
    return CONTACT_AMPLITUDE_DEFAULT * ref / (spacing_for(porosity, d) / l_fea) ** 2


def element_size_for(d: float, a: argparse.Namespace) -> float:
    """The FE element size (lu): d / -elements_across, or the scene's l_fea = 2 lu."""
    return d / a.elements_across if a.elements_across else SCENE_L_FEA


def law_options(porosity: float, d: float, a: argparse.Namespace) -> Dict[str, str]:
    """The compression options that set the FE element size and the contact law in lattice units:
    s_c and sigma (-contact_sc_lu, -contact_sigma_lu; scaled by d/d_ref with -contact_lengths diameter)
    and the amplitude A of the first diameter's run at the scene's defaults, the same stress at every
    diameter and element size. Empty (the scene's defaults, whose lengths are in units of its element
    size) for a single diameter with none of these options given."""
    custom = (a.elements_across or a.contact_sc_lu is not None or a.contact_sigma_lu is not None
              or a.reference_diameter)
    if len(a.diameters) == 1 and not custom:
        return {}
    d_ref = a.reference_diameter or a.diameters[0]
    scale = d / d_ref if a.contact_lengths == "diameter" else 1.0
    l_fea = element_size_for(d, a)
    sc = (SCENE_SC * SCENE_L_FEA if a.contact_sc_lu is None else a.contact_sc_lu) * scale
    sigma = (SCENE_SIGMA * SCENE_L_FEA if a.contact_sigma_lu is None else a.contact_sigma_lu) * scale
    out = {"contact_amplitude": _fmt(contact_amplitude_for(porosity, d, d_ref, l_fea, SCENE_L_FEA))}
    if custom or scale != 1.0:
        out.update({"contact_sc": _fmt(sc / l_fea), "contact_sigma": _fmt(sigma / l_fea)})
    if a.elements_across:
        out["elements_across"] = _fmt(a.elements_across)  # the scene's element size d/N
    return out


def point_stress(arrangement: str, porosity: float, d: float, a: argparse.Namespace, nu: float = 0.3) -> tuple:
    """(sigma_p/E_f, sigma0/E_f) of one point: the study's -preload and -load, both scaled by one factor
    (to 3 significant digits, at most 1) where the analytical strain under their sum would pass
    -strain_target; unchanged with -strain_target 0."""
    total = a.preload + a.load
    if not a.strain_target or total <= 0:
        return a.preload, a.load
    d_over_s = d / spacing_for(porosity, d)
    if float(sm.strain(arrangement, d_over_s, nu, total)) <= a.strain_target:
        return a.preload, a.load
    f = float(f"{sm.stress_ratio_at_strain(arrangement, d_over_s, nu, a.strain_target) / total:.3g}")
    return float(_fmt(a.preload * f)), float(_fmt(a.load * f))


def plan_runs(a: argparse.Namespace) -> List[Run]:
    """The runs for the chosen arrangements, porosities, diameters and parts."""
    runs = []
    fc_extra, cp_extra = _extra(a.fibre_cell_options), _extra(a.compression_options)
    several = len(a.diameters) > 1
    for d in a.diameters:
        for n in a.porosities:
            for arr in a.arrangements:
                tag = f"{arr}_n{n:.3f}" + (f"_d{d:g}" if several else "")
                geo = {"arrangement": arr, "porosity": _fmt(n), "diameter_lu": _fmt(d)}
                for flow in a.flows:
                    opts = {"scene": "fibre-cell", **geo, "flow": flow, **fc_extra}
                    runs.append(Run(f"{tag}_{flow}", flow, arr, n, opts, d))
                preload, load = point_stress(arr, n, d, a)
                comp = {"scene": "compression", **geo, "layers": str(a.layers), "load": _fmt(load),
                        "preload": _fmt(preload)}
                comp.update(law_options(n, d, a))  # the same contact law in lattice units at every diameter
                comp.update(cp_extra)
                dry = {**comp, "fluid": "none"}
                if n >= HIGH_POROSITY and "dry_max_steps" not in cp_extra:
                    dry["dry_max_steps"] = str(DRY_MAX_STEPS_HIGH)
                if a.compression in ("dry", "both"):
                    runs.append(Run(f"{tag}_dry", "dry", arr, n, dry, d))
                if a.compression in ("full", "both"):
                    wet = dict(comp)
                    wet.update(_extra(getattr(a, f"wet_options_{arr}", "")))
                    runs.append(Run(f"{tag}_wet", "wet", arr, n, wet, d))
    return runs


def dry_counterpart(wet: Run, a: argparse.Namespace) -> Run:
    """The dry run of a saturated run's point: its options without the saturated-only extras."""
    opts = {k: v for k, v in wet.options.items() if k not in _extra(getattr(a, f"wet_options_{wet.arrangement}", ""))}
    opts["fluid"] = "none"
    if wet.porosity >= HIGH_POROSITY and "dry_max_steps" not in _extra(a.compression_options):
        opts["dry_max_steps"] = str(DRY_MAX_STEPS_HIGH)
    return Run(wet.name[:-len("_wet")] + "_dry", "dry", wet.arrangement, wet.porosity, opts, wet.diameter)


SCENE_COMPRESSIBILITY_MAX = 0.3  # compression's -compressibility upper bound


def scene_stack_estimate(arrangement: str, porosity: float, d: float, nu: float = 0.3) -> float:
    """compression's beam estimate of the stack modulus over E_f (CompressionScene::ChooseStiffness): staggered
    3 pi (d/s)^5 / (1 + (7 + 6 nu)(d/s)^2), inline d/(2s), with the whole-node spacing."""
    r = d / spacing_for(porosity, d)
    return 3 * math.pi * r ** 5 / (1 + (7 + 6 * nu) * r * r) if arrangement == "staggered" else 0.5 * r


def compressibility_for(arrangement: str, porosity: float, d: float, estatic: float, ratio: float) -> float:
    """The -compressibility that puts a saturated column's static modulus M = E_static at ratio x the fluid's
    bulk modulus rho c_s^2 (the scene sets E_f = compressibility rho c_s^2 / estimate, so M/(rho c_s^2) =
    compressibility E_static / estimate), to 3 digits and at most the scene's 0.3."""
    c = ratio * scene_stack_estimate(arrangement, porosity, d) / estatic
    return min(float(f"{c:.3g}"), SCENE_COMPRESSIBILITY_MAX)


def with_wet_modulus_ratio(run: Run, estatic: float, a: argparse.Namespace) -> Run:
    """-wet_modulus_ratio X: a saturated run given E_static, whose options do not set -compressibility, gets the
    one that puts its M/(rho c_s^2) at X (compressibility_for); unchanged with X = 0."""
    if not getattr(a, "wet_modulus_ratio", 0) or "compressibility" in run.options or not estatic > 0:
        return run
    c = compressibility_for(run.arrangement, run.porosity, run.diameter, estatic, a.wet_modulus_ratio)
    return Run(run.name, run.kind, run.arrangement, run.porosity, {**run.options, "compressibility": _fmt(c)},
               run.diameter)


def with_static_modulus(runs: Sequence[Run], study_dirs: Sequence[str], a: argparse.Namespace) -> List[Run]:
    """Each saturated run is given its point's dry E_static/E_f (-static_modulus) from a completed dry run
    with the same options in one of study_dirs (this study, -dry_study), so that it skips the loaded dry
    relaxation it would repeat (it still relaxes under the preload, its start). A saturated run whose dry
    run is not there is left out (it would repeat the dry run; -compression full runs it on its own)."""
    out = []
    for r in runs:
        if r.kind != "wet" or "static_modulus" in r.options:
            out.append(r)
            continue
        dry = dry_counterpart(r, a)
        for d in study_dirs:
            run_dir = os.path.join(d, "runs", dry.name)
            if is_done(dry, run_dir):
                e = _figure(read_summary(run_dir), "estatic_over_ef")
                out.append(with_wet_modulus_ratio(Run(r.name, r.kind, r.arrangement, r.porosity,
                                                      {**r.options, "static_modulus": _fmt(e)}, r.diameter), e, a))
                break
    return out


def read_summary(run_dir: str) -> Optional[dict]:
    try:
        with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def same_options(run: Run, s: Optional[dict]) -> bool:
    """summary.json s was written by a run with exactly this run's options as given."""
    given = {k: str(v) for k, v in (s or {}).get("user_options", {}).items() if k not in IGNORED_USER_OPTIONS}
    return bool(s) and given == run.options


def is_done(run: Run, run_dir: str) -> bool:
    """summary.json completed, with exactly this run's options as given."""
    s = read_summary(run_dir)
    return bool(s) and s.get("status") == "completed" and same_options(run, s)


def find_lbfe(path: Optional[str]) -> str:
    """-lbfe PATH, $LBFE, $LBFE_EXE, the checkout's build/lbfe, or lbfe on PATH."""
    for cand in (path, os.environ.get("LBFE"), os.environ.get("LBFE_EXE"), os.path.join(ROOT, "build", "lbfe"),
                 shutil.which("lbfe")):
        if cand and os.path.isfile(cand) and os.access(cand, os.X_OK):
            return os.path.abspath(cand)
    if path:
        raise StudyError(f"-lbfe {path}: no such executable")
    raise StudyError("no lbfe executable: give -lbfe PATH, set $LBFE, or build the checkout (build/lbfe)")


def command(run: Run, exe: str, run_dir: str, np_: int) -> List[str]:
    cmd = [exe, *run.args(), "-output", run_dir]
    if np_ > 1:
        cmd = ["mpiexec", "--oversubscribe", "-n", str(np_), *cmd]
    return cmd


CPU_NAME = "study_cpu_s.txt"  # written by run_local into each run directory


def _children_cpu() -> float:
    """User + system CPU seconds of the finished child processes (mpiexec's ranks included)."""
    import resource
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _cpu(run_dir: str) -> float:
    try:
        with open(os.path.join(run_dir, CPU_NAME)) as f:
            return float(f.read())
    except (OSError, ValueError):
        return math.nan


def run_local(runs: Sequence[Run], study_dir: str, exe: str, np_: int, timeout: Optional[float],
              log=print) -> Dict[str, float]:
    """Runs what is not done yet, one after another; returns the wall time of each run made."""
    walls = {}
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    env.setdefault("PYTHONPATH", os.path.join(ROOT, "python"))
    for i, run in enumerate(runs, 1):
        run_dir = os.path.join(study_dir, "runs", run.name)
        if is_done(run, run_dir):
            log(f"[{i}/{len(runs)}] {run.name}: done, skipped")
            continue
        os.makedirs(run_dir, exist_ok=True)
        cmd = command(run, exe, run_dir, np_)
        t0, cpu0 = time.time(), _children_cpu()
        with open(os.path.join(run_dir, "study.log"), "w") as out:
            try:
                rc = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, timeout=timeout).returncode
            except subprocess.TimeoutExpired:
                rc = "timeout"
        walls[run.name] = time.time() - t0
        with open(os.path.join(run_dir, CPU_NAME), "w") as f:  # the run's CPU seconds, all its ranks
            f.write(f"{_children_cpu() - cpu0:.3f}\n")
        s = read_summary(run_dir)
        status = s.get("status") if s else "no summary.json"
        log(f"[{i}/{len(runs)}] {run.name}: {status} (exit {rc}, {walls[run.name]:.1f} s)"
            + ("" if status == "completed" else f"; see {run_dir}/study.log"))
    return walls


def submit(runs: Sequence[Run], study_dir: str, exe: str, a: argparse.Namespace) -> dict:
    """One job array (lbfe.jobs.submit_array) of the runs not done yet; returns its description."""
    try:
        from . import jobs
    except ImportError as exc:  # pragma: no cover - jobs.py is part of the package
        raise StudyError("lbfe.jobs is missing: use -dry-run for the command lines") from exc
    todo = [r for r in runs if not is_done(r, os.path.join(study_dir, "runs", r.name))]
    if not todo:
        return {"job_id": None, "script": None, "outputs": []}
    sets = [{f"-{k}": v for k, v in r.options.items()} for r in todo]
    return jobs.submit_array(a.submit, sets, ntasks=a.np, time=a.time, output=os.path.join(study_dir, "runs"),
                             names=[r.name for r in todo], submit_job=not a.write_only, name="microstructure",
                             lbfe=exe)


# --- collecting the results --------------------------------------------------------------------------

def _figure(s: Optional[dict], key: str) -> float:
    if not s or s.get("status") != "completed":
        return math.nan
    v = s.get("figures", {}).get(key)
    return math.nan if v is None else float(v)


def run_state(s: Optional[dict]) -> str:
    """'completed', 'not run', 'running', 'not at rest' (the dry relaxation ran out of steps) or 'failed'."""
    if not s:
        return "not run"
    status = s.get("status", "failed")
    if status == "failed" and "did not come to rest" in str(s.get("error", "")):
        return "not at rest"
    return status


def _wall(s: Optional[dict]) -> float:
    if not s:
        return math.nan
    return float(s.get("timings_s", {}).get("wall", math.nan)) * int(s.get("mpi_ranks", 1))


def collect(runs: Sequence[Run], study_dir: str, a: argparse.Namespace, nu: float = 0.3) -> List[dict]:
    """One row per (arrangement, porosity): the runs' figures, the models, the analytical modulus."""
    by_point: Dict[tuple, Dict[str, Optional[dict]]] = {}
    cpu: Dict[tuple, Dict[str, float]] = {}
    for r in runs:  # only runs made with this plan's options count (a stale run's figures do not)
        run_dir = os.path.join(study_dir, "runs", r.name)
        s = read_summary(run_dir)  # kept when failed too (its state shows), figures only when completed
        by_point.setdefault((r.arrangement, r.porosity, r.diameter), {})[r.kind] = s if same_options(r, s) else None
        if same_options(r, s):
            cpu.setdefault((r.arrangement, r.porosity, r.diameter), {})[r.kind] = _cpu(run_dir)
    rows = []
    for (arr, n_target, d), s in by_point.items():
        spacing = spacing_for(n_target, d)
        n = 1.0 - math.pi * d / (4.0 * spacing)
        row = {"arrangement": arr, "porosity_target": n_target, "porosity": n, "s_over_d": spacing / d,
               "diameter_lu": d, "spacing_lu": spacing}
        preload, load = point_stress(arr, n_target, d, a)
        row["load"] = load
        row["k_through"] = _figure(s.get("through"), "permeability")
        row["k_inplane"] = _figure(s.get("inplane"), "permeability")
        for name, v in pm.through_plane_models(n).items():
            row[f"k_through_{name}"] = float(v)
        for name, v in pm.inplane_models(n).items():
            row[f"k_inplane_{name}"] = float(v)
        row["estatic_over_ef"] = _figure(s.get("dry"), "estatic_over_ef")
        if not math.isfinite(row["estatic_over_ef"]):  # a saturated run's own dry relaxation, without a dry run
            row["estatic_over_ef"] = _figure(s.get("wet"), "estatic_over_ef")
        row["static_strain"] = _figure(s.get("dry"), "static_strain")
        row["esecant_over_ef"] = _figure(s.get("dry"), "esecant_over_ef")
        row["static_exponent"] = _figure(s.get("dry"), "static_exponent")
        row["preload_strain"] = _figure(s.get("dry"), "preload_strain")
        row["dry_status"] = run_state(s.get("dry"))
        row["eb_over_ef"] = _figure(s.get("wet"), "eb_over_ef")
        row["eavg_over_ef"] = _figure(s.get("wet"), "eavg_over_ef")
        row["fit_rms_error"] = _figure(s.get("wet"), "fit_rms_error")
        row["k_over_d2_wet"] = _figure(s.get("wet"), "k_over_d2")
        row["preload"] = preload
        # The analytical modulus measured as the scene measures E_static: the increment about the preload.
        row["analytical"] = float(sm.increment_modulus(arr, d / spacing, nu, preload, load))
        row["analytical_secant"] = float(sm.modulus(arr, d / spacing, nu, preload + load, "secant"))
        row["analytical_tangent"] = float(sm.modulus(arr, d / spacing, nu, preload + 0.5 * load, "tangent"))
        row["analytical_strain"] = float(sm.strain(arr, d / spacing, nu, preload + load))
        row["bending_limit"] = float(sm.bending_modulus(d / spacing)) if arr == "staggered" else math.nan
        for kind in RUN_KINDS:
            row[f"cost_{kind}_s"] = _wall(s.get(kind))
        row["cpu_s"] = sum(v for v in cpu.get((arr, n_target, d), {}).values() if math.isfinite(v)) \
            if any(math.isfinite(v) for v in cpu.get((arr, n_target, d), {}).values()) else math.nan
        rows.append(row)
    rows.sort(key=lambda r: (r["diameter_lu"], r["arrangement"], r["porosity"]))
    return rows


def fit_power_law(porosity, modulus):
    """E = k (1 - n)^m by least squares in logs: (m, standard error of m, k); NaN with < 3 points."""
    phi = 1.0 - np.asarray(porosity, float)
    e = np.asarray(modulus, float)
    ok = np.isfinite(e) & (e > 0)
    if ok.sum() < 3:
        return math.nan, math.nan, math.nan
    x, y = np.log(phi[ok]), np.log(e[ok])
    coef, cov = np.polyfit(x, y, 1, cov="unscaled") if ok.sum() == 3 else np.polyfit(x, y, 1, cov=True)
    if ok.sum() == 3:  # 1 degree of freedom: scale the unscaled covariance by the residual variance
        res = y - np.polyval(coef, x)
        cov = cov * float(res @ res) / (ok.sum() - 2)
    return float(coef[0]), float(math.sqrt(cov[0][0])), float(math.exp(coef[1]))


AT_STUDY_STRESS = 0.95  # a point within 5 % of the study's preload counts as at its stress (power_laws)


def at_study_stress(rows: Sequence[dict]) -> List[dict]:
    """The rows at the study's stress: a tangent modulus depends on the preload (Hertz), so a point that
    -strain_target scaled down by more than 5 % is left out of the power-law fits."""
    top = max((r.get("preload", 0.0) for r in rows), default=0.0)
    return [r for r in rows if r.get("preload", 0.0) >= AT_STUDY_STRESS * top]


def power_laws(rows: Sequence[dict], key: str = "estatic_over_ef") -> Dict[str, tuple]:
    """E = k (1 - n)^m fitted per arrangement over the points at the study's stress (at_study_stress)."""
    out = {}
    rows = at_study_stress(rows)
    for arr in sorted({r["arrangement"] for r in rows}):
        sel = [r for r in rows if r["arrangement"] == arr]
        out[arr] = fit_power_law([r["porosity"] for r in sel], [r[key] for r in sel])
    return out


# --- outputs -----------------------------------------------------------------------------------------

def write_csv(rows: Sequence[dict], path: str) -> None:
    keys = list(rows[0].keys()) if rows else []
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def _g(v, fmt="{:.3g}"):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)


def _estatic(r: dict) -> str:
    """E_static/E_f, or why there is none (e.g. 'not at rest')."""
    if math.isfinite(r["estatic_over_ef"]):
        return _g(r["estatic_over_ef"])
    return "–" if r.get("dry_status") in (None, "completed") else r["dry_status"]


def _point_table(rows: Sequence[dict]) -> List[str]:
    lines = ["| arrangement | n | s/d | K_through/d² | Gebart sq. | T–R through | K_inplane/d² | T–R in-plane "
             "| σ_p/E_f | E_static/E_f | analytical | sim/analyt. | E_b/E_f | E_avg/E_f | cost (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = r["estatic_over_ef"] / r["analytical"]
        cost = sum(v for k, v in r.items() if k.startswith("cost_") and math.isfinite(v))
        lines.append(
            f"| {r['arrangement']} | {r['porosity']:.3f} | {r['s_over_d']:.3f} | {_g(r['k_through'])} "
            f"| {_g(r['k_through_gebart_square'])} | {_g(r['k_through_tomadakis_robertson'])} | {_g(r['k_inplane'])} "
            f"| {_g(r['k_inplane_tomadakis_robertson'])} | {_g(r['preload'])} | {_estatic(r)} | {_g(r['analytical'])} "
            f"| {_g(ratio, '{:.2f}')} | {_g(r['eb_over_ef'])} | {_g(r['eavg_over_ef'])} | {cost:.0f} |")
    return lines


def _fits(rows: Sequence[dict]) -> List[str]:
    lines = ["Power law E_static/E_f = k (1 - n)^m (least squares in logs, m ± its standard error; Toll's planar "
             "mats: m = 5), over the points at the study's stress:", ""]
    for arr, (m, dm, k) in power_laws(rows).items():
        same = [r for r in at_study_stress(rows)
                if r["arrangement"] == arr and math.isfinite(r["estatic_over_ef"])]  # the simulated points' n
        mm = power_laws(same, "analytical")[arr][0] if same else math.nan
        lines.append(f"- {arr}: m = {_g(m, '{:.2f}')} ± {_g(dm, '{:.2f}')} (k = {_g(k)}); the analytical "
                     f"modulus over the same porosities: m = {_g(mm, '{:.2f}')}")
    inl = {round(r["porosity"], 4): r for r in rows if r["arrangement"] == "inline"}
    pairs = [(r, inl[round(r["porosity"], 4)]) for r in rows
             if r["arrangement"] == "staggered" and round(r["porosity"], 4) in inl]
    if pairs:
        lines += ["", "Inline over staggered, E_static (simulated / analytical): " + ", ".join(
            f"n = {s['porosity']:.3f}: {_g(i['estatic_over_ef'] / s['estatic_over_ef'], '{:.2f}')} / "
            f"{i['analytical'] / s['analytical']:.2f}" for s, i in pairs)]
    return lines


def diameter_pairs(rows: Sequence[dict]) -> List[dict]:
    """For each (arrangement, porosity) run at two diameters d1 < d2: the relative differences
    (value at d2)/(value at d1) - 1 of E_static, E_b, E_avg and K through/in-plane."""
    by = {}
    for r in rows:
        by.setdefault((r["arrangement"], round(r["porosity"], 4)), []).append(r)
    out = []
    for (arr, n), sel in sorted(by.items()):
        if len(sel) < 2:
            continue
        r1, r2 = sorted(sel, key=lambda r: r["diameter_lu"])[:2]
        diff = {k: r2[k] / r1[k] - 1.0 for k in ("estatic_over_ef", "eb_over_ef", "eavg_over_ef", "k_through",
                                                 "k_inplane", "k_over_d2_wet")}
        out.append({"arrangement": arr, "porosity": r1["porosity"], "d1": r1["diameter_lu"],
                    "d2": r2["diameter_lu"], "r1": r1, "r2": r2, **{f"diff_{k}": v for k, v in diff.items()}})
    return out


def _pair_lines(rows: Sequence[dict]) -> List[str]:
    pairs = diameter_pairs(rows)
    if not pairs:
        return []
    lines = ["", "## Diameter independence (same lattice spacing, contact law and load in lattice units)", "",
             "| arrangement | n | d1 → d2 (lu) | E_static/E_f | Δ | E_b/E_f | Δ (5 %) | K_through/d² | Δ (3 %) "
             "| K_inplane/d² | Δ | K/d² pre-run | Δ |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def pct(v):
        return _g(100 * v, "{:+.1f} %")

    for p in pairs:
        r1, r2 = p["r1"], p["r2"]
        lines.append(
            f"| {p['arrangement']} | {p['porosity']:.4f} | {p['d1']:g} → {p['d2']:g} "
            f"| {_g(r1['estatic_over_ef'])} → {_g(r2['estatic_over_ef'])} | {pct(p['diff_estatic_over_ef'])} "
            f"| {_g(r1['eb_over_ef'])} → {_g(r2['eb_over_ef'])} | {pct(p['diff_eb_over_ef'])} "
            f"| {_g(r1['k_through'], '{:.4g}')} → {_g(r2['k_through'], '{:.4g}')} | {pct(p['diff_k_through'])} "
            f"| {_g(r1['k_inplane'], '{:.4g}')} → {_g(r2['k_inplane'], '{:.4g}')} | {pct(p['diff_k_inplane'])} "
            f"| {_g(r1['k_over_d2_wet'], '{:.4g}')} → {_g(r2['k_over_d2_wet'], '{:.4g}')} "
            f"| {pct(p['diff_k_over_d2_wet'])} |")
    return lines


def markdown(rows: Sequence[dict], a: argparse.Namespace) -> str:
    lines = [f"# Micro-structure study: {a.layers} layers, preload sigma_p/E_f = {a.preload:g}, increment "
             f"sigma0/E_f = {a.load:g}", "",
             f"A point whose analytical strain under their sum would pass {a.strain_target:g} has both scaled down "
             "together (-strain_target; its sigma_p/E_f in the table, the ratio of increment to preload kept).", "",
             "K/d^2 of the unit cell (fibre-cell) against Gebart (square, transverse), Tomadakis-Robertson "
             "(2-D layered); E_static/E_f (dry compression, the load increment about the preload) against the "
             "analytical "
             "modulus of the same increment "
             "(lbfe.stack_modulus, nu = 0.3); cost = wall seconds x ranks of the point's runs."]
    for d in sorted({r["diameter_lu"] for r in rows}):
        sel = [r for r in rows if r["diameter_lu"] == d]
        lines += ["", f"## d = {d:g} lu", ""] + _point_table(sel) + [""] + _fits(sel)
    lines += _pair_lines(rows)
    total = sum(v for r in rows for k, v in r.items() if k.startswith("cost_") and math.isfinite(v))
    cpu = [r["cpu_s"] for r in rows if math.isfinite(r.get("cpu_s", math.nan))]
    lines += ["", f"Total cost of the runs: {total:.0f} core-s of wall time ({total / 3600:.3f} core-hours)"
              + (f"; CPU time of the {len(cpu)} points run by this driver: {sum(cpu):.0f} s "
                 f"({sum(cpu) / 3600:.3f} CPU-hours)." if cpu else ".")]
    return "\n".join(lines) + "\n"


def plot(rows: Sequence[dict], study_dir: str) -> List[str]:
    """permeability.png, modulus.png, permeability_modulus.png in the study directory."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not rows:
        return []
    counts = {}
    for r in rows:
        counts[r["diameter_lu"]] = counts.get(r["diameter_lu"], 0) + 1
    d_main = max(counts, key=lambda d: (counts[d], -d))
    rows = [r for r in rows if r["diameter_lu"] == d_main]  # the plots show one diameter
    # The study's stress: the largest (a point scaled down by -strain_target has less, its own marker).
    preload = max(r["preload"] for r in rows)
    load = max(r["load"] for r in rows)
    marks = {"inline": "s", "staggered": "o"}
    nn = np.linspace(min(r["porosity"] for r in rows) - 0.02, max(r["porosity"] for r in rows) + 0.02, 80)
    paths = []

    fig, ax = plt.subplots(1, 2, figsize=(8.0, 3.4), sharey=True)
    tp, ip = pm.through_plane_models(nn), pm.inplane_models(nn)
    for axis, key, models, title in ((ax[0], "k_through", tp, "through the layers"),
                                     (ax[1], "k_inplane", ip, "in their plane")):
        for name, k in models.items():
            if name == "drummond_tahir":
                k = np.where(nn > 0.6, k, np.nan)  # the dilute expansion, phi < 0.4 only
            axis.semilogy(nn, k, lw=1, label=pm.MODEL_LABELS[name])
        for arr in ARRANGEMENTS:
            sel = [r for r in rows if r["arrangement"] == arr]
            if sel:
                axis.semilogy([r["porosity"] for r in sel], [r[key] for r in sel], marks[arr], mfc="none",
                              color="k", label=f"fibre-cell, {arr}")
        axis.set_xlabel("porosity n")
        axis.set_title(title, fontsize=9)
        axis.legend(fontsize=6)
    ax[0].set_ylabel("K/d²")
    fig.tight_layout()
    paths.append(os.path.join(study_dir, "permeability.png"))
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    laws = power_laws(rows)
    for arr, color in (("inline", "C0"), ("staggered", "C1")):
        sel = [r for r in rows if r["arrangement"] == arr]
        if not sel:
            continue
        n = np.array([r["porosity"] for r in sel])
        ax.semilogy(n, [r["estatic_over_ef"] for r in sel], marks[arr], color=color, label=f"{arr}, dry run")
        wet = [r["eb_over_ef"] for r in sel]
        if any(math.isfinite(v) for v in wet):
            ax.semilogy(n, wet, "x", color=color, label=f"{arr}, E_b fit (saturated)")
        ax.semilogy(nn, sm.increment_modulus(arr, 4 * (1 - nn) / math.pi, 0.3, preload, load), "-", color=color, lw=1,
                    label=f"{arr}, analytical")
        at_stress = at_study_stress(rows)
        low = [r for r in sel if r not in at_stress]  # the points the power laws leave out
        if low:
            ax.semilogy([r["porosity"] for r in low], [r["analytical"] for r in low], "+", color=color, ms=8,
                        label=f"{arr}, analytical at the point's lower stress")
        m, dm, k = laws[arr]
        if math.isfinite(m):
            ax.semilogy(nn, k * (1 - nn) ** m, ":", color=color, lw=1, label=f"{arr}, (1-n)^{m:.2f}±{dm:.2f}")
    ax.set_xlabel("porosity n")
    ax.set_ylabel(f"E/E_f (increment {load:g} about σ_p/E_f = {preload:g})" if preload else
                  f"E/E_f (secant, σ0/E_f = {load:g})", fontsize=8)
    ax.set_title(f"d = {d_main:g} lu", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    paths.append(os.path.join(study_dir, "modulus.png"))
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    for arr, color in (("inline", "C0"), ("staggered", "C1")):
        sel = [r for r in rows if r["arrangement"] == arr]
        if sel:
            ax.loglog([r["estatic_over_ef"] for r in sel], [r["k_through"] for r in sel], marks[arr] + "-",
                      color=color, label=f"{arr}")
            for r in sel:
                ax.annotate(f"{r['porosity']:.2f}", (r["estatic_over_ef"], r["k_through"]), fontsize=6)
    ax.set_xlabel("E_static/E_f (dry)")
    ax.set_ylabel("K_through/d²")
    ax.legend(fontsize=7)
    fig.tight_layout()
    paths.append(os.path.join(study_dir, "permeability_modulus.png"))
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)
    return paths


def report(runs: Sequence[Run], study_dir: str, a: argparse.Namespace) -> List[dict]:
    rows = collect(runs, study_dir, a)
    write_csv(rows, os.path.join(study_dir, CSV_NAME))
    with open(os.path.join(study_dir, TABLE_NAME), "w") as f:
        f.write(markdown(rows, a))
    if not a.no_plots:
        plot(rows, study_dir)
    return rows


# --- command line ------------------------------------------------------------------------------------

def _floats(text: str) -> List[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"'{text}': give comma-separated numbers, e.g. 0.45,0.6,0.85") from exc


def _names(allowed):
    def parse(text: str) -> List[str]:
        names = [x.strip() for x in text.split(",") if x.strip()]
        bad = [x for x in names if x not in allowed]
        if bad:
            raise argparse.ArgumentTypeError(f"'{','.join(bad)}': choose from {', '.join(allowed)}")
        return names
    return parse


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python3 -m lbfe.study_microstructure", allow_abbrev=False,
                                description="Porosity, permeability and modulus of inline and staggered "
                                            "orthogonal fibre stacks (docs/microstructure.md).")
    p.add_argument("-dir", default="microstructure-study", help="study directory (default microstructure-study)")
    p.add_argument("-arrangements", type=_names(ARRANGEMENTS), default=list(ARRANGEMENTS),
                   help="comma-separated (default inline,staggered)")
    p.add_argument("-porosities", type=_floats, default=list(DEFAULT_POROSITIES),
                   help="comma-separated (default 0.45,0.53,0.61,0.69,0.77,0.85)")
    p.add_argument("-diameter_lu", "-diameters", dest="diameters", type=_floats, default=[DEFAULT_DIAMETER],
                   help=f"fibre diameter(s), lattice units, comma-separated (default {DEFAULT_DIAMETER:g}); with two, "
                        "d and 2d at one porosity, the diameter-independence comparison (the contact amplitude kept "
                        "in lattice units)")
    p.add_argument("-layers", type=int, default=4, help="compression: fibre layers (4)")
    p.add_argument("-load", type=float, default=4e-5,
                   help="compression: the load increment sigma0/E_f on top of -preload (default 4e-5, the scene's)")
    p.add_argument("-preload", type=float, default=2e-4,
                   help="compression: sigma_p/E_f the stack carries before -load (default 2e-4, the scene's: the "
                        "moduli are tangents about it, docs/compression.md; 0: secants from zero stress)")
    p.add_argument("-strain_target", type=float, default=STRAIN_TARGET,
                   help=f"compression: scale a point's -preload and -load down together where the analytical strain "
                        f"under their sum would exceed this (default {STRAIN_TARGET:g}: only the n = 0.85 stacks at "
                        "d = 9; 0: every point at -preload and -load)")
    p.add_argument("-compression", choices=("dry", "full", "both", "none"), default="dry",
                   help="dry: only the dry static run (-fluid none); full: the saturated run (which makes its own "
                        "dry and permeability pre-runs); both; none (default dry)")
    p.add_argument("-flows", type=_names(("through", "inplane")), default=["through", "inplane"],
                   help="fibre-cell flows, comma-separated (default through,inplane; '' for none)")
    p.add_argument("-fibre_cell_options", default=FIBRE_CELL_OPTIONS,
                   help=f"fibre-cell options (default '{FIBRE_CELL_OPTIONS}': at s = 2d, K/d^2 at d = 6 and 12 lu "
                        "differ by 2 %% with it, 26 %% with halfway bounce-back)")
    p.add_argument("-elements_across", type=float, default=0,
                   help="compression: FE element size d/N (the scene's -elements_across) at every diameter (default "
                        "0: the scene's 2 lu); the contact law is then given in lattice units")
    p.add_argument("-contact_sc_lu", type=float, help="compression: the contact onset gap s_c in lattice units "
                                                      "(default the scene's 0.05 lu at l_fea = 2)")
    p.add_argument("-contact_sigma_lu", type=float, help="compression: the contact decay length sigma in lattice units "
                                                         "(default the scene's 0.01 lu at l_fea = 2)")
    p.add_argument("-reference_diameter", type=float, default=0,
                   help="the diameter whose run at the scene's defaults fixes the contact law in lattice units "
                        "(default the first of -diameters)")
    p.add_argument("-contact_lengths", choices=("lattice", "diameter"), default="lattice",
                   help="with several diameters: s_c and sigma the same in lattice units (default) or scaled with d "
                        "from the first diameter's")
    p.add_argument("-compression_options", default="", help="extra compression options, e.g. '-contact_sigma 0.5'")
    p.add_argument("-dry_study", help="-compression full: give each saturated run the E_static/E_f of its point's "
                                      "completed dry run in this other study directory (-static_modulus)")
    p.add_argument("-wet_modulus_ratio", type=float, default=0,
                   help="-compression both or -dry_study: give each saturated run whose options do not set "
                        "-compressibility the one that puts its dry E_static at this fraction of the fluid's bulk "
                        "modulus (e.g. 0.045; at most the scene's 0.3; default 0: the scene's -compressibility 0.1). "
                        "The scene refuses 0.1 and more, and a smaller ratio makes the consolidation longer")
    for arr in ARRANGEMENTS:
        p.add_argument(f"-wet_options_{arr}", default="",
                       help=f"extra options of the {arr} saturated runs only, e.g. '-compressibility 0.3'")
    p.add_argument("-np", type=int, default=1, help="MPI ranks per run (1)")
    p.add_argument("-lbfe", help="the lbfe executable (default $LBFE, $LBFE_EXE, build/lbfe, PATH)")
    p.add_argument("-timeout", type=float, help="seconds allowed to each local run (default none)")
    p.add_argument("-dry-run", dest="dry_run", action="store_true", help="print each run's command line, run nothing")
    p.add_argument("-report-only", dest="report_only", action="store_true",
                   help="write the table and plots from the runs already there, run nothing")
    p.add_argument("-submit", choices=("slurm", "pbs"), help="submit the runs not done as one job array (lbfe.jobs)")
    p.add_argument("-time", default="01:00:00", help="-submit: wall time of each array element (01:00:00)")
    p.add_argument("-write-only", dest="write_only", action="store_true",
                   help="-submit: write the job script and options files, do not submit")
    p.add_argument("-no-plots", dest="no_plots", action="store_true", help="no PNG plots")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    # '-flows ""' means no fibre-cell runs.
    a = parser().parse_args(argv)
    study_dir = os.path.abspath(a.dir)
    try:
        if a.compression != "none":
            for d in a.diameters:
                check_porosities(a.porosities, d)
        runs = plan_runs(a)
        if a.dry_run:
            exe = a.lbfe or os.environ.get("LBFE") or os.path.join(ROOT, "build", "lbfe")
            if a.dry_study and a.compression == "full":  # the saturated runs as they would run (-static_modulus)
                runs = with_static_modulus(runs, [study_dir, a.dry_study], a)
            for r in runs:
                run_dir = os.path.join(study_dir, "runs", r.name)
                done = "  # done" if is_done(r, run_dir) else ""
                print(" ".join(shlex.quote(w) for w in command(r, exe, run_dir, a.np)) + done)
            return 0
        os.makedirs(study_dir, exist_ok=True)
        if a.submit:
            res = submit(runs, study_dir, find_lbfe(a.lbfe), a)
            print(f"job array {res['job_id'] or '(not submitted)'}: {len(res['outputs'])} runs, script "
                  f"{res['script']}; rerun with -report-only when they have finished")
            return 0
        if not a.report_only:
            t0 = time.time()
            exe = find_lbfe(a.lbfe)
            # The dry columns first (the dearest results), then the unit cells, then the saturated columns.
            run_local([r for r in runs if r.kind == "dry"] + [r for r in runs if r.kind in ("through", "inplane")],
                      study_dir, exe, a.np, a.timeout)
            if a.compression == "both" or a.dry_study:
                runs = with_static_modulus(runs, [study_dir] + ([a.dry_study] if a.dry_study else []), a)
            run_local([r for r in runs if r.kind == "wet"], study_dir, exe, a.np, a.timeout)
            print(f"study: {time.time() - t0:.0f} s of runs")
        elif a.compression == "both" or a.dry_study:
            runs = with_static_modulus(runs, [study_dir] + ([a.dry_study] if a.dry_study else []), a)
        rows = report(runs, study_dir, a)
    except StudyError as e:
        print(f"lbfe.study_microstructure: {e}", file=sys.stderr)
        return 2
    failed = [r.name for r in runs if (read_summary(os.path.join(study_dir, "runs", r.name)) or {}).get("status")
              != "completed"]
    print(f"wrote {os.path.join(study_dir, TABLE_NAME)}, {CSV_NAME} and plots ({len(rows)} points)"
          + (f"; not completed: {', '.join(failed)}" if failed else ""))
    return 1 if failed and not a.report_only else 0


if __name__ == "__main__":
    sys.exit(main())
