"""lbfe Python side: readers for run outputs, mesh generation, analysis and studies."""

from .summary import Summary, load_summary  # noqa: F401

__all__ = ["Summary", "load_summary"]
