"""Generated straight-line code for the dynamics (4.1) of one arm: the fast path.

:mod:`robot.dynamics` shows the structure (energy form of A, Newton–Euler for B) and
costs about half a millisecond per call in numpy, which is mostly interpreter overhead
on 3-vectors. A sampled run needs thousands of calls, so here the *same arm* is run
once through the algorithms on sympy symbols (sin θ_i, cos θ_i and θ̇_i), every
intermediate scalar is given a name (so nothing is expanded), the model's numbers are
folded in (zeros and ones vanish), and the result is printed as one Python function of
plain floats. Nothing is approximated: the generated code is the recursion, unrolled.

Two algorithms, both different from :mod:`robot.dynamics`, so each result has an
independent check in the tests:

* A(θ) by the composite-rigid-body algorithm in world coordinates: with
  S_i = (z_i, o_i × z_i) the twist of joint i and 𝕀ᶜ_i the spatial inertia (about
  the world origin) of links i…N−1, A_ji = S_jᵀ 𝕀ᶜ_i S_i for j ≤ i;
* B(θ, θ̇) by the recursive Newton–Euler algorithm with θ̈ = 0 (gravity folded into
  the base acceleration).

The articulated-body algorithm, θ̈ without A, is generated from the same building blocks
in ``benchmarks/generated_aba.py``: on the package's arms (6 and 7 joints) it is not the
faster program (``benchmarks/bench_scaling.py``), so the plant keeps A, B and a solve.

:func:`compiled_dynamics` caches the generated function per arm (by the arm's
numbers), so the code is generated once per process (about 0.3 s for the paper's
arm, reported by ``benchmarks/bench_robot.py`` as the cold cost).

Backends: ``"python"`` executes the printed source (pure Python, always available), in
which the subexpressions shared across the whole program are computed once (sympy's
``cse``: about a fifth fewer operations, the same values to rounding); ``"llvm"`` hands
the same straight-line program to symengine's LLVM compiler, which shares them itself
(symengine is a dependency; :func:`robot.backends.default_backend` picks it where it
loads): a few µs a call instead of tens.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import math
import os
import pickle
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from .model import ArmModel, rotation_rpy

__all__ = ["CompiledDynamics", "compiled_dynamics", "generate_source", "CompiledKinematics",
           "compiled_kinematics", "generate_kinematics_source", "COMPILERS", "derive_dynamics",
           "derive_kinematics", "kinematics_layout"]

#: what the generated code is compiled to: Python source, or machine code by symengine's LLVM
COMPILERS = ("python", "llvm")


def _num(x):
    """A model number as a sympy number, with exact zeros and small integers."""
    x = float(x)
    if abs(x) < 1e-15:
        return sp.Integer(0)
    if x == round(x) and abs(x) < 1e6:
        return sp.Integer(int(round(x)))
    return sp.Float(x, 17)


class _Program:
    """A straight-line program: every non-trivial expression gets a name."""

    def __init__(self):
        self.lines: list[tuple[sp.Symbol, sp.Expr]] = []

    def let(self, expr):
        expr = sp.sympify(expr)
        if expr.is_Atom or (-expr).is_Atom:
            return expr
        name = sp.Symbol(f"x{len(self.lines)}")
        self.lines.append((name, expr))
        return name

    def vec(self, v):
        return [self.let(c) for c in v]

    def mat(self, M):
        return [[self.let(c) for c in row] for row in M]


def _matvec(M, v):
    return [sum((M[r][c] * v[c] for c in range(3)), sp.Integer(0)) for r in range(3)]


def _matmul(A, B):
    return [[sum((A[r][k] * B[k][c] for k in range(3)), sp.Integer(0)) for c in range(3)]
            for r in range(3)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(a, b):
    return [x + y for x, y in zip(a, b)]


def _dot(a, b):
    return sum((x * y for x, y in zip(a, b)), sp.Integer(0))


def _consts(M):
    return [[_num(x) for x in row] for row in np.asarray(M, dtype=float)]


def _axis_angle(axis, c, s):
    x, y, z = (_num(a) for a in axis)
    C = 1 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def _forward(prog, model, c, s):
    """Forward kinematics on symbols (as robot.kinematics.forward): per joint its world
    origin, world axis and the world rotation of the link after it."""
    R = _consts(np.eye(3))
    o = [sp.Integer(0)] * 3
    origins, axes, rots = [], [], []
    for i, jt in enumerate(model.joints):
        o = prog.vec(_add(o, _matvec(R, [_num(v) for v in jt.xyz])))
        R = prog.mat(_matmul(R, _consts(rotation_rpy(jt.rpy))))
        axes.append(prog.vec(_matvec(R, [_num(v) for v in jt.axis])))
        R = prog.mat(_matmul(R, _axis_angle(jt.axis, c[i], s[i])))
        origins.append(o)
        rots.append(R)
    return origins, axes, rots


@functools.lru_cache(maxsize=None)
def kinematics_layout(N: int, m: int) -> Mapping[str, slice]:
    """Where each quantity sits in the outputs of :func:`derive_kinematics`, in their order:
    R (N×9), o (N×3), z (N×3), p, J (row-major 3×N), h1, n, ∂n/∂θ (row-major 3×N) and
    ∂n/∂φ (row-major 3×m).

    Parameters
    ----------
    N, m : int
        The arm's joints and the gripper's.

    Returns
    -------
    mapping
        ``{"R", "o", "z", "p", "J", "h1", "n", "dn_dtheta", "dn_dphi"}`` → slice (read-only:
        it is computed once per (N, m) and shared).

    Examples
    --------
    >>> kinematics_layout(6, 3)["J"]
    slice(93, 111, None)
    """
    sizes = {"R": 9 * N, "o": 3 * N, "z": 3 * N, "p": 3, "J": 3 * N, "h1": 3, "n": 3,
             "dn_dtheta": 3 * N, "dn_dphi": 3 * m}
    ends = itertools.accumulate(sizes.values())
    return MappingProxyType({name: slice(end - size, end)
                             for (name, size), end in zip(sizes.items(), ends)})


def derive_kinematics(model: ArmModel):
    """The controller's kinematics on symbols, in one pass: the frames, p (4.2),
    J = ∂p/∂θ, h1 = J̇θ̇ (by the recursion of robot.kinematics.h1) and the gripper's
    n(θ, φ) of (4.3) with ∂n/∂θ_i = z_i × n and ∂n/∂φ_j = w_j × n (w_j the gripper's
    world axes, as :func:`robot.kinematics.pointing`).

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    tuple
        ``(program, s, c, dq, outputs)``: the straight-line program, the symbols of
        sin and cos of θ and then of φ (angles N … N + m − 1), the symbols of θ̇, and the
        outputs in the order of :func:`kinematics_layout`.
    """
    N, m = model.dof, model.gripper_dof
    prog = _Program()
    s, c, dq = sp.symbols(f"s0:{N + m}"), sp.symbols(f"c0:{N + m}"), sp.symbols(f"dq0:{N}")
    origins, axes, rots = _forward(prog, model, c, s)
    p = prog.vec(_add(origins[-1], _matvec(rots[-1], [_num(v) for v in model.tool_xyz])))
    r = [[a - b for a, b in zip(p, o)] for o in origins]
    J = [prog.vec(_cross(z, ri)) for z, ri in zip(axes, r)]           # columns
    zero = [sp.Integer(0)] * 3
    w, V, W = zero, zero, zero
    dJ = []
    do = []
    for i in range(N):
        z, o = axes[i], origins[i]
        dz = _cross(w, z)                                 # ż_i = ω (before joint i) × z_i
        do.append(prog.vec([a - b for a, b in zip(_cross(V, o), W)]))
        dJ.append(dz)
        v = [dq[i] * x for x in z]
        w = prog.vec(_add(w, v))
        V = prog.vec(_add(V, v))
        W = prog.vec(_add(W, _cross(v, o)))
    dp = prog.vec([a - b for a, b in zip(_cross(V, p), W)])
    h1 = [sp.Integer(0)] * 3
    for i in range(N):
        col = _add(_cross(dJ[i], r[i]), _cross(axes[i], [a - b for a, b in zip(dp, do[i])]))
        h1 = _add(h1, [dq[i] * x for x in col])
    h1 = prog.vec(h1)
    # the gripper (as robot.kinematics._gripper_frames): its world axes w_j and n
    Rc, w = rots[-1], []
    for j, jt in enumerate(model.gripper_joints):
        Rc = prog.mat(_matmul(Rc, _consts(rotation_rpy(jt.rpy))))
        w.append(prog.vec(_matvec(Rc, [_num(v) for v in jt.axis])))
        Rc = prog.mat(_matmul(Rc, _axis_angle(jt.axis, c[N + j], s[N + j])))
    n = prog.vec(_matvec(Rc, [_num(v) for v in model.pointing_axis]))
    dn_dth = [prog.vec(_cross(z, n)) for z in axes]                  # columns
    dn_dphi = [prog.vec(_cross(wj, n)) for wj in w]
    outs = ([x for R in rots for row in R for x in row] + [x for o in origins for x in o]
            + [x for z in axes for x in z] + list(p)
            + [J[i][k] for k in range(3) for i in range(N)] + list(h1) + list(n)
            + [dn_dth[i][k] for k in range(3) for i in range(N)]
            + [dn_dphi[j][k] for k in range(3) for j in range(m)])
    return prog, s, c, dq, outs


def _links_in_world(prog, model, origins, rots):
    """Each link's mass, centre of mass and inertia about it, in world coordinates."""
    masses = [_num(link.mass) for link in model.links]
    coms, inertias = [], []
    for R, o, link in zip(rots, origins, model.links):
        coms.append(prog.vec(_add(o, _matvec(R, [_num(v) for v in link.com]))))
        RI = _matmul(R, _consts(link.inertia))
        Rt = [[R[k][r] for k in range(3)] for r in range(3)]
        inertias.append(prog.mat(_matmul(RI, Rt)))
    return masses, coms, inertias


