"""The paper's transfer: P0 least-squares projection to the mesh, blended PIC/FLIP back."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..jit import get_threads
from .m2p_kernels import pic_flip_update, pic_flip_update_filtered
from .p2m_kernels import adjoint_sums, apply_gram, p0_sums
from .vertex_values import averaging_weights


@dataclass
class CellFields:
    """P0 fields on the mesh after the particle → mesh projection."""
    rho: np.ndarray     # (nc,)
    u: np.ndarray       # (nc, 2)
    count: np.ndarray   # (nc,) particles per cell
    n_empty: int
    p1_count: np.ndarray | None = None  # (n_nodes,) Σ_p λ_v(x_p), where the transfer has it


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

    def bind(self, averager, wall_velocity) -> None:
        """The model's vertex averaging and wall velocities, given at every change of
        triangulation; the plain P0 means need neither."""

    def to_mesh(self, particles, mesh) -> CellFields:
        s = p0_sums(particles.cell, particles.rho, particles.vel, mesh.n_cells, get_threads(),
                    self.mass_weighted)
        count = s[:, 0]
        empty = count == 0
        inv = 1.0 / np.where(empty, 1.0, count)
        rho = s[:, 1] * inv
        u = s[:, 3:5] / np.where(empty, 1.0, s[:, 2])[:, None]
        return self._fields(mesh, rho, u, count, empty)

    def _fields(self, mesh, rho, u, count, empty, p1_count=None) -> CellFields:
        """The cell fields, empty cells filled from their neighbours."""
        n_empty = int(empty.sum())
        if n_empty:
            rho = fill_empty(rho, empty, mesh.neighbours, self.rho_fallback)
            u = fill_empty(u, empty, mesh.neighbours, 0.0)
        return CellFields(rho=rho, u=np.ascontiguousarray(u), count=count, n_empty=n_empty,
                          p1_count=p1_count)

    def to_particles(self, particles, mesh, cu_old, vu_old, cu_new, vu_new) -> None:
        pic_flip_update(particles.pos, particles.cell, particles.vel, mesh.inverse_maps,
                        mesh.triangles, cu_old, vu_old, cu_new, vu_new, self.alpha)


class AdjointPicFlip(PicFlip):
    """PIC/FLIP whose particle → mesh transfer is the transpose of the mesh → particle one.

    The interpolant writes ũ(x_p) = Σ_c G_pc U_c, with G the sub-element weights composed with
    the area-weighted vertex averaging. Here the cell velocities are U = (Gᵀ m u) / (Gᵀ m),
    m_p = ρ_p: every particle gives its momentum to the cells its own interpolation reads from,
    in the same proportions. The cell density for the pressure is the mean of ρ_p with the same
    weights, (Gᵀ m) / (Gᵀ 1), which particle crowding does not change."""

    name = "pic_flip_adjoint"
    wants_gram = False      # XPIC keeps the cells' Gram matrices of the weights from to_mesh

    def __init__(self, pic_fraction: float, rho_fallback: float, weighting: str = "mass"):
        super().__init__(pic_fraction, rho_fallback, "mass")
        self._averager = None

    def bind(self, averager, wall_velocity) -> None:
        """The model's vertex averaging (its weights for the transpose; with its wall
        conditions for XPIC's filtered field). Unbound, the area averaging is used."""
        self._averager = averager
        self._wall_velocity = wall_velocity

    def _averaging_T(self, mesh) -> sp.csr_matrix:
        if self._averager is not None:
            return self._averager.matrix_T
        return area_averaging(mesh, transpose=True)

    def to_mesh(self, particles, mesh) -> CellFields:
        count, mass, mom, weight, p1, self.gram = adjoint_cell_sums(
            particles, mesh, self.wants_gram, self._averaging_T(mesh))
        empty = (count == 0) | ~(weight > 0)
        rho = mass / np.where(empty, 1.0, weight)
        self._mass = np.where(mass > 0, mass, 1.0)   # Gᵀm, for XPIC's second scatter
        u = mom / self._mass[:, None]
        return self._fields(mesh, rho, u, count, empty, p1)


