"""Water energy and volume from the particles (Fig. 4 of the paper).

Each water particle carries mass m = ρ_w A_p (A_p the seeding area per particle, per metre
width). Kinetic energy Σ ½ m |u|²; potential energy Σ m g y relative to the still-water state of
the same volume spread over the flume bed (ρ_w g L d'²/2 with d' = V / L for a flat bed; over a
bed z_b(x), the level η_s that holds V, and ρ_w g ∫ ½ (η_s² − z_b²) dx over the wet part), so
both are zero for a tank at rest and can be normalised by the initial potential-energy budget.
"""
from __future__ import annotations

import numpy as np

from ..jit import jit
from ..particles.state import WATER


@jit
def _water_sums(pos, vel, phase):
    n = 0
    ke = 0.0
    y = 0.0
    for p in range(pos.shape[0]):
        if phase[p] == WATER:
            n += 1
            ke += 0.5 * (vel[p, 0] * vel[p, 0] + vel[p, 1] * vel[p, 1])
            y += pos[p, 1]
    return n, ke, y


def water_energy(particles, rho_water: float, gravity: float, length: float,
                 bed=None) -> dict:
    """bed: None (flat at y = 0) or a :class:`wavetank.mesh.bed.BedProfile`."""
    n, ke, ysum = _water_sums(particles.pos, particles.vel, particles.phase)
    m = rho_water * particles.area
    volume = n * particles.area
    if bed is None:
        still_depth = volume / length
        pe_still = 0.5 * rho_water * gravity * length * still_depth ** 2
    else:
        level = bed.still_level(volume, 0.0, length)
        pe_still = rho_water * gravity * bed.still_potential(level, 0.0, length)
    return {"kinetic": m * ke, "potential": m * gravity * ysum - pe_still,
            "volume": volume, "n_water": n}
