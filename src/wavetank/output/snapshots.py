"""Snapshots like the paper's Fig. 7: the mesh coloured by pressure, the water particles (whose
outline is the free surface, multi-valued where the wave overturns) drawn over it, the bed
filled below.

    frame = Frame.of(model)                     # a light copy: nodes, pressure, water positions
    plot_frame(frame, "shoaling.png", bed=bed, xlim=(4, 9), ylim=(0, 0.9))
    plot_frames([f1, f2, f3], "fig7.png", ...)  # stacked panels, one colour scale
"""
from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np

from .files import atomic_write_bytes


@dataclass
class Frame:
    t: float
    nodes: np.ndarray          # (nv, 2) float32
    pressure: np.ndarray       # (nv,) float32, Pa
    water: np.ndarray          # (n_water, 2) float32

    @classmethod
    def of(cls, model) -> "Frame":
        from ..particles.state import WATER

        p = model.particles
        pres = model.last.pressure
        pres = np.zeros(model.mesh.n_nodes) if pres is None else pres
        return cls(float(model.time), model.mesh.nodes.astype(np.float32),
                   np.asarray(pres, dtype=np.float32),
                   p.pos[p.phase == WATER].astype(np.float32))


def _panel(ax, frame: Frame, triangles, bed, xlim, ylim, vmin, vmax, cmap, mesh_lines: bool,
           point_size: float):
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(frame.nodes[:, 0], frame.nodes[:, 1], triangles)
    pc = ax.tripcolor(tri, frame.pressure, shading="gouraud", cmap=cmap, vmin=vmin, vmax=vmax,
                      rasterized=True)
    if mesh_lines:
        ax.triplot(tri, color="k", lw=0.15, alpha=0.25)
    w = frame.water
    if xlim is not None:
        keep = (w[:, 0] >= xlim[0] - 0.05) & (w[:, 0] <= xlim[1] + 0.05)
        w = w[keep]
    ax.scatter(w[:, 0], w[:, 1], s=point_size, c="white", marker=".", linewidths=0,
               alpha=0.45, rasterized=True)
    if bed is not None:
        x = np.union1d(np.linspace(bed.x[0], bed.x[-1], 400), bed.x)
        ax.fill_between(x, bed(x), -1.0, color="0.45", zorder=3)
    ax.set_xlim(*(xlim if xlim is not None else (frame.nodes[:, 0].min(), frame.nodes[:, 0].max())))
    ax.set_ylim(*(ylim if ylim is not None else (frame.nodes[:, 1].min(), frame.nodes[:, 1].max())))
    ax.set_aspect("equal")
    ax.set_ylabel("y (m)")
    return pc


def plot_frames(frames, path, triangles, *, bed=None, titles=None, xlim=None, ylim=None,
                vmin=None, vmax=None, cmap="viridis", mesh_lines=True, point_size=0.08,
                suptitle=None, dpi=200) -> None:
    """Stacked panels (one per frame) sharing the pressure colour scale; PNG, written
    atomically (a bare matplotlib Figure: no pyplot state)."""
    from matplotlib.figure import Figure

    frames = list(frames)
    if vmin is None:
        vmin = min(float(f.pressure.min()) for f in frames)
    if vmax is None:
        vmax = max(float(f.pressure.max()) for f in frames)
    xl = xlim if xlim is not None else (float(frames[0].nodes[:, 0].min()),
                                        float(frames[0].nodes[:, 0].max()))
    yl = ylim if ylim is not None else (float(frames[0].nodes[:, 1].min()),
                                        float(frames[0].nodes[:, 1].max()))
    aspect = (yl[1] - yl[0]) / (xl[1] - xl[0])
    width = 10.0
    fig = Figure(figsize=(width, len(frames) * (0.82 * width * aspect + 0.45) + 0.5),
                 layout="constrained")
    axes = fig.subplots(len(frames), 1, squeeze=False, sharex=True)
    pc = None
    for k, (ax, fr) in enumerate(zip(axes[:, 0], frames)):
        pc = _panel(ax, fr, triangles, bed, xlim, ylim, vmin, vmax, cmap, mesh_lines,
                    point_size)
        title = titles[k] if titles is not None else f"t = {fr.t:.2f} s"
        ax.set_title(title, fontsize=10)
    axes[-1, 0].set_xlabel("x (m)")
    cb = fig.colorbar(pc, ax=axes[:, 0].tolist(), shrink=0.9, pad=0.01, aspect=30)
    cb.set_label("pressure (Pa)")
    if suptitle:
        fig.suptitle(suptitle, fontsize=11)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    atomic_write_bytes(path, buf.getvalue())


def plot_frame(frame: Frame, path, triangles, **kw) -> None:
    """One snapshot; keywords as :func:`plot_frames`."""
    plot_frames([frame], path, triangles, **kw)
