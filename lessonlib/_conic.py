"""Compile a cvxpy LMI model once, then re-solve it for new parameter values with Clarabel.

Every LMI in lessonlib is written once, as a cvxpy model (for Theorem 1:
:func:`lessonlib.theorem1.model`). Those LMIs are homogeneous in their matrix variables,
so a feasibility problem with strict inequalities is ill-posed for an interior-point
solver; :func:`margin_problem` poses instead::

    maximise t  subject to  X >= t I   for every matrix variable X,
                            -F >= t I  for every LMI F < 0,
                            sum_X trace(X) = 1,

which is feasible with ``t* > 0`` exactly when the strict LMIs are. Callers verify the
returned matrices independently with numpy: a solver's status word is not evidence.

The delay bounds and rate bounds enter the models only through cvxpy Parameters, in a
DPP-compliant way (Agrawal et al., "Differentiable convex optimization layers", NeurIPS
2019), so cvxpy canonicalises a model once and the conic data ``(c, A, b)`` are affine in the
parameters. :class:`Compiled` keeps that canonical form (``Problem.get_problem_data``) and
the affine map itself, measured once by evaluating the data at zero and at each unit
parameter (``apply_parameters``); each :meth:`Compiled.solve` only evaluates that map at the
new values (one matrix-vector product), calls Clarabel (Goulart & Chen, 2024) directly and
hands the primal result back to cvxpy (``Problem.unpack_results``, without the dual
variables, which nothing here reads), skipping cvxpy's per-solve checks.
``benchmarks/lmi.py`` measures the overhead against Clarabel's own time.
"""

from __future__ import annotations

import time
import types
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import clarabel
import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import dims_to_solver_cones

if TYPE_CHECKING:
    from ._certify import Verification

#: Clarabel's linear solver for the KKT systems. The KKT systems of these SDPs are nearly
#: dense (each PSD cone brings a dense scaling block), where faer's supernodal LDL is several
#: times faster than the default qdldl (measured 96 s -> 15 s on a 5-agent full-structure check).
DIRECT_SOLVE_METHOD = "faer"
#: Tried once more when the first method fails numerically: on badly scaled instances (a
#: vanishing gain at delays of tens of seconds) qdldl still solves where faer's LDL fails.
FALLBACK_SOLVE_METHOD = "qdldl"
#: Threads for Clarabel's factorisation (its ``max_threads``; 0 lets it choose). One thread is
#: faster on every form measured on our 2-core machines, never slower: 1.0x on the small
#: kron checks, 1.25-1.5x on paper/full and sound/full, 1.7-1.8x on Bessel-Legendre orders
#: 1-3, 1.05-1.3x on 10-agent kron and 5-agent full checks (``benchmarks/lmi.py``, "threads";
#: the same checks solved alternately both ways in one run). It also leaves the other core
#: to a demo's background job.
SOLVER_THREADS = 1
#: Clarabel statuses whose solution can be used (and then verified).
SOLVED = ("Solved", "AlmostSolved")
#: Statuses that mean the solver stopped before deciding: a limit, not an answer.
STOPPED = ("MaxIterations", "MaxTime", "CallbackTerminated")


def margin_problem(variables: Sequence[cp.Variable],
                   negative: Sequence[cp.Expression]) -> tuple[cp.Problem, cp.Variable]:
    """Return ``max t`` s.t. ``X >= t I`` (each variable), ``-F >= t I`` (each F), traces = 1.

    Parameters
    ----------
    variables : sequence of cvxpy.Variable
        The symmetric matrix unknowns, each required positive definite.
    negative : sequence of cvxpy.Expression
        Square expressions required negative definite (cvxpy constrains their symmetric part).

    Returns
    -------
    problem, margin : cvxpy.Problem, cvxpy.Variable
        The problem and its scalar margin ``t``.

    Examples
    --------
    >>> P = cp.Variable((2, 2), symmetric=True)
    >>> A = np.array([[-1.0, 2.0], [0.0, -3.0]])
    >>> problem, t = margin_problem([P], [A.T @ P + P @ A])
    >>> _ = problem.solve(solver="CLARABEL")
    >>> bool(t.value > 0)
    True
    """
    t = cp.Variable(name="margin")
    constraints = [X >> t * np.eye(X.shape[0]) for X in variables]
    constraints += [-F >> t * np.eye(F.shape[0]) for F in negative]
    constraints.append(sum(cp.trace(X) for X in variables) == 1)
    return cp.Problem(cp.Maximize(t), constraints), t


