# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 04 · Theorem 1: the Lyapunov–Krasovskii functional and the LMI
#
# | | |
# |---|---|
# | **You will** | state the Lyapunov–Krasovskii theorem that the proof rests on; differentiate the functional (13)–(14) term by term and follow every inequality to eq. (20), with the sound $V_4$ step beside the printed one; assemble $\xi$, $\Gamma$ and $\Pi$ block by block and turn eq. (20) into the LMI (8) by a Schur complement; explain why $I \otimes P$ needs one Lyapunov matrix common to all modes; ask a solver, and read its verdict |
# | **You need** | lessons 02 and 03 (the modes $A - \lambda_i BK$, Lemmas 2 and 3); Lyapunov's theorem for $\dot x = Ax$ ($A^TP + PA < 0$, $P > 0$); the Leibniz rule for integrals with variable limits; what an LMI and a semidefinite program are |
# | **Time** | about 120 minutes (80 reading and running, 40 for the five exercises, 9 points) |
#
# Theorem 1 says: if matrices $P, Q_k, R_k, S_{kj} > 0$ make the LMI of eq. (8) negative
# definite, then the agents reach consensus for **every** delay with
# $0 \le \tau_k(t) \le \bar\tau_k$ and $\dot\tau_k(t) \le \mu_k < 1$. This lesson works
# through the proof with numbers, takes the LMI apart block by block, checks the pieces
# against the $z$-system of lesson 02, and then asks the solver. It uses the **repaired**
# example (the printed $A, B, L, \mu$ with the LQR consensus gain of lesson 02,
# `ll.examples.repaired()`): with the printed gain nothing can be certified (lesson 02), so
# the printed example could not teach the LMI.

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
import scipy.linalg

import lessonlib as ll
from lessonlib.teach.exercises import functional as lk

example = ll.examples.repaired()
system, mu = example.system, np.array(example.mu)
d, r = system.relative_system.d, system.r          # z(t) has d = (N - 1) n entries; r edges
print(example.provenance)

# %% [markdown]
# ## The Lyapunov–Krasovskii theorem
#
# For a delay equation the state at time $t$ is not the vector $z(t)$ but the piece of
# trajectory $z_t(\theta) = z(t + \theta)$, $\theta \in [-h, 0]$, $h = \max_k \bar\tau_k$: the
# future depends on all of it. A Lyapunov function becomes a *functional* $V(t, z_t)$. The
# theorem the paper invokes at the end of its proof, in the quadratic form used for
# linear systems (see [Fridman 2014](../docs/references.md#fridman-2014) and
# [Gu, Kharitonov & Chen 2003](../docs/references.md#gu-kharitonov-and-chen-2003) for the
# general statement and its proof):
#
# > **Theorem (Lyapunov–Krasovskii).** Let $\dot z(t) = f(t, z_t)$ be linear in $z_t$, with
# > bounded coefficients. If there are $\varepsilon_1, \varepsilon_2, \varepsilon_3 > 0$ and
# > a functional $V$ with
# > $$\begin{aligned}\varepsilon_1 |z(t)|^2 \;\le\; V(t, z_t) \;\le\;& \varepsilon_2 \Big(|z(t)|^2\\
# > &+ \int_{-h}^{0} \big(|z(t+\theta)|^2 + |\dot z(t+\theta)|^2\big)\,d\theta\Big)\end{aligned}$$
# > and, along every solution, $\dot V(t, z_t) \le -\varepsilon_3 |z(t)|^2$, then $z = 0$ is
# > uniformly asymptotically (for linear equations: exponentially) stable.
#
# The lower bound makes $V$ measure the size of $z(t)$; the upper bound (which the
# quadratic functional below has automatically, with $\varepsilon_2$ from the largest
# eigenvalues of the matrices and $\bar\tau_k$) keeps $V$ finite on bounded histories;
# the derivative condition is the work. The proof of Theorem 1 is a computation of
# $\dot V$ and a chain of upper bounds on it, ending in eq. (20).

# %% [markdown]
# ## The functional
#
# With $I = I_{N-1}$ (eqs. (13)–(14)), $V = V_1 + V_2 + V_3 + V_4$ and
#
# $$\begin{aligned}
# V_1 &= z^T(t)\,(I \otimes P)\,z(t),\\
# V_2 &= \sum_k \int_{t-\tau_k(t)}^{t} z^T(s)\,(I\otimes Q_k)\,z(s)\,ds,\\
# V_3 &= \sum_k \bar\tau_k \int_{-\bar\tau_k}^{0}\!\int_{t+\theta}^{t} \dot z^T(s)\,(I\otimes R_k)\,\dot z(s)\,ds\,d\theta,\\
# V_4 &= \sum_{k<j} (\bar\tau_k - \bar\tau_j) \int_{-\bar\tau_k}^{-\bar\tau_j}\!\int_{t+\theta}^{t}
# \dot z^T(s)\,(I\otimes S_{kj})\,\dot z(s)\,ds\,d\theta .
# \end{aligned}$$
#
# $V_2, V_3 \ge 0$ because their integrands are; $V_4 \ge 0$ in either order of $\bar\tau_k$,
# $\bar\tau_j$ (when $\bar\tau_k < \bar\tau_j$ the weight and the outer integral both change
# sign). So $V \ge \lambda_{\min}(P)\,|z(t)|^2$: the theorem's lower bound. The identities
# below hold for *any* positive definite matrices, so we check them with random ones, on a
# random smooth history $z(s) \in \mathbb R^d$ and time-varying delays $\tau_k(t) \in
# [\bar\tau_k/2, \bar\tau_k]$ with $\dot\tau_k \le \mu_k$ (`lessonlib.teach.exercises.functional`
# evaluates every expression of the proof by quadrature).

