"""jitcdde as an independent oracle for the delayed network (tests and benchmarks only).

jitcdde (adaptive Bogacki-Shampine, cubic-Hermite history, compiled C) is not a dependency
of lessonlib; :func:`available` says whether it and a C compiler are present, and why not.
The network is written out symbolically from the model, edge by edge, in lessonlib's sign
convention: ``x_i' = A x_i + sum_{k = (i, j)} a_ij BK (x_j - x_i)(t - tau_k(t))``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
import warnings

import numpy as np


class Unavailable(RuntimeError):
    """jitcdde is installed but cannot compile here (the tests skip with this reason)."""


@contextlib.contextmanager
def _cwd(path):
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def available() -> tuple[bool, str]:
    """Return (True, "") when jitcdde, sympy and a C compiler are present, else the reason."""
    try:
        import jitcdde  # noqa: F401
        import sympy  # noqa: F401
    except ImportError as exc:
        return False, f"jitcdde is not installed ({exc.name} missing): pip install jitcdde"
    if not any(shutil.which(c) for c in ("cc", "gcc", "clang")):
        return False, "no C compiler (cc, gcc or clang) on PATH for jitcdde"
    return True, ""


def sinusoid(mean, amplitude, frequency, phase=0.0):
    """``tau(t) = mean + amplitude sin(2 pi frequency t + phase)`` as a sympy expression."""
    import sympy
    from jitcdde import t

    return mean + amplitude * sympy.sin(2 * sympy.pi * frequency * t + phase)


def simulate(system, tau_exprs, x0, times, max_delay, tol=1e-11):
    """Integrate the network with jitcdde and return (x at times, compile s, integrate s).

    ``tau_exprs`` holds one sympy expression of ``jitcdde.t`` per edge (Procedure 1 order);
    ``max_delay`` must bound them all (jitcdde returns NaN silently when it does not).
    The past is constant ``x0``.
    """
    from jitcdde import jitcdde, t, y

    N, n = system.N, system.n
    A, BK = np.asarray(system.A), np.asarray(system.BK)
    f = []
    for i in range(N):
        for a in range(n):
            expr = sum(A[a, b] * y(i * n + b) for b in range(n) if A[a, b] != 0)
            for k, (ii, j) in enumerate(system.edges):
                if ii != i:
                    continue
                w = float(system.edge_weights[k])
                for b in range(n):
                    if BK[a, b] != 0:
                        expr += w * BK[a, b] * (y(j * n + b, t - tau_exprs[k])
                                                - y(i * n + b, t - tau_exprs[k]))
            f.append(expr)
    t0 = time.perf_counter()
    dde = jitcdde(f, max_delay=max_delay, verbose=False)
    # setuptools (which jitcdde calls to compile) reads a pyproject.toml in the working
    # directory: compile from an empty one.
    with tempfile.TemporaryDirectory() as tmp, _cwd(tmp):
        try:
            dde.compile_C(simplify=False, chunk_size=0, verbose=False, omp=False)
        except Exception as exc:  # no Python headers, a broken toolchain...
            raise Unavailable(f"jitcdde could not compile its C code here: {exc}") from exc
    t_compile = time.perf_counter() - t0
    t0 = time.perf_counter()
    dde.constant_past(np.asarray(x0, dtype=float).ravel(), time=0.0)
    dde.set_integration_parameters(atol=tol, rtol=tol, first_step=1e-4, min_step=1e-12)
    dde.adjust_diff()
    x0 = np.asarray(x0, dtype=float).ravel()
    with warnings.catch_warnings():  # loose tolerances step past several sample times
        warnings.filterwarnings("ignore", message="The target time is smaller")
        out = np.array([x0 if s <= 0 else dde.integrate(float(s)) for s in times])
    out = out.reshape(len(times), N, n)
    return out, t_compile, time.perf_counter() - t0
