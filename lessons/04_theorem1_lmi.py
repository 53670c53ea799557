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
# Theorem 1 says: if matrices $P, Q_k, R_k, S_{kj} > 0$ make the LMI of eq. (8) negative
# definite, then the agents reach consensus for **every** delay with
# $0 \le \tau_k(t) \le \bar\tau_k$ and $\dot\tau_k(t) \le \mu_k < 1$. This lesson takes the
# LMI apart block by block, checks the pieces against the $z$-system of lesson 02, and then
# asks the solver. It uses the **repaired** example (the printed $A, B, L, \mu$ with an LQR
# consensus gain, `ll.examples.repaired()`): with the printed gain nothing can be certified
# (lesson 02), so the printed example could not teach the LMI.

# %%
import numpy as np

import lessonlib as ll
from lessonlib import theorem1

example = ll.examples.repaired()
system, mu = example.system, np.array(example.mu)
print(example.provenance)

# %% [markdown]
# ## The functional
#
# With $I = I_{N-1}$ (eqs. (13)–(14)),
#
# $$\begin{aligned}
# V_1 &= z^T(t)\,(I \otimes P)\,z(t), &
# V_2 &= \sum_k \int_{t-\tau_k(t)}^{t} z^T(s)\,(I\otimes Q_k)\,z(s)\,ds,\\
# V_3 &= \sum_k \bar\tau_k \int_{-\bar\tau_k}^{0}\!\int_{t+\theta}^{t} \dot z^T(s)\,(I\otimes R_k)\,\dot z(s)\,ds\,d\theta, &
# V_4 &= \sum_{k<j} (\bar\tau_k - \bar\tau_j) \int_{-\bar\tau_k}^{-\bar\tau_j}\!\int_{t+\theta}^{t}
# \dot z^T(s)\,(I\otimes S_{kj})\,\dot z(s)\,ds\,d\theta .
# \end{aligned}$$
#
# Differentiating (eq. (15)): $V_2$ brings $-(1 - \dot\tau_k)\,z^T(t-\tau_k)\,Q_k\,z(t-\tau_k)$,
# bounded with $\dot\tau_k \le \mu_k$; $V_3$ and $V_4$ bring $\dot z^T\,\Gamma\,\dot z$ minus
# integrals, which Lemmas 2 and 3 (lesson 03) bound by quadratic forms (eqs. (18)–(19)). The
# result (eq. (20)) is $\dot V \le \Sigma^T(t)\,\big[\Pi + \xi^T \Gamma\,\xi\big]\,\Sigma(t)$ with
#
# $$\Sigma(t) = \mathrm{col}\big(z(t),\ z(t-\tau_1(t)),\ z(t-\bar\tau_1),\ \dots,\
# z(t-\tau_r(t)),\ z(t-\bar\tau_r)\big).$$

# %%
print(theorem1.block_labels(system.r))

# %% [markdown]
# ## $\xi$: the dynamics in terms of $\Sigma$
#
# $\xi = [\,I\otimes A,\ -\bar L_1 \otimes BK,\ 0,\ \dots,\ -\bar L_r\otimes BK,\ 0\,]$
# (eq. (10)) is just eq. (7) written as a matrix acting on $\Sigma$: $\dot z(t) = \xi\,
# \Sigma(t)$. The $z(t - \bar\tau_k)$ blocks are zero because the dynamics never reads them.
# Check it on random samples:

# %%
rng = np.random.default_rng(0)
rel = system.relative_system
d = rel.d
z_now = rng.standard_normal(d)
z_tau = rng.standard_normal((system.r, d))     # z(t - tau_k(t))
z_bar = rng.standard_normal((system.r, d))     # z(t - taubar_k): no influence on zdot
Sigma = np.concatenate([z_now, *[np.concatenate([a, b]) for a, b in zip(z_tau, z_bar, strict=True)]])
xi = theorem1.xi_matrix(system)
assert np.allclose(xi @ Sigma, rel.rhs(z_now, z_tau), atol=1e-12)

# %% [markdown]
# ## $\Gamma$ and $\Pi$
#
# $\Gamma = I \otimes \big(\sum_k \bar\tau_k^2 R_k + \sum_{k<j} (\bar\tau_k - \bar\tau_j)^2
# S_{kj}\big)$ (eq. (9)) is the only place where the bounds $\bar\tau_k$ enter. $\Pi$
# (eqs. (11)–(12)) collects everything else:
#
# $$\Pi_{11} = I\otimes\big[A^TP + PA + \textstyle\sum_k (Q_k - R_k)\big],\quad
# \Pi_{1,2k} = I\otimes R_k - \bar L_k \otimes PBK,$$
# $$\Pi_{2k,2k} = I\otimes\big(-(1-\mu_k)Q_k - 2R_k - \textstyle\sum_{j<k} S_{jk} -
# \sum_{j>k} S_{kj}\big),\quad \Pi_{2k,2k+1} = I\otimes R_k,\quad \Pi_{2k+1,2k+1} = -I\otimes R_k,$$
#
# and $\Pi_{2k,2j} = I \otimes S_{kj}$: the Jensen terms of eq. (18) couple $z(t-\tau_k)$
# and $z(t-\tau_j)$. The $R_k$ pattern is Lemma 3's matrix $\begin{bmatrix}-R & R & 0\\ R &
# -2R & R\\ 0 & R & -R\end{bmatrix}$ on $(z(t), z(t-\tau_k), z(t-\bar\tau_k))$, the $-Y$
# version (the printed $+Y$ would put $+R_k$ on the last block, lesson 03).
#
# To *see* the structure, put every matrix variable equal to $I$:

