"""Reader for an lbfe run's summary.json (see src/io/summary.h for the layout)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict

REQUIRED_KEYS = (
    "scene", "status", "options", "user_options", "derived", "figures", "references", "errors",
    "timings_s", "mpi_ranks", "petsc_version", "lbfe_revision", "started",
)


class SummaryError(ValueError):
    """summary.json is missing, malformed or lacks a required field."""


@dataclass
class Summary:
    path: str
    data: Dict[str, Any] = field(repr=False)

    @property
    def scene(self) -> str:
        return self.data["scene"]

    @property
    def status(self) -> str:
        return self.data["status"]

    @property
    def figures(self) -> Dict[str, float]:
        return self.data["figures"]

    @property
    def references(self) -> Dict[str, float]:
        return self.data["references"]

    @property
    def options(self) -> Dict[str, Any]:
        return self.data["options"]

    @property
    def derived(self) -> Dict[str, Any]:
        return self.data["derived"]

    @property
    def timings(self) -> Dict[str, float]:
        return self.data["timings_s"]

    def figure(self, name: str) -> float:
        if name not in self.figures:
            raise SummaryError(f"{self.path}: no figure '{name}' (has: {', '.join(self.figures) or 'none'})")
        v = self.figures[name]
        return math.nan if v is None else float(v)

    def reference(self, name: str) -> float:
        if name not in self.references:
            raise SummaryError(f"{self.path}: no reference for '{name}' (has: {', '.join(self.references) or 'none'})")
        return float(self.references[name])

    def relative_error(self, name: str) -> float:
        r = self.reference(name)
        f = self.figure(name)
        return abs(f - r) / abs(r) if r != 0 else abs(f - r)


def load_summary(path: str) -> Summary:
    """Loads DIR/summary.json (or the file itself) and checks the required fields."""
    if os.path.isdir(path):
        path = os.path.join(path, "summary.json")
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except FileNotFoundError as exc:
        raise SummaryError(f"{path}: not found") from exc
    except json.JSONDecodeError as exc:
        raise SummaryError(f"{path}: not valid JSON ({exc})") from exc
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise SummaryError(f"{path}: missing fields {', '.join(missing)}")
    return Summary(path, data)
