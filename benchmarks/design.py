"""The gain designed for delay (``beyond.design.delay_gain``) against the repaired LQR gain.

    nice .venv/bin/python benchmarks/design.py      # a few minutes on two cores

For each reading of the example with a consensus gain (``examples.repaired()``, the
alternative reading) and each delay-free decay rate imposed (0, half and all of the LQR
gain's), prints the designed K, the bound the design LMI certifies, the bound the ordinary
check certifies for the new gain (Bessel-Legendre order 1, kron, uniform ray, mu = 0), the
exact limit for that gain and its delay-free decay rate, beside the given gain's.
"""

from __future__ import annotations

import time

import numpy as np

from lessonlib import examples, lmi
from lessonlib.beyond.design import delay_gain
from lessonlib.beyond.hierarchy import Legendre


def decay_rate(system) -> float:
    """The delay-free consensus decay rate: -max Re eig(A0 + sum_k A_k)."""
    rel = system.relative_system
    return -float(np.linalg.eigvals(rel.A0 + rel.Ak.sum(axis=0)).real.max())


def exact(res) -> str:
    """The exact limit along the design's ray, when ``lessonlib.beyond.margins`` is there."""
    try:
        return f"{res.exact():.4f}"
    except ModuleNotFoundError:
        return "(no margins module)"


def design_table() -> None:
    print("gain designed for delay (legendre order 1, kron), uniform direction, mu = 0")
    lqr_rate = decay_rate(examples.repaired().system)
    print(f"  repaired()'s LQR gain: delay-free decay rate {lqr_rate:.3f}")
    for ex in (examples.repaired(), examples.paper_alternative()):
        s = ex.system
        given = lmi.max_delay(s, 0.0, variant=Legendre(1), structure="kron", tol=1e-3)
        print(f"  {ex.name}: given K {np.round(s.K, 4).tolist()} certified {given:.4f}")
        for sigma in (0.0, 0.5 * lqr_rate, lqr_rate):
            t0 = time.perf_counter()
            res = delay_gain(s.A, s.B, s.adjacency, 0.0, structure="kron", order=1,
                             decay_rate=sigma, tol=1e-3)
            wall = time.perf_counter() - t0
            print(f"    decay_rate {sigma:.3f}: K {np.round(res.K, 4).tolist()} design "
                  f"{res.design_bound:.4f} certified {res.certified:.4f} exact {exact(res)} "
                  f"rate {decay_rate(res.system):.3f} eps {res.epsilon} ({wall:.0f} s)",
                  flush=True)


if __name__ == "__main__":
    design_table()
