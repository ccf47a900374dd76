"""Assembly into a fixed sparsity pattern (vectorised over elements, COO → CSR once).

``Pattern`` maps the nc × 3 × 3 element entries of any P1–P1 form onto CSR positions once;
assembling is then one ``bincount``. Dirichlet rows/columns are handled by a mask on the CSR data,
so the matrix keeps its pattern and stays symmetric.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class Pattern:
    def __init__(self, triangles: np.ndarray, n_nodes: int):
        rows = np.repeat(triangles, 3, axis=1).ravel()   # (nc*9,) entry (e, i, j) → tri[e, i]
        cols = np.tile(triangles, (1, 3)).ravel()        # → tri[e, j]
        keys = rows * n_nodes + cols
        uniq, self.inverse = np.unique(keys, return_inverse=True)
        self.n = n_nodes
        self.rows = uniq // n_nodes
        self.cols = uniq % n_nodes
        self.indptr = np.concatenate([[0], np.cumsum(np.bincount(self.rows, minlength=n_nodes))])
        self.indices = self.cols.astype(np.int32)
        self.nnz = uniq.size

    def assemble(self, element_matrices: np.ndarray) -> sp.csr_matrix:
        """element_matrices: (nc, 3, 3) → CSR matrix (duplicates summed)."""
        data = np.bincount(self.inverse, weights=element_matrices.ravel(), minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))

    def dirichlet_mask(self, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(entries to zero, diagonal entries to set to one) for Dirichlet ``nodes``."""
        is_d = np.zeros(self.n, dtype=bool)
        is_d[nodes] = True
        zero = is_d[self.rows] | is_d[self.cols]
        diag = zero & (self.rows == self.cols)
        return zero, diag


def stiffness_elements(areas: np.ndarray, grads: np.ndarray) -> np.ndarray:
    """A_e ∇φ_i · ∇φ_j, shape (nc, 3, 3)."""
    return areas[:, None, None] * np.einsum("eik,ejk->eij", grads, grads)


def mass_elements(areas: np.ndarray) -> np.ndarray:
    """Consistent P1 mass matrix A_e (1 + δ_ij) / 12, shape (nc, 3, 3)."""
    m = (np.ones((3, 3)) + np.eye(3)) / 12.0
    return areas[:, None, None] * m[None]


def load_grad_test(areas: np.ndarray, grads: np.ndarray, vec_p0: np.ndarray,
                   triangles: np.ndarray, n_nodes: int) -> np.ndarray:
    """∫ v · ∇φ_i for a P0 vector field v: Σ_e A_e v_e · ∇φ_i."""
    contrib = areas[:, None] * np.einsum("eik,ek->ei", grads, vec_p0)
    return np.bincount(triangles.ravel(), weights=contrib.ravel(), minlength=n_nodes)


def load_p0_test_p1(areas: np.ndarray, vec_p0: np.ndarray, triangles: np.ndarray,
                    n_nodes: int) -> np.ndarray:
    """∫ v φ_i for a P0 vector field v: Σ_e v_e A_e / 3, shape (n_nodes, 2)."""
    contrib = np.repeat((areas[:, None] * vec_p0 / 3.0)[:, None, :], 3, axis=1)  # (nc, 3, 2)
    flat = triangles.ravel()
    return np.stack([np.bincount(flat, weights=contrib[:, :, k].ravel(), minlength=n_nodes)
                     for k in range(2)], axis=1)
