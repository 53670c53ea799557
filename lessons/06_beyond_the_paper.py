# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 06 · Beyond the paper: how good is Theorem 1, and is it true?
#
# | | |
# |---|---|
# | **You will** | measure how much of the exact stable region Theorem 1 certifies, in each form; see what the $I\otimes X$ structure costs; find, in a certified box of the LMI as printed, constant delays that are unstable (the $V_4$ gap is real); compare uniform with per-edge bounds and see the effect of $\mu$ |
# | **You need** | lessons 04 and 05 (the variants and structures of Theorem 1, the characteristic roots and delay margins) |
# | **Time** | about 75 minutes (50 reading and running, 25 for the three exercises, 6 points) |
#
# Theorem 1 gives **sufficient** delay bounds. For constant delays the exact answer is known
# (the characteristic roots, lesson 05), and Theorem 1 covers constant delays too, so every
# bound certified by a *sound* form must lie inside the exact stable region
# (`docs/theory.md`, "What Theorem 1 can be compared with"). This lesson measures the gap,
# shows what the $I \otimes X$ structure costs, and then shows that the LMI **as printed**
# can certify a delay that is not stable: the gap in the proof (the $V_4$ step of lesson 04)
# is real.

# %% tags=["setup"]
# On Colab (or wherever lessonlib is missing), install it from the repository.
import importlib.util
import subprocess
import sys

if importlib.util.find_spec("lessonlib") is None:
    subprocess.run([sys.executable, "-m", "pip", "install", "-q",
                    "lessonlib @ git+https://github.com/OWNER/lessonlib@v0.2.0"], check=True)

# %%
import numpy as np

import lessonlib as ll

repaired = ll.examples.repaired()
system, mu = repaired.system, np.array(repaired.mu)
forms = ll.theorem1.FORMS                       # every (variant, structure)

# %% [markdown]
# ## 1. Certified regions beside the exact one
#
# In the slice $(\bar\tau_1, \bar\tau_3)$ (with $\bar\tau_2 = 0$): the exact stable region
# for constant delays (grey, bounded by the delay margin on 64 rays from the origin, enough
# that refining changes nothing visible), and the largest bound each form of Theorem 1
# certifies on 6 rays (with $\mu$ as printed; dashed: the LMI as printed). Lesson 07 draws its
# regions with the same routine, `ll.beyond.compare.slice_regions`.

# %% tags=["figure"]
regions = ll.beyond.compare.slice_regions(system, mu, k1=0, k2=2, n_rays=6, tol=1e-2)
ll.teach.plotting.regions_figure(regions, "repaired gain: certified (lines) and exact (grey)")

# %%
for name, region in regions.certified.items():
    assert np.all(np.array(region.radii) <= regions.exact_radii), name   # the exact limit bounds
ratios = {name: regions.area_ratio(name) for name in regions.certified}
print("certified area / exact area in this slice:",
      ", ".join(f"{name} {ratio:.3f}" for name, ratio in ratios.items()))
assert ratios["sound/full"] > ratios["sound/kron"]                # full matrices certify more
assert max(ratios.values()) < 0.5

# %% [markdown]
# Even the best form certifies well under half of the exact region's area in this slice.
# Part of the gap is the price of a *time-varying* guarantee (the LMI also covers every
# $\tau_k(t)$ with $\dot\tau_k \le \mu_k$); part is the Jensen bounds of Lemmas 2–3, for which
# tighter inequalities exist (for instance the Wirtinger-based one of
# [Seuret & Gouaisbaut 2013](../docs/references.md#seuret-and-gouaisbaut-2013)).

# %% [markdown]
# ## 2. The $I \otimes X$ restriction
#
# With $I \otimes X$ every relative state shares one $n \times n$ matrix, so at
# $\bar\tau \to 0$ the LMI needs a **common** Lyapunov matrix for all modes
# $A - \lambda_i BK$ (lesson 04). The alternative reading of the example has stable modes
# but no common one: the printed structure certifies nothing, full matrices do.

