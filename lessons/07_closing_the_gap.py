# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 07 · Closing the gap: a hierarchy of certificates beyond the paper
#
# | | |
# |---|---|
# | **You will** | see where Jensen's inequality (the paper's Lemma 2) throws information away, and how the Wirtinger and Bessel-Legendre inequalities keep more of it; certify the same 3-agent example with Jensen, Wirtinger and Bessel-Legendre of increasing order and watch the certified regions grow towards the exact one, or stop at a wall set by the $I\otimes X$ structure; weigh what each order costs in LMI size and solve time; design a gain for delay and compare it with the LQR gain |
# | **You need** | lesson 03 (Jensen's inequality, Lemmas 2 and 3), lesson 04 (Theorem 1, the kron and full structures), lesson 05 (exact margins from the characteristic roots), lesson 06 (certified against exact regions) |
# | **Time** | about 80 minutes (55 reading and running, 25 for the three exercises, 6 points) |
#
# Lesson 06 measured the gap between what Theorem 1 certifies and what is true: on the
# repaired example with constant delays even the best form certifies clearly less than the
# exact limit for one uniform delay (section 5 recomputes both). This lesson closes that gap with results published after
# the paper, each one more LMI form of the same engine, `ll.lmi.check(..., variant=...,
# order=N)`:
#
# * `variant="wirtinger"`: the Wirtinger-based integral inequality
#   ([Seuret & Gouaisbaut 2013](../docs/references.md#seuret-and-gouaisbaut-2013)) with the
#   reciprocally convex combination
#   ([Park, Ko & Jeong 2011](../docs/references.md#park-ko-and-jeong-2011)), for
#   time-varying delays like Theorem 1's;
# * `variant="legendre", order=N`: the Bessel-Legendre hierarchy
#   ([Seuret & Gouaisbaut 2015](../docs/references.md#seuret-and-gouaisbaut-2015)) for
#   constant delays, $N = 0$ (Jensen), $1$ (Wirtinger), $2, 3, \dots$
#
# The derivations for this system, one delay per edge, are in `docs/hierarchy.md`; here
# are the ideas, the numbers and the price.

# %%
# On Colab (or wherever lessonlib is missing), install it from the repository.
import importlib.util
import subprocess
import sys

if importlib.util.find_spec("lessonlib") is None:
    subprocess.run([sys.executable, "-m", "pip", "install", "-q",
                    "lessonlib @ git+https://github.com/OWNER/lessonlib@v0.2.0"], check=True)

# %%
import itertools
import time

import numpy as np
from scipy.integrate import quad

import lessonlib as ll

repaired = ll.examples.repaired()
system = repaired.system                   # the printed A, B, graph; our LQR gain
legendre = ll.hierarchy.legendre

# %% [markdown]
# ## 1. Where Jensen's inequality loses
#
# Every $\dot V$ in lesson 04 ends with an integral $-\bar\tau\int_{t-\bar\tau}^{t}\dot z^TR\dot z$
# that Lemma 2, eq. (1), bounds by the end points only:
#
# $$\int_{-h}^{0}\dot x(u)^TR\,\dot x(u)\,du \;\ge\; \frac1h\,\Omega_0^TR\,\Omega_0,\qquad
# \Omega_0 = \int_{-h}^0 \dot x = x(0) - x(-h).$$
#
# Equality needs $\dot x$ constant. Any wiggle of $x$ between its end points is invisible:
# the functional pays for it in $V$ and gets nothing back in $\dot V$. The fix is Bessel's
# inequality. The Legendre polynomials shifted to $[-h, 0]$, $L_j(u) = P_j(1 + 2u/h)$, are
# orthogonal with $\int_{-h}^0 L_j^2 = h/(2j+1)$; projecting $\dot x$ on the first $N + 1$ of
# them keeps part of its energy:
#
# $$\int_{-h}^{0}\dot x^TR\,\dot x \;\ge\; \frac1h\sum_{j=0}^{N}(2j+1)\,\Omega_j^TR\,\Omega_j,
# \qquad \Omega_j = \int_{-h}^0 L_j(u)\,\dot x(u)\,du .$$
#
# $N = 0$ is Jensen's inequality. $N = 1$ is the Wirtinger-based inequality of
# Seuret & Gouaisbaut (2013), with
# $\Omega_1 = x(0) + x(-h) - \frac2h\int_{-h}^0 x$: it also sees the *average* of $x$ on the
# window. Each order adds one square, so the bounds increase with $N$, towards the integral
# itself (Parseval), and order $N$ is exact when $\dot x$ is a polynomial of degree $\le N$.
#
# An oscillation with $x(0) = x(-h)$ is the worst case for Jensen. With
# $\dot x(u) = \sin(2\pi u)$ on $[-1, 0]$ (`legendre.bessel_legendre_bounds` integrates by
# Gauss-Legendre quadrature):

