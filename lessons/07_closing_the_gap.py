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
# | **You will** | compute, in numpy, what Jensen's inequality (the paper's Lemma 2) throws away and what the Bessel-Legendre inequalities keep; certify the 3-agent example with Jensen, Wirtinger and Bessel-Legendre forms of increasing order and watch the certified regions grow towards the exact one, or stall at the wall set by the $I\otimes X$ structure; count what each order costs; design a gain for delay and measure its true margin with the Nyquist argument you write yourself; bracket the true limit for delays that move, between the best certificate and a delay that destabilises, judged by the Floquet multipliers you compute |
# | **You need** | lesson 03 (Jensen's inequality, Lemmas 2 and 3), lesson 04 (Theorem 1, the kron and full structures), lesson 05 (characteristic roots, delay margins), lesson 06 (certified against exact regions) |
# | **Time** | about 100 minutes (60 reading and running, 40 for the four exercises, 8 points) |
#
# Lesson 06 measured the gap between what Theorem 1 certifies and what is true. This lesson
# closes it with results published after the paper. Each is one more *form* of the same LMI
# engine (`ll.lmi.check(system, taubar, mu, form, structure)`), defined in
# `lessonlib.beyond.hierarchy`:
#
# * `Wirtinger(N)`, $N = 0, 1$: for time-varying delays like Theorem 1's; Jensen's ($N = 0$)
#   or the Wirtinger-based integral inequality
#   ([Seuret & Gouaisbaut 2013](../docs/references.md#seuret-and-gouaisbaut-2013)) with the
#   reciprocally convex combination
#   ([Park, Ko & Jeong 2011](../docs/references.md#park-ko-and-jeong-2011)): a time-varying
#   delay splits the window $[t - \bar\tau, t]$ at $t - \tau(t)$ into parts of shares
#   $\alpha$ and $1 - \alpha$, and Jensen's bound on each part carries a weight $1/\alpha$ or
#   $1/(1 - \alpha)$; the lemma bounds the weighted sum by one quadratic form
#   $\left[\begin{smallmatrix}R & S\\ S^T & R\end{smallmatrix}\right] \succeq 0$ with a new
#   unknown $S$, whatever $\alpha$, so the LMI does not depend on the unknown split;
# * `Legendre(N)`, $N = 0, 1, 2, \dots$: the Bessel-Legendre hierarchy
#   ([Seuret & Gouaisbaut 2015](../docs/references.md#seuret-and-gouaisbaut-2015)) for
#   constant delays.
#
# The derivations for this system, one delay per edge, are in `docs/hierarchy.md`; here are
# the ideas, the numbers and the price.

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
from numpy.polynomial import legendre as npleg
from scipy.optimize import brentq
from scipy.special import lambertw

import lessonlib as ll
from lessonlib.beyond import compare, design, floquet, hierarchy, margins
from lessonlib.beyond.hierarchy import Legendre, Wirtinger

repaired = ll.examples.repaired()
system = repaired.system                   # the printed A, B, graph; our LQR gain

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
# orthogonal, with $\int_{-h}^0 L_j^2 = h/(2j+1)$. Projecting $\dot x$ on the first $N + 1$
# of them keeps part of its energy (the rest is the squared distance to the projection,
# $\ge 0$):
#
# $$\int_{-h}^{0}\dot x^TR\,\dot x \;\ge\; \frac1h\sum_{j=0}^{N}(2j+1)\,\Omega_j^TR\,\Omega_j,
# \qquad \Omega_j = \int_{-h}^0 L_j(u)\,\dot x(u)\,du .$$
#
# $N = 0$ is Jensen's inequality. $N = 1$ is the Wirtinger-based inequality, with
# $\Omega_1 = x(0) + x(-h) - \frac2h\int_{-h}^0 x$: it also sees the *average* of $x$ on the
# window. Each order adds one square, so the bounds increase with $N$ towards the integral
# itself (Parseval), and order $N$ is exact when $\dot x$ is a polynomial of degree $\le N$.
#
# An oscillation with $x(0) = x(-h)$ is the worst case for Jensen. With
# $\dot x(u) = \sin(2\pi u)$ on $[-1, 0]$ and $R = 1$, the integrals by Gauss-Legendre
# quadrature (64 nodes $s_i \in [-1, 1]$, mapped to $u_i = (s_i - 1)h/2$; at $u_i$ the
# shifted polynomial $L_j(u_i)$ is $P_j(s_i)$):

