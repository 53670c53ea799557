"""A hierarchy of Lyapunov-Krasovskii certificates beyond Theorem 1 (``docs/hierarchy.md``).

=====================  ===================================================================
module                 the form (``variant`` of :func:`lessonlib.lmi.check`)
=====================  ===================================================================
:mod:`.wirtinger`      ``"wirtinger"``: time-varying delays ``0 <= tau_k(t) <= taubar_k``,
                       ``tau_k' <= mu_k``: Jensen (order 0) or Wirtinger (order 1) with the
                       reciprocally convex combination (Seuret & Gouaisbaut 2013; Park, Ko
                       & Jeong 2011)
:mod:`.legendre`       ``"legendre"``: constant delays, the Bessel-Legendre hierarchy of
                       order N (Seuret & Gouaisbaut 2015)
=====================  ===================================================================

Each module writes its LMIs in cvxpy (``model``, a :class:`lessonlib._conic.LMIModel`) and
checks a certificate with its own numpy assembly (``verify``). Solving is the engine's job:
``lmi.check``, ``lmi.max_delay``, ``lmi.region`` with ``variant="wirtinger"`` or
``variant="legendre"`` and ``order=N`` (:mod:`lessonlib.lmi`).
"""

from . import legendre, wirtinger
from ._model import STRUCTURES, Certificate, Layout

__all__ = ["STRUCTURES", "Certificate", "Layout", "legendre", "wirtinger"]
