# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 05 · The numerical example, reproduced honestly
#
# | | |
# |---|---|
# | **You will** | know what the characteristic equation of a delay system is, why it has infinitely many roots, how the rightmost ones are computed and what a delay margin is, checked against Lambert W and a classical result; write the method of steps (RK4 with a cubic Hermite history) and check it against an exact solution and against `lessonlib`; use the exact answer as the judge of the paper's example in three readings; read a root as a growth rate and a period; recompute the paper's Figure 1 where Theorem 1 does hold |
# | **You need** | lessons 02 and 04; complex exponentials $e^{st}$; what a branch of a multivalued function is (for Lambert W) |
# | **Time** | about 100 minutes (60 reading and running, 40 for the six exercises, 10 points) |
#
# Section V of the paper takes three agents with
# $A = \begin{bmatrix}-2 & 2\\ -1 & 1\end{bmatrix}$, $B = [1, 0]^T$ (eq. (21)), $K = [-2, -0.5]$,
# the graph of eq. (22) and rate bounds $\mu = (0.7, 0.8, 0.9)$, and reports two things:
#
# * solving the LMI of eq. (8) gives the delay bounds $\bar\tau = (0.29, 0.18, 0.18)$;
# * with delays $\tau = (0.25, 0.16, 0.16)$ (Figure 1) the agents reach consensus.
#
# This lesson checks both claims for three readings of the data (`ll.examples`): the data
# **as printed**, an **alternative reading** ($B = [0, 1]^T$ with the protocol's printed
# sign), and the printed $A, B, L, \mu$ with the **repaired** (LQR) gain of lesson 02, which
# is ours, not the paper's. For each: the hypotheses, Theorem 1's bounds (both variants,
# both matrix structures), the exact limit for constant delays, and simulations. First, where
# that exact limit comes from, and how a delay equation is simulated.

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
from scipy.special import lambertw

import lessonlib as ll

printed, alternative, repaired = ll.examples.all_examples()
claimed, sim_delays = np.array(printed.claimed_taubar), np.array(printed.sim_delays)
mu = np.array(printed.mu)
x0 = np.array(ll.examples.X0)   # the paper prints no initial states: ours
print("claimed bounds", claimed, " simulated delays", sim_delays, " mu", mu)

# %% [markdown]
# ## 0. The exact answer for constant delays: the characteristic equation
#
# For **constant** delays, eq. (7) is $\dot z(t) = A_0 z(t) + \sum_k A_k z(t - \tau_k)$ with
# $A_0 = I\otimes A$ and $A_k = -\bar L_k\otimes BK$. Try an exponential solution
# $z(t) = e^{st}v$: it solves the equation exactly when
#
# $$\Delta(s)\,v = 0, \qquad \Delta(s) = sI - A_0 - \sum_k A_k e^{-s\tau_k},$$
#
# i.e. when $s$ is a root of the **characteristic equation** $\det\Delta(s) = 0$. Because of
# the exponentials this is not a polynomial: it has **infinitely many roots**. For a
# *retarded* equation like ours (no delayed $\dot z$) only finitely many lie to the right
# of any vertical line, so there is a rightmost root, and the equation is exponentially
# stable exactly when every root has $\operatorname{Re} s < 0$
# ([Hale & Verduyn Lunel 1993](../docs/references.md#hale-and-verduyn-lunel-1993)). The
# largest real part is the **spectral abscissa**.
#
# **The scalar case, by hand.** For $\dot x = a x + b x(t - \tau)$ the equation is
# $s - a - b e^{-s\tau} = 0$. Multiply by $\tau e^{(s-a)\tau}$:
# $(s-a)\tau\, e^{(s-a)\tau} = b\tau e^{-a\tau}$. The function $w e^w$ has the inverse
# Lambert $W$, with infinitely many branches $W_k$, so
#
# $$s_k = a + \frac{1}{\tau} W_k\big(b\tau e^{-a\tau}\big), \qquad k \in \mathbb Z :$$
#
# one root per branch. For $\dot x = -x(t-1)$ ($a = 0$, $b = -1$, $\tau = 1$), the roots
# that `lessonlib` computes (below) against the branches of `scipy.special.lambertw`:

