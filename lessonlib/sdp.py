"""A small margin-maximising semidefinite programme on top of Clarabel.

Every LMI in lessonlib (Theorem 1, the common Lyapunov function of the hypothesis report)
is homogeneous in its matrix variables, so a feasibility problem with strict inequalities
is ill-posed for an interior-point solver. We solve instead (``../shared/notes/methods.md``)::

    maximise  t   subject to   X_v - t I  >= 0          for every matrix variable X_v,
                               F_c(y) - t I >= 0        for every constraint c,
                               sum_v trace(X_v) = c0    (the normalisation),

where ``y`` stacks the coordinates of the variables and each ``F_c`` is linear in ``y``.
The strict LMI is feasible exactly when the optimal margin ``t* > 0``. Callers verify the
returned matrices independently (the status word of a solver is not evidence).

The conic data are assembled once with scipy.sparse: a column per coordinate of each
symmetric variable, in Clarabel's ``PSDTriangleConeT`` vectorisation (upper triangle by
columns, off-diagonal entries scaled by sqrt 2). A term of a constraint may carry a *tag*:
tagged terms are multiplied at solve time by a weight per (tag, variable). Theorem 1 puts
its delay bounds and rate bounds there (they enter only as such weights), so a new
``taubar`` costs one vector operation and one Clarabel call, with no re-assembly.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import clarabel
import numpy as np
import scipy.sparse as sp

#: Clarabel's linear solver for the KKT systems (see :meth:`_Compiled.solve`).
DIRECT_SOLVE_METHOD = "faer"

SQRT2 = np.sqrt(2.0)
Weights = dict[str, dict[str, float]]
"""Solve-time weights: ``weights[tag][variable name]``."""


# ----------------------------------------------------------- symmetric vectorisation
def svec_length(p: int) -> int:
    """Return the number of coordinates of a symmetric ``p x p`` matrix."""
    return p * (p + 1) // 2


def _triu_pairs(p: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column of each svec coordinate: upper triangle, column by column."""
    cols = np.repeat(np.arange(p), np.arange(1, p + 1))
    rows = np.concatenate([np.arange(j + 1) for j in range(p)]) if p else np.zeros(0, int)
    return rows, cols


def svec(X: np.ndarray) -> np.ndarray:
    """Return the svec coordinates of a symmetric matrix (Clarabel's convention)."""
    rows, cols = _triu_pairs(X.shape[0])
    return X[rows, cols] * np.where(rows == cols, 1.0, SQRT2)


def smat(v: np.ndarray, p: int) -> np.ndarray:
    """Inverse of :func:`svec`."""
    rows, cols = _triu_pairs(p)
    X = np.zeros((p, p))
    vals = np.asarray(v, dtype=float) / np.where(rows == cols, 1.0, SQRT2)
    X[rows, cols] = vals
    X[cols, rows] = vals
    return X


def _vec_from_svec(p: int) -> sp.csr_matrix:
    """Sparse ``D`` with ``vec(X) = D svec(X)`` (column-major vec)."""
    rows, cols = _triu_pairs(p)
    coord = np.arange(rows.size)
    scale = np.where(rows == cols, 1.0, 1.0 / SQRT2)
    off = rows != cols
    r = np.concatenate([cols * p + rows, (rows * p + cols)[off]])
    c = np.concatenate([coord, coord[off]])
    v = np.concatenate([scale, scale[off]])
    return sp.csr_matrix((v, (r, c)), shape=(p * p, rows.size))


def kron_identity_map(copies: int, p: int) -> sp.csr_matrix:
    """Sparse ``E`` with ``vec(I_copies kron X) = E vec(X)`` for ``p x p`` matrices ``X``."""
    big = copies * p
    a, b = np.meshgrid(np.arange(p), np.arange(p), indexing="ij")  # X[a, b]
    rows, cols = [], []
    for c in range(copies):
        rows.append(((c * p + b) * big + (c * p + a)).ravel())
        cols.append((b * p + a).ravel())
    r = np.concatenate(rows) if rows else np.zeros(0, int)
    k = np.concatenate(cols) if cols else np.zeros(0, int)
    return sp.csr_matrix((np.ones(r.size), (r, k)), shape=(big * big, p * p))


# ---------------------------------------------------------------------- variables

@dataclass(frozen=True)
class SymVar:
    """A symmetric matrix variable: ``size x size`` coordinates, embedded as ``I_copies kron X``.

    ``embedding`` maps its svec coordinates to ``vec`` of the embedded matrix, of side
    ``copies * size``.
    """

    name: str
    size: int
    copies: int
    offset: int
    embedding: sp.csr_matrix = field(repr=False)

    @property
    def ncoords(self) -> int:
        """Number of svec coordinates."""
        return svec_length(self.size)

    @property
    def embedded_size(self) -> int:
        """Side of the embedded matrix ``I_copies kron X``."""
        return self.size * self.copies