# %%
certificate = lk.random_certificate(system, seed=0)     # random P, Q_k, R_k, S_kj > 0 (n x n)
taubar = np.array([0.2, 0.1, 0.15])
delays = ll.examples.delay_profiles(taubar, "time-varying", mu)
history = ll.inequalities.random_function("trigonometric", n=d, seed=0)
V = lk.Functional.of(system, certificate, taubar)
t = 1.0
parts = V.value(history, delays, t)
print("V_1..V_4 at t = 1:", np.round(parts.as_tuple(), 4))
assert min(parts.as_tuple()) >= 0
assert parts.total >= np.linalg.eigvalsh(certificate["P"]).min() * history(t) @ history(t)

# %% [markdown]
# ## Differentiating term by term, eq. (15)
#
# **$V_1$.** By the chain rule and eq. (7),
# $\dot V_1 = 2 z^T (I\otimes P)\,\dot z = 2 z^T (I\otimes P)\big[(I\otimes A)z -
# \sum_k (\bar L_k\otimes BK)\,z(t - \tau_k(t))\big]$, and by the mixed-product rule
# $(I\otimes P)(\bar L_k \otimes BK) = \bar L_k \otimes PBK$: these are the blocks
# $\Pi_{11} \ni I\otimes(A^TP + PA)$ and $\Pi_{1,2k} \ni -\bar L_k\otimes PBK$ of eq. (12).
#
# Before reading on, differentiate $V_2$ yourself.
#
# **Exercise 04.1** (2 points, a derivation). Write the time derivative of one term of
# $V_2$, $\int_{t-\tau(t)}^{t} z^T(s)\,Q\,z(s)\,ds$, as a Python function
# `dV2(z_now, z_delayed, tau_rate, Q)` of $z(t)$, $z(t - \tau(t))$, $\dot\tau(t)$ and $Q$.
# The check compares it with a finite difference of the integral, for random $z$, $Q$ and
# time-varying $\tau(t)$. One point for the Leibniz rule without the chain rule.

# %% tags=["answer"]
my_dV2 = None

# %% [markdown] tags=["solution"]
# *Solution.* The Leibniz rule for $\int_{a(t)}^{t} g(s)\,ds$ gives $g(t) - \dot a(t)\,g(a(t))$,
# and $a(t) = t - \tau(t)$ has $\dot a = 1 - \dot\tau$:
# $\dot V_2 = z^T(t) Q z(t) - (1 - \dot\tau(t))\, z^T(t-\tau(t))\,Q\,z(t-\tau(t))$.

# %% tags=["solution"]
def my_dV2(z_now, z_delayed, tau_rate, Q):
    return z_now @ Q @ z_now - (1 - tau_rate) * z_delayed @ Q @ z_delayed


# %%
ll.teach.exercises.lesson04.check_derivative_of_V2(my_dV2)

# %% [markdown]
# **$V_2$.** With the Leibniz rule,
# $\dot V_2 = \sum_k \big[z^T(t)(I\otimes Q_k)z(t) - (1 - \dot\tau_k(t))\,z^T(t-\tau_k)
# (I\otimes Q_k)\,z(t-\tau_k)\big]$: this is where the delay's *rate* enters.
#
# **$V_3$.** Exchange the order of integration: for $s \in [t - \bar\tau_k, t]$ the inner
# variable $\theta$ runs over $[-\bar\tau_k, s - t]$, so
# $V_3 = \sum_k \bar\tau_k \int_{t-\bar\tau_k}^{t} (s - t + \bar\tau_k)\,\dot z^T(s)
# (I\otimes R_k)\dot z(s)\,ds$ and
#
# $$\dot V_3 = \dot z^T(t)\Big[\sum_k \bar\tau_k^2 (I\otimes R_k)\Big]\dot z(t) - \sum_k
# \bar\tau_k \int_{t-\bar\tau_k}^{t} \dot z^T(s)(I\otimes R_k)\dot z(s)\,ds .$$
#
# **$V_4$.** The same computation on $\theta \in [-\bar\tau_k, -\bar\tau_j]$:
#
# $$\begin{aligned}\dot V_4 = {}& \dot z^T(t)\Big[\sum_{k<j} (\bar\tau_k - \bar\tau_j)^2 (I\otimes S_{kj})\Big]
# \dot z(t)\\ &- \sum_{k<j} (\bar\tau_k - \bar\tau_j) \int_{t-\bar\tau_k}^{t-\bar\tau_j} \dot
# z^T(s)(I\otimes S_{kj})\dot z(s)\,ds .\end{aligned}$$
#
# (The paper writes these integrals as $\int \dot z(t+\theta)\dots d\theta$ with the limits
# $t - \bar\tau_k$, $t$, mixing two variables of integration; the integral meant is over
# $s \in [t - \bar\tau_k, t]$.) Each formula against a central difference of the
# functional itself:

# %%
by_difference, by_formula = V.derivative(history, delays, t), V.formulas(history, delays, t)
for name, fd, fo in zip(("V_1", "V_2", "V_3", "V_4"), by_difference.as_tuple(),
                        by_formula.as_tuple(), strict=True):
    print(f"d{name}/dt at t = 1: central difference {fd:+.6f}, eq. (15) {fo:+.6f}")