# %%
alt = ll.examples.paper_alternative()
print(ll.hypotheses.report(alt.system)["common_lyapunov"].sentence)
by_form = {f: ll.lmi.max_delay(alt.system, alt.mu, variant=f[0], structure=f[1]) for f in forms}
print("largest uniform bound:", ", ".join(f"{v}/{st} {b:.3f}" for (v, st), b in by_form.items()))
assert by_form[("sound", "kron")] == 0 and by_form[("sound", "full")] > 0.1

# %% [markdown]
# ## 3. The $V_4$ gap: a counterexample to the LMI as printed
#
# The printed proof bounds
# $-(\bar\tau_k-\bar\tau_j)\int_{t-\bar\tau_k}^{t-\bar\tau_j}\dot z^TS_{kj}\dot z$ by an
# integral over $[t-\tau_k(t), t-\tau_j(t)]$, which needs $\tau_j(t) \ge \bar\tau_j$. A
# random search (`benchmarks/soundness.py`) found a system where this matters: three agents
# on a strongly connected graph, four edges, every hypothesis holding.

# %%
cx, d, corner = ll.examples.v4_counterexample()
assert not ll.hypotheses.report(cx).failed
printed_bound = ll.lmi.max_delay(cx, 0.0, d, variant="paper", structure="full", tol=1e-4)
taubar = printed_bound * d
assert np.allclose(taubar, ll.teach.exercises.lesson06.box()[0])     # the exercises' box
print("the box 0 <= tau_k <= taubar_k, taubar =", np.round(taubar, 5))

# %% [markdown]
# This box is the largest that the LMI as printed, with full matrices and $\mu = 0$,
# certifies along the direction $d$. Before asking the solver about the other forms,
# predict.
#
# **Exercise 06.1** (2 points, a prediction). Which forms of Theorem 1 certify this box?
# Give a list of `(variant, structure)` pairs (`ll.theorem1.FORMS` lists all four). Think
# first: what does $I\otimes X$ add to full matrices, and what would a sound form
# certifying this box prove? One point off per form too many or missing.

# %% tags=["answer"]
my_forms = None   # e.g. [("paper", "full")]

# %% [markdown] tags=["solution"]
# *Solution.* `paper`/`full` certifies it by construction. $I\otimes X$ is a special case of
# a full matrix, so `paper`/`kron` certifies at most what `paper`/`full` does, and here it
# does not (the box sits at the edge of what `paper`/`full` certifies). A sound form
# certifying the box would *prove* that every delay in it gives consensus, and the next
# cells show unstable constant delays in the box, so neither sound form can. Asking each
# form confirms it:

# %% tags=["solution"]
my_forms = [f for f in forms if ll.lmi.check(cx, taubar, 0.0, *f).feasible]
print(my_forms)

# %%
ll.teach.exercises.lesson06.check_forms_certifying(my_forms)

# %%
result = ll.lmi.check(cx, taubar, 0.0, "paper", "full")
assert result.feasible                                              # verified with numpy
evidence = result.verification
print(f"{result.verdict.mark} {result.verdict.status}: margin {result.margin:.3g}, largest "
      f"eigenvalue of Pi + xi' Gamma xi {evidence.max_lmi_eig:.3g} < 0, smallest "
      f"eigenvalue of the variables {evidence.min_variable_eig:.3g} > 0")

# %% [markdown]
# The margin is tiny: this box is the largest the LMI certifies along $d$, so the solver's
# matrices satisfy it with almost nothing to spare, and numpy's eigenvalues carry rounding
# errors of their own. To make the certificate a proof, `ll.exact.verify_exactly` reads
# every float of the certificate, of the system ($A$, $B$, $K$, the edge weights) and of
# $\bar\tau$ as the rational number it is (a float *is* a rational), assembles
# $\Pi + \xi^T\Gamma\xi$ (eqs. (9)–(12), (20)) in exact rational arithmetic, and decides each
# matrix by Sylvester's criterion: $M > 0$ exactly when every pivot of $M = LDL^T$ is
# positive.

# %%
assert result.margin < 1e-6                          # far too small to trust rounding with
exact_verdict = ll.exact.verify_exactly(result)
print(exact_verdict)
assert exact_verdict.holds                           # the strict LMI holds exactly

