"""Queries on a triangle mesh, below both the particles and the transfers: point location
(walk across neighbours, brute-force fallback, batch locate) and the sub-element interpolant
whose weights both transfers and the advection use."""
from .interpolant import interpolate, subelement_weights
from .locate import (FOUND, HIT_BOUNDARY, LOST, barycentric, brute_force_locate, clamp_into,
                     locate_all, walk)

__all__ = ["FOUND", "HIT_BOUNDARY", "LOST", "barycentric", "brute_force_locate", "clamp_into",
           "locate_all", "walk", "interpolate", "subelement_weights"]
