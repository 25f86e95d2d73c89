"""Independent references shared by tests: discretizations by matrix exponentials."""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def van_loan(order: int, h: float, q: float, sigma_u: float):
    """``(F, G, Q)`` of the continuous chain of integrators with white noise of PSD ``q`` on
    its last state and the held input on the acceleration, by matrix exponentials: F = e^{A h},
    G = int_0^h e^{A s} B ds, Q = int_0^h e^{A s} L q L^T e^{A^T s} ds (Van Loan, 1978), plus
    the input's own noise sigma_u^2 G G^T (a new draw every step, held)."""
    n = order
    A = np.diag(np.ones(n - 1), 1)
    B = np.zeros((n, 1))
    B[1, 0] = 1.0  # the input acts on the acceleration: e'' (or z'') gets u
    L = np.zeros((n, 1))
    L[-1, 0] = 1.0
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n], M[:n, n:], M[n:, n:] = -A, q * L @ L.T, A.T
    E = expm(M * h)
    F = E[n:, n:].T
    Q = F @ E[:n, n:]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n:] = A, B
    G = expm(aug * h)[:n, n]
    return F, G, Q + sigma_u**2 * np.outer(G, G)
