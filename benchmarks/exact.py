"""What a proof costs: exact verification of a certificate and a root enclosure (lesson 06).

    nice python benchmarks/exact.py [--repeat 3]

For lesson 06's counterexample (``examples.v4_counterexample``: the largest box along ``d``
that the LMI as printed certifies, full matrices, mu = 0) and the robust one
(``examples.v4_counterexample_robust``), prints the certificate's margin (normalised: traces
summing to 1), the wall seconds of ``exact.verify_exactly`` and of
``beyond.enclosure.enclose_root`` on the unstable corner (best of ``--repeat``), the root and
the enclosure's half-side; and, for scale, ``verify_exactly`` on the repaired example's
``I kron X`` certificate.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lessonlib import exact, examples, lmi
from lessonlib.beyond import enclosure, roots


def best_of(repeat: int, f):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return out, min(times)


def report(name: str, result, tau, repeat: int) -> None:
    verdict, t_exact = best_of(repeat, lambda: exact.verify_exactly(result))
    side = verdict.evidence["pivots"]["-(Pi + xi^T Gamma xi)"][0]
    print(f"{name}: margin {result.margin:.3g} (numpy: largest eigenvalue of the LMI "
          f"{result.verification.max_lmi_eig:.3g}); verify_exactly on the {side} x {side} LMI: "
          f"{verdict.status}, {t_exact:.3f} s")
    if tau is None:
        return
    guess = roots.rightmost_roots(result.system, tau, k=1)[0]
    enc, t_enc = best_of(repeat, lambda: enclosure.enclose_root(result.system, tau, guess))
    ev = enc.evidence
    print(f"  unstable corner tau = {np.round(tau, 6).tolist()}: root {guess:.8f}, enclosure "
          f"half-side {ev['radius']:.3g} ({ev['boxes']} boxes), winding {ev['winding']}, Re s > 0 "
          f"on it: {ev['right_half_plane']}; enclose_root {t_enc:.3f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    system, d, corner = examples.v4_counterexample()
    scale = lmi.max_delay(system, 0.0, d, "paper", "full", tol=1e-4)
    report("lesson 06 (largest box along d)", lmi.check(system, scale * d, 0.0, "paper", "full"),
           scale * corner, a.repeat)
    system, taubar, tau = examples.v4_counterexample_robust()
    report("robust counterexample", lmi.check(system, taubar, 0.0, "paper", "full"), tau,
           a.repeat)
    ex = examples.repaired()
    report("repaired gain, sound/kron at 0.1", lmi.check(ex, 0.1, ex.mu), None, a.repeat)


if __name__ == "__main__":
    main()
