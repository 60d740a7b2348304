"""Prints a run's headline: scene, status, figures against references, cost, and where outputs are.

    /usr/bin/python3 -m lbfe.report runs/out/NAME
"""

from __future__ import annotations

import os
import sys

from .summary import load_summary


def format_report(directory: str) -> str:
    s = load_summary(directory)
    lines = [f"scene {s.scene}: {s.status} on {s.data['mpi_ranks']} rank(s), lbfe {s.data['lbfe_revision']}"]
    if s.status == "failed":
        lines.append(f"  error: {s.data.get('error', '?')}")
    for name, value in s.figures.items():
        line = f"  {name:28s} {value if value is None else f'{value:.6g}'}"
        if name in s.references:
            line += f"   reference {s.references[name]:.6g}"
            if name in s.data["errors"]:
                line += f", error {100 * s.data['errors'][name]:.3g}%"
        lines.append(line)
    t = s.timings
    if t:
        parts = ", ".join(f"{k} {v:.3g} s" for k, v in t.items() if v and k != "wall")
        lines.append(f"  cost: wall {t.get('wall', 0):.3g} s" + (f" ({parts})" if parts else ""))
    outputs = sorted(f for f in os.listdir(directory) if not f.startswith("."))
    lines.append(f"  outputs in {os.path.abspath(directory)}: {', '.join(outputs)}")
    return "\n".join(lines)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python3 -m lbfe.report RUN_DIRECTORY", file=sys.stderr)
        return 2
    print(format_report(argv[0]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