assert np.allclose(by_difference.as_tuple(), by_formula.as_tuple(), rtol=1e-6, atol=1e-9)

# %% [markdown]
# ## From eq. (16) to eq. (20)
#
# **Eq. (16).** The two $\dot z^T(\cdot)\dot z$ terms add up to $\dot z^T\Gamma\dot z$ with
# $\Gamma = I\otimes\big(\sum_k\bar\tau_k^2R_k + \sum_{k<j}(\bar\tau_k-\bar\tau_j)^2S_{kj}\big)$
# (eq. (9)), and along a solution $\dot z(t) = \xi\,\Sigma(t)$ (eq. (7), with $\xi$ of
# eq. (10) and $\Sigma(t) = \mathrm{col}\big(z(t), z(t-\tau_1(t)), z(t-\bar\tau_1), \dots\big)$),
# so $\dot z^T\Gamma\dot z = \Sigma^T\xi^T\Gamma\xi\,\Sigma$.
#
# **Eq. (17), the rate bound.** $-(1 - \dot\tau_k) \le -(1 - \mu_k)$ and $Q_k > 0$, so the
# $V_2$ term is at most $-(1-\mu_k)\,z^T(t-\tau_k)(I\otimes Q_k)z(t-\tau_k)$: this is why
# $\mu_k$ appears in $\Pi_{2k,2k}$ and why $\mu_k < 1$ is needed.
#
# **Eq. (19), Lemma 3** with $h_1 = 0$, $h_2 = \bar\tau_k$, $\tau = \tau_k(t)$ and
# $Y = I\otimes R_k$ bounds the $R_k$ integral by the quadratic form of
# $\begin{bmatrix}-Y & Y & 0\\ Y & -2Y & Y\\ 0 & Y & -Y\end{bmatrix}$ in
# $(z(t), z(t-\tau_k(t)), z(t-\bar\tau_k))$: the $R_k$ entries of $\Pi$ (lesson 03).
#
# **The $S_{kj}$ integrals** remain: $-(\bar\tau_k - \bar\tau_j)\int_{t-\bar\tau_k}^{t-\bar\tau_j}
# \dot z^T (I\otimes S_{kj})\dot z\,ds$, an integral over a *fixed* window between two
# delay bounds. Bound it yourself before reading how the paper does it.
#
# **Exercise 04.2** (2 points, a derivation). Apply Lemma 2 (lesson 03) to this integral as
# it stands (take $\bar\tau_k > \bar\tau_j$). Write the bound as a Python function
# `bound(z_far, z_near, S)` of $z(t - \bar\tau_k)$, $z(t - \bar\tau_j)$ and
# $S = I\otimes S_{kj}$. Any equivalent form counts; one point for a bound that is true but
# weaker than Lemma 2's.

# %% tags=["answer"]
my_bound = None

# %% [markdown] tags=["solution"]
# *Solution.* Lemma 2 with $\gamma = \bar\tau_k - \bar\tau_j$ on the window
# $[t - \bar\tau_k, t - \bar\tau_j]$ (its "$z(t)$" is $z(t - \bar\tau_j)$, its
# "$z(t-\gamma)$" is $z(t - \bar\tau_k)$):
# $-(\bar\tau_k - \bar\tau_j)\int \dots \le -\big(z(t-\bar\tau_j) - z(t-\bar\tau_k)\big)^T S
# \big(z(t-\bar\tau_j) - z(t-\bar\tau_k)\big)$.

# %% tags=["solution"]
def my_bound(z_far, z_near, S):
    difference = z_near - z_far
    return -difference @ S @ difference


# %%
ll.teach.exercises.lesson04.check_jensen_on_V4(my_bound)

# %% [markdown]
# ### The $V_4$ step: as printed, and sound
#
# **As printed (eqs. (17)–(18)).** The paper first *replaces* the term by
# $-(\tau_k(t) - \tau_j(t))\int_{t-\tau_k(t)}^{t-\tau_j(t)}\dot z^T(I\otimes S_{kj})\dot z$,
# an integral over the window between the two *current* delays, claiming "$\le$", and
# then applies Lemma 2 there, which couples $z(t - \tau_k(t))$ and $z(t - \tau_j(t))$. The
# replacement is an upper bound only if the new window lies inside the old one, which needs
# $\tau_j(t) \ge \bar\tau_j$: false whenever the delay is below its bound
# ([errata E6](../docs/errata.md#e6-the-v4-step)).
#
# **Sound.** Apply Lemma 2 to the window as it stands (exercise 04.2): the $S_{kj}$ terms
# then couple $z(t - \bar\tau_k)$ and $z(t - \bar\tau_j)$, the blocks $2k+1$ and $2j+1$ of
# $\Sigma$. This holds for any ordering of the bounds and needs no assumption on
# $\tau_j(t)$. lessonlib offers both, `variant="paper"` and `variant="sound"`.
#
# Each step, evaluated on the history above (its left side, its right side and whether
# "$\le$" holds), first as printed, then sound:

# %%
for variant in ("paper", "sound"):
    print(f"variant {variant!r}:")
    for step in lk.steps(V, history, delays, mu, t, variant=variant):
        print(f"  {step.equation:>6} {step.what:48} {step.left:+9.4f} <= {step.right:+9.4f}: "
              f"{'holds' if step.holds else 'FAILS'}")
sound_steps = lk.steps(V, history, delays, mu, t, variant="sound")
printed_steps = lk.steps(V, history, delays, mu, t, variant="paper")
assert all(step.holds for step in sound_steps)
print(f"printed steps that fail on this history: {sum(not s.holds for s in printed_steps)}")

