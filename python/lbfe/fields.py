"""Readers for lbfe HDF5 field output (lattice fields: one file per step, XDMF index)."""

from __future__ import annotations

import glob
import os
import re
import xml.etree.ElementTree as ET
from typing import Dict, List, Tuple

import numpy as np


def read_step(path: str) -> Dict[str, np.ndarray]:
    """All datasets of one step file under /fields, as arrays indexed [z, y, x(, component)]."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        grp = f["fields"]
        for name in grp:
            out[name] = np.asarray(grp[name])
    return out


def list_steps(directory: str, name: str) -> List[Tuple[int, str]]:
    """(step, path) of every complete step file of field set `name` in `directory`, sorted."""
    out = []
    for p in glob.glob(os.path.join(directory, f"{name}_*.h5")):
        m = re.search(r"_(\d+)\.h5$", p)
        if m:
            out.append((int(m.group(1)), p))
    return sorted(out)


def xdmf_steps(xmf_path: str) -> List[Tuple[float, str]]:
    """(time, file) of each step listed in an XDMF index."""
    root = ET.parse(xmf_path).getroot()
    steps = []
    for grid in root.iter("Grid"):
        if grid.get("GridType") != "Uniform":
            continue
        t = float(grid.find("Time").get("Value"))
        item = grid.find("Attribute/DataItem")
        steps.append((t, item.text.split(":")[0] if item is not None else ""))
    return steps