# %%
h, orders = 1.0, 6
s, weights = npleg.leggauss(64)
u, w = (s - 1) * h / 2, weights * h / 2                  # nodes and weights on [-h, 0]
xdot = np.sin(2 * np.pi * u)
integral = w @ xdot ** 2
omega = [w @ (npleg.legval(s, np.eye(orders)[j]) * xdot) for j in range(orders)]
bounds = np.cumsum([(2 * j + 1) * om ** 2 / h for j, om in enumerate(omega)])
print(f"integral of x'(u)^2 on [-1, 0]: {integral:.4f}")
for N, b in enumerate(bounds):
    print(f"  order N = {N}: lower bound {b:.4f}  ({100 * b / integral:5.1f} % of it)")

# %% [markdown]
# Jensen sees nothing at all here; order 1 recovers more than half of the energy, order 3
# nearly all of it (the percentages above). The even orders add nothing: this $\dot x$ is
# odd about the middle of the window and the even $L_j$ are even about it. In the LMI this
# means: the state may swing inside a delay window without the bound on $\dot V$ losing what
# the functional paid for it. lessonlib computes the same bounds
# (`hierarchy.bessel_legendre_bounds`):

# %%
library_integral, library_bounds = hierarchy.bessel_legendre_bounds(
    lambda v: np.sin(2 * np.pi * v), h, orders - 1)
print("largest difference from the cell above:",
      f"{np.abs(library_bounds - bounds).max():.1e} (bounds), "
      f"{abs(library_integral - integral):.1e} (integral)")

# %% [markdown]
# **Exercise 07.1** (2 points). Write `my_bounds(derivative, h, N)`: the lower bounds of
# orders $0, \dots, N$ (a list or array of $N + 1$ numbers) of $\int_{-h}^0\dot x(u)^2\,du$
# for a scalar $\dot x$ given as a function that takes an array of $u$. It is run on random
# smooth functions, windows $h$ and orders; calling `bessel_legendre_bounds` scores 0. Full
# points if right on every case, half if right on at least half of them.

# %% tags=["answer"]
my_bounds = None   # a function of (derivative, h, N)

# %% [markdown] tags=["solution"]
# *Solution.* The cell above, with $h$, $N$ and $\dot x$ as arguments.

# %% tags=["solution"]
def my_bounds(derivative, h, N):
    s, weights = npleg.leggauss(64)
    u, w = (s - 1) * h / 2, weights * h / 2
    values = derivative(u)
    omega = [w @ (npleg.legval(s, np.eye(N + 1)[j]) * values) for j in range(N + 1)]
    return np.cumsum([(2 * j + 1) * om ** 2 / h for j, om in enumerate(omega)])


# %%
ll.teach.exercises.lesson07.check_bessel_legendre_bounds(my_bounds)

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
# constant delay $a\bar\tau$, $0 \le a \le 1$ (`certify="segment"`, the default; what a
# search along a ray needs). The certified sets are nested: a solution of order $N$ gives
# one of order $N+1$ (take $P$ block diagonal with a small block on the new moments), so the
# bounds never decrease with $N$.
#
# For **time-varying** delays ($\dot\tau_k \le \mu_k$, as in Theorem 1) the Wirtinger form
# keeps the integrals over the fixed windows $[t - \bar\tau_k, t]$ in $\zeta$, splits the
# double integral at $t - \tau_k(t)$ and recombines the two halves by reciprocal convexity;
# $\Phi$ is affine in $\tau(t)$, so it is imposed at the $2^r$ corners of the box.
#
# Every form is solved by the same engine, and every yes is checked with numpy eigenvalues
# of the form's own dense assembly of its LMIs. One point, $\bar\tau = 0.2$ on every edge,
# $\mu = 0$:

# %%
for form in ("sound", Wirtinger(0), Legendre(1), Legendre(2)):
    res = ll.lmi.check(system, 0.2, 0.0, form, "kron")
    evidence = (f"largest eigenvalue of the LMIs {res.verification.max_lmi_eig:.2g}"
                if res.feasible else f"optimal margin {res.margin:.2g}")
    print(f"{res.form:22s} {res.answer:14s} ({evidence})")

# %% [markdown]
# ## 3. The price of each order
#
# Each order adds $r$ blocks of size $d$ to $\xi$ and to $\zeta$ ($d = (N-1)n$ with full
# matrices, $n$ with $I\otimes X$): bigger LMIs and more unknowns, and an interior-point
# solver whose work grows much faster than the LMI's side (Clarabel factors a dense block of
# side $m(m+1)/2$ for a semidefinite cone of side $m$). Each form reports its sizes without
# building anything; one check each at $\bar\tau = 0.1$ measures Clarabel's time:

# %%
print(f"{'form':22s} {'LMI sides':>12s} {'unknowns':>8s} {'Clarabel':>9s}")
for form, structure in (("sound", "kron"), (Legendre(0), "kron"), (Legendre(1), "kron"),
                        (Legendre(2), "kron"), (Legendre(0), "full"), (Legendre(1), "full")):
    sides, unknowns = ll.lmi.as_form(form).sizes(system, structure)
    res = ll.lmi.check(system, 0.1, 0.0, form, structure)
    print(f"{res.form:22s} {sides!s:>12s} {unknowns:8d} {1e3 * res.solve_time:6.0f} ms")