# %% [markdown]
# Every rate bound, every Lemma 3 step and every Lemma 2 step holds: they are theorems.
# The printed replacement of the $S_{kj}$ integrals is not, and it can fail even on a smooth
# history (the count above). It fails grossly on a history that moves only around
# $s = t - 0.05$, with constant delays $\tau = (0.08, 0.02, 0.05)$ under the bounds
# $\bar\tau = (0.3, 0.1, 0.2)$: the window $[t - 0.3, t - 0.1]$ of the pair $(1, 2)$, where
# the history is still, does not meet the window $[t - 0.08, t - 0.02]$ between the current
# delays, where it moves, so the replacement claims "almost 0 $\le$ something clearly
# negative":

# %%
wide = np.array([0.3, 0.1, 0.2])
constant = [ll.delays.Constant(tau) for tau in (0.08, 0.02, 0.05)]
moving = lk.step_history(d, at=t - 0.05, width=0.01, seed=1)
V_wide = lk.Functional.of(system, certificate, wide)
steps_wide = lk.steps(V_wide, moving, constant, mu, t, variant="paper")
replaced = next(s for s in steps_wide if s.equation == "(17)" and "S_12" in s.what)
print(f"as it stands {replaced.left:.3g} <= replaced {replaced.right:.4g}: "
      f"{'holds' if replaced.holds else 'FAILS'}")
assert not replaced.holds
assert all(s.holds for s in lk.steps(V_wide, moving, constant, mu, t, variant="sound"))

# %% [markdown]
# A failing step does not yet make the theorem false (other terms may absorb it, as they do
# in the comparison of eq. (20) below); lesson 06 finds a system where the LMI as printed certifies an unstable delay, so for the
# printed variant the gap is real.
#
# ### Eq. (20)
#
# Collecting every term, $\dot V \le \Sigma^T(t)\big[\Pi + \xi^T\Gamma\xi\big]\Sigma(t)$
# along every solution, with $\Pi$ of eqs. (11)–(12). The difference between the two sides
# is exactly the sum of the gaps of the steps (the rate bound, Lemma 3, Lemma 2). Along the
# solution that continues the smooth history above (its $\dot z(t) = \xi\Sigma(t)$):

# %%
for variant in ("sound", "paper"):
    chain = lk.along_solution(system, certificate, taubar, mu, history, delays, t, variant)
    total_gap = sum(step.gap for step in chain.steps)
    print(f"{variant}: V-dot = {chain.vdot:.4f} <= {chain.bound:.4f} (eq. (20)); "
          f"difference {chain.slack:.6f}, sum of the steps' gaps {total_gap:.6f}")
    assert np.isclose(chain.slack, total_gap, rtol=1e-9, atol=1e-9)

# %% [markdown]
# So if $\Pi + \xi^T\Gamma\xi < 0$, then $\dot V \le \lambda_{\max}(\Pi + \xi^T\Gamma\xi)\,
# |\Sigma(t)|^2 \le -\varepsilon_3|z(t)|^2$ with $\varepsilon_3 = -\lambda_{\max}(\Pi +
# \xi^T\Gamma\xi)$, since $|\Sigma(t)| \ge |z(t)|$; with $\varepsilon_1 = \lambda_{\min}(P)$
# the Lyapunov–Krasovskii theorem gives asymptotic stability of eq. (7), hence consensus
# (Lemma 1). (With the random matrices above $\Pi + \xi^T\Gamma\xi$ is not negative definite:
# the bound holds, but says nothing. The solver's job is to find matrices for which it
# does; we come back to $\varepsilon_1$ and $\varepsilon_3$ once it has.)

# %% [markdown]
# ## $\xi$: the dynamics in terms of $\Sigma$
#
# $\xi = [\,I\otimes A,\ -\bar L_1 \otimes BK,\ 0,\ \dots,\ -\bar L_r\otimes BK,\ 0\,]$
# (eq. (10)) is eq. (7) written as a matrix acting on $\Sigma$: $\dot z(t) = \xi\,
# \Sigma(t)$. The $z(t - \bar\tau_k)$ blocks are zero because the dynamics never reads them.
# Built in numpy and checked on random samples:

# %%
A0, Ak = system.relative_system.A0, system.relative_system.Ak        # eq. (7), lesson 02
n = system.n
xi = np.hstack([A0, *(np.hstack([Ak[k], np.zeros((d, d))]) for k in range(r))])
rng = np.random.default_rng(0)
z_now = rng.standard_normal(d)
z_tau = rng.standard_normal((r, d))     # z(t - tau_k(t))
z_bar = rng.standard_normal((r, d))     # z(t - taubar_k): no influence on zdot
Sigma = np.concatenate([z_now, *(np.concatenate([a, b]) for a, b in zip(z_tau, z_bar, strict=True))])
assert np.allclose(xi @ Sigma, system.relative_system.rhs(z_now, z_tau), atol=1e-12)

