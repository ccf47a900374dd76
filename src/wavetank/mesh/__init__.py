"""Triangle meshes: the array dataclass with lazy topology, and generators."""
from .structured import rectangle_mesh
from .triangle_mesh import MeshError, TriangleMesh

__all__ = ["TriangleMesh", "MeshError", "rectangle_mesh"]
