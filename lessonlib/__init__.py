"""lessonlib: Bhusal & Subbarao's consensus paper, computed.

The model is :class:`MultiAgentSystem`; each paper-facing module asks one question of it:

=================  ==========================================================
``graphs``         the communication graph, Laplacians, Procedure 1
``protocol``       the protocol, eqs. (4)-(5), agent by agent
``lemma1``         Lemma 1: relative states and the Kronecker reduction
``hypotheses``     the paper's hypotheses, each with the numbers behind it
``examples``       the numerical example as printed, another reading, a repair
``inequalities``   Lemmas 2 and 3 (Jensen-type integral inequalities)
``theorem1``       Theorem 1's LMI in cvxpy, block by block, and its numpy check
``lmi``            the verified engine: ``check``, ``max_delay``, ``region``
``exact``          a certificate of Theorem 1 checked in exact rational arithmetic
``delays``         delay profiles tau_k(t) and their bounds
``simulation``     what the agents do: the delayed network simulated
=================  ==========================================================

``beyond`` holds what lies beyond the paper (exact stability for constant delays, the
certificates sharper than Jensen, a gain designed for delay) and ``teach`` the demos,
figures, exercises and report; the paper's modules import neither. Submodules load on first
use, so ``import lessonlib`` is fast.
"""

from ._guard import TooLarge, no_limits
from ._lazy import lazy
from .system import MultiAgentSystem

__version__ = "0.2.0"
__all__ = ["MultiAgentSystem", "TooLarge", "__version__", "no_limits"]

_SUBMODULES = ("beyond", "dde", "delays", "exact", "examples", "graphs", "hypotheses",
               "inequalities", "lemma1", "lmi", "protocol", "simulation", "teach", "theorem1")
__getattr__, __dir__ = lazy(__name__, _SUBMODULES)
