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
# The derivative of Theorem 1's Lyapunov–Krasovskii functional contains integrals such as
# $-\bar\tau_k \int_{t-\bar\tau_k}^{t} \dot z^T(s) R_k \dot z(s)\,ds$ (eq. (16)). An LMI
# cannot hold an integral, so the proof bounds each one by a quadratic form in a few samples
# of $z$: Lemma 2 (eq. (1), used in eq. (18)) and Lemma 3 (eq. (2), used in eq. (19)).
# Here both sides are computed for real functions $z$, so you can see the gap.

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
# \gamma \int \dot z^T X \dot z$, since $\int_{t-\gamma}^t \dot z = z(t) - z(t-\gamma)$.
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
# $$-(h_2 - h_1) \int_{t-h_2}^{t-h_1} \dot z^T(s)\,Y\,\dot z(s)\,ds \;\le\; \zeta^T
# \begin{bmatrix} -Y & Y & 0 \\ Y & -2Y & Y \\ 0 & Y & -Y \end{bmatrix} \zeta
# = -a^T Y a - b^T Y b,$$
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
demo = ll.teach.widgets.inequality_demo()
demo

# %% [markdown]
# Driven from code: on an affine $z$, Lemma 2 is an equality, and Lemma 3 is one when
# $\tau(t)$ sits at an end of $[h_1, h_2]$ but not in between.

# %%
demo.set(family="affine", h1=0.0, h2=1.0, tau=0.0)
bars = demo.artists["bars"].data()
values = list(bars.values())  # integral side, Lemma 2, Lemma 3, printed Lemma 3
assert np.isclose(values[0], values[1], rtol=1e-9) and np.isclose(values[0], values[2], rtol=1e-9)
demo.set(tau=0.5)
values = list(demo.artists["bars"].data().values())
assert np.isclose(values[0], values[1], rtol=1e-9) and values[2] > values[0] + 1e-6
print(demo.status_text)

# %% [markdown]
# ## Exercises
#
# Replace each `None` and run the cell. Worked solutions are in `solutions/`.
#
# **Exercise 1.** For the function `w`, $\gamma = 0.8$, $X$ below and $t = 0$, compute both
# sides of Lemma 2 yourself (`w(s)` and `w.derivative(s)` evaluate $z$ and $\dot z$;
# `scipy.integrate.quad` integrates).

# %%
w = iq.random_function("damped oscillation", n=2, seed=3)
X1 = iq.random_spd(2, seed=4)
my_lhs, my_rhs = None, None
ll.teach.exercises.check_jensen_sides(w, 0.8, X1, my_lhs, my_rhs)

# %% [markdown]
# **Exercise 2.** For an affine $z$ ($\dot z = v$ constant), find a closed form of Lemma 3's
# gap (right side minus left side) in terms of $h_1, h_2, \tau, v, Y$. Write it as a Python
# function `gap(h1, h2, tau, v, Y)`; the check compares it with the quadrature on random
# cases.

# %%
my_gap = None
ll.teach.exercises.check_split_gap_formula(my_gap)

# %% [markdown]
# **Exercise 3.** Give a *non-constant* $z$ for which Lemma 2 is an equality on $[-1, 0]$:
# either an `iq.VectorFunction`, or two plain functions `z(s)` and `zdot(s)` of one number.

# %%
my_z, my_zdot = None, None
ll.teach.exercises.check_jensen_equality(my_z, my_zdot)