# %%
test_equation = ll.dde.LinearDDE(A0=[[0.0]], Ak=[[[-1.0]]])          # x' = -x(t - tau)
found = ll.beyond.roots.rightmost_roots(test_equation, 1.0, k=6)
branches = np.array([lambertw(-1.0, k) for k in (0, -1, 1, -2, 2, -3)])  # a = 0, tau = 1
for s_root in found:
    nearest = branches[np.argmin(np.abs(branches - s_root))]
    print(f"root {s_root:.6f}   Lambert W branch {nearest:.6f}")
    assert abs(s_root - nearest) < 1e-10
assert np.isclose(found[0].real, lambertw(-1.0, 0).real)    # the principal branch is rightmost

# %% [markdown]
# **How the rightmost roots are computed** for the $d$-dimensional systems of the paper,
# where no closed form exists (`ll.beyond.roots`,
# [methods](../docs/methods.md#3-exact-stability-for-constant-delays)): the delay equation
# is a linear ODE on the space of histories, and its generator is discretised by Chebyshev
# collocation on $M + 1$ nodes of $[-\tau_{\max}, 0]$
# ([Breda, Maset & Vermiglio 2005](../docs/references.md#breda-maset-and-vermiglio-2005)):
# the eigenvalues of that matrix converge to the rightmost roots as $M$ grows. Each is then
# polished by Newton's method on $\Delta(s)v = 0$, and a count by the argument principle
# (the change of $\arg\det\Delta$ along a contour) certifies that the number of roots to
# the right of a line $\operatorname{Re} s = \sigma$ is exactly the number reported: none
# was missed. The report says which $M$ passed and what was counted:

# %%
ll.beyond.roots.characteristic_roots(test_equation, 1.0, k=4)

# %% [markdown]
# **The delay margin.** As the delays grow along a ray $\tau = \alpha d$, the roots move
# continuously, and $s = 0$ is a root for no $\alpha$ once it is not one at $\alpha = 0$
# (there $\det\Delta(0) = \det(-A_0 - \sum_k A_k)$ does not depend on the delays). So a
# system stable at $\alpha = 0$ loses stability exactly when a pair of roots reaches the
# imaginary axis, $s = \pm i\omega$: the smallest such $\alpha$ is the **delay margin**
# (`ll.beyond.margins.delay_margin`). For $\dot x = -x(t - \tau)$: $i\omega = -e^{-i\omega\tau}$
# gives $|\omega| = 1$ and $\omega\tau = \pi/2$, so the equation is stable exactly for
# $\tau < \pi/2$ ([Hayes 1950](../docs/references.md#hayes-1950)):

# %%
margin = ll.beyond.margins.delay_margin(test_equation)
print(f"delay margin {float(margin):.10f}, pi/2 = {np.pi / 2:.10f}; {margin.reason}")
assert np.isclose(float(margin), np.pi / 2, rtol=1e-9)
for tau in (0.99 * np.pi / 2, 1.01 * np.pi / 2):
    print(f"tau = {tau:.4f}: spectral abscissa {ll.beyond.roots.spectral_abscissa(test_equation, tau):+.4f}")

# %% [markdown]
# **Exercise 05.1** (2 points). Use Lambert W to find the rightmost characteristic root of
# $\dot x = -0.5\,x - 2\,x(t - 0.8)$ (either member of the conjugate pair). One point for
# another root of the equation.

# %% tags=["answer"]
my_root = None

# %% [markdown] tags=["solution"]
# *Solution.* $a = -0.5$, $b = -2$, $\tau = 0.8$: $s = a + W_0(b\tau e^{-a\tau})/\tau$; the
# principal branch gives the rightmost root (as for $\dot x = -x(t-1)$ above).

# %% tags=["solution"]
a, b, tau = -0.5, -2.0, 0.8
my_root = a + lambertw(b * tau * np.exp(-a * tau), 0) / tau

# %%
ll.teach.exercises.lesson05.check_rightmost_root(my_root)

# %% [markdown]
# **Exercise 05.2** (1 point). What is the delay margin of $\dot x = -2.5\,x(t - \tau)$?
# (Hint: rescale time.)

# %% tags=["answer"]
my_margin = None

# %% [markdown] tags=["solution"]
# *Solution.* With $x(t) = y(bt)$, $\dot y(u) = -y(u - b\tau)$: the delay is multiplied by
# $b$, so stability needs $b\tau < \pi/2$, i.e. $\tau < \pi/(2b)$. (Or directly:
# $i\omega = -b e^{-i\omega\tau}$ gives $|\omega| = b$ and $\omega\tau = \pi/2$.)