# %%
integral, bounds = legendre.bessel_legendre_bounds(lambda u: np.sin(2 * np.pi * u), 1.0, 5)
print(f"integral of x'(u)^2 on [-1, 0]: {integral:.4f}")
for N, b in enumerate(bounds):
    print(f"  order N = {N}: lower bound {b:.4f}  ({100 * b / integral:5.1f} % of it)")
assert bounds[0] < 1e-12 and np.all(np.diff(bounds) >= 0) and bounds[-1] <= integral
assert bounds[1] > 0.5 * integral and bounds[3] > 0.95 * integral     # the claims below
assert abs(bounds[2] - bounds[1]) < 1e-12 and abs(bounds[4] - bounds[3]) < 1e-12

# %% [markdown]
# Jensen sees nothing at all here; order 1 recovers more than half of the energy and order 3
# nearly all of it (the percentages above; the even orders add nothing: this $\dot x$ is odd about the middle of the window, the
# even $L_j$ are even about it). In the LMI this means: the state may swing inside a delay
# window without the bound on $\dot V$ losing what the functional paid for it.
#
# **Exercise 07.1** (2 points). For $\dot x(u) = e^{u}$ on $[-1, 0]$ give the lower bounds of
# orders 0, 1 and 2, as a list of three numbers. Work them out (by hand, or with
# `scipy.integrate.quad` and `numpy.polynomial.legendre`), do not call
# `bessel_legendre_bounds`: the check does. One point for orders 0 and 1.

# %% tags=["answer"]
my_bounds = None   # [order 0, order 1, order 2]

# %% [markdown] tags=["solution"]
# *Solution.* $\Omega_0 = \int_{-1}^0 e^u = 1 - e^{-1}$. With $L_1(u) = 1 + 2u$ and
# $L_2(u) = P_2(1 + 2u) = \frac12(3(1+2u)^2 - 1)$, integrate $L_j e^u$; then
# bound$_N = \sum_{j \le N}(2j+1)\Omega_j^2$ (here $h = 1$).

# %% tags=["solution"]
def shifted_legendre(j, u, h=1.0):
    return np.polynomial.legendre.legval(1 + 2 * u / h, np.eye(j + 1)[j])


omegas = [quad(lambda u, j=j: shifted_legendre(j, u) * np.exp(u), -1.0, 0.0)[0]
          for j in range(3)]
my_bounds = list(np.cumsum([(2 * j + 1) * om ** 2 for j, om in enumerate(omegas)]))

# %% tags=["slip"]
# A common slip: the bound is a square, (Omega_0)^2 / h, not Omega_0 / h.
omega_0 = 1 - np.exp(-1.0)
ll.teach.exercises.lesson07.check_bessel_legendre_bounds(np.exp, 1.0, [omega_0] * 3)

# %%
ll.teach.exercises.lesson07.check_bessel_legendre_bounds(np.exp, 1.0, my_bounds)

