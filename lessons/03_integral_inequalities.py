# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 03 · The integral inequalities: Lemmas 2 and 3
#
# | | |
# |---|---|
# | **You will** | state Lemma 2 (Jensen's inequality) and Lemma 3 (its split form) and prove both from Cauchy–Schwarz; evaluate both sides on real functions and see when they are tight; spot the $+Y$ misprint in Lemma 3 and say why it matters for Theorem 1 |
# | **You need** | lessons 00–02; the Cauchy–Schwarz inequality; quadratic forms $v^T X v$ with $X > 0$; numerical integration (`scipy.integrate.quad`) |
# | **Time** | about 60 minutes (35 reading and running, 25 for the four exercises, 6 points) |
#
# The derivative of Theorem 1's Lyapunov–Krasovskii functional contains integrals such as
# $-\bar\tau_k \int_{t-\bar\tau_k}^{t} \dot z^T(s) R_k \dot z(s)\,ds$ (eq. (16)). An LMI
# cannot hold an integral, so the proof bounds each one by a quadratic form in a few samples
# of $z$: Lemma 2 (eq. (1), used in eq. (18)) and Lemma 3 (eq. (2), used in eq. (19)).
# Here both sides are computed for real functions $z$, so you can see the gap.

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
from scipy.integrate import quad

import lessonlib as ll
from lessonlib import inequalities as iq

# %% [markdown]
# ## Lemma 2 (Jensen)
#
# For $X = X^T > 0$ and $\gamma > 0$,
#
# $$-\gamma \int_{t-\gamma}^{t} \dot z^T(s)\,X\,\dot z(s)\,ds \;\le\;
# \begin{bmatrix} z(t) \\ z(t-\gamma)\end{bmatrix}^T
# \begin{bmatrix} -X & X \\ X & -X\end{bmatrix}
# \begin{bmatrix} z(t) \\ z(t-\gamma)\end{bmatrix}
# = -\big(z(t) - z(t-\gamma)\big)^T X \big(z(t) - z(t-\gamma)\big).$$
#
# It is the Cauchy–Schwarz inequality $\big(\int \dot z\big)^T X \big(\int \dot z\big) \le
# \gamma \int \dot z^T X \dot z$, since $\int_{t-\gamma}^t \dot z = z(t) - z(t-\gamma)$; in
# this form it entered the stability analysis of delay systems through
# [Gu 2000](../docs/references.md#gu-2000). (With $X = C^TC$, apply the scalar
# Cauchy–Schwarz inequality to each component of $C\dot z$ and add.)
# (The paper writes the integrand as $\dot z(t+\theta)$ with limits $t-\gamma, t$; the
# integral meant is over $s \in [t-\gamma, t]$.)
#
# Take a seeded random smooth $z:\mathbb R \to \mathbb R^2$ and a random $X > 0$:

# %%
z = iq.random_function("trigonometric", n=2, seed=1)
X = iq.random_spd(2, seed=1)
gamma = 1.2
lemma2 = iq.jensen(z, gamma, X, t=0.0)
print(lemma2)
assert lemma2.holds and lemma2.gap > 0

# %% [markdown]
# The left side comes from `lessonlib`'s Gauss–Legendre quadrature. An independent check with
# `scipy.integrate.quad`, and the right side from its closed form:

# %%
integral, _ = quad(lambda s: z.derivative(s) @ X @ z.derivative(s), -gamma, 0.0,
                   epsabs=1e-13, epsrel=1e-13)
assert np.isclose(lemma2.lhs, -gamma * integral, rtol=1e-11)
d = z(0.0) - z(-gamma)
assert np.isclose(lemma2.rhs, -d @ X @ d, rtol=1e-12)

# %% [markdown]
# **When is it tight?** Cauchy–Schwarz is an equality exactly when $\dot z$ is constant, so
# Lemma 2 loses nothing on an affine $z(s) = c + v s$. On a smooth $z$ and a short interval,
# $z$ is nearly affine and the *relative* gap shrinks (like $\gamma^2$).

# %%
affine = iq.affine_function([1.0, -2.0], [0.5, 3.0])
exact = iq.jensen(affine, gamma, X)
assert abs(exact.gap) <= 1e-12 * abs(exact.lhs)
gammas = (0.1, 0.05, 0.025, 0.0125)
gaps = [iq.jensen(z, g, X).relative_gap for g in gammas]
assert np.all(np.diff(gaps) < 0)
assert 3.5 < gaps[-2] / gaps[-1] < 4.5  # halving gamma divides the relative gap by about 4

# %%
print("gamma:       ", gammas)
print("relative gap:", [f"{g:.3g}" for g in gaps])