# %% tags=["solution"]
my_margin = np.pi / (2 * 2.5)

# %%
ll.teach.exercises.lesson05.check_scalar_delay_margin(my_margin)

# %% [markdown]
# ## 1. Simulating a delay equation: the method of steps
#
# The exact answer above is for constant delays. To see what the agents actually do, and with
# time-varying delays, we integrate the delay equation
# $\dot x(t) = A_0 x(t) + \sum_k A_k\, x(t - \tau_k(t))$ with a history $x(s)$, $s \le 0$.
# If the step $h$ is no longer than the smallest delay, every delayed time $s - \tau_k(s)$ met
# during a step lies in the part already computed, so each step is an ordinary
# initial-value problem: the **method of steps**. Three ingredients:
#
# * **classical RK4** for the step, with the delayed terms as known inputs;
# * **the past between grid points**, read from the **cubic Hermite interpolant** of the
#   stored $x(t_m)$ and $\dot x(t_m)$: on $[t_m, t_{m+1}]$, with $u = (s - t_m)/h$,
#   $$x(s) \approx (1+2u)(1-u)^2 x_m + u^2(3-2u)\,x_{m+1} + h\,u(1-u)^2\,\dot x_m
#   - h\,u^2(1-u)\,\dot x_{m+1},$$
#   exact for cubics, so its error $O(h^4)$ matches RK4's;
# * **breakpoints.** RK4 needs a smooth right-hand side inside each step, but a delay equation's
#   solution has kinks: $\dot x$ jumps at $t = 0$ (the history's slope is not the equation's),
#   which makes $\ddot x$ jump at $t = \tau_k$, $\dddot x$ at $\tau_k + \tau_j$, and so on. With
#   constant delays that are multiples of $h$ these times fall on the grid and nothing is lost;
#   with time-varying delays they are the solutions of $\xi - \tau_k(\xi) = $ an earlier
#   breakpoint, which `lessonlib` puts on its grid (the method above loses an order where it
#   does not).
#
# Here it is, about twenty lines of numpy; change it if you like:

# %%
def method_of_steps(A0, Ak, delays, history, t_end, dt):
    """Solve x'(t) = A0 x(t) + sum_k A_k x(t - tau_k(t)) on [0, t_end] by RK4 with step dt.

    The past is history(s) for s <= 0 and, after that, the cubic Hermite interpolant of the
    computed x and x'. The step must not exceed the smallest delay, so that every delayed time
    of a step lies in the computed past.
    """
    steps = round(t_end / dt)
    t = dt * np.arange(steps + 1)
    x = np.zeros((steps + 1, len(A0)))
    dx = np.zeros_like(x)                         # x'(t_m), for the interpolant

    def x_at(s):                                  # x(s) for s <= the last computed t_m
        if s <= 0:
            return history(s)
        m = min(int(s / dt), steps - 1)           # s in [t_m, t_m+1]
        u = s / dt - m
        return ((1 + 2 * u) * (1 - u) ** 2 * x[m] + u ** 2 * (3 - 2 * u) * x[m + 1]
                + dt * (u * (1 - u) ** 2 * dx[m] - u ** 2 * (1 - u) * dx[m + 1]))

    def f(s, xs):                                 # the right-hand side of the delay equation
        return A0 @ xs + sum(A @ x_at(s - tau(s)) for A, tau in zip(Ak, delays, strict=True))

    x[0] = history(0.0)
    for m in range(steps):
        dx[m] = k1 = f(t[m], x[m])
        k2 = f(t[m] + dt / 2, x[m] + dt / 2 * k1)
        k3 = f(t[m] + dt / 2, x[m] + dt / 2 * k2)
        k4 = f(t[m] + dt, x[m] + dt * k3)
        x[m + 1] = x[m] + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, x


# %% [markdown]
# **Against an exact solution.** For $\dot x = -x(t - 1)$ with $x = 1$ in the past, on
# $[n, n+1]$ the equation reads $\dot x(t) = -x(t-1)$ with $x(t - 1)$ already known, so
# $x(t) = x(n) - \int_n^t x(s-1)\,ds$: a polynomial of degree $n + 1$, built piece by piece
# with `numpy.polynomial` (this is the method of steps done by hand). Halving the step divides
# the error by about $2^4 = 16$: fourth order.

# %%
from numpy.polynomial import Polynomial

