"""Triangle meshes: the array dataclass with lazy topology, and generators."""
from .read import read_mesh
from .structured import rectangle_mesh
from .triangle_mesh import MeshError, TriangleMesh

__all__ = ["TriangleMesh", "MeshError", "read_mesh", "rectangle_mesh"]
