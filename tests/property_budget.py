"""Hypothesis under one convention: the same examples on every run, fresh ones on request.

The test command (``python3 tasks.py test``, and so CI) runs the ``gate`` profile:
derandomized, so every machine tries the same examples and a red run can be reproduced
anywhere, with no example database. ``LESSONLIB_EXPLORE=<factor>`` loads ``explore``: fresh
random examples, every test's budget times the factor, failures kept in ``.hypothesis/``.
Exploring is how new counterexamples are found; commit each one as a named test (as
``tests/exact/test_spectrum.py`` does for the short delays a random run found), so that the
gate keeps it.

Loaded by ``tests/conftest.py`` before any test module builds its settings. A test states
its gate budget with :func:`cases`::

    @settings(max_examples=cases(40), deadline=None)
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

#: Factor on every test's number of examples; 0 (unset) means the gate.
EXPLORE = float(os.environ.get("LESSONLIB_EXPLORE", "0") or 0)

settings.register_profile("gate", derandomize=True, database=None, deadline=None,
                          print_blob=True)
settings.register_profile("explore", derandomize=False, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("explore" if EXPLORE > 0 else "gate")


def cases(gate: int) -> int:
    """Return a test's number of examples: ``gate``, times ``LESSONLIB_EXPLORE`` if set."""
    return max(1, round(gate * EXPLORE)) if EXPLORE > 0 else gate