pieces = [Polynomial([1.0])]                            # the history x = 1 on [-1, 0]
for n in range(8):                                      # x on [n, n + 1], exactly
    delayed = pieces[-1](Polynomial([-1.0, 1.0]))       # x(s - 1) as a polynomial in s
    integral = delayed.integ()
    pieces.append(pieces[-1](float(n)) - (integral - integral(float(n))))


def exact_solution(t):
    return np.array([pieces[min(int(s), 7) + 1](s) for s in t])


errors = []
for dt in (0.2, 0.1, 0.05, 0.025):
    t, x = method_of_steps(np.zeros((1, 1)), [-np.eye(1)], [lambda s: 1.0],
                           lambda s: np.ones(1), 8.0, dt)
    errors.append(np.abs(x[:, 0] - exact_solution(t)).max())
orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
print("largest error on [0, 8]:", ", ".join(f"{e:.2e}" for e in errors))
print("observed order:", np.round(orders, 2))
assert np.all(orders > 3.8)

# %% [markdown]
# **Against `lessonlib`.** `ll.simulation.simulate_dde` is the same method, vectorised over
# the delayed terms, with the breakpoints on its grid and the step chosen for you. On the
# relative-state system of the repaired example with the paper's simulation delays
# $(0.25, 0.16, 0.16)$ held constant and the same step (which divides every delay), the two
# agree to rounding; with time-varying delays (whose breakpoints fall between our grid
# points), closely:

# %%
repaired_rel = repaired.system.relative_system
z0 = ll.lemma1.to_relative(x0).ravel()          # Lemma 1, eq. (23)
t, ours = method_of_steps(repaired_rel.A0, repaired_rel.Ak,
                          [lambda s, tau=tau: tau for tau in sim_delays], lambda s: z0, 20.0, 0.01)
library = ll.simulation.simulate_dde(repaired_rel, sim_delays, z0, 20.0, dt=0.01)
gap_constant = np.abs(library.x - ours).max() / np.abs(ours).max()
varying_profiles = ll.examples.delay_profiles(sim_delays, "time-varying", mu)
t, ours_tv = method_of_steps(repaired_rel.A0, repaired_rel.Ak, varying_profiles,
                             lambda s: z0, 20.0, 0.01)
fine = ll.simulation.simulate_dde(repaired_rel, varying_profiles, z0, 20.0, dt=0.002)
gap_varying = np.abs(fine.at(t) - ours_tv).max() / np.abs(ours_tv).max()
print(f"constant delays, the same grid: largest difference {gap_constant:.1e} of max |z|")
print(f"time-varying delays, against lessonlib at a 5x finer step: {gap_varying:.1e} of max |z|")
assert gap_constant < 1e-12 and gap_varying < 1e-5

# %% [markdown]
# **Exercise 05.3** (2 points). Write the cubic Hermite interpolant as a function
# `hermite(u, x0, x1, d0, d1, h)`: the value at $s = t_m + u h$, $0 \le u \le 1$, of the cubic
# with values $x_0, x_1$ and slopes $d_0, d_1$ at the ends of a step of length $h$. It is
# checked on random cubics (for which it must be exact) and random data of several sizes.

# %% tags=["answer"]
my_hermite = None

# %% tags=["solution"]
def my_hermite(u, x0, x1, d0, d1, h):
    return ((1 + 2 * u) * (1 - u) ** 2 * x0 + u ** 2 * (3 - 2 * u) * x1
            + h * (u * (1 - u) ** 2 * d0 - u ** 2 * (1 - u) * d1))


# %%
ll.teach.exercises.lesson05.check_hermite(my_hermite)

# %% [markdown]
# ## 2. The data as printed
#
# Theorem 1 is stated for a gain with $A - BK$ Hurwitz and a graph with a spanning tree; its
# conclusion, consensus, must in particular hold without delay. The hypothesis report
# (lesson 02) checks all of it:

# %%
report = ll.hypotheses.report(printed.system)
report

# %%
assert {"feedback_hurwitz", "zero_delay_consensus", "common_lyapunov"} <= set(report.failed)
s = printed.system
assert np.linalg.eigvals(s.A - s.B @ s.K).real.max() > 0          # A - BK is not Hurwitz
assert ll.beyond.roots.spectral_abscissa(s, np.zeros(s.r)) > 0        # no consensus at tau = 0