sides, unknowns = Wirtinger(1).sizes(system, "kron")
print(f"{'wirtinger N=1/kron':22s} {len(sides):3d} LMIs, up to {max(sides)} {unknowns:5d}"
      "   (2^r corner LMIs; benchmarks/lmi.py times it)")

# %% [markdown]
# **Exercise 07.2** (2 points). Write `my_unknowns(N, r, d)`: the number of scalar unknowns
# of the order-$N$ Bessel-Legendre LMI with **full** matrices, for $r$ edges and a relative
# state of size $d$ (a symmetric $m \times m$ matrix has $m(m+1)/2$ unknowns). Derive it from
# $V_N$; the table above lets you test it for this example ($r = 3$, $d = 4$). It is run on
# random $N, r, d$.

# %% tags=["answer"]
my_unknowns = None   # a function of (N, r, d)

# %% [markdown] tags=["solution"]
# *Solution.* $P$ acts on $\zeta$, which has $1 + rN$ blocks of size $d$; each $S_k$ and
# $R_k$ acts on $z$ alone: $2r$ symmetric matrices of side $d$.

# %% tags=["solution"]
def my_unknowns(N, r, d):
    side = (1 + r * N) * d
    return side * (side + 1) // 2 + 2 * r * d * (d + 1) // 2


# %%
ll.teach.exercises.lesson07.check_unknowns(my_unknowns)

# %% [markdown]
# ## 4. The classic benchmark: reproducing the published values
#
# The single-delay system $\dot x = Ax + A_dx(t-\tau)$ with
# $A = \begin{bmatrix}-2&0\\0&-0.9\end{bmatrix}$,
# $A_d = \begin{bmatrix}-1&0\\-1&-1\end{bmatrix}$ is the test bed of this literature. As two
# agents (agent 2 listens to agent 1, $B = I$, $K = -A_d$) it is eq. (7) with one edge.
# Published: Jensen 4.47 ([Fridman & Shaked 2002](../docs/references.md#fridman-and-shaked-2002)),
# Wirtinger 6.059 (Seuret & Gouaisbaut 2013). Those papers certify the delay itself
# (`certify="point"`); `hierarchy.climb` raises the order one step at a time, starting each
# order from the bound of the one below (the sets are nested). The exact limit for a constant
# delay comes from the characteristic roots (lesson 05):

# %%
A = np.array([[-2.0, 0.0], [0.0, -0.9]])
Ad = np.array([[-1.0, 0.0], [-1.0, -1.0]])
bench = ll.MultiAgentSystem(A, np.eye(2), -Ad, ll.graphs.path(2))
exact_bench = float(margins.delay_margin(bench))
bench_bounds = [hierarchy.climb(bench, Legendre(N, "point"), tol=1e-4, alpha_max=20.0)
                for N in range(5)]
print(f"exact constant-delay limit: {exact_bench:.4f}")
for N, b in enumerate(bench_bounds):
    print(f"  Bessel-Legendre N = {N}: {b:.4f}")
print(f"order 4 is {100 * (exact_bench - bench_bounds[-1]) / exact_bench:.2g} % below the "
      "exact limit")

# %% [markdown]
# Orders 0 and 1 are the published 4.47 and 6.059; the bounds rise with the order and stay
# below the exact limit: for one delay the hierarchy closes the gap (the last line above).

# %% [markdown]
# ## 5. The 3-agent example: the structure is the wall
#
# One uniform constant delay on the repaired example, each order in both structures, beside
# the exact limit (Theorem 1's sound variant, $\mu = 0$, for reference):

# %%
exact_uniform = float(margins.uniform_delay_margin(system))
uniform = {"sound/kron": ll.lmi.max_delay(system, 0.0, None, "sound", "kron", 5e-3),
           "sound/full": ll.lmi.max_delay(system, 0.0, None, "sound", "full", 5e-3)}
for structure, top in (("kron", 2), ("full", 1)):
    for N in range(top + 1):
        uniform[compare.form_name((Legendre(N), structure))] = hierarchy.climb(
            system, Legendre(N), structure=structure, tol=5e-3)
print(f"exact uniform limit (constant delays): {exact_uniform:.3f}")
for name, b in uniform.items():
    print(f"  {name:22s} {b:.3f}  ({100 * b / exact_uniform:4.0f} % of the exact limit)")
lam = ll.lemma1.modes(system).laplacian_eigenvalues
print("the Laplacian modes lambda_i of this graph:", ", ".join(f"{x.real:.3f}" for x in lam))