def derive_dynamics(model: ArmModel):
    """Run kinematics, CRBA and RNEA on symbols.

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    tuple
        ``(program, s, c, dq, A, B)``: the straight-line program, the symbols of sin θ,
        cos θ and θ̇, and the entries of A(θ) and B(θ, θ̇).
    """
    N = model.dof
    prog = _Program()
    s = sp.symbols(f"s0:{N}")
    c = sp.symbols(f"c0:{N}")
    dq = sp.symbols(f"dq0:{N}")
    origins, axes, rots = _forward(prog, model, c, s)
    masses, coms, inertias = _links_in_world(prog, model, origins, rots)
    # A by composite rigid bodies: (m, h = m c, I_O about the world origin)
    A = [[None] * N for _ in range(N)]
    mc, h, IO = sp.Integer(0), [sp.Integer(0)] * 3, [[sp.Integer(0)] * 3 for _ in range(3)]
    twists = [(z, prog.vec(_cross(o, z))) for z, o in zip(axes, origins)]
    for i in range(N - 1, -1, -1):
        m, cc, Ic = masses[i], coms[i], inertias[i]
        cc2 = _dot(cc, cc)
        I_link = [[Ic[r][k] + m * ((cc2 if r == k else 0) - cc[r] * cc[k]) for k in range(3)]
                  for r in range(3)]
        mc = prog.let(mc + m)
        h = prog.vec(_add(h, [m * x for x in cc]))
        IO = prog.mat([[IO[r][k] + I_link[r][k] for k in range(3)] for r in range(3)])
        w, v = twists[i]
        moment = prog.vec(_add(_matvec(IO, w), _cross(h, v)))    # I_O ω + h × v
        force = prog.vec([mc * v[r] - _cross(h, w)[r] for r in range(3)])  # m v − h × ω
        for j in range(i + 1):
            wj, vj = twists[j]
            A[j][i] = A[i][j] = prog.let(_dot(wj, moment) + _dot(vj, force))
    # B by Newton–Euler with θ̈ = 0 (as robot.dynamics.inverse_dynamics)
    g = [_num(x) for x in model.gravity]
    w = [sp.Integer(0)] * 3
    dw = [sp.Integer(0)] * 3
    a_o = [-x for x in g]
    o_prev = [sp.Integer(0)] * 3
    F, T = [], []
    for i in range(N):
        d = [a - b for a, b in zip(origins[i], o_prev)]
        a_o = prog.vec(_add(a_o, _add(_cross(dw, d), _cross(w, _cross(w, d)))))
        z = axes[i]
        dw = prog.vec(_add(dw, [dq[i] * x for x in _cross(w, z)]))
        w = prog.vec(_add(w, [dq[i] * x for x in z]))
        r = [a - b for a, b in zip(coms[i], origins[i])]
        a_c = _add(a_o, _add(_cross(dw, r), _cross(w, _cross(w, r))))
        F.append(prog.vec([masses[i] * x for x in a_c]))
        Iw = _matvec(inertias[i], w)
        T.append(prog.vec(_add(_matvec(inertias[i], dw), _cross(w, Iw))))
        o_prev = origins[i]
    B = [None] * N
    f_next, n_next = [sp.Integer(0)] * 3, [sp.Integer(0)] * 3
    for i in range(N - 1, -1, -1):
        f_i = prog.vec(_add(F[i], f_next))
        n_i = _add(_add(T[i], _cross([a - b for a, b in zip(coms[i], origins[i])], F[i])), n_next)
        if i + 1 < N:
            n_i = _add(n_i, _cross([a - b for a, b in zip(origins[i + 1], origins[i])], f_next))
        n_i = prog.vec(n_i)
        B[i] = prog.let(_dot(n_i, axes[i]))
        f_next, n_next = f_i, n_i
    return prog, s, c, dq, A, B