# %% [markdown]
# Without delay the relative-state system has a root in the right half-plane, so **no**
# delay bound can be certified: a certificate at any $\bar\tau$ would prove consensus at
# $\tau = 0$ too (constant delays are among those it covers). The solver agrees, for every
# form of Theorem 1:

# %%
forms = ll.theorem1.FORMS                       # every (variant, structure)
for tb in (np.zeros(3), 0.01 * np.ones(3), claimed):
    assert not any(ll.lmi.check(s, tb, mu, v, st).feasible for v, st in forms)
at_zero = ll.simulation.simulate(s, [0.0, 0.0, 0.0], x0, 10.0)
print(at_zero.verdict())
assert at_zero.verdict().status == "diverging"

# %% [markdown]
# So the reported $\bar\tau = (0.29, 0.18, 0.18)$ cannot come from the printed data.

# %% [markdown]
# ## 3. The alternative reading: $B = [0, 1]^T$, the protocol's printed sign
#
# Now every mode $A - \lambda_i BK$ is Hurwitz (consensus without delay), but there is no
# common Lyapunov matrix, so the printed $I \otimes X$ structure certifies nothing
# (lesson 04). With full matrices Theorem 1 does certify small bounds. The comparison table
# puts each form's largest bound beside the exact limit for constant delays, along two rays:
# one uniform bound, and the direction of the paper's reported bounds.

# %%
report = ll.hypotheses.report(alternative.system)
assert report["zero_delay_consensus"].holds and not report["common_lyapunov"].holds
rays = [np.ones(3), claimed]
table = ll.beyond.compare.compare(alternative.system, rays, mu=mu)
table

# %%
uniform = table.rays[0]
assert uniform.bounds["paper/kron"] == 0 and uniform.bounds["sound/kron"] == 0
assert 0 < uniform.bounds["sound/full"] <= float(uniform.exact)
assert not table.counterexamples

# %% [markdown]
# What about the paper's simulation delays, held constant? The rightmost characteristic
# root decides:

# %%
roots = ll.beyond.roots.rightmost_roots(alternative.system, sim_delays, k=2)
print("rightmost roots at tau = (0.25, 0.16, 0.16):", np.round(roots, 4))
assert roots[0].real > 0

# %% [markdown]
# **Exercise 05.4** (1 point, read a root). A root $s = \sigma \pm i\omega$ is a solution
# $e^{\sigma t}\cos(\omega t + \varphi)$. Under this reading, how many seconds does the
# disagreement between the agents take to grow tenfold?

# %% tags=["answer"]
my_seconds = None

# %% [markdown] tags=["solution"]
# *Solution.* The amplitude grows like $e^{\sigma t}$ with $\sigma$ the real part of the
# rightmost root: tenfold in $\ln 10/\sigma$ seconds. The imaginary part sets the period
# $2\pi/\omega$, not the growth.

# %% tags=["solution"]
my_seconds = np.log(10) / roots[0].real

# %%
ll.teach.exercises.lesson05.check_growth_time(my_seconds)

# %% [markdown]
# So the solution is a **fast oscillation whose amplitude grows slowly**:

# %%
sigma, omega = roots[0].real, abs(roots[0].imag)
print(f"period 2 pi / omega = {2 * np.pi / omega:.2f} s; the amplitude grows by a factor e "
      f"every 1 / sigma = {1 / sigma:.1f} s")
long_run = ll.simulation.simulate(alternative.system, sim_delays, x0, 80.0)
print(long_run.verdict())
assert long_run.verdict().status == "diverging"

# %% [markdown]
# Under this reading the paper's Figure 1 delays, held constant, do **not** give consensus.
# Over the paper's 20 s the amplitude grows by the factor $e^{20\sigma}$ printed below,
# under oscillations of the period above; the 80 s run makes the simulation's verdict
# (which reads the trend of the last third of the run) unambiguous. The figure cannot have
# been made with this reading either.

# %%
print(f"growth of the amplitude over 20 s: a factor {np.exp(20 * sigma):.1f}")

# %% [markdown]
# ## 4. The repaired gain
#
# Keep $A$, $B$, $L$ and $\mu$, and take $K = K_{\mathrm{lqr}} / (2\lambda_{\min})$: lesson 02
# showed that LQR's gain margin makes every mode Hurwitz with the Riccati solution as a
# common Lyapunov matrix, so the $I \otimes X$ form of Theorem 1 can certify something.
# Now Theorem 1 works, and we can measure it against the truth:

# %%
table = ll.beyond.compare.compare(repaired.system, rays, mu=mu)
table

# %%
assert not table.counterexamples                                   # bound <= exact, every form
print("Theorem 1 at taubar = the simulated delays (0.25, 0.16, 0.16):")
for v, st in forms:
    verdict = ll.lmi.check(repaired.system, sim_delays, mu, v, st).verdict
    print(f"  {v}/{st}: {verdict.mark} {verdict.status}")
assert ll.beyond.roots.spectral_abscissa(repaired.system, sim_delays) < 0

# %% [markdown]
# ### Figure 1, recomputed
#
# The states of every agent with the paper's delays held constant, and with time-varying
# delays $\tau_k(t) = \tfrac{\bar\tau}{4}(3 + \sin(\omega_k t + \phi_k))$ (between $\bar\tau/2$ and $\bar\tau$) inside a box that the
# **sound** variant certifies ($\bar\tau_k = 0.9 \times$ its uniform bound, rates
# $\dot\tau_k \le \mu_k$): Theorem 1, in its proven form, guarantees consensus for those.

# %% tags=["figure"]
constant = ll.simulation.simulate(repaired.system, sim_delays, x0, 20.0)
assert constant.verdict().status == "converging"
ll.teach.plotting.figure1(constant, "repaired gain, constant delays (0.25, 0.16, 0.16)")

# %% tags=["figure"]
box = 0.9 * ll.lmi.max_delay(repaired.system, mu, variant="sound")
assert ll.lmi.check(repaired.system, box, mu, "sound").feasible
profiles = ll.examples.delay_profiles([box] * 3, "time-varying", mu)
assert ll.delays.fits(profiles, [box] * 3, mu).holds
varying = ll.simulation.simulate(repaired.system, profiles, x0, 20.0)
assert varying.verdict().status == "converging"
ll.teach.plotting.figure1(varying, f"repaired gain, time-varying delays in [{box / 2:.3f}, {box:.3f}], rates mu_k")

# %% [markdown]
# ## 5. The slider demo
#
# Pick a reading and move the delays (constant, or time-varying between $\tau_k/2$ and $\tau_k$ at a
# chosen rate). Three answers update side by side: the **simulation** (converging or
# diverging, with the rate it measured), **Theorem 1** at $\bar\tau = \tau$ (and whether
# the delays fit its bounds), and the **exact** oracle for the delays held constant. Find a
# delay where the simulation converges but Theorem 1 says nothing: that gap is what
# "sufficient condition" means.

# %%
demo = ll.teach.demos.example_demo()
demo

# %% [markdown]
# ## Exercises
#
# **Exercise 05.5** (2 points). For the repaired gain, let agent 2's two links (edges 1 and
# 2) have the same constant delay $\alpha$, and let agent 3 hear agent 2 without delay:
# $\tau = \alpha\,(1, 1, 0)$. Find the largest $\alpha$ that keeps consensus, within 2 %
# (one point within 8 %).

# %% tags=["answer"]
my_alpha = None

# %% [markdown] tags=["solution"]
# *Solution.* That is the delay margin along the ray $d = (1, 1, 0)$: where a pair of
# characteristic roots reaches the imaginary axis.

# %% tags=["solution"]
my_alpha = float(ll.beyond.margins.delay_margin(repaired.system, [1.0, 1.0, 0.0]))
my_alpha = 0.995 * my_alpha       # just inside: at the margin itself a root is on the axis

# %%
ll.teach.exercises.lesson05.check_exact_margin(my_alpha)

# %% [markdown]
# **Exercise 05.6** (2 points). Give constant delays $(\tau_1, \tau_2, \tau_3)$ for the
# repaired gain that **do** give consensus, although Theorem 1 (sound variant, full
# matrices, $\mu$ as printed) does not certify them.

# %% tags=["answer"]
my_tau = None   # e.g. [0.1, 0.1, 0.1]

# %% [markdown] tags=["solution"]
# *Solution.* The comparison table of section 3 gives, along the uniform ray, Theorem 1's
# bound (sound, full) and the exact margin; any uniform delay strictly between them works.

# %% tags=["solution"]
uniform_ray = table.rays[0]
bound, limit = uniform_ray.bounds["sound/full"], float(uniform_ray.exact)
my_tau = np.full(3, bound + 0.5 * (limit - bound))

# %%
ll.teach.exercises.lesson05.check_stable_but_not_certified(my_tau)