# %% [markdown]
# With full matrices order 1 certifies nearly all of the limit. With $I\otimes X$ the orders
# barely move: one matrix $X$ must serve every relative state, and the two Laplacian modes of
# this graph (printed above, far apart) pull it apart. Each mode alone is certified almost to
# its own limit at order 1, so it is not the inequality that stops the kron structure but the
# structure itself (`docs/hierarchy.md`, section 5, has the measured decomposition). Raising
# $N$ cannot remove a restriction of the unknowns.
#
# Two rows above rest on Jensen's inequality, `sound/kron` and `legendre N=0/kron`, yet the
# first certifies more. They bound the same integrals the same way; they differ in the
# functional. Theorem 1's $V$ holds, besides $P$, $Q_k$ and $R_k$, a matrix $S_{kj}$ for
# each pair of edges, which couples the delayed states of two edges (eq. (9), and the block
# $\Pi_{2k,2j} = I\otimes S_{kj}$ of eq. (11), lesson 04); $V_0$ of the hierarchy treats one
# edge at a time. With $I\otimes X$, where one $X$ must serve every mode, those extra unknowns
# are room the certificate uses; with full matrices it does not need them, and the two agree.
# (Removing the $S_{kj}$ from Theorem 1 gives exactly the order-0 bound: `docs/hierarchy.md`,
# section 6.) The larger bound does not come from assuming less: Theorem 1 covers delays that
# vary ($\dot\tau_k \le \mu_k$; here $\mu = 0$), `Legendre(N)` constant delays only.

# %% [markdown]
# ## 6. Nested certified regions, and a demo
#
# In the slice $(\bar\tau_1, \bar\tau_3)$ with $\bar\tau_2 = 0$: the exact stable region
# (grey, from the characteristic roots) and the certified region of each order, along five
# rays. The demo computes them once, when it is built (its progress is printed); after that a
# move of its sliders only looks up the computed radius on the chosen ray and finds the
# rightmost characteristic roots at the point.

# %%
demo = ll.teach.demos.hierarchy_demo()
regions = demo.regions
full = [demo.names["full", N] for N in demo.orders["full"]]
kron = [demo.names["kron", N] for N in demo.orders["kron"]]

# %% tags=["figure"]
ll.teach.plotting.regions_figure(regions, "full matrices: Jensen (N = 0) and Wirtinger "
                                 "(N = 1) inside the exact region", forms=full)

# %% tags=["figure"]
ll.teach.plotting.regions_figure(regions, "I ⊗ X: the orders stall far inside", forms=kron)

# %% [markdown]
# Only the dots on the five rays are computed: the straight lines between them are drawn for
# the eye, and where the exact boundary bends between two rays a line may cut across it. The
# area ratios below compare polygons through the points on the same five rays, the exact
# region's included (more rays, `hierarchy_demo(n_rays=9)`, cost more time when the demo is
# built).

# %%
print("certified area / exact area in this slice:",
      ", ".join(f"{name} {regions.area_ratio(name):.2f}" for name in full + kron))

# %% [markdown]
# Move the order, the structure, the direction and the scale $\alpha$ (the point is
# $\alpha(\cos\theta, 0, \sin\theta)$). The verdict says whether that order certifies every
# constant delay on the segment to the point (exact along the ray up to the search
# tolerance), and what the rightmost characteristic root says at the point itself. At
# $\alpha = 1.5$ on the $\bar\tau_1$ axis, for instance:

# %%
for structure in ("full", "kron"):
    print(demo.set(structure=structure, order=1, ray=0, scale=1.5).status_text)
demo

# %% [markdown]
# ## 7. A gain designed for delay, and its true margin
#
# So far the gain $K$ was given (the LQR gain of lesson 02) and the LMI certified it. Can
# $K$ be chosen to maximise the certified bound? The LMI is bilinear in $K$ and $P$ (through
# $PA_k$, $A_k = -\bar L_k\otimes BK$). The descriptor method (it treats $\dot z$ as an
# unknown of its own, tied to $z$ by the equation) of
# [Fridman & Shaked 2002](../docs/references.md#fridman-and-shaked-2002) adds the zero term
# $2(z^TP_2^T + \dot z^TP_3^T)(-\dot z + A_0z + \sum_kA_kz(t-h_k))$ to $\dot V_N$, fixes
# $P_3 = \varepsilon P_2$ and $P_2^{-1} = I\otimes X$; after a congruence (multiplying the
# LMI $M \prec 0$ on both sides by an invertible $D$, $D^TMD \prec 0$, which keeps its sign)
# the LMI is linear
# in $X$, $W = KX$ and the other matrices; a line search on $\varepsilon$ and a bisection on
# the delay do the rest, and $K = WX^{-1}$ (`docs/hierarchy.md`, section 4). Maximising the
# bound alone drives $K$ to 0 for this marginally stable $A$ (huge margins, endless
# consensus), so the design also asks the delay-free network to decay at least at half the
# LQR gain's rate.

