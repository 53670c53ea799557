"""What the forms of the hierarchy share: named signals, the two structures, the certificate.

Each form (:mod:`~lessonlib.hierarchy.wirtinger`, :mod:`~lessonlib.hierarchy.legendre`) writes
its LMIs in the block notation of its paper, on an augmented vector ``xi`` made of named
blocks of size ``d = (N-1) n`` (:class:`Layout`), and hands them to
:func:`lessonlib._conic.margin_problem`. The result is a :class:`lessonlib._conic.LMIModel`,
the one model type that :class:`lessonlib.lmi.Engine` compiles and checks for every form.

Structures (``docs/hierarchy.md``, section 1). A Lyapunov matrix on ``b`` signals is either a
full symmetric ``b d x b d`` matrix (``"full"``) or ``T^T (I_{N-1} kron X) T`` with ``X`` of size
``b n`` and ``T`` the permutation that reorders the augmented vector from block-major
(signal, agent, state) to agent-major (agent, signal, state) order (``"kron"``): each
``n x n`` sub-block ``(i, j)`` of the matrix is then ``I_{N-1} kron X_ij``, the printed structure
of Theorem 1 applied block by block.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from .._certify import validate_system
from ..system import MultiAgentSystem

STRUCTURES = ("kron", "full")


@dataclass(frozen=True)
class Certificate:
    """The matrices a form of the hierarchy found, by name, and the form they belong to.

    Attributes
    ----------
    mats : mapping of str to numpy.ndarray
        ``P``, ``S1``, ``R1``, ... (the small ``X`` of ``I kron X`` for the kron structure).
    form : str
        ``"wirtinger"`` or ``"legendre"``.
    structure : str
        ``"kron"`` or ``"full"``.
    order : int
        The order of the integral inequality.
    certify : str
        What a Bessel-Legendre certificate proves (``"segment"``, ``"box"``, ``"point"``);
        empty for the Wirtinger form.
    """

    mats: Mapping[str, np.ndarray]
    form: str
    structure: str
    order: int
    certify: str = ""

    def matrices(self) -> dict[str, np.ndarray]:
        """All matrices by name (as :meth:`lessonlib.theorem1.Certificate.matrices`)."""
        return dict(self.mats)


def check_order(order: int, orders: tuple[int, int], form: str) -> int:
    """Return ``order`` as an int, or raise ``ValueError`` unless it is in ``orders``."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
        raise ValueError(f"order must be a non-negative integer; got {order!r}")
    if order < 0:
        raise ValueError(f"order must be a non-negative integer; got {order}")
    if not orders[0] <= order <= orders[1]:
        raise ValueError(f"the {form} form has orders {orders[0]}..{orders[1]}; got order = "
                         f"{order} (variant='legendre' has the higher orders)")
    return int(order)


def check_structure(structure: str) -> None:
    """Raise ``ValueError`` unless ``structure`` is ``"kron"`` or ``"full"``."""
    if structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {STRUCTURES}; got {structure!r}")


def check_arguments(system: MultiAgentSystem, structure: str, order: int,
                    orders: tuple[int, int], form: str) -> int:
    """Check a form's system, structure and order (raising ``ValueError``); return the order."""
    validate_system(system)
    check_structure(structure)
    return check_order(order, orders, form)


# ------------------------------------------------------------------ named signals
class Layout:
    """The augmented vector ``xi`` as named blocks of size ``d``, and its selection matrices.

    Parameters
    ----------
    names : sequence of str
        The blocks of ``xi`` in order (``"z"``, ``"z_h1"``, ``"chi1_0"``, ...).
    d : int
        The size of each block, ``(N-1) n``.

    Examples
    --------
    >>> xi = Layout(["z", "z_h1"], 2)
    >>> xi.signal({"z": 1.0, "z_h1": -1.0})  # z(t) - z(t - h_1)
    array([[ 1.,  0., -1.,  0.],
           [ 0.,  1.,  0., -1.]])
    """

    def __init__(self, names: Sequence[str], d: int) -> None:
        self.names = tuple(names)
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"block names must be distinct; got {self.names}")
        self.d = int(d)
        self._index = {name: i for i, name in enumerate(self.names)}

    @property
    def blocks(self) -> int:
        """The number of blocks of ``xi``."""
        return len(self.names)

    def index(self, name: str) -> int:
        """Return the position of block ``name`` in ``xi``."""
        return self._index[name]

    def signal(self, terms: Mapping[str, float | np.ndarray]) -> np.ndarray:
        """Return the ``d x (blocks d)`` matrix ``E`` with ``E xi = sum_b M_b xi_b``.

        Each coefficient is a scalar (times the identity) or a ``d x d`` matrix.
        """
        d = self.d
        out = np.zeros((d, self.blocks * d))
        for name, M in terms.items():
            b = self._index[name]
            out[:, b * d:(b + 1) * d] += M * np.eye(d) if np.ndim(M) == 0 else M
        return out


# ------------------------------------------------------------------ structures
def agent_major(blocks: int, copies: int, n: int) -> np.ndarray:
    """Return ``T`` with ``T v`` in (agent, block, state) order, ``v`` in (block, agent, state)."""
    size = blocks * copies * n
    T = np.zeros((size, size))
    for i in range(blocks):
        for a in range(copies):
            for s in range(n):
                T[a * blocks * n + i * n + s, i * copies * n + a * n + s] = 1.0
    return T


def structured_matrix(name: str, blocks: int, system: MultiAgentSystem, structure: str, *,
                      symmetric: bool = True) -> tuple[cp.Variable, cp.Expression]:
    """Return a variable on ``blocks`` signals and its embedding of side ``blocks d``.

    ``symmetric=False`` gives a square slack matrix (the reciprocally convex ``X_k``), with
    the same structure.
    """
    copies, n = system.N - 1, system.n
    side = blocks * (copies * n if structure == "full" else n)
    X = cp.Variable((side, side), symmetric=symmetric, name=name)
    if structure == "full" or copies == 1:
        return X, X
    T = agent_major(blocks, copies, n)
    return X, T.T @ cp.kron(np.eye(copies), X) @ T


def embed(X: np.ndarray, blocks: int, system: MultiAgentSystem, structure: str) -> np.ndarray:
    """numpy: the matrix of side ``blocks d`` that the variable ``X`` stands for.

    Written with explicit indices (not :func:`agent_major`), so that the forms' ``verify``
    functions do not share the cvxpy code's embedding: entry ``(i, a, s), (j, a, s')`` of the
    embedded matrix is ``X[i n + s, j n + s']`` for each agent ``a``, all other entries are 0.
    """
    X = np.asarray(X, dtype=float)
    if structure == "full":
        return X
    copies, n = system.N - 1, system.n
    d = copies * n
    out = np.zeros((blocks * d, blocks * d))
    for a in range(copies):
        for i in range(blocks):
            for j in range(blocks):
                out[i * d + a * n: i * d + (a + 1) * n, j * d + a * n: j * d + (a + 1) * n] = \
                    X[i * n:(i + 1) * n, j * n:(j + 1) * n]
    return out


def symmetric(expr: cp.Expression) -> cp.Expression:
    """``(M + M^T) / 2``: an expression cvxpy knows to be symmetric."""
    return (expr + expr.T) / 2


__all__ = ["STRUCTURES", "Certificate", "Layout", "agent_major", "check_arguments", "check_order",
           "check_structure", "embed", "structured_matrix", "symmetric"]
