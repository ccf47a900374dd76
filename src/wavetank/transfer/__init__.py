"""Particle ↔ mesh transfers, registered by name (``transfer.scheme`` in the case)."""
from ..meshquery.interpolant import interpolate, subelement_weights
from .pic_flip import TRANSFERS, CellFields, PicFlip, make_transfer
from .vertex_values import VertexAverager

__all__ = ["TRANSFERS", "make_transfer", "PicFlip", "CellFields", "VertexAverager",
           "subelement_weights", "interpolate"]