# %% [markdown]
# ## Lemma 3 (the split bound)
#
# For $Y = Y^T > 0$, $h_1 \le \tau(t) \le h_2$ and $\zeta = \mathrm{col}\big(z(t-h_1),\
# z(t-\tau(t)),\ z(t-h_2)\big)$,
#
# $$\begin{aligned}-(h_2 - h_1) \int_{t-h_2}^{t-h_1} \dot z^T(s)\,Y\,\dot z(s)\,ds \;&\le\; \zeta^T
# \begin{bmatrix} -Y & Y & 0 \\ Y & -2Y & Y \\ 0 & Y & -Y \end{bmatrix} \zeta\\
# &= -a^T Y a - b^T Y b,\end{aligned}$$
#
# with $a = z(t-h_1) - z(t-\tau)$ and $b = z(t-\tau) - z(t-h_2)$. Proof: split the integral at
# $t - \tau$, replace $h_2 - h_1$ by each piece's (shorter) length, and apply Lemma 2 to each
# piece. Theorem 1 uses it with $h_1 = 0$, $h_2 = \bar\tau_k$, $\tau = \tau_k(t)$ (eq. (19)):
# that is how $z(t - \tau_k(t))$ and $z(t - \bar\tau_k)$ both enter $\Sigma(t)$.
#
# **A misprint.** The statement of Lemma 3 prints $+Y$ in the $(3, 3)$ entry; eq. (19) uses
# $-Y$, which is the lemma proved above.

# %%
Y = iq.random_spd(2, seed=2)
h1, h2, tau = 0.0, 1.0, 0.35
lemma3 = iq.split_bound(z, h1, h2, tau, Y)
printed = iq.split_bound(z, h1, h2, tau, Y, printed=True)
print(lemma3)
assert lemma3.holds and lemma3.gap > 0
a = z(-h1) - z(-tau)
b = z(-tau) - z(-h2)
assert np.isclose(lemma3.rhs, -a @ Y @ a - b @ Y @ b, rtol=1e-12)

# %% [markdown]
# With $+Y$ the right side grows by $2\,z(t-h_2)^T Y z(t-h_2) \ge 0$: the printed inequality
# is still *true*, only weaker. But in Theorem 1 it would put $+(I \otimes R_k)$ on the
# diagonal block of $z(t - \bar\tau_k)$, a block nothing else makes negative, so the LMI
# could never hold. The version the proof needs is the $-Y$ one.

# %%
zh2 = z(-h2)
assert np.isclose(printed.rhs - lemma3.rhs, 2 * zh2 @ Y @ zh2, rtol=1e-12)
assert printed.holds and printed.rhs >= lemma3.rhs

# %% [markdown]
# **Lemma 2 against Lemma 3.** Lemma 2 on the whole interval $[t-h_2, t-h_1]$ gives
# $-(a + b)^T Y (a + b) = -a^TYa - b^TYb - 2a^TYb$: it differs from Lemma 3 by $-2a^TYb$,
# so neither is always tighter; which one wins depends on the sign of $a^T Y b$.

# %%
whole = iq.jensen(z, h2 - h1, Y, t=-h1)
assert np.isclose(whole.rhs, lemma3.rhs - 2 * a @ Y @ b, rtol=1e-12)
assert np.isclose(whole.lhs, lemma3.lhs, rtol=1e-12)  # the same integral
print("a'Yb =", round(float(a @ Y @ b), 4), "->",
      "Lemma 3 is tighter" if lemma3.rhs < whole.rhs else "Lemma 2 is tighter")

# %% [markdown]
# ## Explore
#
# Choose the function family and its seed, the interval $[h_1, h_2]$ and the delay
# $\tau(t)$ inside it. The left panel shades the integral's interval and marks the three
# samples of $\zeta$; the bars show the integral side and the three right sides (Lemma 2 on
# the whole interval, Lemma 3, and the printed $+Y$ version).

# %%
demo = ll.teach.demos.inequality_demo()
demo

# %% [markdown]
# Driven from code (a second copy; the demo above keeps its own settings): on an affine
# $z$, Lemma 2 is an equality, and Lemma 3 is one when $\tau(t)$ sits at an end of
# $[h_1, h_2]$ but not in between.

# %%
probe = ll.teach.demos.inequality_demo(family="affine", h1=0.0, h2=1.0, tau=0.0)
values = list(probe.bars.values())  # integral side, Lemma 2, Lemma 3, printed
assert np.isclose(values[0], values[1], rtol=1e-9) and np.isclose(values[0], values[2], rtol=1e-9)
probe.set(tau=0.5)
values = list(probe.bars.values())
assert np.isclose(values[0], values[1], rtol=1e-9) and values[2] > values[0] + 1e-6
print(probe.status_text)

# %% [markdown]
# ## Exercises
#
# Replace each `None`, run the cell and the check below it.
#
# **Exercise 03.1** (2 points, one per side). For the function `w`, $\gamma = 0.8$, $X$
# below and $t = 0$, compute both sides of Lemma 2 yourself (`w(s)` and `w.derivative(s)`
# evaluate $z$ and $\dot z$; `scipy.integrate.quad` integrates).