def _shared_lines(prog, printer) -> list:
    """The program's lines with the subexpressions they share computed once (sympy's
    ``cse`` over the whole program): each shared value ``t…`` is placed right after the
    last line it depends on. The same values, about a fifth fewer operations."""
    names = [sym for sym, _ in prog.lines]
    line_of = {sym: i for i, sym in enumerate(names)}
    shared, reduced = sp.cse([e for _, e in prog.lines], symbols=sp.numbered_symbols("t"),
                             optimizations=None)
    after, slot = {}, {}             # the line a shared value follows (−1: the start)
    for sym, expr in shared:
        k = max([line_of[f] for f in expr.free_symbols if f in line_of]
                + [slot[f] for f in expr.free_symbols if f in slot] + [-1])
        slot[sym] = k
        after.setdefault(k, []).append((sym, expr))
    out = [f"    {sym} = {printer.doprint(e)}" for sym, e in after.get(-1, [])]
    for i, (sym, expr) in enumerate(zip(names, reduced)):
        out.append(f"    {sym} = {printer.doprint(expr)}")
        out += [f"    {t} = {printer.doprint(e)}" for t, e in after.get(i, [])]
    return out


def _program_source(name, doc, N, prog, dq, returns, Q=None, phi=0, cse=False) -> str:
    """Python source of ``name(theta, dtheta)`` (``name(theta, dtheta, Q)`` if the symbols
    ``Q`` are given, ``name(theta, dtheta, phi)`` for ``phi`` > 0 gripper angles, which are
    angles N … N + phi − 1): sin/cos of the angles, the program's lines (with ``cse``, their
    shared subexpressions computed once: :func:`_shared_lines`), and the ``returns`` line
    (printed with the same printer)."""
    def unpack(names, value):
        return "    " + ", ".join(names) + ("," if len(names) == 1 else "") + f" = {value}"
    extra = ", Q" if Q else ", phi" if phi else ""
    out = [f"def {name}(theta, dtheta{extra}):",
           f'    """{doc}, generated by robot.codegen."""',
           unpack([f"q{i}" for i in range(N)], "theta"), unpack(list(map(str, dq)), "dtheta")]
    if Q:
        out.append(unpack(list(map(str, Q)), "Q"))
    if phi:
        out.append(unpack([f"q{i}" for i in range(N, N + phi)], "phi"))
    for i in range(N + phi):
        out.append(f"    s{i} = sin(q{i}); c{i} = cos(q{i})")
    printer = PythonCodePrinter({"fully_qualified_modules": False})
    if cse:
        out += _shared_lines(prog, printer)
    else:
        out += [f"    {sym} = {printer.doprint(expr)}" for sym, expr in prog.lines]
    out.append("    return " + returns(printer))
    return "\n".join(out) + "\n"


