r"""The distributed protocol agent by agent: eqs. (4), (5).

The Kronecker form of eq. (6) is a compact way of writing N agents that each apply the
protocol to what they receive; here the inputs are computed one agent and one edge at a
time, to check the Kronecker form against (agent ``i`` follows ``x_i' = A x_i + B u_i``,
eq. (5)).

lessonlib's convention (the form of Theorem 1)::

    u_i(t) = K sum_{j in N_i} a_ij ( x_j(t - tau_ij(t)) - x_i(t - tau_ij(t)) ),

and the protocol exactly as printed in eq. (4),
``u_i = K sum_j a_ij (x_i - x_j)``, is the same with ``K`` replaced by ``-K``
(``printed_sign=True`` below).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._validate import as_system, real_array

if TYPE_CHECKING:
    from .system import MultiAgentSystem


def control_inputs(
    system: MultiAgentSystem, x_delayed: ArrayLike, *, printed_sign: bool = False
) -> np.ndarray:
    """Return every agent's input ``u_i(t)``, shape ``(N, m)``, from the delayed states.

    Parameters
    ----------
    system : MultiAgentSystem
        Agents, gain and graph.
    x_delayed : array_like, shape (r, N, n)
        ``x_delayed[k - 1]`` holds every agent's state at ``t - tau_k(t)``, the delay of
        edge ``k`` (Procedure 1 order). Edge ``k = (i, j)`` only reads agents ``i`` and ``j``.
    printed_sign : bool
        Use the sign printed in eq. (4),
        ``u_i = K sum_j a_ij (x_i - x_j)``, instead of lessonlib's ``(x_j - x_i)``.

    Examples
    --------
    In the paper's example, only agent 1 away from the origin, at every delayed time: agent 2
    (which listens to agent 1, edge 1) reacts with ``K x_1 = -2``, the others not at all;
    the printed sign of eq. (4) gives the opposite input:

    >>> import numpy as np
    >>> from lessonlib import examples
    >>> s = examples.paper().system
    >>> x_delayed = np.zeros((s.r, s.N, s.n))
    >>> x_delayed[:, 0] = [1.0, 0.0]
    >>> control_inputs(s, x_delayed).ravel().tolist()
    [0.0, -2.0, 0.0]
    >>> control_inputs(s, x_delayed, printed_sign=True)[1].tolist()  # agent 2
    [2.0]
    """
    system = as_system(system)
    xd = real_array("x_delayed", x_delayed)
    shape = (system.r, system.N, system.n)
    if xd.shape != shape:
        raise ValueError(
            f"x_delayed must hold every agent's state at each edge's delay, shape (r, N, n) = "
            f"{shape}; got {xd.shape}"
        )
    u = np.zeros((system.N, system.m))
    for k, (i, j) in enumerate(system.edges):
        diff = xd[k, j] - xd[k, i]  # x_j(t - tau_k) - x_i(t - tau_k)
        u[i] += system.adjacency[i, j] * (system.K @ diff)
    return -u if printed_sign else u
