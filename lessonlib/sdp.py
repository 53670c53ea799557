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
columns, off-diagonal entries scaled by sqrt 2). A constraint may carry a second, *scaled*
part whose columns are multiplied by per-variable weights at solve time; Theorem 1 puts
its delay bounds there (they enter only through Gamma), so a new ``taubar`` costs one
vector operation and one Clarabel call, with no re-assembly.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import clarabel
import numpy as np
import scipy.sparse as sp

SQRT2 = np.sqrt(2.0)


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

    def constraint_matrix(
        self, lmi: BlockLMI, weights: dict[str, float] | None = None
    ) -> sp.csc_matrix:
        """Return the sparse map ``y -> svec(F(y))`` of one constraint, weights applied."""
        base, scaled = lmi.columns(self.nvars)
        return sp.csc_matrix(base + scaled @ sp.diags(self._column_weights(weights)))

    def _column_weights(self, weights: dict[str, float] | None) -> np.ndarray:
        w = np.zeros(self.nvars)
        for var in self.variables:
            w[var.offset : var.offset + var.ncoords] = (weights or {}).get(var.name, 0.0)
        return w

    def compile(self) -> None:
        """Assemble the conic data (done once; :meth:`solve` only updates the scaled values)."""
        self._compiled = _Compiled(self)

    def solve(
        self, weights: dict[str, float] | None = None, *, max_iter: int = 200,
        time_limit: float = 60.0,
    ) -> SDPSolution:
        """Solve with the scaled parts of the constraints multiplied by ``weights[variable]``."""
        if self._compiled is None:
            self.compile()
        return self._compiled.solve(self._column_weights(weights), max_iter, time_limit)

    def evaluate(self, lmi: BlockLMI, matrices: dict[str, np.ndarray],
                 weights: dict[str, float] | None = None) -> np.ndarray:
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
        self._terms: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]] = []

    def add(
        self, p: int, q: int, var: SymVar, left: np.ndarray | sp.spmatrix,
        right: np.ndarray | sp.spmatrix, coeff: float = 1.0, *, scaled: bool = False,
    ) -> None:
        """Add ``coeff * left X right`` at block ``(p, q)`` (and the transpose at ``(q, p)``).

        ``scaled=True`` puts the term in the part multiplied by the variable's weight at solve
        time.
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
        self._terms.append((rows, cols, coord, T.data, scaled))
        if p != q:
            self._terms.append((cols, rows, coord, T.data, scaled))

    def columns(self, nvars: int) -> tuple[sp.csc_matrix, sp.csc_matrix]:
        """Return the sparse maps ``y -> svec(F)`` of the fixed and of the scaled part."""
        out = []
        for want in (False, True):
            parts = [t for t in self._terms if t[4] is want]
            if not parts:
                out.append(sp.csc_matrix((svec_length(self.size), nvars)))
                continue
            rows = np.concatenate([t[0] for t in parts])
            cols = np.concatenate([t[1] for t in parts])
            coord = np.concatenate([t[2] for t in parts])
            vals = np.concatenate([t[3] for t in parts])
            upper = rows <= cols
            rows, cols, coord, vals = rows[upper], cols[upper], coord[upper], vals[upper]
            index = cols * (cols + 1) // 2 + rows
            vals = vals * np.where(rows == cols, 1.0, SQRT2)
            out.append(sp.csc_matrix((vals, (index, coord)), shape=(svec_length(self.size), nvars)))
        return out[0], out[1]


class _Compiled:
    """Clarabel data with a fixed sparsity pattern; only the scaled values change per solve."""

    def __init__(self, sdp: MarginSDP) -> None:
        nv = sdp.nvars
        self.sdp = sdp
        blocks_fixed, blocks_scaled, cones, b = [], [], [], []
        # normalisation: sum of traces (diagonal svec coordinates) = c0
        norm = np.zeros(nv)
        for var in sdp.variables:
            rows, cols = _triu_pairs(var.size)
            norm[var.offset + np.flatnonzero(rows == cols)] = 1.0
        blocks_fixed.append(sp.csc_matrix(np.concatenate(([0.0], norm))[None, :]))
        blocks_scaled.append(sp.csc_matrix((1, nv + 1)))
        cones.append(clarabel.ZeroConeT(1))
        b.append([sdp.normalisation])
        # X_v - t I in PSD:  s = y_v - t svec(I) = b - A x  with  A = [svec(I), -Sel_v]
        for var in sdp.variables:
            m = var.ncoords
            cols = var.offset + np.arange(m)
            sel = sp.csc_matrix((-np.ones(m), (np.arange(m), cols)), shape=(m, nv))
            blocks_fixed.append(sp.hstack([sp.csc_matrix(svec(np.eye(var.size))[:, None]), sel]))
            blocks_scaled.append(sp.csc_matrix((m, nv + 1)))
            cones.append(clarabel.PSDTriangleConeT(var.size))
            b.append(np.zeros(m))
        # F_c(y) - t I in PSD:  A = [svec(I), -C_c]
        for lmi in sdp.lmis:
            base, scaled = lmi.columns(nv)
            ident = sp.csc_matrix(svec(np.eye(lmi.size))[:, None])
            blocks_fixed.append(sp.hstack([ident, -base]))
            blocks_scaled.append(sp.hstack([sp.csc_matrix((ident.shape[0], 1)), -scaled]))
            cones.append(clarabel.PSDTriangleConeT(lmi.size))
            b.append(np.zeros(ident.shape[0]))
        fixed = sp.vstack(blocks_fixed, format="coo")
        scaled = sp.vstack(blocks_scaled, format="coo")
        self.shape = fixed.shape
        # one pattern for both parts: linear index col * nrows + row, summed duplicates
        rows = np.concatenate([fixed.row, scaled.row])
        cols = np.concatenate([fixed.col, scaled.col])
        key, inverse = np.unique(cols.astype(np.int64) * self.shape[0] + rows, return_inverse=True)
        nf = fixed.nnz
        self.v_fixed = np.bincount(inverse[:nf], weights=fixed.data, minlength=key.size)
        self.v_scaled = np.bincount(inverse[nf:], weights=scaled.data, minlength=key.size)
        self.indices = (key % self.shape[0]).astype(np.int64)
        col_of = key // self.shape[0]
        self.col_of_nz = col_of
        self.indptr = np.searchsorted(col_of, np.arange(self.shape[1] + 1)).astype(np.int64)
        self.b = np.concatenate([np.atleast_1d(np.asarray(x, dtype=float)) for x in b])
        self.cones = cones
        self.q = np.zeros(self.shape[1])
        self.q[0] = -1.0  # minimise -t
        self.P = sp.csc_matrix((self.shape[1], self.shape[1]))

    def solve(self, w: np.ndarray, max_iter: int, time_limit: float) -> SDPSolution:
        t0 = time.perf_counter()
        wx = np.concatenate(([0.0], w))  # column 0 is t
        data = self.v_fixed + self.v_scaled * wx[self.col_of_nz]
        A = sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.max_iter = max_iter
        settings.time_limit = time_limit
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