def generate_source(model: ArmModel, name="arm_dynamics", derived=None, cse=False) -> str:
    """Python source of ``name(theta, dtheta) -> (A rows, B)`` for this arm
    (``derived``: the output of :func:`derive_dynamics`, if already at hand).

    Parameters
    ----------
    model : ArmModel
        The arm.
    name : str
        The generated function's name.
    derived : optional
        The output of :func:`derive_dynamics`, if already at hand.
    cse : bool
        Compute the shared subexpressions once (the pure-Python compiler's code; about a
        fifth fewer operations, the same values to rounding).

    Returns
    -------
    str
        Python source of one straight-line function of floats.
    """
    prog, s, c, dq, A, B = derived or derive_dynamics(model)
    rows = ", ".join("(" + ", ".join(map(str, row)) + ",)" for row in A)
    return _program_source(name, f"A(θ) and B(θ, θ̇) of {model.name!r}", model.dof, prog, dq,
                           lambda pr: f"({rows},), ({', '.join(map(str, B))},)", cse=cse)


def generate_kinematics_source(model: ArmModel, name="arm_kinematics", derived=None,
                               cse=False) -> str:
    """Python source of ``name(theta, dtheta, phi) -> flat tuple`` (the outputs of
    :func:`derive_kinematics`: frames, p, J, h1, n and its derivatives).

    Parameters
    ----------
    model : ArmModel
        The arm.
    name : str
        The generated function's name.
    derived : optional
        The output of :func:`derive_kinematics`, if already at hand.
    cse : bool
        Compute the shared subexpressions once (the pure-Python compiler's code; about a
        fifth fewer operations, the same values to rounding).

    Returns
    -------
    str
        Python source of one straight-line function of floats.
    """
    prog, s, c, dq, outs = derived or derive_kinematics(model)
    return _program_source(name, f"Frames, p, J, h1 and n of {model.name!r}", model.dof, prog,
                           dq, lambda pr: f"({', '.join(pr.doprint(x) for x in outs)},)",
                           phi=model.gripper_dof, cse=cse)