@dataclass(frozen=True)
class Solution:
    """What the solver returned, before any independent verification.

    Attributes
    ----------
    margin : float
        Optimal ``t`` (NaN when the solver failed).
    matrices : dict of str to numpy.ndarray
        The value of each variable, by its cvxpy name.
    status : str
        Clarabel's status word.
    solved, stopped : bool
        ``status`` in :data:`SOLVED`; ``status`` in :data:`STOPPED` (a limit was hit).
    solve_time, total_time : float
        Clarabel's own solve time, and the whole call, in seconds.
    iterations : int
        Interior-point iterations.
    """

    margin: float
    matrices: dict[str, np.ndarray]
    status: str
    solved: bool
    stopped: bool
    solve_time: float
    total_time: float
    iterations: int


class Compiled:
    """A DPP cvxpy problem canonicalised once and re-solved with Clarabel directly.

    Parameters
    ----------
    problem : cvxpy.Problem
        A DPP-compliant problem (``problem.is_dpp()``).
    margin : cvxpy.Variable
        The scalar whose optimum :meth:`solve` reports.
    variables : sequence of cvxpy.Variable
        The matrices whose values :meth:`solve` returns, by name.

    Examples
    --------
    >>> P = cp.Variable((1, 1), symmetric=True, name="P")
    >>> a = cp.Parameter(nonneg=True, name="a")
    >>> problem, t = margin_problem([P], [a * P - 2 * P])
    >>> solver = Compiled(problem, t, [P])
    >>> [round(solver.solve({a: value}).margin, 6) for value in (0.0, 1.0, 3.0)]
    [1.0, 1.0, -1.0]
    """

    def __init__(self, problem: cp.Problem, margin: cp.Variable,
                 variables: Sequence[cp.Variable]) -> None:
        if not problem.is_dpp():
            raise ValueError("the LMI model is not DPP: cvxpy would recompile it at every solve")
        for p in problem.parameters():
            if p.value is None:  # canonicalisation needs values; any will do
                p.value = np.zeros(p.shape)
        data, self._chain, self._inverse = problem.get_problem_data(cp.CLARABEL, solver_opts={})
        self._program = data["param_prob"]
        self._cones = dims_to_solver_cones(data["dims"])
        self._shape = tuple(int(v) for v in data["A"].shape)
        self._quadratic = sp.csc_matrix((data["c"].size, data["c"].size))
        self.problem, self.margin, self.variables = problem, margin, list(variables)
        self._parameters = list(problem.parameters())
        self._affine_map()
        self._primal = self._primal_map()

    def _affine_map(self) -> None:
        """Measure ``(c, -A, b)`` as affine functions of the flattened parameter values.

        The data at 0 and at each unit parameter give the constant and the columns exactly
        (DPP: cvxpy's own map is a linear tensor); ``-A`` is stored on the union of the
        sparsity patterns so that each solve fills a fixed pattern.
        """
        saved = [p.value for p in self._parameters]
        size = sum(int(np.prod(p.shape)) for p in self._parameters)
        evaluations = []
        for j in range(size + 1):  # j = 0: every parameter 0; j >= 1: unit parameter j - 1
            flat = np.zeros(size)
            if j:
                flat[j - 1] = 1.0
            self._assign(flat)
            c, _, A, b = self._program.apply_parameters()
            evaluations.append((np.asarray(c, dtype=float), sp.coo_matrix(-A),
                                np.asarray(b, dtype=float)))
        for p, value in zip(self._parameters, saved, strict=True):
            p.value = value
        rows, cols = self._shape
        union = sp.csc_matrix((rows, cols))
        for _, A, _ in evaluations:
            union = union + sp.csc_matrix((np.ones(A.nnz), (A.row, A.col)), shape=(rows, cols))
        union.sort_indices()
        col_of = np.repeat(np.arange(cols), np.diff(union.indptr))
        keys = col_of.astype(np.int64) * rows + union.indices
        values = np.zeros((keys.size, size + 1))
        for j, (_, A, _) in enumerate(evaluations):
            where = np.searchsorted(keys, A.col.astype(np.int64) * rows + A.row)
            np.add.at(values[:, j], where, A.data)
        c0, A0, b0 = values[:, 0].copy(), evaluations[0][0], evaluations[0][2]
        values[:, 1:] -= c0[:, None]
        self._A = (values, union.indices.copy(), union.indptr.copy())
        self._c = (A0, np.column_stack([e[0] - A0 for e in evaluations[1:]])
                   if size else np.zeros((A0.size, 0)))
        self._b = (b0, np.column_stack([e[2] - b0 for e in evaluations[1:]])
                   if size else np.zeros((b0.size, 0)))

    def _unpack(self, x: np.ndarray, status: object = "Solved") -> None:
        """Hand a primal point back to cvxpy (``unpack_results``, without the duals)."""
        primal = types.SimpleNamespace(x=x, z=None, status=status, obj_val=0.0,
                                       solve_time=0.0, iterations=0)
        with warnings.catch_warnings():  # "may be inaccurate" for AlmostSolved: we verify
            warnings.simplefilter("ignore", UserWarning)
            self.problem.unpack_results(primal, self._chain, self._inverse)

    def _primal_map(self) -> dict[str, np.ndarray] | None:
        """Where each entry of each variable sits in Clarabel's ``x``, or None.

        cvxpy's inverse chain copies entries of ``x`` into the variables (a symmetric matrix
        from its triangle). Unpacking ``x = 1, 2, .., n`` once shows which entry goes where;
        a second, random ``x`` confirms it, else each solve keeps using ``unpack_results``.
        """
        n = self._shape[1]
        targets = [*self.variables, self.margin]
        self._unpack(np.arange(1.0, n + 1.0))
        index = {}
        for X in targets:
            v = np.asarray(X.value, dtype=float)
            if not (np.all(v == np.round(v)) and v.min() >= 1 and v.max() <= n):
                return None
            index[X.id] = v.astype(int) - 1
        check = np.random.default_rng(0).normal(size=n)
        self._unpack(check)
        if not all(np.array_equal(np.asarray(X.value, dtype=float), check[index[X.id]])
                   for X in targets):
            return None
        return index

    def _assign(self, flat: np.ndarray) -> None:
        at = 0
        for p in self._parameters:
            k = int(np.prod(p.shape))
            p.value = flat[at:at + k].reshape(p.shape) if p.shape else float(flat[at])
            at += k

    def _flat(self) -> np.ndarray:
        if not self._parameters:
            return np.zeros(0)
        return np.concatenate([np.ravel(np.asarray(p.value, dtype=float))
                               for p in self._parameters])

    def data(self) -> tuple[np.ndarray, sp.csc_matrix, np.ndarray]:
        """Clarabel's ``(q, A, b)`` at the parameters' current values (``b - A x`` in the cones)."""
        theta = self._flat()
        values, indices, indptr = self._A
        A = sp.csc_matrix((values[:, 0] + values[:, 1:] @ theta, indices.copy(), indptr.copy()),
                          shape=self._shape)
        A.eliminate_zeros()  # in place (hence the copies): a weight 0 here is no structure
        return self._c[0] + self._c[1] @ theta, A, self._b[0] + self._b[1] @ theta

    @property
    def shape(self) -> tuple[int, int]:
        """Rows (cone coordinates) and columns (scalar unknowns) of Clarabel's matrix ``A``."""
        return self._shape

    def solve(self, values: Mapping[cp.Parameter, float | np.ndarray], *,
              max_iter: int = 200, time_limit: float = 60.0) -> Solution:
        """Solve at the given parameter values; never raises for a solver failure."""
        start = time.perf_counter()
        for parameter, value in values.items():
            parameter.value = value
        nan = {X.name(): np.full(X.shape, np.nan) for X in self.variables}
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.max_iter = int(max_iter)
        settings.max_threads = SOLVER_THREADS
        settings.time_limit = float(time_limit)
        spent = 0.0
        try:
            # cvxpy's form is A x + b in K; Clarabel's is b - A x in K (ConicSolver.apply)
            c, A, b = self.data()
            for method in (DIRECT_SOLVE_METHOD, FALLBACK_SOLVE_METHOD):
                settings.direct_solve_method = method
                result = clarabel.DefaultSolver(self._quadratic, c, A, b, self._cones,
                                                settings).solve()
                spent += float(result.solve_time)
                if str(result.status).split(".")[-1] != "NumericalError":
                    break
        except BaseException as exc:  # Clarabel raises Rust panics as BaseException
            if isinstance(exc, KeyboardInterrupt):
                raise
            return Solution(np.nan, nan, f"solver error: {exc}", False, False, 0.0,
                            time.perf_counter() - start, 0)
        status = str(result.status).split(".")[-1]
        solved = status in SOLVED
        if solved and self._primal is not None:  # read the variables straight from x
            x = np.asarray(result.x, dtype=float)
            margin = float(x[self._primal[self.margin.id]])
            matrices = {X.name(): x[self._primal[X.id]] for X in self.variables}
        elif solved:
            self._unpack(result.x, result.status)
            margin = float(self.margin.value)
            matrices = {X.name(): np.array(X.value, dtype=float) for X in self.variables}
        else:
            margin, matrices = np.nan, nan
        return Solution(margin, matrices, status, solved, status in STOPPED, spent,
                        time.perf_counter() - start, int(result.iterations))


