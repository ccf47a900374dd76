"""Particles: state (struct of arrays), seeding, location; numba kernels in ``kernels/``."""
from .seeding import initial_cells, lattice_positions, seed_two_phase
from .state import AIR, PHASE_NAMES, WATER, Particles

__all__ = ["Particles", "WATER", "AIR", "PHASE_NAMES", "seed_two_phase", "lattice_positions",
           "initial_cells"]