def _exec_source(source, label, name):
    """The function ``name`` defined by generated ``source`` (pure Python, math.sin/cos)."""
    namespace = {"sin": math.sin, "cos": math.cos}
    exec(compile(source, f"<robot.codegen{label}>", "exec"), namespace)
    return namespace[name]


def symengine_outputs(N, prog, outs, angles=None):
    """The outputs of a program of :func:`derive_kinematics` or :func:`derive_dynamics` as
    symengine expressions, shared subexpressions kept shared.

    Parameters
    ----------
    N : int
        The arm's joints.
    prog : _Program
        The straight-line program.
    outs : list
        Its outputs (sympy expressions of the program's names).
    angles : int, optional
        How many angles q the sines and cosines are of (default N: θ; N + m with the
        gripper's φ after θ).

    Returns
    -------
    tuple
        ``(symengine, q, dq, outputs)``.
    """
    try:
        import symengine as se
    except ImportError as exc:
        raise ImportError("backend='llvm' needs symengine (a dependency): pip install "
                          "symengine") from exc
    q, dq = se.symbols(f"q0:{angles or N}"), se.symbols(f"dq0:{N}")
    env = {}
    for i in range(angles or N):
        env[se.Symbol(f"s{i}")] = se.sin(q[i])
        env[se.Symbol(f"c{i}")] = se.cos(q[i])
    for i in range(N):
        env[se.Symbol(f"dq{i}")] = dq[i]
    for name, expr in prog.lines:
        env[se.Symbol(str(name))] = se.sympify(expr).subs(env)
    return se, q, dq, [se.sympify(x).subs(env) for x in outs]


@dataclass(frozen=True)
class CompiledKinematics:
    """The controller's kinematics from generated code: one call per state gives the
    frames, p, J = ∂p/∂θ, h1 = J̇θ̇ and the gripper's n with its derivatives
    (:meth:`frames`)."""

    source: str
    n_lines: int
    generation_seconds: float
    _func: object
    dof: int
    gripper_dof: int = 0

    def frames(self, theta, dtheta, phi=None):
        """:class:`robot.kinematics.Frames` at θ, carrying J and h1 at (θ, θ̇) and, given
        φ, n(θ, φ), ∂n/∂θ and ∂n/∂φ of (4.3).

        Parameters
        ----------
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        phi : array (m,), optional
            Gripper angles φ (rad); without them the frames carry no n.

        Returns
        -------
        Frames
        """
        from .kinematics import Frames
        N, m = self.dof, self.gripper_dof
        if m:
            a = self._func(theta, dtheta, np.zeros(m) if phi is None else phi)
        else:
            a = self._func(theta, dtheta)
        a = np.asarray(a, dtype=float)
        at = {name: a[where] for name, where in kinematics_layout(N, m).items()}
        common = dict(J=at["J"].reshape(3, N), h1=at["h1"], dtheta=np.array(dtheta, float))
        frames = (at["R"].reshape(N, 3, 3), at["o"].reshape(N, 3), at["z"].reshape(N, 3),
                  at["p"])
        if phi is None:
            return Frames(*frames, **common)
        return Frames(*frames, **common, phi=np.array(phi, float), n=at["n"],
                      dn_dtheta=at["dn_dtheta"].reshape(3, N),
                      dn_dphi=at["dn_dphi"].reshape(3, m))