# %%
n = system.n
eye = np.eye(n)
unit = theorem1.Certificate(eye, (eye,) * system.r, (eye,) * system.r,
                            {kj: eye for kj in theorem1.pairs(system.r)})
taubar = np.array([0.2, 0.1, 0.1])
B = theorem1.blocks(system, unit, taubar, mu)


def blk(M, p, q):
    """Block (p, q) of M, 0-based: 0 = z(t), 2k+1 = z(t - tau_k(t)), 2k+2 = z(t - taubar_k)."""
    return M[p * d:(p + 1) * d, q * d:(q + 1) * d]


I_d = np.eye(d)
assert np.allclose(blk(B.Pi, 2, 2), -I_d)                    # Pi_{2k+1,2k+1} = -I kron R_1
assert np.allclose(blk(B.Pi, 1, 2), I_d)                     # Pi_{2k,2k+1} = I kron R_1
assert np.allclose(blk(B.Pi, 1, 3), I_d)                     # Pi_{2,4} = I kron S_12
assert np.allclose(blk(B.Pi, 1, 1), -(1 - mu[0]) * I_d - 2 * I_d - 2 * I_d)  # S_12 and S_13
weight = sum(taubar**2) + sum((taubar[k] - taubar[j]) ** 2 for k, j in theorem1.pairs(system.r))
assert np.allclose(B.Gamma, weight * I_d)                      # eq. (9) with R = S = I

# %% [markdown]
# ## The Schur complement
#
# The proof needs $\Pi + \xi^T\Gamma\xi < 0$, which is not linear in the unknowns ($\Gamma$
# appears twice). Since $\Gamma > 0$, the Schur complement turns it into the LMI of eq. (8):
#
# $$\Pi + \xi^T \Gamma\,\xi < 0 \;\Longleftrightarrow\; M = \begin{bmatrix} \Pi & \xi^T\Gamma
# \\ \Gamma\,\xi & -\Gamma \end{bmatrix} < 0 .$$
#
# Now ask the solver. `ll.lmi.check` maximises a margin (every variable $\ge$ margin $\cdot I$,
# $M \le -$margin$\cdot I$, traces normalised), and then verifies the returned matrices with
# numpy; the verdict is *certified* only when both agree.

# %%
result = ll.lmi.check(system, taubar, mu)
print(result.status)
assert result.feasible and result.margin > 0
Bc = theorem1.blocks(system, result.certificate, taubar, mu)
assert np.linalg.eigvalsh(Bc.M).max() < 0                      # the LMI, eq. (8)
assert np.linalg.eigvalsh(Bc.compact).max() < 0                # Pi + xi' Gamma xi
assert np.linalg.eigvalsh(Bc.Gamma).min() > 0
assert all(np.linalg.eigvalsh(X).min() > 0 for X in result.certificate.matrices().values())

# %% [markdown]
# ## The largest certified bounds
#
# Scaling every bound by $\alpha < 1$ scales $\Gamma$ by $\alpha^2$, and
# $\xi^T\Gamma\xi \ge 0$, so a certificate at $\bar\tau$ also works at $\alpha\bar\tau$: along a
# ray the certified set is an interval, and bisection finds its end.
#
# Two variants: **as printed** (`"paper"`) and **V4 repaired** (`"sound"`). The step from
# eq. (16) to eq. (17) replaces $-(\bar\tau_k - \bar\tau_j)\int_{t-\bar\tau_k}^{t-\bar\tau_j}$
# by $-(\tau_k(t) - \tau_j(t))\int_{t-\tau_k(t)}^{t-\tau_j(t)}$, which is an upper bound only
# if the second interval lies inside the first, i.e. only if $\tau_j(t) \ge \bar\tau_j$: not
# true in general. The sound variant applies Lemma 2 to $V_4$ as it stands, so its $S_{kj}$
# terms couple $z(t-\bar\tau_k)$ and $z(t-\bar\tau_j)$ instead. The printed LMI is therefore
# **not proven**; the sound one is.