@dataclass(frozen=True)
class LMIModel:
    """An LMI form written in cvxpy, with the numpy check of what the solver returns.

    Every form of lessonlib is one of these (Theorem 1: :func:`lessonlib.theorem1.model`; the
    hierarchy: :func:`lessonlib.hierarchy.wirtinger.model`,
    :func:`lessonlib.hierarchy.legendre.model`); :class:`lessonlib.lmi.Engine` compiles it once
    (:meth:`compile`) and checks any bounds with it.

    Attributes
    ----------
    problem : cvxpy.Problem
        The margin problem (:func:`margin_problem`), DPP in ``parameters``.
    margin : cvxpy.Variable
        Its scalar margin ``t``.
    matrices : dict of str to cvxpy.Variable
        The unknown matrices by the paper's names (``P``, ``Q1``, ``R1``, ``S12``, ...).
    lmis : tuple of cvxpy.Expression
        The matrices required negative definite (one per vertex of the form).
    parameters : dict of str to cvxpy.Parameter
        Where the delay bounds and rate bounds enter.
    values : callable
        ``values(taubar, mu)`` returns the parameter values (by the names of
        ``parameters``) that pose the LMI for those bounds.
    verify : callable
        ``verify(matrices, taubar, mu)``: the form's own numpy assembly of its LMIs from the
        matrices (by name), checked by eigenvalues
        (:class:`lessonlib._certify.Verification`); written independently of the cvxpy model.
    certificate : callable
        ``certificate(matrices)``: the matrices packaged as the form's certificate.
    lyapunov : tuple of str
        The names of the matrices required positive definite (the others are slack).
    """

    problem: cp.Problem
    margin: cp.Variable
    matrices: dict[str, cp.Variable]
    lmis: tuple[cp.Expression, ...]
    parameters: dict[str, cp.Parameter]
    values: Callable[[np.ndarray, np.ndarray], dict[str, float | np.ndarray]]
    verify: Callable[[Mapping[str, np.ndarray], np.ndarray, np.ndarray], Verification]
    certificate: Callable[[Mapping[str, np.ndarray]], Any]
    lyapunov: tuple[str, ...] = ()

    @property
    def lmi_sizes(self) -> tuple[int, ...]:
        """The side of each LMI given to the solver."""
        return tuple(int(F.shape[0]) for F in self.lmis)

    @property
    def n_scalars(self) -> int:
        """Scalar unknowns of the matrices (symmetric ones counted once per pair)."""
        return sum(X.shape[0] * (X.shape[0] + 1) // 2 if X.is_symmetric() else X.size
                   for X in self.matrices.values())

    def compile(self) -> Compiled:
        """Canonicalise once (:class:`Compiled`)."""
        return Compiled(self.problem, self.margin, list(self.matrices.values()))

    def solve(self, compiled: Compiled, taubar: np.ndarray, mu: np.ndarray,
              **limits: float) -> Solution:
        """Solve the compiled model at ``(taubar, mu)`` (``limits``: max_iter, time_limit)."""
        values = self.values(taubar, mu)
        return compiled.solve({self.parameters[name]: v for name, v in values.items()}, **limits)