@dataclass
class SDPSolution:
    """What the solver returned, before any independent verification.

    Attributes
    ----------
    margin : float
        Optimal ``t`` (NaN when the solver failed).
    matrices : dict of str to numpy.ndarray
        Each variable's value (its ``size x size`` matrix, not the embedded one).
    status : str
        Clarabel's status word.
    ok : bool
        Whether the status is ``Solved`` or ``AlmostSolved``.
    solve_time : float
        Clarabel's own solve time in seconds.
    setup_time : float
        Time to build the solver object (copying data into Clarabel) in seconds.
    iterations : int
        Interior-point iterations.
    """

    margin: float
    matrices: dict[str, np.ndarray]
    status: str
    ok: bool
    solve_time: float
    setup_time: float
    iterations: int


class MarginSDP:
    """Build and solve ``max t`` over symmetric variables under LMIs ``F_c(y) >= t I``.

    Examples
    --------
    >>> sdp = MarginSDP()
    >>> P = sdp.variable("P", 2)
    >>> lmi = sdp.block_lmi("Lyapunov", [2])
    >>> A = np.array([[-1.0, 2.0], [0.0, -3.0]])
    >>> lmi.add(0, 0, P, -A.T, np.eye(2)); lmi.add(0, 0, P, -np.eye(2), A)
    >>> sdp.solve().margin > 0
    True
    """

    def __init__(self, normalisation: float = 1.0) -> None:
        if not np.isfinite(normalisation) or normalisation <= 0:
            raise ValueError(f"normalisation must be a positive number; got {normalisation}")
        self.normalisation = float(normalisation)
        self.variables: list[SymVar] = []
        self.lmis: list[BlockLMI] = []
        self._compiled: _Compiled | None = None

    @property
    def nvars(self) -> int:
        """Number of scalar coordinates of all variables."""
        return sum(v.ncoords for v in self.variables)

    def variable(self, name: str, size: int, copies: int = 1) -> SymVar:
        """Add a symmetric ``size x size`` variable ``X`` (constrained ``X >= t I``).

        It enters the constraints embedded as ``I_copies kron X``.
        """
        if any(v.name == name for v in self.variables):
            raise ValueError(f"variable {name!r} already exists")
        emb = kron_identity_map(copies, size) @ _vec_from_svec(size)
        var = SymVar(name, size, copies, self.nvars, sp.csr_matrix(emb))
        self.variables.append(var)
        self._compiled = None
        return var

    def block_lmi(self, name: str, block_sizes: list[int]) -> BlockLMI:
        """Add a constraint ``F(y) >= t I`` with ``F`` made of blocks of the given sizes."""
        lmi = BlockLMI(name, list(block_sizes))
        self.lmis.append(lmi)
        self._compiled = None
        return lmi

    def constraint_matrix(self, lmi: BlockLMI, weights: Weights | None = None) -> sp.csc_matrix:
        """Return the sparse map ``y -> svec(F(y))`` of one constraint, weights applied."""
        base, tagged = lmi.columns(self.nvars)
        out = base
        for tag, part in tagged.items():
            out = out + part @ sp.diags(self._column_weights(weights, tag))
        return sp.csc_matrix(out)

    def _column_weights(self, weights: Weights | None, tag: str) -> np.ndarray:
        """Weight of each coordinate for ``tag`` (0 for variables not given)."""
        given = (weights or {}).get(tag, {})
        w = np.zeros(self.nvars)
        for var in self.variables:
            w[var.offset : var.offset + var.ncoords] = given.get(var.name, 0.0)
        return w

    def compile(self) -> None:
        """Assemble the conic data (done once; :meth:`solve` only updates the scaled values)."""
        self._compiled = _Compiled(self)

    def solve(
        self, weights: Weights | None = None, *, max_iter: int = 200, time_limit: float = 60.0,
    ) -> SDPSolution:
        """Solve with each tagged term multiplied by ``weights[tag][variable]`` (default 0)."""
        if self._compiled is None:
            self.compile()
        w = {tag: self._column_weights(weights, tag) for tag in self._compiled.tags}
        return self._compiled.solve(w, max_iter, time_limit)

    def evaluate(self, lmi: BlockLMI, matrices: dict[str, np.ndarray],
                 weights: Weights | None = None) -> np.ndarray:
        """Return ``F(y)`` as a dense matrix for given variable values (to test the assembly)."""
        y = np.zeros(self.nvars)
        for var in self.variables:
            y[var.offset : var.offset + var.ncoords] = svec(np.asarray(matrices[var.name]))
        return smat(self.constraint_matrix(lmi, weights) @ y, lmi.size)


