"""The paper's transfer: P0 least-squares projection to the mesh, blended PIC/FLIP back."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..jit import get_threads
from .m2p_kernels import pic_flip_update
from .p2m_kernels import p0_sums


@dataclass
class CellFields:
    """P0 fields on the mesh after the particle → mesh projection."""
    rho: np.ndarray     # (nc,)
    u: np.ndarray       # (nc, 2)
    count: np.ndarray   # (nc,) particles per cell
    n_empty: int


def fill_empty(values: np.ndarray, empty: np.ndarray, neighbours: np.ndarray,
               fallback) -> np.ndarray:
    """Empty cells take the mean of their non-empty neighbours (one sweep), else ``fallback``."""
    idx = np.flatnonzero(empty)
    if idx.size == 0:
        return values
    nb = neighbours[idx]
    ok = (nb >= 0)
    ok[ok] &= ~empty[nb[ok]]
    safe = np.where(ok, nb, 0)
    vals = values[safe] * (ok[..., None] if values.ndim == 2 else ok)
    n = ok.sum(axis=1)
    s = vals.sum(axis=1)
    out = values.copy()
    has = n > 0
    denom = n[has][:, None] if values.ndim == 2 else n[has]
    out[idx[has]] = s[has] / denom
    out[idx[~has]] = fallback
    return out


class PicFlip:
    """Eqs. 4–5 (P0: cell means) and Eq. 10 (blend with PIC fraction α).

    ``weighting = "unweighted"`` is Eq. 5 as printed: the cell velocity is the plain mean of its
    particles' velocities. ``"mass"`` weights each particle by its density (momentum / mass).
    Measured on the standing wave (40 × 20 cells, 80 000 particles, Δt = 0.005 s, α = 0.02):
    the unweighted mean loses 70% of the water's energy in two periods, the mass-weighted one
    keeps it within 3%, because at the 1000:1 interface the unweighted mean drags the water's
    surface layer towards the opposite-moving air.
    """

    name = "pic_flip"

    def __init__(self, pic_fraction: float, rho_fallback: float, weighting: str = "unweighted"):
        if weighting not in ("unweighted", "mass"):
            raise ValueError(f"transfer.weighting = {weighting!r}: use 'unweighted' or 'mass'")
        self.alpha = float(pic_fraction)
        self.rho_fallback = float(rho_fallback)
        self.mass_weighted = weighting == "mass"

    def to_mesh(self, particles, mesh) -> CellFields:
        s = p0_sums(particles.cell, particles.rho, particles.vel, mesh.n_cells, get_threads(),
                    self.mass_weighted)
        count = s[:, 0]
        empty = count == 0
        inv = 1.0 / np.where(empty, 1.0, count)
        rho = s[:, 1] * inv
        u = s[:, 3:5] / np.where(empty, 1.0, s[:, 2])[:, None]
        n_empty = int(empty.sum())
        if n_empty:
            rho = fill_empty(rho, empty, mesh.neighbours, self.rho_fallback)
            u = fill_empty(u, empty, mesh.neighbours, 0.0)
        return CellFields(rho=rho, u=np.ascontiguousarray(u), count=count, n_empty=n_empty)

    def to_particles(self, particles, mesh, cu_old, vu_old, cu_new, vu_new) -> None:
        pic_flip_update(particles.pos, particles.cell, particles.vel, mesh.inverse_maps,
                        mesh.triangles, cu_old, vu_old, cu_new, vu_new, self.alpha)


TRANSFERS = {"pic_flip": PicFlip}


def make_transfer(name: str, **kwargs):
    try:
        cls = TRANSFERS[name]
    except KeyError:
        raise ValueError(f"unknown transfer {name!r}; known: {sorted(TRANSFERS)}") from None
    return cls(**kwargs)