# %%
def decay_rate(s):
    """The slowest delay-free decay rate: minus the largest real part of eq. (7)'s matrix."""
    return -float(np.linalg.eigvals(s.delay_free_matrix).real.max())


lqr_rate = decay_rate(system)
designed = design.delay_gain(system.A, system.B, system.adjacency, 0.0, structure="kron",
                             order=1, decay_rate=lqr_rate / 2, epsilons=(0.4,), tol=5e-3)
lqr_bound = hierarchy.climb(system, Legendre(1), tol=5e-3)
print(f"designed K = {np.round(designed.K, 3).tolist()}   (LQR gain: "
      f"{np.round(system.K, 3).tolist()})")
print(f"certified uniform bound (Bessel-Legendre N = 1, I x X): designed "
      f"{designed.certified:.3f}, LQR {lqr_bound:.3f}")

# %% [markdown]
# The design certifies more. Is the designed network really more tolerant of delay? For a
# uniform constant delay $\tau$, eq. (7) splits into one mode per Laplacian eigenvalue
# $\lambda_i$ (lesson 02): $\dot x = Ax - \lambda_i BK\,x(t - \tau)$. With one input ($B$ is
# $n \times 1$) its characteristic equation is, by the matrix determinant lemma,
#
# $$\det(sI - A + \lambda BKe^{-s\tau}) = \det(sI - A)\,\big(1 + \lambda G(s)e^{-s\tau}\big),
# \qquad G(s) = K(sI - A)^{-1}B,$$
#
# the loop of a unit negative feedback with the loop transfer function $\lambda G(s)e^{-s\tau}$.
# If the mode is stable at $\tau = 0$, a root reaches the imaginary axis first at some
# $s = i\omega$ with $1 + \lambda G(i\omega)e^{-i\omega\tau} = 0$: the magnitude
# $|\lambda G(i\omega)| = 1$ fixes the crossover frequencies $\omega_c$ (the delay does not
# change the magnitude), and the phase fixes the delay: $e^{-i\omega_c\tau} = -1/(\lambda
# G(i\omega_c))$, so $\tau = \varphi/\omega_c$ with
# $\varphi = -\arg\big(-1/(\lambda G(i\omega_c))\big)$ taken in $[0, 2\pi)$: the phase
# margin, the phase lag the loop can still take at $\omega_c$ before it reaches $-1$. The
# margin is
# the smallest such $\tau$ over the crossovers (none: stable for every delay).
#
# **Exercise 07.3** (2 points). Write `my_margin(A, B, K, lam)`: the exact delay margin of
# the mode $\dot x = Ax - \lambda BKx(t-\tau)$ (one input, $A - \lambda BK$ Hurwitz, $\lambda$
# real), by the argument above. Find the crossovers on a grid of $\omega$ (say
# `np.logspace(-3, 3, 4000)`) and refine each sign change of $|\lambda G(i\omega)| - 1$ with
# `scipy.optimize.brentq`. It is run on random modes, relative tolerance $10^{-4}$; calling
# `lessonlib.beyond.margins` scores 0.

# %% tags=["answer"]
my_margin = None   # a function of (A, B, K, lam)

# %% tags=["solution"]
def my_margin(A, B, K, lam):
    eye = np.eye(len(A))

    def loop(omega):                     # lam G(i omega)
        return (lam * K @ np.linalg.solve(1j * omega * eye - A, B)).item()

    def gap(omega):
        return abs(loop(omega)) - 1.0

    grid = np.logspace(-3, 3, 4000)
    values = [gap(omega) for omega in grid]
    delays = []
    for a, b, ga, gb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True):
        if ga * gb < 0:
            omega = brentq(gap, a, b, xtol=1e-14)
            delays.append((-np.angle(-1.0 / loop(omega))) % (2 * np.pi) / omega)
    return min(delays, default=np.inf)


# %%
ll.teach.exercises.lesson07.check_mode_margin(my_margin)

# %% [markdown]
# The network's uniform margin is the smallest over its modes. With your function, for both
# gains, beside lessonlib's characteristic-root computation (lesson 05's method, which needs
# neither one input nor a grid):

# %%
for name, s in (("LQR", system), ("designed", designed.system)):
    modes = [float(my_margin(s.A, s.B, s.K, lam.real)) if my_margin is not None else np.nan
             for lam in ll.lemma1.modes(s).laplacian_eigenvalues]
    print(f"{name:9s} mode margins {np.round(modes, 4).tolist()}, network "
          f"{min(modes):.4f}; lessonlib {float(margins.uniform_delay_margin(s)):.4f}")