# %% [markdown]
# ## The LMI in cvxpy, block by block
#
# $\Gamma$ (eq. (9)) is the only place where the bounds $\bar\tau_k$ enter; $\Pi$
# (eqs. (11)–(12)) collects everything else:
#
# $$\Pi_{11} = I\otimes\big[A^TP + PA + \textstyle\sum_k (Q_k - R_k)\big],\quad
# \Pi_{1,2k} = I\otimes R_k - \bar L_k \otimes PBK,$$
# $$\Pi_{2k,2k} = I\otimes\big(-(1-\mu_k)Q_k - 2R_k - \textstyle\sum_{j<k} S_{jk} -
# \sum_{j>k} S_{kj}\big),\quad \Pi_{2k,2k+1} = I\otimes R_k,\quad \Pi_{2k+1,2k+1} = -I\otimes R_k,$$
#
# and $\Pi_{2k,2j} = I \otimes S_{kj}$: the Jensen terms of eq. (18) couple $z(t-\tau_k)$ and
# $z(t-\tau_j)$ (as printed; the sound variant puts the $S_{kj}$ terms on the blocks $2k+1$,
# $2j+1$ instead). The $R_k$ pattern is Lemma 3's matrix on $(z(t), z(t-\tau_k),
# z(t-\bar\tau_k))$, with $-Y$ (lesson 03).
#
# Here is the whole LMI in [cvxpy](https://www.cvxpy.org), one line per block, in the paper's
# notation: the unknowns $P, Q_k, R_k, S_{kj}$ are symmetric `Variable`s, the bounds are
# `Parameter`s, and `I(X)` is $I_{N-1} \otimes X$. (A `Parameter` must enter affinely for cvxpy
# to re-solve without compiling again, so the parameters are $\bar\tau_k^2$ and
# $(\bar\tau_k - \bar\tau_j)^2$ rather than $\bar\tau_k$ itself.) Read it beside the formulas,
# and change it if you like: `lessonlib` solves exactly this function, and the cell after it
# checks that it is the same text.

# %%
import inspect
import warnings

import cvxpy as cp

# Near a bound Clarabel may stop "almost solved" and cvxpy warns; the numpy check decides.
warnings.filterwarnings("ignore", "Solution may be inaccurate")

from lessonlib import MultiAgentSystem
from lessonlib.theorem1 import Theorem1LMI, checked, pairs


# %%
def model(system: MultiAgentSystem, variant: str = "sound", structure: str = "kron"
          ) -> Theorem1LMI:
    """Write Theorem 1's LMI, eqs. (8)-(12), in cvxpy in the paper's blocks (lesson 04).

    Examples
    --------
    >>> from lessonlib import examples
    >>> sorted(model(examples.repaired(), "sound", "full").variables)[:3]
    ['P', 'Q1', 'Q2']
    """
    system = checked(system, variant, structure)         # a clear error for a wrong name
    r, N, n = system.r, system.N, system.n
    d = (N - 1) * n                                      # the size of z(t)
    size = n if structure == "kron" else d               # each matrix is I kron X, or full

    def unknown(name):                                   # a symmetric matrix variable
        return cp.Variable((size, size), symmetric=True, name=name)

    def I(X):                                            # I_{N-1} kron X (X itself if full)
        return cp.kron(np.eye(N - 1), X) if structure == "kron" else X

    P = unknown("P")
    Q = [unknown(f"Q{k + 1}") for k in range(r)]
    R = [unknown(f"R{k + 1}") for k in range(r)]
    S = {(k, j): unknown(f"S{k + 1}{j + 1}") for k, j in pairs(r)}
    taubar_sq = cp.Parameter(r, nonneg=True, name="taubar_sq")    # taubar_k^2
    gap_sq = cp.Parameter((r, r), nonneg=True, name="gap_sq")     # (taubar_k - taubar_j)^2
    mu = cp.Parameter(r, nonneg=True, name="mu")

    A0, Ak = system.relative_system.A0, system.relative_system.Ak  # eq. (7)
    # the blocks of Sigma: 0 is z(t); 2k+1 is z(t - tau_k(t)); 2k+2 is z(t - taubar_k)
    Pi = [[np.zeros((d, d))] * (2 * r + 1) for _ in range(2 * r + 1)]

    def add(p, q, X):                                    # Pi is symmetric: X and X^T
        Pi[p][q] = Pi[p][q] + X
        if p != q:
            Pi[q][p] = Pi[q][p] + X.T

    add(0, 0, A0.T @ I(P) + I(P) @ A0 + sum(I(Q[k]) - I(R[k]) for k in range(r)))   # Pi_11
    for k in range(r):
        tau, bar = 2 * k + 1, 2 * k + 2
        add(0, tau, I(R[k]) + I(P) @ Ak[k])         # Pi_{1,2k} = I kron R_k - Lbar_k kron PBK
        add(tau, tau, -(1 - mu[k]) * I(Q[k]) - 2 * I(R[k]))                       # Pi_{2k,2k}
        add(tau, bar, I(R[k]))                                                  # Pi_{2k,2k+1}
        add(bar, bar, -I(R[k]))                                               # Pi_{2k+1,2k+1}
    for (k, j), X in S.items():           # Jensen on V_4: as printed (eq. (18)), or as it stands
        p, q = (2 * k + 1, 2 * j + 1) if variant == "paper" else (2 * k + 2, 2 * j + 2)
        add(p, p, -I(X))
        add(q, q, -I(X))
        add(p, q, I(X))
    Pi = cp.bmat(Pi)                                                          # eqs. (11)-(12)
    xi = np.hstack([A0, *(np.hstack([Ak[k], np.zeros((d, d))]) for k in range(r))])  # eq. (10)
    Gamma = (sum(taubar_sq[k] * I(R[k]) for k in range(r))
             + sum(gap_sq[k, j] * I(X) for (k, j), X in S.items()))                   # eq. (9)
    schur = cp.bmat([[Pi, xi.T @ Gamma], [Gamma @ xi, -Gamma]])                       # LMI (8)
    compact = Pi + xi.T @ Gamma @ xi                                                 # eq. (20)
    variables = {X.name(): X for X in (P, *Q, *R, *S.values())}
    return Theorem1LMI(variables, Pi, xi, Gamma, schur, compact, taubar_sq, gap_sq, mu)