# %% [markdown]
# ## 2. From an inequality to an LMI, per edge
#
# Lemma 1, eq. (7), gives the relative-state system
# $\dot z = A_0 z + \sum_k A_k z(t-\tau_k)$, one delay per edge. For constant delays $h_k$ the
# order-$N$ functional of Seuret & Gouaisbaut (2015), written per edge
# (`docs/hierarchy.md`, section 3), is
#
# $$V_N = \zeta^TP\zeta + \sum_k\int_{t-h_k}^t z^TS_kz
# + \sum_k h_k\int_{-h_k}^0\!\!\int_{t+\theta}^t \dot z^TR_k\dot z,\qquad
# \zeta = \big(z(t),\ h_k\chi_{k,0},\dots,h_k\chi_{k,N-1}\big),$$
#
# with the Legendre moments $\chi_{k,i} = \frac1{h_k}\int_{-h_k}^0 L_i(u)z(t+u)\,du$ of the
# state on each edge's window. Its derivative, with the double integral bounded by the
# inequality above, is $\xi^T\Phi_N(h)\xi$ for the augmented vector
# $\xi = (z,\ z(t-h_1),\dots,z(t-h_r),\ \chi_{k,i})$, and $\Phi_N(h) \prec 0$ is the LMI. It
# is matrix-convex in $h$ (affine plus $\sum_k h_k^2F^TR_kF \succeq 0$), so the two LMIs
# $\Phi_N(0) \prec 0$ and $\Phi_N(\bar\tau) \prec 0$ with the same matrices certify every
# constant delay $a\bar\tau$, $0 \le a \le 1$: what `lmi.max_delay` compares with the exact
# limit along a ray. The certified sets are nested: a solution of order $N$ gives one of
# order $N+1$ (take $P$ block diagonal with a small block on the new moments), so the bounds
# never decrease with $N$.
#
# For **time-varying** delays ($\dot\tau_k \le \mu_k$, as in Theorem 1) the Wirtinger form
# keeps the integrals over the fixed windows $[t - \bar\tau_k, t]$ in $\zeta$, splits the
# double integral at $t - \tau_k(t)$ and recombines the two halves by reciprocal convexity;
# $\Phi$ is affine in $\tau(t)$, so it is imposed at the $2^r$ corners of the box.
#
# Every form is solved by the same engine and every yes is verified with numpy, from the
# form's own dense assembly of its LMIs:

# %%
taubar = np.array([0.2, 0.2, 0.2])
for variant, order in (("sound", None), ("wirtinger", 0), ("legendre", 1), ("legendre", 2)):
    res = ll.lmi.check(system, taubar, 0.0, variant, "kron", order=order)
    evidence = (f"largest eigenvalue of the LMIs {res.verification.max_compact_eig:.2g}"
                if res.feasible else f"optimal margin {res.margin:.2g}")
    print(f"{res.form:20s} at taubar = 0.2, mu = 0: {res.verdict.mark} {res.verdict.status} "
          f"({evidence})")

# %% [markdown]
# ## 3. The price of each order
#
# Each order adds $r$ blocks of size $d = (N-1)n$ to $\xi$ and to $\zeta$: bigger LMIs,
# more unknowns, and an interior-point solver whose work grows much faster than the LMI's
# side (Clarabel's scaling of a semidefinite cone of side $m$ is a dense block of side
# $m(m+1)/2$). Measured here, one check each at $\bar\tau = 0.1$:

# %%
price = []
for variant, structure, order in (("sound", "kron", None), ("legendre", "kron", 0),
                                  ("legendre", "kron", 1), ("legendre", "kron", 2),
                                  ("legendre", "kron", 3), ("legendre", "full", 0),
                                  ("legendre", "full", 1)):
    engine = ll.lmi.compiled(system, variant, structure, order=order)
    res = engine.check(0.1, 0.0)
    price.append((engine.form, len(engine.lmi_sizes), engine.solved_size,
                  engine.model.n_scalars, res.solve_time))
wirtinger = ll.lmi.form_model(system, "wirtinger", "kron", 1)
print(f"{'form':20s} {'LMIs':>4} {'side':>5} {'unknowns':>8} {'Clarabel':>9}")
for form, count, side, unknowns, seconds in price:
    print(f"{form:20s} {count:4d} {side:5d} {unknowns:8d} {1e3 * seconds:7.0f} ms")
print(f"{'wirtinger N=1/kron':20s} {len(wirtinger.lmis):4d} {max(wirtinger.lmi_sizes):5d} "
      f"{wirtinger.n_scalars:8d}   (2^r corner LMIs: not solved here, benchmarks/lmi.py times it)")
sides = [side for form, _, side, _, _ in price if form.startswith("legendre") and "kron" in form]
assert sides == [16, 28, 40, 52]                      # (1 + r + r N) d with r = 3, d = 4

# %% [markdown]
# **Exercise 07.2** (2 points). Give a function `my_unknowns(N)` that returns the number of
# scalar unknowns of the order-$N$ Bessel-Legendre LMI with **full** matrices for this
# example (symmetric matrices count each pair of entries once). Derive it from the
# functional; the table above lets you test it at $N = 0, 1$. It is checked for
# $N = 0, \dots, 4$; one point if only $N = 0$ is right.

