"""lessonlib: Bhusal & Subbarao's consensus paper, computed.

The model is :class:`MultiAgentSystem`; the paper-facing modules each ask one question of it:

=================  ==========================================================
``graphs``         the communication graph, Laplacians, Procedure 1
``protocol``       the protocol, eqs. (4)-(5), agent by agent
``lemma1``         Lemma 1: the relative states and the Kronecker reduction
``hypotheses``     the paper's hypotheses, each with the numbers behind it
``examples``       the numerical example as printed, another reading, a repair
``inequalities``   Lemmas 2 and 3 (Jensen-type integral inequalities)
``theorem1``       Theorem 1's matrices, block by block, and its LMI in cvxpy
``lmi``            every LMI form solved and verified: ``check``, ``max_delay``, ``region``
``delays``         delay profiles tau_k(t) and their bounds
``simulation``     what the agents do: the delayed network simulated
=================  ==========================================================

Subpackages: ``beyond`` (beyond the paper; ``beyond.hierarchy``: the Wirtinger and
Bessel-Legendre forms that ``lmi`` checks as ``variant=Wirtinger(N)``, ``Legendre(N)``;
``beyond.design``: a consensus gain designed for delay),
``exact`` (exact stability for constant delays, and Theorem 1's bounds beside it) and
``teach`` (demos, plots, exercises and the report: the only part that imports ipywidgets or
matplotlib). Submodules load on first use, so ``import lessonlib`` is fast.
"""

from __future__ import annotations

import importlib
from typing import Any

from .system import MultiAgentSystem

__version__ = "0.1.0"
__all__ = ["MultiAgentSystem", "__version__"]

_SUBMODULES = (
    "beyond", "dde", "delays", "examples", "exact", "graphs", "hypotheses",
    "inequalities", "lemma1", "lmi", "protocol", "simulation", "teach", "theorem1",
)


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'lessonlib' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES))