# %%
assert inspect.getsource(model) == inspect.getsource(ll.theorem1.model)   # one text
lmi = model(system, "sound")
print(f"{len(lmi.variables)} unknown matrices {list(lmi.variables)}; Pi is "
      f"{lmi.Pi.shape[0]} x {lmi.Pi.shape[1]}, LMI (8) is {lmi.schur.shape[0]} x {lmi.schur.shape[1]}")

# %% [markdown]
# To *see* the structure, give every unknown the value $I$ and evaluate the blocks:

# %%
for X in lmi.variables.values():
    X.value = np.eye(n)
lmi.set_bounds(taubar, mu)
Pi = lmi.Pi.value


def blk(M, p, q):
    """Block (p, q) of M, 0-based: 0 = z(t), 2k+1 = z(t - tau_k(t)), 2k+2 = z(t - taubar_k)."""
    return M[p * d:(p + 1) * d, q * d:(q + 1) * d]


I_d = np.eye(d)
assert np.allclose(blk(Pi, 2, 2), -I_d - 2 * I_d)          # -I kron R_1, then S_12 and S_13
assert np.allclose(blk(Pi, 1, 2), I_d)                     # Pi_{2k,2k+1} = I kron R_1
assert np.allclose(blk(Pi, 2, 4), I_d)                     # sound: S_12 couples the taubar blocks
assert np.allclose(blk(Pi, 1, 1), -(1 - mu[0]) * I_d - 2 * I_d)
weight = sum(taubar ** 2) + sum((taubar[k] - taubar[j]) ** 2 for k, j in pairs(r))
assert np.allclose(lmi.Gamma.value, weight * I_d)           # eq. (9) with R = S = I

# %% [markdown]
# ## The Schur complement: what it is for
#
# The proof ends with $\Pi + \xi^T\Gamma\xi < 0$ (eq. (20)) and the paper states Theorem 1 as
# the LMI (8) "using the Schur complement". Both are linear in the unknowns: $\xi$ is data and
# $\Gamma$ is linear in $R_k, S_{kj}$, so $\xi^T\Gamma\xi$ is linear too. The Schur form matters
# when $\xi$ itself holds an unknown: to *design* $K$ (lesson 07) $\xi$ contains $BK$ and
# $\xi^T\Gamma\xi$ becomes a product of unknowns, while (8) keeps $\Gamma$ and $\Gamma\xi$
# apart, which a change of variables can then make linear. To check a given $K$, eq. (20) is the
# smaller LMI (one block row less) and, unlike (8), still meaningful at $\bar\tau = 0$, where
# $\Gamma = 0$ and (8) cannot be strictly negative. Work the equivalence out first.
#
# **Exercise 04.3** (1 point). For a symmetric block matrix
# $\begin{bmatrix} M_{11} & C^T \\ C & D \end{bmatrix}$ with $D < 0$, the Schur complement of
# $D$ is $M_{11} - C^T D^{-1} C$, and the block matrix is negative definite exactly when
# $D < 0$ and the complement is. Write the Schur complement of the lower-right block of the
# LMI (8), $\begin{bmatrix}\Pi & \xi^T\Gamma \\ \Gamma\xi & -\Gamma\end{bmatrix}$, as a Python
# function `schur(Pi, xi, Gamma)` returning a matrix (checked on random matrices).

# %% tags=["answer"]
my_schur = None

# %% [markdown] tags=["solution"]
# *Solution.* $C = \Gamma\xi$ and $D = -\Gamma$: $\Pi - \xi^T\Gamma(-\Gamma)^{-1}\Gamma\xi =
# \Pi + \xi^T\Gamma\xi$, the matrix of eq. (20).

# %% tags=["solution"]
def my_schur(Pi, xi, Gamma):
    return Pi + xi.T @ Gamma @ xi


# %%
ll.teach.exercises.lesson04.check_schur_complement(my_schur)

# %% [markdown]
# ## Ask the solver
#
# The LMI is homogeneous in its unknowns (scaling every matrix by 2 keeps every sign), so
# "feasible" means strictly feasible, which an interior-point solver cannot decide as posed.
# The standard fix: maximise a margin $t$ with every unknown $\succeq tI$, the LMI $\preceq -tI$
# and the traces summing to 1; the bounds are certified when $t^\star > 0$. Then numpy checks
# the matrices the solver returned (never trust the status word). Here with eq. (20), solved by
# [Clarabel](https://clarabel.org):

# %%
def solve(lmi, taubar, mu, form="compact"):
    """Maximise the margin t of an LMI of `model` at the given bounds; return t."""
    M = lmi.compact if form == "compact" else lmi.schur
    t = cp.Variable()
    unknowns = list(lmi.variables.values())
    constraints = [X >> t * np.eye(X.shape[0]) for X in unknowns]
    constraints += [(M + M.T) / 2 << -t * np.eye(M.shape[0]),
                    sum(cp.trace(X) for X in unknowns) == 1]
    lmi.set_bounds(taubar, mu)
    cp.Problem(cp.Maximize(t), constraints).solve(solver=cp.CLARABEL)
    return t.value


