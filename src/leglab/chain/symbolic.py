"""Symbolic kinematics and Euler-Lagrange dynamics of serial chains, compiled to NumPy.

Route (chosen for speed; ``bench/bench_dynamics.py`` measures it against SymPy's
``KanesMethod`` and ``LagrangesMethod``): the equations are not obtained by differentiating
an expanded Lagrangian. The COM positions ``c_i(q)`` and link rotations ``R_i(q)`` come
from the symbolic DH product; the mass matrix is assembled as
``M = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i`` (``Jv_i`` the COM Jacobian,
``Jw_i`` the joint axes); ``C_ij = sum_k Gamma_ijk qd_k`` from the Christoffel symbols of
``M``; ``G = dV/dq`` with ``V = -sum_i m_i g . c_i``; ``K = qd^T M qd / 2``. The algebra
runs in SymEngine (a C++ engine with SymPy's semantics, many times faster on expressions
this size) without simplification; results convert to SymPy for printing, and
:meth:`Lagrangian.compile` generates NumPy code with common-subexpression elimination.

>>> import leglab
>>> arm = leglab.chain.serial_chain(a=[1.0, 1.0], mass=[1.0, 1.0], com=[[-0.5, 0, 0]] * 2)
>>> eq = lagrange(arm)
>>> eq.sympy(simplify=True).M[1, 1]
0.250000000000000
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._extras import missing
from .._types import Array

try:
    import symengine as se
    import sympy as sp
except ImportError as exc:
    raise missing("symbolic", "symbolic derivation", exc) from None

from ..errors import ModelError
from .model import Convention, SerialChain

__all__ = ["SymbolicChain", "symbolic_chain", "forward_kinematics", "jacobian", "Lagrangian", "lagrange", "CompiledDynamics"]


def _angle(x: float) -> Any:
    """Exact multiples of pi/12 where the number is one (so cos(pi/2) is 0, not 6e-17)."""
    f = Fraction(float(x) / np.pi).limit_denominator(12)
    if abs(float(f) * np.pi - x) < 1e-12:
        return se.Rational(f.numerator, f.denominator) * se.pi
    return se.RealDouble(float(x))


def _num(x: float) -> Any:
    x = float(x)
    return se.Integer(int(x)) if x.is_integer() else se.RealDouble(x)


@dataclass(frozen=True)
class SymbolicChain:
    """Symbols of a chain: joint variables ``q``, rates ``qd`` and the (numeric or symbolic)
    DH and inertial parameters used to build the expressions (SymEngine objects)."""

    model: SerialChain
    q: tuple[Any, ...]
    qd: tuple[Any, ...]
    a: tuple[Any, ...]
    alpha: tuple[Any, ...]
    d: tuple[Any, ...]
    theta: tuple[Any, ...]
    offset: tuple[Any, ...]
    mass: tuple[Any, ...]
    com: tuple[Any, ...]
    inertia: tuple[Any, ...]
    gravity: Any
    parameters: tuple[Any, ...]


def symbolic_chain(model: SerialChain, *, parametric: bool | list[str] = False) -> SymbolicChain:
    """Symbols for a chain. ``parametric=True`` makes every non-zero link length ``a_i``,
    offset ``d_i`` and mass ``m_i`` a symbol (the paper's "parametric" equations); a list
    such as ``["a", "m"]`` makes only those kinds symbolic."""
    n = model.n
    kinds = {"a", "d", "m"} if parametric is True else set(parametric or [])
    unknown = kinds - {"a", "d", "m"}
    if unknown:
        raise ModelError(f"parametric: unknown parameter kinds {sorted(unknown)} (use 'a', 'd', 'm')")
    params: list[Any] = []

    def maybe(kind: str, i: int, value: float) -> Any:
        if kind in kinds and value != 0:
            s = se.Symbol(f"{kind}_{i + 1}")
            params.append(s)
            return s
        return _num(value)

    return SymbolicChain(
        model=model,
        q=tuple(se.Symbol(f"q{i + 1}") for i in range(n)),
        qd=tuple(se.Symbol(f"qd{i + 1}") for i in range(n)),
        a=tuple(maybe("a", i, model.a[i]) for i in range(n)),
        alpha=tuple(_angle(x) for x in model.alpha),
        d=tuple(maybe("d", i, model.d[i]) for i in range(n)),
        theta=tuple(_angle(x) for x in model.theta),
        offset=tuple(_num(x) if model.prismatic[i] else _angle(x) for i, x in enumerate(model.offset)),
        mass=tuple(maybe("m", i, model.mass[i]) for i in range(n)),
        com=tuple(se.DenseMatrix(3, 1, [_num(v) for v in c]) for c in model.com),
        inertia=tuple(se.DenseMatrix(3, 3, [_num(v) for v in I.ravel()]) for I in model.inertia),
        gravity=se.DenseMatrix(3, 1, [_num(v) for v in model.base[:3, :3] @ model.gravity]),
        parameters=tuple(params),
    )


def _matrix4(T: Array) -> Any:
    return se.DenseMatrix(4, 4, [_num(v) for v in np.asarray(T).ravel()])


def _frames(s: SymbolicChain) -> list[Any]:
    T = _matrix4(s.model.base)
    frames = [T]
    for i in range(s.model.n):
        pris = bool(s.model.prismatic[i])
        th = s.theta[i] + (0 if pris else s.q[i] + s.offset[i])
        di = s.d[i] + (s.q[i] + s.offset[i] if pris else 0)
        ct, st, ca, sa = se.cos(th), se.sin(th), se.cos(s.alpha[i]), se.sin(s.alpha[i])
        a = s.a[i]
        if s.model.placement is not None:  # placement[i], then Rz(theta) Tz(d)
            motion = [[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, di], [0, 0, 0, 1]]
            T = T * _matrix4(s.model.placement[i]) * se.DenseMatrix(motion)
            frames.append(T)
            continue
        if s.model.convention is Convention.STANDARD:
            rows = [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, di], [0, 0, 0, 1]]
        else:
            rows = [[ct, -st, 0, a], [st * ca, ct * ca, -sa, -di * sa], [st * sa, ct * sa, ca, di * ca], [0, 0, 0, 1]]
        T = T * se.DenseMatrix(rows)
        frames.append(T)
    return frames


def _col(M: Any, j: int, rows: int = 3) -> Any:
    return se.DenseMatrix(rows, 1, [M[r, j] for r in range(rows)])


def _cross(a: Any, b: Any) -> Any:
    return se.DenseMatrix(3, 1, [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _axes(s: SymbolicChain, frames: list[Any]) -> list[tuple[Any, Any]]:
    sel = frames[:-1] if s.model.convention is Convention.STANDARD else frames[1:]
    return [(_col(F, 2), _col(F, 3)) for F in sel]


def _chop(e: Any) -> Any:
    """Drop the round-off terms that float cancellations leave (|coefficient| < 1e-12)."""
    return e.xreplace({f: 0 for f in e.atoms(sp.Float) if abs(f) < 1e-12})


def _to_sympy(M: Any, simplify: bool) -> sp.Matrix:
    out = sp.Matrix(sp.sympify(M)).applyfunc(_chop)
    return out.applyfunc(sp.trigsimp) if simplify else out


def forward_kinematics(
    model: SerialChain, *, parametric: bool | list[str] = False, simplify: bool | None = None
) -> sp.Matrix:
    """``T_world_tool(q)`` as a SymPy 4x4 matrix in the symbols ``q1..qn``.

    ``simplify`` (default: for chains of up to three joints) applies ``trigsimp``.

    >>> from leglab.chain import serial_chain
    >>> forward_kinematics(serial_chain(a=[1.0, 1.0]))[0, 3]
    cos(q1) + cos(q1 + q2)
    """
    s = symbolic_chain(model, parametric=parametric)
    T = _frames(s)[-1] * _matrix4(model.tool)
    return _to_sympy(T, model.n <= 3 if simplify is None else simplify)


def jacobian(model: SerialChain, *, parametric: bool | list[str] = False, simplify: bool | None = None) -> sp.Matrix:
    """Geometric Jacobian (6 x n) of the tool origin in world axes, as a SymPy matrix."""
    s = symbolic_chain(model, parametric=parametric)
    frames = _frames(s)
    o = _col(frames[-1] * _matrix4(model.tool), 3)
    J = se.zeros(6, model.n)
    for j, (z, p) in enumerate(_axes(s, frames)):
        lin = z if model.prismatic[j] else _cross(z, o - p)
        for r in range(3):
            J[r, j] = lin[r]
            J[3 + r, j] = 0 if model.prismatic[j] else z[r]
    return _to_sympy(J, model.n <= 3 if simplify is None else simplify)


@dataclass(frozen=True, eq=False)
class SympyEquations:
    """The equations as SymPy objects: symbols ``q``, ``qd`` and ``K, V, M, C, G``."""

    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    K: sp.Expr
    V: sp.Expr
    M: sp.Matrix
    C: sp.Matrix
    G: sp.Matrix


@dataclass(frozen=True, eq=False)
class Lagrangian:
    """Euler-Lagrange equations ``M(q) qdd + C(q, qd) qd + G(q) = tau`` of a chain.

    The fields are SymEngine objects (fast); :meth:`sympy` converts them. ``K`` and ``V``
    are the kinetic and potential energy. Joint friction of the model (viscous, Coulomb)
    is not part of a Lagrangian; armature is, on ``M``'s diagonal.
    """

    chain: SymbolicChain
    K: Any
    V: Any
    M: Any
    C: Any
    G: Any

    def sympy(self, *, simplify: bool = False) -> SympyEquations:
        """The equations as SymPy objects.

        ``simplify=True`` applies ``trigsimp`` to ``M`` and ``V`` and then derives ``C`` (from
        the Christoffel symbols of the simplified ``M``) and ``G = dV/dq`` in SymPy, which
        gives the compact textbook forms for small chains (seconds for three joints).
        """
        q = tuple(sp.Symbol(str(x)) for x in self.chain.q)
        qd = tuple(sp.Symbol(str(x)) for x in self.chain.qd)
        K = _chop(sp.sympify(self.K))
        V = _chop(sp.sympify(self.V))
        M = _to_sympy(self.M, False)
        if not simplify:
            return SympyEquations(q, qd, K, V, M, _to_sympy(self.C, False), _to_sympy(self.G, False))
        M = M.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
        V = sp.trigsimp(V)
        n = len(q)
        dM = [M.diff(qk) for qk in q]
        C = sp.Matrix(n, n, lambda i, j: sp.factor_terms(
            sum(sp.Rational(1, 2) * (dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * qd[k] for k in range(n))))
        G = sp.Matrix([sp.trigsimp(V.diff(qk)) for qk in q])
        K = sp.factor_terms(sp.Rational(1, 2) * (sp.Matrix(qd).T * M * sp.Matrix(qd))[0])
        return SympyEquations(q, qd, K, V, M, C, G)

    def latex(self, *, simplify: bool = False, cse: bool | None = None) -> str:
        """The equations as a LaTeX ``aligned`` block: the entries of M, C and G, with V.

        ``cse`` (default: for chains of more than three joints) first prints the common
        subexpressions ``x_k`` and then every entry in terms of them, which keeps a six-joint
        arm to a few hundred short lines instead of megabytes.
        """
        n = self.chain.model.n
        use_cse = n > 3 if cse is None else cse
        names = [f"M_{{{i + 1}{j + 1}}}" for i in range(n) for j in range(i, n)]
        names += [f"C_{{{i + 1}{j + 1}}}" for i in range(n) for j in range(n)]
        names += [f"G_{{{i + 1}}}" for i in range(n)] + ["V"]
        # joint rates print as q-dot; round-off terms left by simplification are dropped
        dots = {sp.Symbol(f"qd{i + 1}"): rf"\dot{{q}}_{{{i + 1}}}" for i in range(n)}

        def tex(v: Any) -> str:
            return str(sp.latex(_chop(sp.sympify(v)), symbol_names=dots))

        if use_cse:
            exprs = [self.M[i, j] for i in range(n) for j in range(i, n)]
            exprs += [self.C[i, j] for i in range(n) for j in range(n)] + [self.G[i] for i in range(n)] + [self.V]
            subs, reduced = se.cse(exprs)
            lines = [rf"{sp.latex(sp.Symbol(str(x)))} &= {tex(e)} \\" for x, e in subs]
            lines += [rf"{nm} &= {tex(e)} \\" for nm, e in zip(names, reduced, strict=True)]
        else:
            e = self.sympy(simplify=simplify)
            vals = [e.M[i, j] for i in range(n) for j in range(i, n)] + list(e.C) + list(e.G) + [e.V]
            lines = [rf"{nm} &= {tex(v)} \\" for nm, v in zip(names, vals, strict=True)]
        return "\n".join([r"\begin{aligned}", *lines, r"\end{aligned}"])

    def compile(self) -> CompiledDynamics:
        """NumPy functions ``M(q)``, ``C(q, qd)``, ``G(q)`` batched over leading dimensions,
        generated with common-subexpression elimination (SymEngine ``Lambdify``)."""
        s = self.chain
        if s.parameters:
            raise ModelError("compile: these equations are parametric; derive them with numbers (parametric=False)")
        n = s.model.n
        q, qd = list(s.q), list(s.qd)
        return CompiledDynamics(
            n=n,
            _M=se.Lambdify(q, [self.M[i, j] for i in range(n) for j in range(n)], cse=True),
            _C=se.Lambdify(q + qd, [self.C[i, j] for i in range(n) for j in range(n)], cse=True),
            _G=se.Lambdify(q, [self.G[i] for i in range(n)], cse=True),
        )


@dataclass(frozen=True, eq=False)
class CompiledDynamics:
    """Compiled equations of motion; each method broadcasts over leading dimensions."""

    n: int
    _M: Any
    _C: Any
    _G: Any

    def _call(self, f: Any, x: Array, shape: tuple[int, ...]) -> Array:
        flat = np.ascontiguousarray(x.reshape(-1, x.shape[-1]))
        return np.asarray(f(flat), float).reshape(x.shape[:-1] + shape)

    def M(self, q: ArrayLike) -> Array:
        """``M(q)``, ``(..., n, n)``."""
        return self._call(self._M, np.asarray(q, float), (self.n, self.n))

    def C(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """``C(q, qd)``, ``(..., n, n)``."""
        qa, qda = np.broadcast_arrays(np.asarray(q, float), np.asarray(qd, float))
        return self._call(self._C, np.concatenate([qa, qda], axis=-1), (self.n, self.n))

    def G(self, q: ArrayLike) -> Array:
        """``G(q)``, ``(..., n)``."""
        return self._call(self._G, np.asarray(q, float), (self.n,))


def lagrange(model: SerialChain, *, parametric: bool | list[str] = False) -> Lagrangian:
    """Derive ``K``, ``V``, ``M``, ``C``, ``G`` of a chain by the Euler-Lagrange method.

    ``parametric`` makes link lengths, offsets and masses symbols (see
    :func:`symbolic_chain`); such equations print but do not :meth:`~Lagrangian.compile`.
    """
    if not model.has_inertia:
        raise ModelError(f"{model.name}: has no inertial parameters (mass, inertia or armature); the Lagrangian is zero")
    s = symbolic_chain(model, parametric=parametric)
    n = model.n
    frames = _frames(s)
    axes = _axes(s, frames)
    M = se.zeros(n, n)
    V: Any = se.Integer(0)
    for i in range(n):
        F = frames[i + 1]
        R = se.DenseMatrix(3, 3, [F[r, k] for r in range(3) for k in range(3)])
        c = _col(F, 3) + R * s.com[i]
        Jv = se.zeros(3, n)
        Jw = se.zeros(3, n)
        for j in range(i + 1):
            z, p = axes[j]
            v = z if model.prismatic[j] else _cross(z, c - p)
            for r in range(3):
                Jv[r, j] = v[r]
                if not model.prismatic[j]:
                    Jw[r, j] = z[r]
        if s.mass[i] != 0:
            M = M + (Jv.T * Jv) * s.mass[i]
            V = V - s.mass[i] * (s.gravity[0] * c[0] + s.gravity[1] * c[1] + s.gravity[2] * c[2])
        if any(x != 0 for x in model.inertia[i].ravel()):
            M = M + Jw.T * (R * s.inertia[i] * R.T) * Jw
    for i in range(n):
        M[i, i] = M[i, i] + _num(model.armature[i])
    M = M.expand() if n <= 3 else M  # small chains: expanded terms print and simplify better
    dM = [M.diff(qk) for qk in s.q]
    C = se.zeros(n, n)
    half = se.Rational(1, 2)
    for i in range(n):
        for j in range(n):
            C[i, j] = sum(((dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * half * s.qd[k] for k in range(n)), se.Integer(0))
    G = se.DenseMatrix(n, 1, [V.diff(qk) for qk in s.q])
    qdv = se.DenseMatrix(n, 1, list(s.qd))
    K = ((qdv.T * M * qdv)[0, 0]) * half
    return Lagrangian(chain=s, K=K, V=V, M=M, C=C, G=G)