# %%
w = ll.teach.exercises.lesson03.W          # z: a damped oscillation in R^2
X1 = ll.teach.exercises.lesson03.X
X1

# %% tags=["answer"]
my_lhs, my_rhs = None, None

# %% [markdown] tags=["solution"]
# *Solution.* The left side is $-\gamma \int_{-\gamma}^{0} \dot w^T X \dot w\,ds$ (a
# number $\le 0$); the right side is $-d^T X d$ with $d = w(0) - w(-\gamma)$.

# %% tags=["solution"]
integral, _ = quad(lambda s: w.derivative(s) @ X1 @ w.derivative(s), -0.8, 0.0,
                   epsabs=1e-12, epsrel=1e-12)
d = w(0.0) - w(-0.8)
my_lhs, my_rhs = -0.8 * integral, -d @ X1 @ d

# %%
ll.teach.exercises.lesson03.check_jensen_sides(my_lhs, my_rhs)

# %% [markdown]
# **Exercise 03.2** (2 points, a derivation). For an affine $z$ ($\dot z = v$ constant),
# find a closed form of Lemma 3's gap (right side minus left side) in terms of
# $h_1, h_2, \tau, v, Y$. Write it as a Python function `gap(h1, h2, tau, v, Y)`; the check
# compares it with the quadrature on random cases, so any equivalent form counts. One point
# for the right formula up to a constant factor.

# %% tags=["answer"]
my_gap = None

# %% [markdown] tags=["solution"]
# *Solution.* With $\dot z = v$, the left side is $-(h_2 - h_1)\cdot(h_2 - h_1)\,v^TYv$.
# The differences are $a = (\tau - h_1)\,v$ and $b = (h_2 - \tau)\,v$, so the right side is
# $-\big((\tau - h_1)^2 + (h_2 - \tau)^2\big)\,v^TYv$. With $h_2 - h_1 = (\tau - h_1) +
# (h_2 - \tau)$,
#
# $$\text{gap} = \big((h_2-h_1)^2 - (\tau-h_1)^2 - (h_2-\tau)^2\big)\,v^TYv
# = 2\,(\tau - h_1)(h_2 - \tau)\,v^T Y v,$$
#
# zero at both ends of $[h_1, h_2]$.

# %% tags=["solution"]
def my_gap(h1, h2, tau, v, Y):
    return 2 * (tau - h1) * (h2 - tau) * (v @ Y @ v)


# %%
ll.teach.exercises.lesson03.check_split_gap_formula(my_gap)

# %% [markdown]
# **Exercise 03.3** (1 point). Give a *non-constant* $z$ for which Lemma 2 is an equality on
# $[-1, 0]$: either an `iq.VectorFunction`, or two plain functions `z(s)` and `zdot(s)` of
# one number.

# %% tags=["answer"]
my_z, my_zdot = None, None

# %% [markdown] tags=["solution"]
# *Solution.* Any affine $z(s) = c + v s$ with $v \ne 0$: $\dot z = v$ is constant, which is
# exactly the equality case of Cauchy–Schwarz.

# %% tags=["solution"]
def my_z(s):
    return [1 + 3 * s, 2 - s]


def my_zdot(s):
    return [3.0, -1.0]


# %%
ll.teach.exercises.lesson03.check_jensen_equality(my_z, my_zdot)

# %% [markdown] tags=["solution"]
# A quadratic $z$ is not enough: its $\dot z$ varies, and the check reports the gap
# ($-1 \cdot \int_{-1}^0 4 s^2\,ds = -4/3$ against $-(0 - 1)^2 = -1$).

# %% tags=["solution", "slip"]
ll.teach.exercises.lesson03.check_jensen_equality(lambda s: [s**2], lambda s: [2 * s])

# %% [markdown]
# **Exercise 03.4** (1 point, a prediction). Theorem 1 uses Lemma 3 on $[h_1, h_2] =
# [0, \bar\tau_k]$ with $\tau = \tau_k(t)$. For an affine $z$ on $[h_1, h_2] = [0.3, 1.1]$,
# at which delay $\tau$ does Lemma 3 lose the most (largest gap)?

# %% tags=["answer"]
my_tau = None

# %% [markdown] tags=["solution"]
# *Solution.* By exercise 03.2 the gap $2(\tau - h_1)(h_2 - \tau)\,v^TYv$ is a downward
# parabola in $\tau$, zero at both ends: largest at the midpoint $(h_1 + h_2)/2$.

# %% tags=["solution"]
my_tau = (0.3 + 1.1) / 2

# %%
ll.teach.exercises.lesson03.check_widest_gap_delay(my_tau)