lmi = model(system, "sound")
margin = solve(lmi, taubar, mu)
found = {name: X.value for name, X in lmi.variables.items()}
check = ll.theorem1.blocks(system, found, taubar, mu, "sound")     # numpy, from the matrices
print(f"margin {margin:.3g}; largest eigenvalue of Pi + xi' Gamma xi "
      f"{np.linalg.eigvalsh(check.compact).max():.3g}; smallest of the unknowns "
      f"{min(np.linalg.eigvalsh(X).min() for X in found.values()):.3g}")
assert margin > 0 and np.linalg.eigvalsh(check.compact).max() < 0

# %% [markdown]
# `ll.lmi.check` does exactly this (it compiles `model` once and re-solves it for each bound)
# and says it in words; a "yes" from the LMI **as printed** rests on the unproven $V_4$ step,
# and the verdict says so:

# %%
results = {v: ll.lmi.check(system, taubar, mu, variant=v) for v in ("sound", "paper")}
for variant, result in results.items():
    print(f"{variant:5}: {result.verdict.mark} {result.verdict.status} ({result.status})")
    assert result.feasible
certified = results["sound"].certificate
Bc = ll.theorem1.blocks(system, certified, taubar, mu, "sound")
epsilon_1 = np.linalg.eigvalsh(certified["P"]).min()
epsilon_3 = -np.linalg.eigvalsh(Bc.compact).max()
print(f"Lyapunov-Krasovskii constants: V >= {epsilon_1:.3g} |z(t)|^2 and V-dot <= "
      f"-{epsilon_3:.3g} |z(t)|^2 for every delay with tau_k(t) <= {taubar}, rates <= {mu}")

# %% [markdown]
# ## The largest certified bounds, and (8) against (20)
#
# Scaling every bound by $\alpha < 1$ scales $\Gamma$ by $\alpha^2$, and $\xi^T\Gamma\xi
# \succeq 0$, so a certificate at $\bar\tau$ also works at $\alpha\bar\tau$: along a ray the
# certified set is an interval and bisection finds its end (`ll.lmi.max_delay`). Around each
# variant's largest uniform bound, our `solve` with (8) and with (20) and `ll.lmi.check` give
# the same verdict at each of 10 points (20 in all), certified below the bound and not above:

# %%
uniform = {v: ll.lmi.max_delay(system, mu, variant=v, tol=1e-4) for v in ("sound", "paper")}
for v, bound in uniform.items():
    lmi_v = model(system, v)
    grid = bound + np.linspace(-0.005, 0.005, 10)
    ours = [(solve(lmi_v, np.full(r, a), mu) > ll.lmi.MARGIN_TOL,
             solve(lmi_v, np.full(r, a), mu, "schur") > ll.lmi.MARGIN_TOL) for a in grid]
    library = [ll.lmi.check(system, a, mu, variant=v).feasible for a in grid]
    assert all(c == s == lib for (c, s), lib in zip(ours, library, strict=True))
    print(f"{v:5}: largest uniform bound {bound:.4f}; eqs. (8), (20) and ll.lmi.check agree "
          f"at {len(grid)} points in [{grid[0]:.4f}, {grid[-1]:.4f}]")

# %% [markdown]
# What about the paper's numbers? It reports $\bar\tau = (0.29, 0.18, 0.18)$ and simulates
# $(0.25, 0.16, 0.16)$. For the printed data nothing is certified (lesson 02: no consensus even
# without delay), so those numbers cannot come from them. For the repaired gain, which is *not*
# the paper's:

# %%
for label, tb in (("reported bounds", example.claimed_taubar), ("simulated delays", example.sim_delays)):
    verdicts = {v: ll.lmi.check(system, tb, mu, variant=v).verdict for v in ("sound", "paper")}
    print(f"{label} {tb}: " + "; ".join(f"{v}: {x.mark} {x.status}" for v, x in verdicts.items()))
printed = ll.examples.paper().system
assert not any(ll.lmi.check(printed, tb, mu).feasible for tb in (0.0, 0.01, 0.1))

# %% [markdown]
# ## The $I \otimes X$ structure needs a common Lyapunov matrix
#
# Every matrix of the functional is $I \otimes X$: one $n \times n$ matrix shared by all
# $N - 1$ relative states. What does that cost? Try it first.
#
# **Exercise 04.4** (2 points). For the repaired gain, give a $2\times 2$ matrix $P > 0$ with
# $(A - \lambda_i BK)^T P + P(A - \lambda_i BK) < 0$ for **both** modes $\lambda_i$ at once
# (one point if it works for one of them).

# %% tags=["answer"]
my_P = None

# %% [markdown] tags=["solution"]
# *Solution.* Lesson 02: with $K = K_{\mathrm{lqr}}/(2\lambda_{\min})$ the Riccati solution $X$
# satisfies $F_g^TX + XF_g = -I - (2g-1)XBB^TX < 0$ for every mode. (The $P$ of any
# certificate of the $I\otimes X$ form also works, by the argument below.)

# %% tags=["solution"]
my_P = scipy.linalg.solve_continuous_are(system.A, system.B, np.eye(2), np.eye(1))

# %%
ll.teach.exercises.lesson04.check_common_lyapunov(my_P)