# %% tags=["answer"]
my_unknowns = None   # a function of N

# %% [markdown] tags=["solution"]
# *Solution.* With full matrices a block of $\zeta$ or $\xi$ has size $d = (N_{\rm agents}-1)n
# = 4$. $P$ acts on $\zeta$, which has $1 + rN$ blocks, so it is a symmetric matrix of side
# $(1 + rN)d$; each $S_k$ and $R_k$ acts on $z$ alone: $2r$ symmetric matrices of side $d$.

# %% tags=["solution"]
def my_unknowns(N, r=system.r, d=(system.N - 1) * system.n):
    side = (1 + r * N) * d
    return side * (side + 1) // 2 + 2 * r * d * (d + 1) // 2


# %%
ll.teach.exercises.lesson07.check_unknowns(system, my_unknowns)

# %% [markdown]
# ## 4. The classic benchmark: reproducing the published values
#
# The single-delay system $\dot x = Ax + A_dx(t-\tau)$ with
# $A = \begin{bmatrix}-2&0\\0&-0.9\end{bmatrix}$,
# $A_d = \begin{bmatrix}-1&0\\-1&-1\end{bmatrix}$ is the test bed of this literature. As two
# agents (agent 2 listens to agent 1, $B = I$, $K = -A_d$) it is eq. (7) with one edge.
# Jensen gives 4.47 ([Fridman & Shaked 2002](../docs/references.md#fridman-and-shaked-2002));
# Wirtinger 6.059 (Seuret & Gouaisbaut 2013); the exact limit for a constant delay comes
# from the characteristic roots (lesson 05). The published values certify the delay itself
# (`certify="point"`, the condition of those papers):

# %%
A = np.array([[-2.0, 0.0], [0.0, -0.9]])
Ad = np.array([[-1.0, 0.0], [-1.0, -1.0]])
bench = ll.MultiAgentSystem(A, np.eye(2), -Ad, ll.graphs.directed_path(2))
exact_bench = float(ll.exact.spectrum.delay_margin(bench))
published = {0: "4.47 (Fridman & Shaked 2002)", 1: "6.059 (Seuret & Gouaisbaut 2013)"}
bench_bounds = [ll.lmi.max_delay(bench, 0.0, variant="legendre", order=N, tol=1e-4,
                                 alpha_max=20.0, certify="point") for N in range(5)]
print(f"exact constant-delay limit: {exact_bench:.4f}")
for N, b in enumerate(bench_bounds):
    print(f"  Bessel-Legendre N = {N}: {b:.4f}   published: {published.get(N, '-')}")
assert abs(bench_bounds[0] - 4.472) < 1e-3 and abs(bench_bounds[1] - 6.059) < 1e-3
assert np.all(np.diff(bench_bounds) > -1e-4) and bench_bounds[-1] <= exact_bench
print(f"order 4 is {100 * (exact_bench - bench_bounds[-1]) / exact_bench:.2g} % below the "
      "exact limit")

# %% [markdown]
# For one delay the hierarchy closes the gap (the last line above).

# %% [markdown]
# ## 5. The 3-agent example: the structure is the wall
#
# One uniform constant delay on the repaired example, each order in both structures,
# beside the exact limit (Theorem 1's sound variant, $\mu = 0$, for reference):

# %%
exact_uniform = float(ll.exact.crossings.uniform_delay_margin(system)[0])
uniform = {}
for variant, structure, order in (("sound", "kron", None), ("sound", "full", None),
                                  ("legendre", "kron", 0), ("legendre", "kron", 1),
                                  ("legendre", "kron", 2), ("legendre", "full", 0),
                                  ("legendre", "full", 1)):
    uniform[variant, structure, order] = ll.lmi.max_delay(system, 0.0, None, variant,
                                                          structure, 5e-3, order=order)
print(f"exact uniform limit (constant delays): {exact_uniform:.3f}")
for (variant, structure, order), b in uniform.items():
    name = ll.lmi.form_name(variant, structure, order)
    print(f"  {name:20s} {b:.3f}  ({100 * b / exact_uniform:4.0f} % of the exact limit)")