_KIN_CACHE: dict[tuple, CompiledKinematics] = {}


def compiled_kinematics(model: ArmModel, compiler: str = "python") -> CompiledKinematics:
    """The generated kinematics of ``model`` (generated on first use, then cached).

    Parameters
    ----------
    model : ArmModel
        The arm.
    compiler : {"python", "llvm"}
        As in :func:`compiled_dynamics`.

    Returns
    -------
    CompiledKinematics
        Frames, p, J and h1 = J̇θ̇ from one generated call.
    """
    def make():
        derived = derive_kinematics(model)
        source = generate_kinematics_source(model, derived=derived, cse=compiler == "python")
        if compiler == "python":
            return source, None
        return source, _llvm_lambdify(model.dof, derived[0], derived[4], phi=model.gripper_dof)

    def build(t0):
        if compiler == "python":
            source, _ = make()
            func = _exec_source(source, f" kinematics: {model.name}", "arm_kinematics")
        else:
            source, f = disk_cached("kinematics", model, make)
            func = _with_angles(f, model.gripper_dof)
        return CompiledKinematics(source, source.count("\n"), time.perf_counter() - t0, func,
                                  model.dof, model.gripper_dof)
    return _cached(_KIN_CACHE, model, compiler, build)


def _cached(cache, model, compiler, build):
    """``cache[(model, compiler)]``, made by ``build(t0)`` (t0: when the build started) on
    first use; the compiler checked against :data:`COMPILERS`."""
    if compiler not in COMPILERS:
        raise ValueError(f"compiler must be one of {COMPILERS}, got {compiler!r}")
    key = (model_fingerprint(model), compiler)
    if key not in cache:
        cache[key] = build(time.perf_counter())
    return cache[key]


def _llvm_lambdify(N, prog, outs, phi=0, inputs=None):
    """A program compiled by symengine's LLVM backend, a function of the concatenation of
    θ, θ̇ and either ``phi`` gripper angles (angles N … N + phi − 1) or the plain inputs
    ``inputs`` names (``"Q0:6"``)."""
    se, q, dq, exprs = symengine_outputs(N, prog, outs, N + phi)
    x = list(q[N:]) if inputs is None else list(se.symbols(inputs))
    return se.Lambdify(list(q[:N]) + list(dq) + x, exprs, backend="llvm", cse=True,
                       opt_level=2)


def _with_angles(f, extra):
    """``f(theta, dtheta)``, or ``f(theta, dtheta, z)`` with ``extra`` more inputs."""
    if not extra:
        return lambda theta, dtheta: f(np.concatenate([theta, dtheta]))
    return lambda theta, dtheta, z: f(np.concatenate([theta, dtheta, z]))


# --- compiled code kept between processes -------------------------------------------------

#: the modules whose code decides what the compiled programs compute: their text keys the
#: disk cache, with the arm's numbers, symengine's version and the CPU
_CODE_FILES = ("codegen.py", "compiled_law.py", "model.py")


def cache_root() -> Path:
    """Where the package keeps what it computed for the next process: ``$ZH_CACHE_DIR``,
    else ``~/.cache/zhanghuang-tracking`` (the main command's run cache lives there too).

    Returns
    -------
    pathlib.Path
    """
    return Path(os.environ.get("ZH_CACHE_DIR") or Path.home() / ".cache" / "zhanghuang-tracking")


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def disk_cached(kind: str, model: ArmModel, make):
    """``make()`` (a picklable tuple holding symengine's LLVM-compiled functions), kept in
    ``cache_root()/llvm`` so that another process on this machine loads it in milliseconds
    instead of deriving and compiling it again (about 0.3 to 1 s a program and arm).

    The key is ``kind``, the numbers the code folds in (:func:`model_fingerprint`), the
    text of the modules that generate it, symengine's version, Python's, and the CPU (the
    code is machine code for this one). A file that does not load is made again.
    ``ZH_CODE_CACHE=0`` turns the cache off.

    Parameters
    ----------
    kind : str
        Which program ("dynamics", "kinematics", "forward", "law").
    model : ArmModel
        The arm.
    make : callable
        Builds the tuple.

    Returns
    -------
    tuple
    """
    try:
        import symengine
    except ImportError:
        return make()               # which says what is missing
    if os.environ.get("ZH_CODE_CACHE", "1") == "0":
        return make()
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for part in (kind, model_fingerprint(model), symengine.__version__, platform.machine(),
                 _cpu(), platform.python_version()):
        h.update(str(part).encode() + b"\0")
    for name in _CODE_FILES:
        h.update((here / name).read_bytes())
    path = cache_root() / "llvm" / f"{kind}-{h.hexdigest()[:32]}.pkl"
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except Exception:                 # absent, or unreadable: made again
        pass
    value = make()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(value, fh)
        os.replace(tmp, path)           # whole, or not at all, for a process reading it
    except OSError:
        pass                            # a read-only home: compiled again next time
    return value