# %%
table = {"LQR": (system, lqr_bound), "designed": (designed.system, designed.certified)}
exact = {name: float(margins.uniform_delay_margin(s)) for name, (s, _) in table.items()}
print(f"{'gain':9s} {'certified':>9s} {'exact limit':>11s} {'delay-free decay rate':>22s}")
for name, (s, bound) in table.items():
    print(f"{name:9s} {bound:9.3f} {exact[name]:11.3f} {decay_rate(s):22.3f}")
change = 100 * (exact["designed"] / exact["LQR"] - 1)
print(f"the design changes the certified bound by "
      f"{100 * (designed.certified / lqr_bound - 1):+.0f} %, the exact limit by {change:+.1f} %, "
      f"the delay-free decay rate by {100 * (decay_rate(designed.system) / lqr_rate - 1):+.0f} %")

# %% [markdown]
# The design optimises the certificate, and the certificate is conservative (here with
# $I\otimes X$, far from the exact limit): what it gains in the certified bound (the last
# line above) it does not gain in the exact limit, and it pays for it in the delay-free decay
# rate. Both networks at one uniform constant delay between the two certified bounds
# (certified by the form for the designed gain, not for the LQR gain):

# %% tags=["figure"]
tau = np.full(3, np.floor(1000 * designed.certified) / 1000)    # just below the designed bound
x0 = np.array(ll.examples.X0)
runs = [ll.simulation.simulate(s, tau, x0, 20.0) for s in (system, designed.system)]
said = [ll.lmi.check(s, tau, 0.0, Legendre(1), "kron").answer
        for s in (system, designed.system)]
ll.teach.plotting.trajectories_figure(runs, [
    f"{name} gain: {word} at τ = {tau[0]:.3f} by N = 1 (I ⊗ X), simulation "
    f"{run.verdict().status}"
    for name, word, run in zip(("LQR", "designed"), said, runs, strict=True)])

# %% [markdown]
# ## 8. Time-varying delays: where the truth lies
#
# Every exact limit so far (lessons 05 and 06, section 7) is for *constant* delays. Theorem 1
# is about delays that move: $0 \le \tau_k(t) \le \bar\tau_k$ and $\dot\tau_k(t) \le \mu_k$. A
# constant delay is one of them, so a box that holds an unstable constant delay is not safe:
# the constant-delay limit bounds the true limit from above, and a delay that moves may
# destabilise where no constant one does. The truth lies in a bracket
#
# $$\text{certified (a sound form)} \;\le\; \text{true limit for time-varying delays}
# \;\le\; \text{falsified} \;\le\; \text{exact limit for constant delays},$$
#
# where *falsified* is the smallest box in which we have found an admissible delay under which
# consensus fails. To find one we must judge a moving delay exactly, and for delays of period
# $T$ there is a way: **Floquet theory**. Let $x_t$ be the state on the window $[t - H, t]$,
# $H = \max_k\bar\tau_k$. The equation is linear and its coefficients repeat every $T$, so the
# map $U: x_0 \mapsto x_T$ (solve over one period) is linear and the same in every period:
# $x_{jT} = U^jx_0$. The solutions decay for every initial history if and only if every
# eigenvalue of $U$, a *Floquet multiplier*, has modulus below 1
# ([Hale & Verduyn Lunel 1993](../docs/references.md#hale-and-verduyn-lunel-1993), chapter 8).
# For a constant delay the multipliers are $e^{sT}$ of the characteristic roots $s$
# of lesson 05. $U$ acts on functions on the window; on a grid of the window it becomes a
# matrix, whose spectral radius $\rho$ tends to the true one as the grid is refined.
#
# The classical test is the scalar $\dot x(t) = -a\,x(t - \tau(t))$. For constant delays it is
# stable while $a\tau < \pi/2$ (lesson 05); for every delay with $0 \le \tau(t) \le \bar\tau$
# only while $a\bar\tau < 3/2$ ([Myshkis 1949](../docs/references.md#myshkis-1949),
# [Yorke 1970](../docs/references.md#yorke-1970)). Between
# $3/2$ and $\pi/2$ some moving delay destabilises it, though every constant one is stable.
#
# **Exercise 07.4** (2 points). Write `my_rho(a, tau, T)`: the spectral radius of the map $U$
# of $\dot x(t) = -a\,x(t - \tau(t))$ for a $T$-periodic delay `tau` (a lessonlib delay:
# `tau(t)` is its value, `tau.taubar` its bound) by the method of steps on a grid: nodes
# $t_j = jh$ with $h = T/n$ (say $n = 400$), the history $x_{-M}, \dots, x_0$ with
# $Mh \ge \bar\tau$, the trapezoidal rule $x_{j+1} = x_j + \tfrac h2(f_j + f_{j+1})$ with
# $f_j = -a\,x(t_j - \tau(t_j))$ read off the nodes by linear interpolation. When the delay is
# short, $f_{j+1}$ needs $x_{j+1}$ itself: write the period's $n$ equations as one linear
# system, $E_\text{new}\,x_\text{new} + E_\text{old}\,x_\text{old} = 0$, and solve it for the
# new values. The history one period later is the last $M + 1$ values; $U$ is that linear map.
# It is run on six periodic delays the page does not show, to 1 %; calling
# `lessonlib.beyond.floquet` scores 0.