class XpicAdjoint(AdjointPicFlip):
    """``pic_flip_adjoint`` with XPIC(2) (Hammerquist & Nairn 2017) as its PIC part.

    With the adjoint transfer, S = G P2G (particle values → mesh → particle values) is
    symmetric in the particles' mass-weighted inner product with eigenvalues in [0, 1]. PIC
    pulls each particle towards S u: it damps the particle noise (eigenvalues near 0) but also
    the resolved wave by 1 − λ, which is O((kΔx)²). XPIC(2) pulls towards (2S − S²) u instead,
    whose defect (1 − λ)² is O((kΔx)⁴) for the resolved wave while the noise is damped as
    before. On the mesh: U_x = 2 U^{n+1} − P2G(G U^{n+1}), one more interpolation and scatter
    per step. The particles have not moved since ``to_mesh``, whose pass also summed each
    cell's Gram matrix Σ ρ w_i w_j of its four weights, so P2G(G U) is mesh work
    (``apply_gram``) divided by the same Gᵀm: no second pass over the particles."""

    name = "xpic_adjoint"
    wants_gram = True

    def to_particles(self, particles, mesh, cu_old, vu_old, cu_new, vu_new) -> None:
        if self._averager is None:
            raise RuntimeError("xpic_adjoint needs the model's vertex averaging: call bind()")
        oc, ov = apply_gram(self.gram, mesh.triangles, cu_new, vu_new, mesh.n_nodes)
        su = (oc + self._averaging_T(mesh) @ ov) / self._mass[:, None]
        cu_x = np.ascontiguousarray(2.0 * cu_new - su)
        vu_x = self._averager(cu_x, self._wall_velocity, None)
        pic_flip_update_filtered(particles.pos, particles.cell, particles.vel,
                                 mesh.inverse_maps, mesh.triangles, cu_old, vu_old, cu_new,
                                 vu_new, cu_x, vu_x, self.alpha)


_AVERAGING: dict[int, tuple[np.ndarray, sp.csr_matrix, sp.csr_matrix]] = {}


def area_averaging(mesh, transpose: bool = False) -> sp.csr_matrix:
    """(n_nodes, n_cells): vertex value = area-weighted mean of the cells around it (or its
    transpose), for a transfer used without a model (``bind``). Kept per mesh until its cell
    areas change (a moving piston)."""
    hit = _AVERAGING.get(id(mesh))
    if hit is None or hit[0].shape != mesh.areas.shape or not np.array_equal(hit[0], mesh.areas):
        inc = averaging_weights(mesh, "area")
        w = np.asarray(inc.sum(axis=1)).ravel()
        avg = (sp.diags(1.0 / w) @ inc).tocsr()
        hit = (mesh.areas.copy(), avg, avg.T.tocsr())
        _AVERAGING.clear()                 # one mesh at a time is what a run needs
        _AVERAGING[id(mesh)] = hit
    return hit[2] if transpose else hit[1]


def adjoint_cell_sums(particles, mesh, gram: bool = False, averaging_T=None):
    """Gᵀ applied to the particles' (1, ρ, ρu): per cell the particle count, Σ G ρ, Σ G ρ u
    (n_cells, 2) and Σ G, with G the interpolant's weights (sub-element weights composed with
    the vertex averaging, ``averaging_T`` its transpose (n_cells, n_nodes), the area averaging
    when None; the wall conditions are left out); and per vertex the
    P1 count Σ λ_v(x_p); last, with ``gram``, the cells' Gram matrices of the weights
    (n_cells, 10) for ``apply_gram`` (else an empty array)."""
    oc, ov, og = adjoint_sums(particles.pos, particles.cell, particles.rho, particles.vel,
                              mesh.inverse_maps, mesh.triangles, mesh.n_cells, mesh.n_nodes,
                              get_threads(), gram is not None)
    if averaging_T is None:
        averaging_T = area_averaging(mesh, transpose=True)
    back = averaging_T @ ov[:, :4]
    return (oc[:, 0], oc[:, 2] + back[:, 0], oc[:, 3:5] + back[:, 1:3], oc[:, 5] + back[:, 3],
            ov[:, 4], og)


TRANSFERS = {"pic_flip": PicFlip, "pic_flip_adjoint": AdjointPicFlip,
             "xpic_adjoint": XpicAdjoint}


def make_transfer(name: str, **kwargs):
    try:
        cls = TRANSFERS[name]
    except KeyError:
        raise ValueError(f"unknown transfer {name!r}; known: {sorted(TRANSFERS)}") from None
    return cls(**kwargs)