assert all(b <= exact_uniform for b in uniform.values())               # every form is sound
assert uniform["legendre", "full", 1] >= 0.98 * exact_uniform          # the gap closes ...
assert uniform["legendre", "kron", 2] < 0.6 * exact_uniform            # ... but not with I x X
assert uniform["legendre", "kron", 2] - uniform["legendre", "kron", 1] < 0.05 * exact_uniform
lam = np.sort(np.real(ll.graphs.laplacian_spectrum(system.adjacency)))[1:]
print("the Laplacian modes lambda_i of this graph:", ", ".join(f"{x:.3f}" for x in lam))

# %% [markdown]
# With full matrices order 1 already certifies nearly all of the limit. With $I\otimes X$ the
# orders barely move: one matrix $X$ must serve every relative state, and the two Laplacian
# modes of this graph (printed above, far apart) pull it apart. Each mode alone is certified
# almost to its own limit at order 1, so it is not the inequality that stops the kron
# structure but the structure itself (`docs/hierarchy.md`, section 5, has the
# measured decomposition). Raising $N$ cannot remove a restriction of the unknowns.

# %% [markdown]
# ## 6. Nested certified regions, and a demo
#
# In the slice $(\bar\tau_1, \bar\tau_3)$ with $\bar\tau_2 = 0$: the exact stable region
# (grey, from the characteristic roots) and the certified region of each order, along five
# rays. The demo below computes every order once, when it is built (its progress is printed
# ray by ray); after that a move of its sliders only looks up the computed radius on
# the chosen ray and computes the rightmost characteristic root at the point. (Order 2
# with $I\otimes X$ is left out of it: in section 5 it adds almost nothing to order 1.)

# %%
demo = ll.teach.demos.hierarchy_demo()
regions = demo.regions
full = [("legendre", "full", N) for N in demo.orders["full"]]
kron = [("legendre", "kron", N) for N in demo.orders["kron"]]
for forms in (full, kron):
    for form in forms:
        assert np.all(regions.certified[form] <= regions.exact)        # sound
    for low, high in itertools.pairwise(forms):
        assert np.all(regions.certified[high] >= regions.certified[low] - demo.tol)  # nested

# %% tags=["figure"]
ll.teach.plotting.regions_figure(regions, "full matrices: Jensen (N = 0) and Wirtinger "
                                 "(N = 1) inside the exact region", forms=full)

# %% tags=["figure"]
ll.teach.plotting.regions_figure(regions, "I ⊗ X: the orders stall far inside", forms=kron)

# %%
ratios = {ll.teach.plotting.form_label(f): regions.area_ratio(f) for f in full + kron}
print("certified area / exact area in this slice:",
      ", ".join(f"{name} {ratio:.2f}" for name, ratio in ratios.items()))

# %% [markdown]
# Move the order, the structure, the direction and the scale $\alpha$ (the point is
# $\alpha(\cos\theta, 0, \sin\theta)$). The verdict says whether that order certifies every
# constant delay on the segment to the point (a lookup, exact along the ray up to the search
# tolerance), and what the rightmost characteristic root says at the point itself.

# %%
demo.set(structure="full", order=1)
demo

# %%
start = time.perf_counter()
demo.set(ray=0, scale=1.5)
assert time.perf_counter() - start < 0.2 and demo.verdict.holds   # a lookup, fast
demo.set(structure="kron", order=1)
assert demo.verdict.holds is False             # I x X does not certify it; it is stable
print(demo.status_text)

# %% [markdown]
# ## 7. A gain designed for delay
#
# So far the gain $K$ was given (the LQR gain of lesson 02) and the LMI certified it. Can
# $K$ be chosen to maximise the certified bound? The LMI is bilinear in $K$ and $P$ (through
# $PA_k$, $A_k = -\bar L_k\otimes BK$). The descriptor method of
# [Fridman & Shaked 2002](../docs/references.md#fridman-and-shaked-2002) adds the zero term
# $2(z^TP_2^T + \dot z^TP_3^T)(-\dot z + A_0z + \sum_kA_kz(t-h_k))$ to $\dot V_N$, fixes
# $P_3 = \varepsilon P_2$ and $P_2^{-1} = I\otimes X$, and after a congruence the LMI is
# linear in $X$, $W = KX$ and the other matrices; a line search on $\varepsilon$ and a
# bisection on the delay do the rest, and $K = WX^{-1}$ (`docs/hierarchy.md`, section 4).
# Maximising the bound alone drives $K$ to 0 for this marginally stable $A$ (huge margins,
# endless consensus), so the design also asks the delay-free network to decay at least at
# half the LQR gain's rate.

