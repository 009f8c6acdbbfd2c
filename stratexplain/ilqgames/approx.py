"""The local approximation of a game about an operating point: linear dynamics, quadratic costs.

Both work on a whole trajectory at once, the derivatives (``jax.jacfwd``, forward over reverse for
the Hessians) vmapped over the time steps.
"""

from __future__ import annotations

from typing import Any

import jax

from stratexplain.ilqgames.problem import Array, Dynamics, RunningCost

__all__ = ["linearize", "quadratize"]


def linearize(dynamics: Dynamics, xs: Array, us: Array, ks: Array) -> tuple[Array, Array]:
    """Jacobians of the dynamics along a trajectory, all steps at once.

    Parameters
    ----------
    dynamics : callable
        ``dynamics(x, u, k) -> x_next``.
    xs : array, shape (T, n)
    us : array, shape (T, m)
    ks : array of int, shape (T,)

    Returns
    -------
    A : array, shape (T, n, n)
        :math:`\\partial f / \\partial x` at each step.
    B : array, shape (T, n, m)
        :math:`\\partial f / \\partial u` at each step.

    Examples
    --------
    >>> import jax.numpy as jnp
    >>> A, B = linearize(lambda x, u, k: 2 * x + u, jnp.ones((3, 1)), jnp.ones((3, 1)), jnp.arange(3))
    >>> A.shape, float(A[0, 0, 0]), float(B[0, 0, 0])
    ((3, 1, 1), 2.0, 1.0)
    """
    return jax.vmap(jax.jacfwd(dynamics, argnums=(0, 1)))(xs, us, ks)


def quadratize(cost: RunningCost, xs: Array, us: Array, ks: Array) -> tuple[Array, ...]:
    """Gradient and Hessian of one player's running cost along a trajectory, all steps at once.

    Parameters
    ----------
    cost : callable
        ``g(x, u, k) -> scalar``.
    xs : array, shape (T, n)
    us : array, shape (T, m)
    ks : array of int, shape (T,)

    Returns
    -------
    Q : (T, n, n), N : (T, n, m), R : (T, m, m), l : (T, n), r : (T, m)
        The cost about :math:`(x_k, u_k)` to second order is
        :math:`\\tfrac12 \\delta x^\\top Q \\delta x + \\delta x^\\top N \\delta u
        + \\tfrac12 \\delta u^\\top R \\delta u + l^\\top \\delta x + r^\\top \\delta u` (plus a
        constant).
    """

    def gradient_twice(x: Array, u: Array, k: Array) -> tuple[Any, Any]:
        grad = jax.grad(cost, argnums=(0, 1))(x, u, k)
        return grad, grad

    # Forward over reverse, as jax.hessian, with the gradient as the auxiliary output: one
    # reverse pass gives both.
    hess, grad = jax.vmap(jax.jacfwd(gradient_twice, argnums=(0, 1), has_aux=True))(xs, us, ks)
    (hxx, hxu), (_, huu) = hess
    return hxx, hxu, huu, grad[0], grad[1]
