"""Beyond the paper: what lessonlib computes that Bhusal & Subbarao do not.

``roots``      the exact oracle for constant delays: certified characteristic roots of eq. (7)
``enclosure``  a root of eq. (7) enclosed in interval arithmetic (a proof of instability)
``margins``    exact delay margins along a ray or per Laplacian mode
``compare``    Theorem 1's certified bounds and regions beside the exact ones
``hierarchy``  sharper certificates as forms of :mod:`lessonlib.lmi`: ``Wirtinger(N)``
               (time-varying delays) and ``Legendre(N)`` (constant delays)
``design``     a consensus gain designed for delay (the descriptor method)
``floquet``    periodic time-varying delays: Floquet multipliers, and a falsifier

The paper's modules never import this subpackage; its submodules load on first use.
"""

from .._lazy import lazy

__getattr__, __dir__ = lazy(__name__, ("compare", "design", "enclosure", "floquet", "hierarchy",
                                       "margins", "roots"))