# %% tags=["answer"]
my_rho = None   # a function of (a, tau, T)

# %% tags=["solution"]
def my_rho(a, tau, T, n=400):
    h = T / n
    M = int(np.ceil(tau.taubar / h))                # history nodes j = -M..0, then 1..n
    nodes = M + 1 + n

    def weights(t):                                 # x(t) by linear interpolation
        u = t / h + M
        i = min(int(np.floor(u)), nodes - 2)
        w = np.zeros(nodes)
        w[i], w[i + 1] = i + 1 - u, u - i
        return w

    f = np.array([-a * weights(j * h - tau(j * h)) for j in range(n + 1)])  # f_j = x'(t_j)
    E = np.zeros((n, nodes))                        # x_{j+1} - x_j - h (f_j + f_{j+1}) / 2 = 0
    for j in range(n):
        E[j, M + j + 1] += 1.0
        E[j, M + j] -= 1.0
        E[j] -= h / 2 * (f[j] + f[j + 1])
    new = -np.linalg.solve(E[:, M + 1:], E[:, :M + 1])   # x_1..x_n from the history
    U = np.vstack([np.eye(M + 1), new])[-(M + 1):]       # the window one period later
    return float(np.abs(np.linalg.eigvals(U)).max())


# %%
ll.teach.exercises.lesson07.check_multiplier(my_rho)

# %% [markdown]
# A first check on a constant delay, $a = 1$, $\tau = 1.5$, $T = 2$: the multiplier is
# $|e^{sT}|$ of the rightmost root, $s = W_0(-\tau)/\tau$ (Lambert W, lesson 05). Beside it,
# lessonlib's `floquet`, which discretises $U$ by Chebyshev collocation on pieces of the
# period ([Breda, Maset & Vermiglio 2012](../docs/references.md#breda-maset-and-vermiglio-2012))
# and reports its error as the change of $\rho$ when
# the degree is raised:

# %%
scalar = ll.dde.LinearDDE([[0.0]], [[[-1.0]]])        # x'(t) = -x(t - tau(t))
s_root = complex(lambertw(-1.5)) / 1.5
by_floquet = floquet.floquet(scalar, [1.5], 2.0)
mine = my_rho(1.0, ll.delays.Constant(1.5), 2.0) if my_rho is not None else np.nan
print(f"|e^(sT)| = {abs(np.exp(2.0 * s_root)):.10f}  floquet {by_floquet.rho:.10f} (error "
      f"{by_floquet.error:.0e})  my_rho {mine:.6f}")

# %% [markdown]
# Now the falsifier, `floquet.destabilize(system, taubar, mu)`. It tries the corners of the
# box held constant (exact roots), then periodic *sawtooth* delays: each rises at the largest
# slope allowed ($\mu_k$, or just under 1 when there is no rate bound), stays at $\bar\tau_k$,
# and drops (a drop is allowed: $\dot\tau \le \mu$ bounds only the rise). It searches their
# periods, floors and phases by their multipliers. A search, not a proof: "none found" proves
# nothing, but "found" comes with its multipliers, which we check by simulation (lesson 05's
# method of steps, `simulate_dde`) and with your `my_rho`:

# %%
print(f"constant delays: stable up to {float(margins.delay_margin(scalar)):.4f}")
for taubar in (1.45, 1.52):
    print(f"taubar = {taubar}: {floquet.destabilize(scalar, [taubar])}")
found = floquet.destabilize(scalar, [1.52])
T = found.evidence.period
run = ll.simulation.simulate_dde(scalar, found.delays, [1.0], 30 * T, history=lambda t: [1.0])
x = np.abs(run.at(np.arange(31) * T)).ravel()
mine = my_rho(1.0, found.delays[0], T) if my_rho is not None else np.nan
print(f"its multiplier: floquet {found.rho:.5f}, my_rho {mine:.5f}, measured by simulation "
      f"{x[-1] / x[-2]:.5f} per period T = {T:.3f}")
limit = floquet.falsified_delay(scalar, rtol=2e-3)
print(f"the smallest taubar found destabilising: {limit:.4f}   (3/2 = 1.5; constant delays: "
      f"pi/2 = {np.pi / 2:.4f})")
assert 1.5 <= limit < 1.01 * 1.5 < np.pi / 2   # what the text below says

