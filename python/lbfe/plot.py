"""Plots a `compression` run: top settlement against the fitted and predicted curves, bottom pressure.

    /usr/bin/python3 -m lbfe.plot RUN_DIRECTORY      -> RUN_DIRECTORY/compression.png

The fit and the prediction are lbfe.consolidation.analyse_run's (which also writes consolidation.json).
"""

from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import consolidation as cons  # noqa: E402
from .summary import SummaryError  # noqa: E402

PNG_FILE = "compression.png"


def plot_compression(directory: str, path: str = None) -> str:
    """Writes the two-panel figure; returns its path. Raises ColumnError naming a missing column."""
    cons.read_column(directory, required=(cons.COL_TIME, cons.COL_TOP, cons.COL_PRESSURE))
    r = cons.analyse_run(directory)
    f = r["figures"]
    t_c = f["consolidation_time"]
    t, s = r["t"], r["settlement"]
    inp = r["inputs"]
    load_start = inp[cons.KEY_LOAD_START]
    sigma0, H = inp[cons.KEY_SIGMA0], inp[cons.KEY_HEIGHT]

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.0, 7.5), sharex=True)
    ax1.plot(t, s, "k.", ms=3, label="simulation")
    ax1.plot(t, r["fitted"], "C0-", label=f"fit: $E_b$ = {f['eb']:.4g}, rms {100 * f['fit_rms_error']:.2g}%")
    if r["predicted"] is not None:
        ax1.plot(t, r["predicted"], "C1--",
                 label=f"prediction: M = {inp[cons.KEY_M_STATIC]:.4g}, K = {inp[cons.KEY_PERMEABILITY]:.4g}, "
                       f"rms {100 * f['prediction_rms_error']:.2g}%")
    ax1.axhline(sigma0 * H / f["eb"], color="C0", lw=0.5, ls=":")
    ax1.set_ylabel("top settlement")
    ax1.set_title(f"{os.path.basename(os.path.abspath(directory))}: $H^2/c_v$ = {t_c:.4g}, "
                  f"$E_{{avg}}$ = {f['eavg']:.4g}")
    ax1.legend(fontsize=8, loc="lower right")
    sec = ax1.secondary_xaxis("top", functions=(lambda x: x / t_c, lambda T: T * t_c))
    sec.set_xlabel("$T = c_v t / H^2$")

    cols = r["columns"]
    tp = cols[cons.COL_TIME] - load_start
    keep = tp >= 0.0
    ax2.plot(tp[keep], cols[cons.COL_PRESSURE][keep], "k.", ms=3, label="simulation")
    ax2.plot(t, cons.terzaghi_bottom_pressure(t, sigma0, H, f["c_v"], inp[cons.KEY_RAMP]), "C0-",
             label="Terzaghi with the fitted $c_v$ (no inertia)")
    ax2.set_xlabel("time (lattice units, from the load start)")
    ax2.set_ylabel("bottom pore pressure")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    path = path or os.path.join(directory, PNG_FILE)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python3 -m lbfe.plot RUN_DIRECTORY", file=sys.stderr)
        return 2
    try:
        print(plot_compression(argv[0]))
    except (cons.ColumnError, SummaryError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