# %%
lqr_rate = -float(np.linalg.eigvals(system.relative_system.A0
                                    + system.relative_system.Ak.sum(axis=0)).real.max())
design = ll.design.delay_gain(system.A, system.B, system.adjacency, 0.0, structure="kron",
                              order=1, decay_rate=lqr_rate / 2, epsilons=(0.4,), tol=5e-3)
lqr_bound = ll.lmi.max_delay(system, 0.0, None, "legendre", "kron", 5e-3, order=1)
print(f"designed K = {np.round(design.K, 3).tolist()}   (LQR gain: "
      f"{np.round(system.K, 3).tolist()})")
print(f"certified uniform bound (Bessel-Legendre N = 1, I x X): designed {design.certified:.3f},"
      f" LQR {lqr_bound:.3f}")
assert design.certified > lqr_bound                     # the design wins on its own terms

# %% [markdown]
# **Exercise 07.3** (2 points). The design maximises what the LMI can *certify*. Is the
# designed network really more tolerant of delay? Give its exact uniform delay limit for
# constant delays (`design.system` is the network with the designed gain), within 0.5 %.

# %% tags=["answer"]
my_margin = None

# %% [markdown] tags=["solution"]
# *Solution.* The exact limit comes from the characteristic roots, mode by mode
# (lesson 05), not from an LMI.

# %% tags=["solution"]
my_margin = float(ll.exact.crossings.uniform_delay_margin(design.system)[0])

# %%
ll.teach.exercises.lesson07.check_designed_margin(design.system, my_margin)

# %%
rate = -float(np.linalg.eigvals(design.system.relative_system.A0
                                + design.system.relative_system.Ak.sum(axis=0)).real.max())
print(f"{'gain':9s} {'certified':>9s} {'exact limit':>11s} {'delay-free decay rate':>22s}")
print(f"{'LQR':9s} {lqr_bound:9.3f} {exact_uniform:11.3f} {lqr_rate:22.3f}")
print(f"{'designed':9s} {design.certified:9.3f} {design.exact:11.3f} {rate:22.3f}")

# %% [markdown]
# The designed gain certifies more under the same form, yet its exact limit is a little
# *lower* and it decays more slowly without delay: the design optimises the certificate, and
# the certificate is conservative (here with $I\otimes X$, far from the exact limit). Both
# networks at one uniform constant delay between the two certified bounds (certified by the
# form for the designed gain, not for the LQR gain), where both are stable:

# %% tags=["figure"]
tau = np.floor(1000 * design.certified) / 1000 * np.ones(3)     # just below the designed bound
assert lqr_bound < tau[0] <= design.certified
x0 = np.array(ll.examples.X0)
runs = [ll.simulation.simulate(s, tau, x0, 20.0) for s in (system, design.system)]
assert all(run.verdict().status == "converging" for run in runs)
said = [ll.lmi.check(s, tau, 0.0, "legendre", "kron", order=1).answer
        for s in (system, design.system)]
assert said == ["not certified", "certified"]
ll.teach.plotting.trajectories_figure(runs, [
    f"{name} gain: {word} at τ = {tau[0]:.3f} by N = 1 (I ⊗ X), simulation "
    f"{run.verdict().status}"
    for name, word, run in zip(("LQR", "designed"), said, runs, strict=True)])

# %% [markdown]
# ## Summary
#
# * Jensen's inequality keeps only the end points of the state on a delay window; the
#   Bessel-Legendre inequality of order $N$ keeps $N$ Legendre moments more, and the LMIs
#   built on it form a hierarchy whose certified sets are nested.
# * For one delay the hierarchy reproduces the published bounds and reaches the exact limit
#   by order 4 (section 4). On the 3-agent example full matrices come within a hair of it at
#   order 1; the printed $I\otimes X$ structure stalls about halfway, whatever the order
#   (section 5).
# * The price grows fast: the LMI's side grows linearly in $N$, the solver's work much
#   faster; the Wirtinger form for time-varying delays needs $2^r$ corner LMIs.
# * A gain can be designed for delay, but what it maximises is the certificate, not the
#   exact margin: always compare with the exact limit.
#
# `python -m lessonlib reproduce` prints one row per form beside the paper's claims;
# `benchmarks/lmi.py` measures every form.