class BlockLMI:
    """The constraint ``F(y) >= t I``, ``F`` symmetric and built block by block.

    Each :meth:`add` puts ``coeff * left @ X @ right`` (``X`` a variable, embedded) at block
    ``(p, q)``, and its transpose at ``(q, p)`` when ``p != q``. A term may span several
    consecutive blocks. On a diagonal block the terms added must sum to a symmetric matrix.
    """

    def __init__(self, name: str, block_sizes: list[int]) -> None:
        self.name = name
        self.block_sizes = block_sizes
        self.offsets = np.concatenate(([0], np.cumsum(block_sizes))).astype(int)
        self.size = int(self.offsets[-1])
        self._terms: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str | None]] = []

    def add(
        self, p: int, q: int, var: SymVar, left: np.ndarray | sp.spmatrix,
        right: np.ndarray | sp.spmatrix, coeff: float = 1.0, *, tag: str | None = None,
    ) -> None:
        """Add ``coeff * left X right`` at block ``(p, q)`` (and the transpose at ``(q, p)``).

        With a ``tag`` the term is multiplied at solve time by ``weights[tag][X.name]``.
        """
        L = sp.csr_matrix(left)
        R = sp.csr_matrix(right)
        if L.shape[1] != var.embedded_size or R.shape[0] != var.embedded_size:
            raise ValueError(
                f"{self.name}: left {L.shape} and right {R.shape} do not fit variable "
                f"{var.name} of embedded size {var.embedded_size}"
            )
        a = L.shape[0]
        T = sp.coo_matrix(coeff * (sp.kron(R.T, L, format="csr") @ var.embedding))
        i, j = T.row % a, T.row // a  # position inside the term
        rows, cols = self.offsets[p] + i, self.offsets[q] + j
        if rows.size and (rows.max() >= self.size or cols.max() >= self.size):
            raise ValueError(f"{self.name}: a term at block ({p}, {q}) overflows the matrix")
        coord = T.col + var.offset
        self._terms.append((rows, cols, coord, T.data, tag))
        if p != q:
            self._terms.append((cols, rows, coord, T.data, tag))

    @property
    def tags(self) -> set[str]:
        """The tags used by this constraint's terms."""
        return {t[4] for t in self._terms if t[4] is not None}

    def columns(self, nvars: int) -> tuple[sp.csc_matrix, dict[str, sp.csc_matrix]]:
        """Return the sparse maps ``y -> svec(F)`` of the untagged part and of each tag."""
        out = {}
        for want in [None, *sorted(self.tags)]:
            parts = [t for t in self._terms if t[4] == want]
            if not parts:
                out[want] = sp.csc_matrix((svec_length(self.size), nvars))
                continue
            rows = np.concatenate([t[0] for t in parts])
            cols = np.concatenate([t[1] for t in parts])
            coord = np.concatenate([t[2] for t in parts])
            vals = np.concatenate([t[3] for t in parts])
            upper = rows <= cols
            rows, cols, coord, vals = rows[upper], cols[upper], coord[upper], vals[upper]
            index = cols * (cols + 1) // 2 + rows
            vals = vals * np.where(rows == cols, 1.0, SQRT2)
            out[want] = sp.csc_matrix((vals, (index, coord)), shape=(svec_length(self.size), nvars))
        base = out.pop(None)
        return base, out