@dataclass(frozen=True)
class CompiledDynamics:
    """A(θ), B(θ, θ̇) and θ̈ = A⁻¹(Q − B) from generated code; ``source`` is the code.
    :class:`robot.backends.GeneratedDynamics` wraps it as a backend."""

    source: str
    n_lines: int
    generation_seconds: float
    _func: object
    dof: int = 0
    _forward: object = None     # θ̈ in one compiled call ("llvm" backend)
    _held: object = None        # Q ↦ the held-torque right-hand side ("llvm" backend)

    def _check(self, name, value):
        v = np.asarray(value, dtype=float)
        if v.shape != (self.dof,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be {self.dof} finite numbers, got shape {v.shape}"
                             + ("" if v.shape != (self.dof,) else " with non-finite entries"))
        return v

    def mass_and_bias(self, theta, dtheta):
        """A(θ) and B(θ, θ̇) of (4.1) from one call of the generated program, inputs checked.

        Parameters
        ----------
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).

        Returns
        -------
        (ndarray (N, N), ndarray (N,))
            A and B.
        """
        A, B = self._func(self._check("theta", theta), self._check("dtheta", dtheta))
        return np.asarray(A), np.asarray(B)

    def forward_dynamics_unchecked(self, theta, dtheta, Q):
        """θ̈ = A⁻¹(θ)(Q − B(θ, θ̇)) of (4.1), inputs unchecked: the integrator's right-hand
        side (:class:`robot.backends.GeneratedDynamics` gives the checked entry points).

        Parameters
        ----------
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        Q : array (N,)
            Joint torques.

        Returns
        -------
        ndarray (N,)
            θ̈.
        """
        if self._forward is not None:
            return self._forward(theta, dtheta, Q)
        A, B = self._func(theta, dtheta)
        return np.linalg.solve(np.asarray(A), Q - np.asarray(B))

    def held_torque_rhs(self, Q):
        """ṡ(t, s) = (θ̇, θ̈) with s = (θ, θ̇) under the torques ``Q`` held over a period, as
        one call of the compiled θ̈ on a buffer that already holds Q: the integrator's
        right-hand side, inputs unchecked, with the values of
        :meth:`forward_dynamics_unchecked` bit for bit and fewer calls and copies.

        Parameters
        ----------
        Q : array (N,)
            Joint torques.

        Returns
        -------
        callable or None
            ``rhs(t, s)`` → array (2N,); None for the pure-Python code, which has no
            compiled θ̈ (:func:`robot.backends.held_torque_rhs` then builds it from
            :meth:`forward_dynamics_unchecked`).
        """
        return None if self._held is None else self._held(np.asarray(Q, dtype=float))


def model_fingerprint(model: ArmModel):
    """The numbers the generated code folds in (the gripper's too: the kinematics hold n).

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    str
        Their text: two arms with the same text get the same code.
    """
    parts = [model.tool_xyz, model.gravity, model.pointing_axis]
    for jt, link in zip(model.joints, model.links):
        parts += [jt.xyz, jt.rpy, jt.axis, link.mass, link.com,
                  np.asarray(link.inertia, dtype=float).tobytes()]
    for jt in model.gripper_joints:
        parts += [jt.xyz, jt.rpy, jt.axis]
    return repr(parts)


_CACHE: dict[tuple, CompiledDynamics] = {}