# %%
uniform = {v: ll.lmi.max_delay(system, mu, variant=v, tol=1e-3) for v in ("paper", "sound")}
for v, alpha in uniform.items():
    assert ll.lmi.check(system, alpha, mu, variant=v).feasible
    assert not ll.lmi.check(system, alpha + 2e-3, mu, variant=v).feasible

# %%
for v, alpha in uniform.items():
    print(f"{v:5}: largest uniform bound taubar_k = {alpha:.2f}")


# %% [markdown]
# What about the paper's numbers? It reports $\bar\tau = (0.29, 0.18, 0.18)$ and simulates
# $(0.25, 0.16, 0.16)$. For the printed data nothing is certified (lesson 02: no consensus
# even without delay), so those numbers cannot come from them. For the repaired gain, which
# is *not* the paper's, here is what each variant says:

# %%
for label, tb in (("reported bounds", example.claimed_taubar), ("simulated delays", example.sim_delays)):
    verdicts = {v: ll.lmi.check(system, tb, mu, variant=v).feasible for v in ("paper", "sound")}
    print(f"{label} {tb}: {verdicts}")
printed = ll.examples.paper().system
assert not any(ll.lmi.check(printed, tb, mu).feasible for tb in (0.0, 0.01, 0.1))

# %% [markdown]
# ## The $I \otimes X$ structure
#
# Every matrix of the functional is $I \otimes X$: one $n \times n$ matrix shared by all
# $N - 1$ relative states. At $\bar\tau = 0$ the LMI then needs one $P$ with
# $(A - \lambda_i BK)^T P + P(A - \lambda_i BK) < 0$ for every mode, a *common* Lyapunov
# matrix, which is much more than each mode being Hurwitz. The "alternative reading" of the
# example ($B = [0, 1]^T$, the printed protocol sign) has stable modes but no common $P$:
# the printed structure certifies nothing, while full symmetric matrices (every step of the
# proof still holds) do.

# %%
alt = ll.examples.paper_alternative().system
report = ll.hypotheses.report(alt)
assert report["zero_delay_consensus"].holds and not report["common_lyapunov"].holds
small = 0.01
assert not ll.lmi.check(alt, small, mu, structure="kron").feasible
assert ll.lmi.check(alt, small, mu, structure="full").feasible

# %% [markdown]
# ## The LMI, live
#
# Move each $\bar\tau_k$ and $\mu_k$: every move solves and verifies the LMI (a few
# milliseconds) and redraws $M$ block by block. Switch the variant and the structure, or the
# example. **Certified region** computes, along rays, the certified set in the chosen slice
# (the other bounds held at their sliders), and the point shows where the sliders are.

# %%
demo = ll.teach.widgets.theorem1_demo()
demo

# %% [markdown]
# Driven from code: just below the largest uniform bound the verdict is *certified*, just
# above it is not; with full matrices the alternative reading is certified at small bounds.

# %%
a = uniform["paper"]
demo.set(taubar1=a - 0.005, taubar2=a - 0.005, taubar3=a - 0.005)
assert demo.verdict.holds
demo.set(taubar1=a + 0.005, taubar2=a + 0.005, taubar3=a + 0.005)
assert demo.verdict.holds is False
demo.set(example="alternative reading", structure="full", taubar1=0.01, taubar2=0.01, taubar3=0.01)
assert demo.verdict.holds
print(demo.status_text)

# %% [markdown]
# ## Exercises
#
# Replace each `None` and run the cell. Worked solutions are in `solutions/`.
#
# **Exercise 1.** Build $\xi$ of eq. (10) for the repaired example with `np.kron`, from
# `system.A`, `system.BK` and `system.reduced_laplacians` (not with `theorem1.xi_matrix`).

# %%
my_xi = None
ll.teach.exercises.check_xi(system, my_xi)

# %% [markdown]
# **Exercise 2.** For the matrices `R_k`, `S_kj` below and $\bar\tau = (0.3, 0.2, 0.1)$,
# build $\Gamma$ of eq. (9) (shape $(N-1)n \times (N-1)n$).

# %%
R = tuple(ll.inequalities.random_spd(2, seed=k) for k in range(3))
S = {kj: ll.inequalities.random_spd(2, seed=10 + i) for i, kj in enumerate(theorem1.pairs(3))}
given = theorem1.Certificate(np.eye(2), (np.eye(2),) * 3, R, S)
my_Gamma = None
ll.teach.exercises.check_gamma(system, [0.3, 0.2, 0.1], given, my_Gamma)

# %% [markdown]
# **Exercise 3.** With `ll.lmi.check`, find (by hand or by a bisection of your own) the
# largest uniform bound $\bar\tau_k = \alpha$ that the **sound** variant certifies for
# $\mu = (0.7, 0.8, 0.9)$, to within 5 %.

# %%
my_alpha = None
ll.teach.exercises.check_largest_uniform_bound(system, mu, my_alpha, variant="sound")