class _Compiled:
    """Clarabel data with a fixed sparsity pattern; only the tagged values change per solve."""

    def __init__(self, sdp: MarginSDP) -> None:
        nv = sdp.nvars
        self.sdp = sdp
        self.tags = sorted(set().union(*(lmi.tags for lmi in sdp.lmis)))
        fixed_blocks, tagged_blocks, cones, b = [], {t: [] for t in self.tags}, [], []

        def add_rows(fixed: sp.spmatrix, tagged: dict[str, sp.spmatrix], cone, rhs) -> None:
            fixed_blocks.append(sp.csc_matrix(fixed))
            for tag in self.tags:
                part = tagged.get(tag)
                tagged_blocks[tag].append(sp.csc_matrix(fixed.shape) if part is None else part)
            cones.append(cone)
            b.append(np.atleast_1d(np.asarray(rhs, dtype=float)))

        # normalisation: sum of traces (diagonal svec coordinates) = c0
        norm = np.zeros(nv + 1)
        for var in sdp.variables:
            rows, cols = _triu_pairs(var.size)
            norm[1 + var.offset + np.flatnonzero(rows == cols)] = 1.0
        add_rows(sp.csc_matrix(norm[None, :]), {}, clarabel.ZeroConeT(1), [sdp.normalisation])
        # X_v - t I in PSD:  s = y_v - t svec(I) = b - A x  with  A = [svec(I), -Sel_v]
        for var in sdp.variables:
            m = var.ncoords
            cols = 1 + var.offset + np.arange(m)
            sel = sp.csc_matrix((-np.ones(m), (np.arange(m), cols)), shape=(m, nv + 1))
            ident = sp.csc_matrix((svec(np.eye(var.size)), (np.arange(m), np.zeros(m, int))),
                                  shape=(m, nv + 1))
            add_rows(ident + sel, {}, clarabel.PSDTriangleConeT(var.size), np.zeros(m))
        # F_c(y) - t I in PSD:  A = [svec(I), -C_c]
        for lmi in sdp.lmis:
            base, tagged = lmi.columns(nv)
            ident = sp.csc_matrix(svec(np.eye(lmi.size))[:, None])
            zero = sp.csc_matrix((ident.shape[0], 1))
            add_rows(sp.hstack([ident, -base]),
                     {tag: sp.hstack([zero, -part]).tocsc() for tag, part in tagged.items()},
                     clarabel.PSDTriangleConeT(lmi.size), np.zeros(ident.shape[0]))
        parts = [sp.vstack(fixed_blocks, format="coo")]
        parts += [sp.vstack(tagged_blocks[tag], format="coo") for tag in self.tags]
        self.shape = parts[0].shape
        # one pattern for every part: linear index col * nrows + row, duplicates summed
        rows = np.concatenate([q.row for q in parts])
        cols = np.concatenate([q.col for q in parts]).astype(np.int64)
        key, inverse = np.unique(cols * self.shape[0] + rows, return_inverse=True)
        bounds = np.cumsum([0] + [q.nnz for q in parts])
        values = [np.bincount(inverse[lo:hi], weights=q.data, minlength=key.size)
                  for q, lo, hi in zip(parts, bounds[:-1], bounds[1:], strict=True)]
        self.v_fixed, self.v_tagged = values[0], dict(zip(self.tags, values[1:], strict=True))
        self.indices = (key % self.shape[0]).astype(np.int64)
        self.col_of_nz = key // self.shape[0]
        self.indptr = np.searchsorted(self.col_of_nz, np.arange(self.shape[1] + 1)).astype(np.int64)
        self.b = np.concatenate(b)
        self.cones = cones
        self.q = np.zeros(self.shape[1])
        self.q[0] = -1.0  # minimise -t
        self.P = sp.csc_matrix((self.shape[1], self.shape[1]))

    def solve(self, w: dict[str, np.ndarray], max_iter: int, time_limit: float) -> SDPSolution:
        t0 = time.perf_counter()
        data = self.v_fixed.copy()
        for tag, v in self.v_tagged.items():
            wx = np.concatenate(([0.0], w[tag]))  # column 0 is t
            data += v * wx[self.col_of_nz]
        A = sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.max_iter = max_iter
        settings.time_limit = time_limit
        # faer's supernodal LDL: the KKT systems of these SDPs are nearly dense (each PSD
        # cone brings a dense scaling block), where it is several times faster than the
        # default qdldl (benchmarks/lmi.py; e.g. 96 s -> 15 s on a 5-agent full-structure check)
        settings.direct_solve_method = DIRECT_SOLVE_METHOD
        nan = {v.name: np.full((v.size, v.size), np.nan) for v in self.sdp.variables}
        try:
            solver = clarabel.DefaultSolver(self.P, self.q, A, self.b, self.cones, settings)
            setup = time.perf_counter() - t0
            sol = solver.solve()
        except BaseException as exc:  # Clarabel raises Rust panics as BaseException
            if isinstance(exc, KeyboardInterrupt):
                raise
            return SDPSolution(np.nan, nan, f"solver error: {exc}", False,
                               0.0, time.perf_counter() - t0, 0)
        status = str(sol.status).split(".")[-1]
        ok = status in ("Solved", "AlmostSolved")
        x = np.asarray(sol.x, dtype=float)
        mats = {}
        for var in self.sdp.variables:
            mats[var.name] = smat(x[1 + var.offset : 1 + var.offset + var.ncoords], var.size)
        return SDPSolution(float(x[0]) if x.size else np.nan, mats, status, ok,
                           float(sol.solve_time), setup, int(sol.iterations))