def _llvm_function(model: ArmModel, derived):
    """The program of :func:`derive_dynamics` compiled by symengine's LLVM backend: the
    compiled (A, B) and θ̈ = A⁻¹(Q − B) (as symengine functions of the concatenated
    inputs)."""
    prog, _, _, _, A, B = derived
    N = model.dof
    se, q, dq, outs = symengine_outputs(
        N, prog, [A[i][j] for i in range(N) for j in range(N)] + list(B))
    f = se.Lambdify(list(q) + list(dq), outs, backend="llvm", cse=True, opt_level=2)
    # θ̈ = A⁻¹(Q − B) by an unrolled LDLᵀ solve (A is symmetric positive definite), so a
    # forward-dynamics call needs no numpy at all
    Qs = se.symbols(f"Q0:{N}")
    Am = [[outs[i * N + j] for j in range(N)] for i in range(N)]
    x = ldlt_solve(se, Am, [Qs[i] - outs[N * N + i] for i in range(N)])
    g = se.Lambdify(list(q) + list(dq) + list(Qs), x, backend="llvm", cse=True, opt_level=2)
    return f, g


def ldlt_solve(se, M, r):
    """y with M y = r, M symmetric positive definite, by LDLᵀ unrolled on symbols.

    Parameters
    ----------
    se : module
        symengine.
    M : list of lists
        The n × n matrix, as expressions.
    r : list
        The right-hand side, n expressions.

    Returns
    -------
    list
        y, n expressions.
    """
    n = len(r)
    L = [[se.Integer(0)] * n for _ in range(n)]
    D = [se.Integer(0)] * n
    for j in range(n):
        D[j] = M[j][j] - sum((L[j][k] ** 2 * D[k] for k in range(j)), se.Integer(0))
        for i in range(j + 1, n):
            L[i][j] = (M[i][j] - sum((L[i][k] * L[j][k] * D[k] for k in range(j)),
                                     se.Integer(0))) / D[j]
    z = [se.Integer(0)] * n
    for i in range(n):
        z[i] = r[i] - sum((L[i][k] * z[k] for k in range(i)), se.Integer(0))
    y = [se.Integer(0)] * n
    for i in range(n - 1, -1, -1):
        y[i] = z[i] / D[i] - sum((L[k][i] * y[k] for k in range(i + 1, n)), se.Integer(0))
    return y


def _dynamics_calls(f, g, N):
    """The compiled (A, B) and forward dynamics as functions of θ, θ̇ (and Q), and the
    held-torque right-hand side (see :meth:`CompiledDynamics.held_torque_rhs`)."""
    def arm_dynamics(theta, dtheta):
        out = f(np.concatenate([theta, dtheta]))
        return out[:N * N].reshape(N, N), out[N * N:]

    def forward(theta, dtheta, Q):
        return g(np.concatenate([theta, dtheta, Q]))

    # symengine's unchecked entry point writes θ̈ straight into the output's second half: the
    # same compiled function on the same inputs, without the checked call's conversions (it
    # checks no size: used only where the function is known to give the N values of θ̈)
    fill = getattr(g, "unsafe_real", None)
    if fill is not None and np.size(g(np.zeros(3 * N))) != N:
        fill = None

    def held(Q):
        inputs = np.zeros(3 * N)        # (θ, θ̇, Q), Q written once for the period
        inputs[2 * N:] = Q

        def rhs(_t, s):
            inputs[:2 * N] = s
            if fill is None:
                return np.concatenate((s[N:], g(inputs)))
            out = np.empty(2 * N)
            out[:N] = s[N:]
            fill(inputs, out[N:])
            return out
        return rhs
    return arm_dynamics, forward, held


def compiled_dynamics(model: ArmModel, compiler: str = "python") -> CompiledDynamics:
    """The generated dynamics of ``model`` (generated on first use, then cached).

    Parameters
    ----------
    model : ArmModel
        The arm.
    compiler : {"python", "llvm"}
        Pure Python (exec of the generated source) or LLVM through symengine.

    Returns
    -------
    CompiledDynamics
        A(θ), B(θ, θ̇) and forward dynamics as generated code.
    """
    def make():
        derived = derive_dynamics(model)
        source = generate_source(model, derived=derived, cse=compiler == "python")
        if compiler == "python":
            return source, None, None
        return (source, *_llvm_function(model, derived))

    def build(t0):
        if compiler == "python":
            source, _, _ = make()
            func = _exec_source(source, f": {model.name}", "arm_dynamics")
            forward = held = None
        else:
            source, f, g = disk_cached("dynamics", model, make)
            func, forward, held = _dynamics_calls(f, g, model.dof)
        return CompiledDynamics(source, source.count("\n"), time.perf_counter() - t0, func,
                                model.dof, forward, held)
    return _cached(_CACHE, model, compiler, build)
