"""The feedback Nash equilibrium of a time-varying LQ game: the coupled Riccati recursion."""

from __future__ import annotations

from collections.abc import Sequence

import jax.numpy as jnp
import numpy as np
from jax import lax

from stratexplain.ilqgames.problem import Array

__all__ = ["solve_lq_game"]


def _owner_mask(control_dims: Sequence[int]) -> np.ndarray:
    """(N, m) 0/1 matrix: row i marks player i's entries of the joint control."""
    m = int(sum(control_dims))
    mask = np.zeros((len(control_dims), m), dtype=np.float32)
    start = 0
    for i, d in enumerate(control_dims):
        mask[i, start : start + d] = 1.0
        start += d
    return mask


def solve_lq_game(
    A: Array,
    B: Array,
    Q: Array,
    N: Array | None,
    R: Array,
    q: Array,
    r: Array,
    QT: Array,
    lT: Array,
    control_dims: Sequence[int],
) -> tuple[Array, Array]:
    """Feedback Nash equilibrium of a time-varying LQ game by the coupled Riccati recursion.

    Parameters
    ----------
    A : (T, n, n), B : (T, n, m)
        Dynamics :math:`\\delta x_{k+1} = A_k \\delta x_k + B_k \\delta u_k`.
    Q : (N, T, n, n), N : (N, T, n, m) or None, R : (N, T, m, m), q : (N, T, n), r : (N, T, m)
        Each player's stage cost (see :func:`~stratexplain.ilqgames.quadratize`; ``q`` is the
        state gradient :math:`l`); ``R[i]`` is player i's Hessian in the joint control, its block
        ``R_ij`` the part in player j's control. ``N=None`` says the costs have no state-control
        cross terms (the same as zeros, without their arithmetic).
    QT : (N, n, n), lT : (N, n)
        Each player's terminal cost Hessian and gradient.
    control_dims : sequence of int
        Sizes of the players' controls.

    Returns
    -------
    P : (T, m, n), alpha : (T, m)
        The strategies :math:`\\delta u_k = -P_k \\delta x_k - \\alpha_k`.

    Notes
    -----
    Backward from :math:`Z_i = Q^T_i`, :math:`\\zeta_i = l^T_i`, at each step one linear system
    :math:`S [P \\mid \\alpha] = [Y_P \\mid Y_\\alpha]` gives every player's stationarity condition
    at once, player i's block rows being

    .. math::
        S_{ij} = R_{i,ij} + B_i^\\top Z_i B_j, \\quad
        Y_{P,i} = B_i^\\top Z_i A + N_{i,\\cdot i}^\\top, \\quad
        Y_{\\alpha,i} = B_i^\\top \\zeta_i + r_{ii}

    (:math:`R_{i,ij} = 0` for :math:`j \\ne i` and :math:`N = 0` in the reference's costs).
    With :math:`F = A - \\sum_j B_j P_j` and :math:`\\beta = -\\sum_j B_j \\alpha_j`,

    .. math::
        \\zeta_i &\\leftarrow F^\\top (\\zeta_i + Z_i \\beta) + l_i
            + \\sum_j P_j^\\top (R_{ij} \\alpha_j - r_{ij}) - N_i \\alpha, \\\\
        Z_i &\\leftarrow F^\\top Z_i F + Q_i + \\sum_j P_j^\\top R_{ij} P_j - N_i P - P^\\top N_i^\\top.

    The :math:`r_{ij}` terms matter whenever a player's cost has a gradient in a control.

    Examples
    --------
    One player, one step: the LQR gain :math:`(R + B^\\top Q^T B)^{-1} B^\\top Q^T A`.

    >>> import jax.numpy as jnp
    >>> one = jnp.ones((1, 1, 1))
    >>> P, alpha = solve_lq_game(
    ...     one, one, 0 * one[None], 0 * one[None], one[None], jnp.zeros((1, 1, 1)),
    ...     jnp.zeros((1, 1, 1)), jnp.ones((1, 1, 1)), jnp.zeros((1, 1)), (1,),
    ... )
    >>> float(P[0, 0, 0]), float(alpha[0, 0])
    (0.5, 0.0)
    """
    n = A.shape[-1]
    owner = jnp.asarray(_owner_mask(control_dims), dtype=A.dtype)  # (N, m)
    cross = N is not None  # state-control cross terms (N = None: none, skipped)

    def step(carry, inputs):
        Z, zeta = carry  # (N, n, n), (N, n)
        a, b, qq, nn, rr, ll, rv = inputs  # one step; player axis leading from qq on
        bz = jnp.einsum("am,iab->imb", b, Z)  # B' Z_i, all rows: (N, m, n)
        s = jnp.einsum("im,imk->mk", owner, bz @ b + rr)  # (m, m)
        yp = bz @ a + jnp.swapaxes(nn, 1, 2) if cross else bz @ a
        yp = jnp.einsum("im,imn->mn", owner, yp)
        ya = jnp.einsum("im,im->m", owner, jnp.einsum("am,ia->im", b, zeta) + rv)
        x = jnp.linalg.solve(s, jnp.concatenate([yp, ya[:, None]], axis=1))
        p, alpha = x[:, :n], x[:, n]
        f = a - b @ p
        beta = -b @ alpha
        rp = rr @ p  # (N, m, n)
        ra = rr @ alpha  # (N, m)
        zeta_new = (
            jnp.einsum("ba,ib->ia", f, zeta + jnp.einsum("iab,b->ia", Z, beta))
            + ll
            + jnp.einsum("mn,im->in", p, ra - rv)
        )
        z_new = jnp.einsum("ba,ibc,cd->iad", f, Z, f) + qq + jnp.einsum("mn,imk->ink", p, rp)
        if cross:
            zeta_new = zeta_new - nn @ alpha
            npm = nn @ p  # (N, n, n)
            z_new = z_new - npm - jnp.swapaxes(npm, 1, 2)
        z_new = 0.5 * (z_new + jnp.swapaxes(z_new, 1, 2))
        return (z_new, zeta_new), (p, alpha)

    if N is None:
        N = jnp.zeros((Q.shape[0], A.shape[0], 0), A.dtype)  # scanned along, never read
    per_step = (A, B, *(jnp.swapaxes(v, 0, 1) for v in (Q, N, R, q, r)))
    _, (P, alpha) = lax.scan(step, (QT, lT), per_step, reverse=True)
    return P, alpha