# %% [markdown]
# The falsifier comes within a fraction of a percent of the classical $3/2$, far below the
# constant-delay $\pi/2$. Now the 3-agent network along the uniform ray
# $\bar\tau = \alpha(1, 1, 1)$, for the paper's rates and for $\mu = 0$: the sound forms'
# certified scales (lesson 04's Theorem 1 repaired, in both structures, and the Jensen form
# with the reciprocally convex combination of section 1, which bounds time-varying delays),
# the falsified scale (`falsified_delay`, bisecting from the best certified scale up to the
# constant-delay limit) and the exact constant-delay limit:

# %%
forms = {"Theorem 1 (sound), I ⊗ X": ("sound", "kron"),
         "Theorem 1 (sound), full": ("sound", "full"),
         "Jensen + RCC, full": (Wirtinger(0), "full")}
constant_limit = float(margins.delay_margin(system, np.ones(3)))
bracket = []
for label, mu in (("μ = (0.7, 0.8, 0.9)", repaired.mu), ("μ = 0", 0.0)):
    certified = {name: float(ll.lmi.max_delay(system, mu, None, form, st, 5e-3))
                 for name, (form, st) in forms.items()}
    best = max(certified.values())
    falsified = floquet.falsified_delay(system, mu, rtol=0.01, lower=best)
    bracket.append((label, certified, falsified, constant_limit))
    print(f"{label}: certified {', '.join(f'{v:.3f}' for v in certified.values())} <= true "
          f"<= falsified {falsified:.3f} <= exact constant {constant_limit:.3f}: the true limit "
          f"is known to {100 * (falsified - best) / falsified:.0f} %; of the gap between the "
          f"best certificate and the constant limit, "
          f"{100 * (constant_limit - falsified) / (constant_limit - best):.0f} % is real")
assert bracket[0][2] < constant_limit and bracket[1][2] <= constant_limit   # as said below

# %% [markdown]
# With the paper's rates, a moving delay destabilises the network below the constant-delay
# limit: part of the gap that lesson 06 blamed on the LMI is real, and the rest is the LMI's.
# The bracket that remains (the percentage above) is what no method here closes: a sharper
# certificate from below, or a cleverer delay from above. With $\mu = 0$ a periodic delay
# cannot rise, so it is constant: the falsifier has only the box's constant delays, and the
# constant-delay limit is the upper end. Below, the delays that destabilise the network inside
# the bracket's top half (at a scale between the falsified and the constant limit, where every
# constant delay is stable), and the network under them:

# %% tags=["figure"]
label, certified, falsified, constant_limit = bracket[0]
scale = (falsified + constant_limit) / 2
worst = floquet.destabilize(system, np.full(3, scale), repaired.mu)
period = worst.evidence.period if worst.found else 1.0
grown = ll.simulation.simulate(system, worst.delays, ll.examples.X0, 60 * period)
size = np.linalg.norm(grown.z.reshape(len(grown.t), -1), axis=1)
peaks = [size[(grown.t >= j * period) & (grown.t < (j + 1) * period)].max() for j in range(60)]
measured = np.polyfit(np.arange(30, 60) * period, np.log(peaks[30:]), 1)[0]
print(f"at taubar = {scale:.4f} (1, 1, 1): {worst}\ngrowth rate by simulation (the largest "
      f"|z| of each of the last 30 periods): {measured:.4f} per unit time")
ll.teach.plotting.bracket_figure(bracket, worst.delays, period, grown)

# %% [markdown]
# ## Summary
#
# * Jensen's inequality keeps only the end points of the state on a delay window; the
#   Bessel-Legendre inequality of order $N$ keeps $N$ Legendre moments more, and the LMIs
#   built on it form a hierarchy whose certified sets are nested.
# * For one delay the hierarchy reproduces the published bounds and closes in on the exact
#   limit by order 4 (section 4). On the 3-agent example full matrices come within a hair of
#   it at order 1; the printed $I\otimes X$ structure stalls far below, whatever the order
#   (section 5).
# * The price grows fast: the LMI's side grows linearly in $N$, the unknowns quadratically,
#   the solver's work much faster; the Wirtinger form for time-varying delays needs $2^r$
#   corner LMIs.
# * A gain can be designed for delay, but what it maximises is the certificate, not the
#   exact margin: always compare with the exact limit, which for one input is the phase
#   margin over the crossover frequency, mode by mode.
# * For delays that move, the constant-delay limit is only an upper bound. Floquet
#   multipliers judge a periodic delay exactly, and a search over them finds delays that
#   destabilise below it ($3/2$ against $\pi/2$ for the scalar test; on the 3-agent example
#   with the paper's rates, a part of lesson 06's gap): the true limit lies between the best
#   certificate and the falsified scale (section 8).
#
# `python -m lessonlib reproduce` prints one row per form beside the paper's claims;
# `benchmarks/lmi.py` measures every form.