# %% [markdown]
# **Why Theorem 1 needs one.** Put the same vector $v \in \mathbb R^d$ in every block of
# $\Sigma$, $\Sigma = \mathbf 1_{2r+1}\otimes v$. In $\Sigma^T\Pi\Sigma$ the $R_k$ terms cancel
# ($-1 + 2 - 2 + 2 - 1 = 0$ times $v^T R_k v$) and so do the $S_{kj}$ terms, in both
# variants; the $Q_k$ terms leave $\mu_k v^TQ_kv$; and $\xi\Sigma = Fv$ with
# $F = I\otimes A - \bar L\otimes BK$, the delay-free $z$-system. So
#
# $$\Sigma^T(\Pi + \xi^T\Gamma\xi)\Sigma = v^T\big(\mathcal P F + F^T\mathcal P +
# \textstyle\sum_k \mu_k\mathcal Q_k\big)v + (Fv)^T\Gamma(Fv), \qquad \mathcal P = I\otimes P,
# \ \mathcal Q_k = I\otimes Q_k .$$
#
# If the LMI holds the left side is negative, and the last two terms are $\ge 0$, so
# $\mathcal PF + F^T\mathcal P < 0$ **whatever $\bar\tau$ is**. Now take $v = w\otimes u$ with
# $\bar Lw = \lambda w$: $F(w\otimes u) = w\otimes(A - \lambda BK)u$, hence
# $u^H\big[(A - \lambda BK)^HP + P(A - \lambda BK)\big]u < 0$ for every $u$ and every
# eigenvalue $\lambda$ of $\bar L$: **one $P$ is a Lyapunov matrix for every mode**, a common
# quadratic Lyapunov function. That is much more than each mode being Hurwitz. The
# cancellation and the conclusion, with the sound certificate found above:

# %%
v = rng.standard_normal(d)
ones_v = np.tile(v, 2 * r + 1)
F = system.relative_system.delay_free_matrix
P_cert = certified["P"]
Pbig = np.kron(np.eye(system.N - 1), P_cert)
Qbig = [np.kron(np.eye(system.N - 1), certified[f"Q{k + 1}"]) for k in range(r)]
expected = v @ (Pbig @ F + F.T @ Pbig + sum(m * Q for m, Q in zip(mu, Qbig, strict=True))) @ v
assert np.isclose(ones_v @ Bc.Pi @ ones_v, expected)
for lam_i in np.linalg.eigvals(system.reduced_laplacian).real:
    mode = system.A - lam_i * system.BK
    print(f"lambda = {lam_i:.3f}: largest eigenvalue of mode'P + P mode = "
          f"{np.linalg.eigvalsh(mode.T @ P_cert + P_cert @ mode).max():.3g} < 0")

# %% [markdown]
# The "alternative reading" of the example ($B = [0, 1]^T$, the printed protocol sign) has
# stable modes but no common $P$: the printed structure certifies nothing, while full
# symmetric matrices (every step of the proof still holds) do.

# %%
alt = ll.examples.paper_alternative().system
report = ll.hypotheses.report(alt)
assert report["zero_delay_consensus"].holds and not report["common_lyapunov"].holds
small = 0.01
assert not ll.lmi.check(alt, small, mu, structure="kron").feasible
assert ll.lmi.check(alt, small, mu, structure="full").feasible
print(report["common_lyapunov"].sentence)

# %% [markdown]
# ## The LMI, live
#
# Move each $\bar\tau_k$ and $\mu_k$: every move solves and verifies the LMI and redraws
# $\Pi + \xi^T\Gamma\xi$ block by block. Switch the variant and the
# structure, or the example. **Certified region** computes, along rays, the certified set
# in the chosen slice (the other bounds held at their sliders), and the point shows where
# the sliders are. The demo opens on the repaired gain with the sound variant; switch the
# variant to "as printed" to see what the unproven LMI would certify.

# %%
demo = ll.teach.demos.theorem1_demo(variant="sound")
demo

# %% [markdown]
# Driven from code (a second copy, so the demo above keeps its opening state): just below
# the largest uniform bound the verdict is *certified*, just above it is not; with full
# matrices the alternative reading is certified at small bounds.

# %%
probe = ll.teach.demos.theorem1_demo(variant="sound")
a = uniform["sound"]
probe.set(taubar1=a - 0.005, taubar2=a - 0.005, taubar3=a - 0.005)
assert probe.verdict.holds
probe.set(taubar1=a + 0.005, taubar2=a + 0.005, taubar3=a + 0.005)
assert probe.verdict.holds is False
probe.set(example="alternative reading", structure="full", taubar1=0.01, taubar2=0.01, taubar3=0.01)
assert probe.verdict.holds
print(probe.status_text)

# %% [markdown]
# ## One more exercise
#
# **Exercise 04.5** (2 points). Write eqs. (9) and (10) in numpy, for any system:
# `xi_matrix(A0, Ak)` from the matrices of eq. (7) ($A_0$ of shape $(d, d)$, the stack $A_k$
# of shape $(r, d, d)$), and `gamma_matrix(R, S, taubar)` from a list of $r$ matrices
# $I \otimes R_k$, a dict `{(k, j): I kron S_kj}` (0-based, $k < j$) and the bounds. They are
# checked on random systems of several sizes; one point each.

# %% tags=["answer"]
my_xi = None
my_gamma = None

# %% tags=["solution"]
def my_xi(A0, Ak):
    d = A0.shape[0]
    return np.hstack([A0, *(np.hstack([A, np.zeros((d, d))]) for A in Ak)])


def my_gamma(R, S, taubar):
    return (sum(t ** 2 * Rk for t, Rk in zip(taubar, R, strict=True))
            + sum((taubar[k] - taubar[j]) ** 2 * X for (k, j), X in S.items()))


# %%
ll.teach.exercises.lesson04.check_xi_and_gamma(my_xi, my_gamma)
