"""PNG plots of gauge records and energy histories, drawn on a bare ``Figure`` (no pyplot state)."""
from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .files import atomic_write_bytes


def _save(fig: Figure, path: str | os.PathLike) -> Path:
    """Render ``fig`` to PNG and write it atomically to ``path``."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    return atomic_write_bytes(path, buf.getvalue())


def plot_gauges(t, eta: dict[str, np.ndarray], theory: dict[str, np.ndarray] | None,
                path: str | os.PathLike, title: str = "") -> Path:
    """Plot one subplot per gauge: simulated η(t) as a line, theory (if given) dashed; save a PNG."""
    if not eta:
        raise ValueError("plot_gauges: no gauge records given")
    t = np.asarray(t, dtype=float)
    theory = theory or {}
    for name in theory:
        if name not in eta:
            raise ValueError(f"plot_gauges: theory given for unknown gauge {name!r}")
    n = len(eta)
    fig = Figure(figsize=(8.0, 1.0 + 2.0 * n), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, y) in zip(axes, eta.items()):
        y = np.asarray(y, dtype=float)
        if y.shape != t.shape:
            raise ValueError(f"plot_gauges: gauge {name!r} has shape {y.shape}, t has {t.shape}")
        ax.plot(t, y, "-", lw=1.2, label="simulation")
        if name in theory:
            yt = np.asarray(theory[name], dtype=float)
            if yt.shape != t.shape:
                raise ValueError(f"plot_gauges: theory for {name!r} has shape {yt.shape}, t has {t.shape}")
            ax.plot(t, yt, "--", lw=1.0, color="k", label="theory")
        ax.set_ylabel("η (m)")
        ax.set_title(str(name), fontsize="medium", loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("t (s)")
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def plot_energy(t, kinetic, potential, path: str | os.PathLike, title: str = "") -> Path:
    """Plot kinetic, potential and total energy normalised by the initial potential energy; save a PNG.

    The inputs are the raw energies; they are divided by ``potential[0]`` (the paper's Fig. 4).
    """
    t = np.asarray(t, dtype=float)
    ek = np.asarray(kinetic, dtype=float)
    ep = np.asarray(potential, dtype=float)
    if not (t.shape == ek.shape == ep.shape) or t.ndim != 1 or t.size == 0:
        raise ValueError(f"plot_energy: t, kinetic, potential must be equal-length 1-D arrays, "
                         f"got shapes {t.shape}, {ek.shape}, {ep.shape}")
    e0 = ep[0]
    if not np.isfinite(e0) or e0 == 0.0:
        raise ValueError(f"plot_energy: initial potential energy {e0} cannot normalise the energies")
    fig = Figure(figsize=(8.0, 4.0), layout="constrained")
    ax = fig.subplots()
    ax.plot(t, ek / e0, "-", label="kinetic")
    ax.plot(t, ep / e0, "-", label="potential")
    ax.plot(t, (ek + ep) / e0, "-", color="k", label="total")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("E / E_p,0")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_height_along_flume(x, ratio, path: str | os.PathLike, wavelength: float | None = None,
                            title: str = "", settled: tuple | None = None) -> Path:
    """H(x)/H_target at the gauges (regular waves) or Hs(x)/Hs_target (irregular); with
    ``settled`` = (x, ratio, label), the heights over the settled window beside them."""
    fig = Figure(figsize=(7, 3.5))
    ax = fig.add_subplot()
    x = np.asarray(x, float)
    xs = x / wavelength if wavelength else x
    ax.plot(xs, ratio, "o-", label="from the train's arrival")
    if settled is not None:
        x2 = np.asarray(settled[0], float)
        ax.plot(x2 / wavelength if wavelength else x2, settled[1], "s--", label=settled[2])
        ax.legend(fontsize=8)
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.axhspan(0.97, 1.03, color="0.9")
    ax.set_xlabel("distance from the paddle (wavelengths)" if wavelength else "x (m)")
    ax.set_ylabel("measured / target height")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def plot_spectra(f, S_measured, S_target, path: str | os.PathLike, title: str = "") -> Path:
    fig = Figure(figsize=(7, 3.5))
    ax = fig.add_subplot()
    ax.plot(f, S_measured, label="measured")
    ax.plot(f, S_target, "k--", label="target (JONSWAP)")
    ax.set_xlabel("f (Hz)")
    ax.set_ylabel("S(f) (m² s)")
    ax.legend()
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)