# %% [markdown]
# The LMI as printed certifies this box: it claims consensus for **every** delay with
# $0 \le \tau_k(t) \le \bar\tau_k$. Take constant delays at that box's corner with
# $\tau_3 = 0$ (and, to show it is not about a zero delay, $\tau_3 = \bar\tau_3/10$):

# %%
shown = []
for tau3 in (0.0, taubar[2] / 10):
    tau = taubar.copy()
    tau[2] = tau3
    root = ll.beyond.roots.rightmost_roots(cx, tau, k=1)[0]
    print(f"tau = {np.round(tau, 5)}: rightmost root {root:.5f}")
    assert root.real > 0                                            # no consensus there
    assert np.all(tau <= taubar)                                    # yet inside the box
    shown.append(tau)
sound_bound = ll.lmi.max_delay(cx, 0.0, d, variant="sound", structure="full", tol=1e-4)
assert not ll.lmi.check(cx, taubar, 0.0, "sound", "full").feasible
print(f"largest certified scale along d: printed {printed_bound:.4f}, sound {sound_bound:.4f}")

# %% [markdown]
# Those roots are floating-point numbers too. `ll.beyond.enclosure.enclose_root` proves the
# first one: it evaluates $f(s) = \det(sI - A_0 - \sum_k A_k e^{-s\tau_k})$ (eq. (7)) in
# interval arithmetic, where every result is an interval that contains the exact value, on
# small boxes covering the boundary of a tiny square around the computed root. No box's
# interval contains 0, so the winding number of $f$ around 0 along the boundary is decided,
# and by the argument principle it is the number of roots inside the square.

# %%
corner_tau = shown[0]                                # the corner with tau_3 = 0
enclosure = ll.beyond.enclosure.enclose_root(
    cx, corner_tau, ll.beyond.roots.rightmost_roots(cx, corner_tau, k=1)[0])
print(enclosure)
assert enclosure.holds and enclosure.evidence["unstable"]        # one root, Re s > 0 on it

# %% [markdown]
# **Why this is a proof.** The rational matrices $P, Q_k, R_k, S_{kj}$ satisfy the strict LMI
# of Theorem 1 as printed *exactly*: $P, Q_k, R_k, S_{kj} > 0$ and
# $\Pi + \xi^T\Gamma\xi < 0$ (equivalent to (8)) for these $\bar\tau_k$ and $\mu_k = 0$. So
# the printed theorem would claim consensus for every delay with
# $0 \le \tau_k(t) \le \bar\tau_k$ and $\dot\tau_k(t) \le 0$, constant delays included. The
# enclosure shows a root with $\operatorname{Re} s > 0$ of eq. (7) at constant delays inside
# that box: a solution growing like $e^{st}$, so no consensus there. Neither step depends on
# floating-point rounding: the first is exact rational arithmetic, the second interval
# arithmetic whose every result contains the true value.
#
# So the printed Theorem 1 (here with full matrices) is **false**: it certifies a box that
# holds an unstable constant delay. The sound variant, which applies Jensen's inequality to
# $V_4$ as it stands, certifies a smaller scale and no unstable point. The printed
# $I\otimes X$ structure rests on the same step of the proof, so it is unproven too, even
# where no counterexample is known.

# %% [markdown]
# The exact check makes the size of the margin irrelevant, but a counterexample far from the
# edge of what the LMI certifies is more telling still. A search over random systems
# (`benchmarks/counterexample.py`) found a second one, again with every hypothesis holding:
# the LMI as printed certifies its box with a margin thousands of times larger, and a corner
# of the box (the fifth delay 0) is unstable. The same two checks:

# %%
robust, robust_taubar, robust_tau = ll.examples.v4_counterexample_robust()
assert not ll.hypotheses.report(robust).failed
assert np.all(robust_tau <= robust_taubar)                      # inside the box
robust_result = ll.lmi.check(robust, robust_taubar, 0.0, "paper", "full")
print(f"taubar = {robust_taubar}: margin {robust_result.margin:.2g}, "
      f"{robust_result.margin / result.margin:,.0f} times the first box's")
robust_exact = ll.exact.verify_exactly(robust_result)
robust_enclosure = ll.beyond.enclosure.enclose_root(
    robust, robust_tau, ll.beyond.roots.rightmost_roots(robust, robust_tau, k=1)[0])
print(robust_exact, robust_enclosure, sep="\n")
assert robust_result.margin > 1000 * result.margin and robust_exact.holds
assert robust_enclosure.evidence["unstable"]
assert not ll.lmi.check(robust, robust_taubar, 0.0, "sound", "full").feasible

# %% [markdown]
# ## 4. Uniform versus non-uniform bounds
#
# Raise one bound with the others at 0 (`ll.lmi.max_delay` along the edge's axis), beside
# the exact limit for that edge alone, and compare with one uniform bound:

# %%
rows = []
for k in range(system.r):
    e = np.eye(system.r)[k]
    rows.append((k + 1, ll.lmi.max_delay(system, mu, e, tol=2e-3),
                 float(ll.beyond.margins.delay_margin(system, e))))
uniform = ll.lmi.max_delay(system, mu, variant="sound")
for k, certified, exact in rows:
    limit = f"{exact:.3f}" if np.isfinite(exact) else "none (stable for every delay on it)"
    print(f"edge {k}: certified alone {certified:.3f}   exact limit alone {limit}")
print(f"one uniform bound: {uniform:.3f}")
assert all(certified >= uniform - 2e-3 for _, certified, _ in rows)

# %% [markdown]
# ## 5. The effect of $\mu$
#
# $\mu_k$ enters only through $-(1-\mu_k)Q_k$. A faster-varying delay (larger $\mu$) can
# only shrink the certified bound, since a certificate for a larger $\mu$ also works for a
# smaller one. How much it shrinks, for the repaired gain:

# %%
rates = [0.0, 0.5, 0.9, 0.99]
bounds = [ll.lmi.max_delay(system, m, variant="sound") for m in rates]
for m, b in zip(rates, bounds, strict=True):
    print(f"mu_k = {m:4}: largest certified uniform bound {b:.3f}")
assert all(np.diff(bounds) <= 1e-3)

# %% [markdown]
# (At $\mu_k = 0.99$ the $Q_k$ terms hardly help any more; that the bound stays where it is
# says that for this system they are not what limits it.)

# %% [markdown]
# ## Exercises
#
# **Exercise 06.2** (2 points). For the repaired gain, how much does the full structure buy
# over $I \otimes X$ for one uniform bound (sound variant, $\mu$ as printed)? Give the ratio
# `max_delay(full) / max_delay(kron)` to within 2 %.

# %% tags=["answer"]
my_ratio = None

# %% [markdown] tags=["solution"]
# *Solution.* Two bisections, one per structure.

# %% tags=["solution"]
full = ll.lmi.max_delay(system, mu, variant="sound", structure="full")
kron = ll.lmi.max_delay(system, mu, variant="sound", structure="kron")
my_ratio = full / kron

# %%
ll.teach.exercises.lesson06.check_structure_gain(my_ratio)

# %% [markdown]
# **Exercise 06.3** (2 points). Section 3 showed two unstable constant delays inside the box
# that the LMI as printed certifies for the counterexample. Find **another** one: delays
# $0 \le \tau_k \le \bar\tau_k$ (the `taubar` of section 3) with a characteristic root in
# $\operatorname{Re} s > 0$.

# %% tags=["answer"]
my_unstable = None

# %% [markdown] tags=["solution"]
# *Solution.* The corner with $\tau_3 = 0$ is unstable and $\tau = \bar\tau$ itself is not
# (it lies on the ray where the certified scale is just below the margin), so follow the
# edge between them: $\tau_3 = \bar\tau_3/2$ is still unstable. (The set of unstable points
# in the box has positive volume: it is not a corner case.)

# %% tags=["solution"]
my_unstable = taubar * np.array([1.0, 1.0, 0.5, 1.0])
print(f"spectral abscissa at tau = taubar: {ll.beyond.roots.spectral_abscissa(cx, taubar):.3g}")

# %%
ll.teach.exercises.lesson06.check_unstable_in_box(my_unstable)
