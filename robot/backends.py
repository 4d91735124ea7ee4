"""One dynamics interface for (4.1) and the kinematics the controller needs.

A :class:`Dynamics` object is chosen once, on the controller
(``VelocityAccelerationController(model, backend=...)``), and
:func:`robot.simulate.simulate` integrates the same object as the plant unless it is
given another one (``plant=``: a different model, a payload).

=================  ========================================================  ==========
name               what computes A(θ) and B(θ, θ̇)                            needs
=================  ========================================================  ==========
``"generated"``    :mod:`robot.codegen`'s straight-line Python code          —
``"llvm"``         the same program compiled by symengine's LLVM             symengine
``"numpy"``        :mod:`robot.dynamics` (energy form of A, Newton–Euler)    —
``"pinocchio"``    Pinocchio's CRBA and RNEA on :func:`robot.urdf.to_urdf`   ``pin``
=================  ========================================================  ==========

All four agree to rounding (the tests hold them to 1e-9 relative against
``"numpy"``, the package's reference). The default (``backend=None``, see
:func:`default_backend`) is ``"llvm"`` where symengine's LLVM compiler loads (symengine is
a dependency) and ``"generated"`` where it does not: the same program, the first about
3.5 times faster over a run, the second needing nothing but Python.

The kinematics (p, J, h1 = J̇θ̇, n and its derivatives) are the package's own:
:mod:`robot.kinematics` in numpy, and for the generated backends the frames, p, J and
h1 come from one call of generated code (:func:`robot.codegen.compiled_kinematics`,
equal to the numpy pass to rounding).

Conventions: the parameters that keep one meaning in every method here, and that the
methods' own Parameters do not repeat (N arm joints, m gripper angles):

``theta``
    θ, the joint angles (rad), an array (N,).
``dtheta``
    θ̇, the joint speeds (rad/s), an array (N,).
``phi``
    φ, the gripper's angles (rad), an array (m,).
``Q``
    The joint torques (N·m), an array (N,).
``frames``
    The forward pass at θ, where it is already at hand; computed when None.
"""

from __future__ import annotations

from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

from . import dynamics as _numpy_dynamics
from . import kinematics
from .codegen import compiled_dynamics, compiled_kinematics
from .model import ArmModel

__all__ = ["Dynamics", "BACKENDS", "default_backend", "llvm_available", "make_dynamics",
           "held_torque_rhs", "GeneratedDynamics", "NumpyDynamics", "PinocchioDynamics"]

BACKENDS = ("generated", "llvm", "numpy", "pinocchio")


def llvm_available() -> bool:
    """Whether symengine loads and its LLVM backend compiles (checked once per process).

    Returns
    -------
    bool
    """
    global _LLVM
    if _LLVM is None:
        try:
            import symengine as se
            x = se.Symbol("x")
            _LLVM = float(se.Lambdify([x], [2 * x], backend="llvm")([1.5])[0]) == 3.0
        except Exception:            # no wheel, or a symengine built without LLVM
            _LLVM = False
    return _LLVM


_LLVM = None


def default_backend() -> str:
    """The backend of ``backend=None``: ``"llvm"`` if :func:`llvm_available`, else
    ``"generated"`` (pure Python). ``ZH_BACKEND=generated`` (or another name of
    :data:`BACKENDS`) in the environment overrides it.

    The two give the same verdict on every claim of the registry, and its values to 3e-7
    relative or better, except in runs that lose tracking, where rounding grows (measured:
    ``docs/performance.md``); ``claims.json`` is computed with ``"llvm"``.

    Returns
    -------
    str
    """
    import os
    name = os.environ.get("ZH_BACKEND")
    if name:
        if name not in BACKENDS:
            raise ValueError(f"ZH_BACKEND must be one of {BACKENDS}, got {name!r}")
        return name
    return "llvm" if llvm_available() else "generated"


@runtime_checkable
class Dynamics(Protocol):
    """What the controller and the simulation need of an arm: (4.1) and its kinematics.

    Every backend of :data:`BACKENDS` implements it (:func:`make_dynamics`); so can a
    user's own object, passed as ``backend=`` to the controller or ``plant=`` to
    :func:`robot.simulate.simulate`. N is the number of arm joints. An object may also
    offer ``held_torque_rhs(Q)``, a faster form of the period's right-hand side
    (:func:`held_torque_rhs` uses it where it is not None), and ``quiet = True`` when it
    raises no floating-point warnings.
    """

    model: ArmModel
    name: str

    def mass_and_bias(self, theta, dtheta) -> tuple[np.ndarray, np.ndarray]:
        """A(θ) and B(θ, θ̇) of (4.1), A(θ)θ̈ + B(θ, θ̇) = Q, in one call.

        Returns
        -------
        (ndarray (N, N), ndarray (N,))
            The mass matrix A and the bias B (Coriolis, centrifugal and gravity torques).
        """
        raise NotImplementedError(f"{type(self).__name__} must implement mass_and_bias")

    def mass_matrix(self, theta) -> np.ndarray:
        """A(θ) of (4.1).

        Returns
        -------
        ndarray (N, N)
            Symmetric, positive definite.
        """

    def bias_forces(self, theta, dtheta) -> np.ndarray:
        """B(θ, θ̇) of (4.1): the torques that hold the arm at θ̈ = 0.

        Returns
        -------
        ndarray (N,)
        """

    def forward_dynamics(self, theta, dtheta, Q) -> np.ndarray:
        """θ̈ = A⁻¹(θ)(Q − B(θ, θ̇)), (4.1), with the inputs checked.

        Returns
        -------
        ndarray (N,)
            θ̈; a wrong shape or a non-finite entry raises a ValueError naming the input.
        """

    def forward_dynamics_unchecked(self, theta, dtheta, Q) -> np.ndarray:
        """:meth:`forward_dynamics` without the input checks (integrator right-hand sides).

        Returns
        -------
        ndarray (N,)
            θ̈.
        """

    def frames(self, theta, dtheta=None, phi=None) -> kinematics.Frames:
        """The forward pass at θ: every joint's frame and p.

        Returns
        -------
        robot.kinematics.Frames
        """

    def jacobian(self, theta, frames=None) -> np.ndarray:
        """J = ∂p/∂θ of (4.2).

        Returns
        -------
        ndarray (3, N)
        """

    def h1(self, theta, dtheta, frames=None) -> np.ndarray:
        """h1 = J̇θ̇, the part of p̈ that θ̈ does not multiply: p̈ = Jθ̈ + h1.

        Returns
        -------
        ndarray (3,)
        """

    def pointing(self, theta, phi, frames=None):
        """The gripper direction n(θ, φ) of (4.3) and its derivatives.

        Returns
        -------
        (n, dn_dtheta, dn_dphi)
            Arrays (3,), (3, N) and (3, gripper_dof).
        """


class _Base(Dynamics):
    """The package's kinematics and the checked entry points, shared by every backend."""

    name = "base"
    quiet = False      # True: the plant raises no floating-point warnings (compiled code)

    def __init__(self, model: ArmModel):
        if not isinstance(model, ArmModel):
            raise TypeError(f"model must be a robot.ArmModel, got {type(model).__name__}")
        self.model = model

    def _vector(self, name, value):
        v = np.asarray(value, dtype=float)
        N = self.model.dof
        if v.shape != (N,):
            raise ValueError(f"{name} must be {N} numbers (one per arm joint), got shape "
                             f"{v.shape}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} has non-finite entries: {v.tolist()}")
        return v

    def mass_matrix(self, theta):
        return self.mass_and_bias(theta, np.zeros(self.model.dof))[0]

    def bias_forces(self, theta, dtheta):
        return self.mass_and_bias(theta, dtheta)[1]

    def forward_dynamics(self, theta, dtheta, Q):
        theta, dtheta = self._vector("theta", theta), self._vector("dtheta", dtheta)
        return self.forward_dynamics_unchecked(theta, dtheta, self._vector("Q", Q))

    def forward_dynamics_unchecked(self, theta, dtheta, Q):
        A, B = self.mass_and_bias(theta, dtheta)
        return np.linalg.solve(A, Q - B)

    # the kinematics the controller needs (the package's own for every backend)
    def frames(self, theta, dtheta=None, phi=None):
        return kinematics.forward(self.model, theta)

    def jacobian(self, theta, frames=None):
        return kinematics.jacobian(self.model, theta, frames)

    def h1(self, theta, dtheta, frames=None):
        return kinematics.h1(self.model, theta, dtheta, frames)

    def pointing(self, theta, phi, frames=None):
        return kinematics.pointing(self.model, theta, phi, frames)

    def __repr__(self):
        return f"{type(self).__name__}({self.model.name!r}, name={self.name!r})"


class GeneratedDynamics(_Base):
    """:mod:`robot.codegen`'s generated code, executed as Python (``compiler="python"``)
    or compiled by symengine's LLVM backend (``compiler="llvm"``)."""

    def __init__(self, model: ArmModel, compiler: str = "python"):
        super().__init__(model)
        if compiler == "llvm":
            import importlib.util
            if importlib.util.find_spec("symengine") is None:
                raise ImportError("backend='llvm' needs symengine (a dependency): pip install "
                                  "symengine")
        self._compiler = compiler
        self.name = "generated" if compiler == "python" else "llvm"
        self.quiet = compiler == "llvm"
        self._zeros = np.zeros(model.dof)

    # the code is generated on first use (then cached per process by robot.codegen): a
    # controller built only to name a job, whose result the run cache already holds,
    # never pays for it
    @cached_property
    def code(self):
        """The generated dynamics (:func:`robot.codegen.compiled_dynamics`)."""
        return compiled_dynamics(self.model, self._compiler)

    @cached_property
    def kinematics_code(self):
        """The generated kinematics (:func:`robot.codegen.compiled_kinematics`)."""
        return compiled_kinematics(self.model, self._compiler)

    def frames(self, theta, dtheta=None, phi=None):
        """Frames, J and h1 (at ``dtheta``, default 0) and, given φ, the gripper's n with
        its derivatives, from one call of the generated kinematics
        (:func:`robot.codegen.compiled_kinematics`).

        Returns
        -------
        Frames
            With J and h1 attached, and n, ∂n/∂θ, ∂n/∂φ given φ.
        """
        theta = self._vector("theta", theta)
        dtheta = self._zeros if dtheta is None else np.asarray(dtheta, dtype=float)
        if phi is not None:
            phi = kinematics.check_gripper_angles(self.model, phi)
        return self.kinematics_code.frames(theta, dtheta, phi)

    def pointing(self, theta, phi, frames=None):
        # n from the frames' own pass where it was computed at these φ, else from a pass of
        # the same generated code at (θ, φ): one implementation of n per backend, whatever
        # the caller handed over (a φ of the wrong shape is named by the pass's check)
        if (frames is None or frames.n is None or np.shape(phi) != frames.phi.shape
                or not (frames.phi == phi).all()):
            frames = self.frames(theta, None, phi)
        return frames.n, frames.dn_dtheta, frames.dn_dphi

    def __reduce__(self):          # the generated code is rebuilt (and cached) on arrival
        return (GeneratedDynamics, (self.model, "python" if self.name == "generated" else "llvm"))

    def mass_and_bias(self, theta, dtheta):
        return self.code.mass_and_bias(theta, dtheta)

    def forward_dynamics_unchecked(self, theta, dtheta, Q):
        return self.code.forward_dynamics_unchecked(theta, dtheta, Q)

    def held_torque_rhs(self, Q):
        """The compiled held-torque right-hand side, or None for the pure-Python code
        (:meth:`robot.codegen.CompiledDynamics.held_torque_rhs`).

        Returns
        -------
        callable or None
        """
        return self.code.held_torque_rhs(Q)


class NumpyDynamics(_Base):
    """:mod:`robot.dynamics`: A from the kinetic energy, B by Newton–Euler (the reference)."""

    name = "numpy"

    def mass_and_bias(self, theta, dtheta):
        f = kinematics.forward(self.model, theta)
        return (_numpy_dynamics.mass_matrix(self.model, theta, f),
                _numpy_dynamics.bias_forces(self.model, theta, dtheta, f))


class PinocchioDynamics(_Base):
    """Pinocchio's CRBA (A), RNEA (B), ABA and kinematics (frames, J, h1) on the arm's URDF
    (:func:`robot.urdf.to_urdf`, without the massless gripper). Optional
    (``pip install pin``): a speed reference and a check of the package's own dynamics
    and kinematics, never a dependency of the core. The gripper's n stays the package's."""

    name = "pinocchio"

    def __init__(self, model: ArmModel):
        super().__init__(model)
        try:
            import pinocchio as pin
        except ImportError as exc:
            raise ImportError("backend='pinocchio' needs Pinocchio: pip install pin") from exc
        from .urdf import to_urdf
        self._pin = pin
        self._model = pin.buildModelFromXML(to_urdf(model, gripper=False))
        if self._model.nq != model.dof or self._model.nv != model.dof:
            raise ValueError(f"Pinocchio's model of {model.name!r} has nq = {self._model.nq}, "
                             f"nv = {self._model.nv}; expected {model.dof} revolute joints")
        self._model.gravity.linear = np.asarray(model.gravity, dtype=float)
        self._data = self._model.createData()
        self._tip = self._model.getFrameId("gripper_root")
        self._axes = [np.asarray(j.axis, dtype=float) for j in model.joints]
        self._zeros = np.zeros(model.dof)

    def frames(self, theta, dtheta=None, phi=None):
        """Frames, p, J and h1 from Pinocchio (forward kinematics, the frame Jacobian at p
        and p's classical acceleration at θ̈ = 0): the whole loop on Pinocchio.

        Returns
        -------
        Frames
            With J and h1 attached.
        """
        pin, pm, pd = self._pin, self._model, self._data
        q = np.asarray(theta, dtype=float)
        v = self._zeros if dtheta is None else np.asarray(dtheta, dtype=float)
        pin.forwardKinematics(pm, pd, q, v, self._zeros)
        pin.updateFramePlacement(pm, pd, self._tip)
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        J = pin.computeFrameJacobian(pm, pd, q, self._tip, world)[:3]
        h1 = pin.getFrameClassicalAcceleration(pm, pd, self._tip, world).linear
        R = np.array([pd.oMi[i].rotation for i in range(1, pm.njoints)])
        o = np.array([pd.oMi[i].translation for i in range(1, pm.njoints)])
        z = np.einsum("nij,nj->ni", R, np.array(self._axes))
        return kinematics.Frames(R, o, z, np.array(pd.oMf[self._tip].translation), J=J,
                                 h1=np.array(h1), dtheta=np.array(v))

    def __reduce__(self):
        return (PinocchioDynamics, (self.model,))

    def mass_and_bias(self, theta, dtheta):
        pin = self._pin
        A = pin.crba(self._model, self._data, np.asarray(theta, dtype=float))
        A = np.triu(A) + np.triu(A, 1).T
        B = pin.nonLinearEffects(self._model, self._data, np.asarray(theta, dtype=float),
                                 np.asarray(dtheta, dtype=float))
        return A, np.array(B)

    def forward_dynamics_unchecked(self, theta, dtheta, Q):
        return np.array(self._pin.aba(self._model, self._data, np.asarray(theta, float),
                                      np.asarray(dtheta, float), np.asarray(Q, float)))


def held_torque_rhs(plant: Dynamics, Q):
    """ṡ(t, s) = (θ̇, θ̈) with s = (θ, θ̇): the plant (4.1) under the torques ``Q`` held over
    one sample period, the right-hand side its integrator calls. A plant with a compiled
    form of it (``plant.held_torque_rhs(Q)`` not None: the LLVM backend) gives that;
    any other is called through its ``forward_dynamics_unchecked``, and, unless it is
    ``quiet``, with numpy's overflow warnings off (a diverging run overflows inside the
    solver's stages; the integrator's own checks, non-finite and ``max_norm``, then stop
    it).

    Parameters
    ----------
    plant : Dynamics
        What the arm really is.
    Q : array (N,)
        The held torques.

    Returns
    -------
    callable
        ``rhs(t, s)`` → array (2N,).

    Examples
    --------
    The compiled form and the plain one give the same numbers, bit for bit:

    >>> import numpy as np
    >>> from robot import paper_robot
    >>> fast = make_dynamics(paper_robot(), "llvm")
    >>> s, Q = np.linspace(-1.0, 1.0, 12), np.full(6, 2.0)
    >>> plain = np.concatenate([s[6:], fast.forward_dynamics_unchecked(s[:6], s[6:], Q)])
    >>> bool((held_torque_rhs(fast, Q)(0.0, s) == plain).all())
    True
    """
    compiled = getattr(plant, "held_torque_rhs", None)
    rhs = compiled(Q) if compiled is not None else None
    if rhs is not None:
        return rhs
    N, fd = plant.model.dof, plant.forward_dynamics_unchecked
    if getattr(plant, "quiet", False):
        def rhs(_t, s):
            return np.concatenate([s[N:], fd(s[:N], s[N:], Q)])
    else:
        def rhs(_t, s):
            with np.errstate(over="ignore", invalid="ignore"):
                return np.concatenate([s[N:], fd(s[:N], s[N:], Q)])
    return rhs


def make_dynamics(model: ArmModel, backend=None) -> Dynamics:
    """The :class:`Dynamics` of ``model`` named by ``backend`` (one of :data:`BACKENDS`),
    or ``backend`` itself when it already is a :class:`Dynamics` of this model.

    Parameters
    ----------
    model : ArmModel
        The arm.
    backend : str, Dynamics or None
        ``"generated"``, ``"llvm"``, ``"numpy"`` or ``"pinocchio"``, a ready
        :class:`Dynamics` of ``model``, or None for :func:`default_backend`.

    Returns
    -------
    Dynamics
        Mass matrix, bias, forward dynamics and the controller's kinematics of
        ``model``.

    Examples
    --------
    The numpy reference and the generated code give the same A and B, to rounding:

    >>> import numpy as np
    >>> from robot import paper_robot
    >>> from robot.paper import THETA0
    >>> arm, w = paper_robot(), np.linspace(0.0, 0.5, 6)
    >>> (A1, B1), (A2, B2) = (make_dynamics(arm, b).mass_and_bias(THETA0, w)
    ...                       for b in ("numpy", "generated"))
    >>> close = lambda x, y: bool(np.abs(x - y).max() < 1e-12 * np.abs(x).max())
    >>> close(A1, A2), close(B1, B2)
    (True, True)
    """
    if backend is None:
        backend = default_backend()
    if isinstance(backend, str):
        if backend == "generated":
            return GeneratedDynamics(model, "python")
        if backend == "llvm":
            return GeneratedDynamics(model, "llvm")
        if backend == "numpy":
            return NumpyDynamics(model)
        if backend == "pinocchio":
            return PinocchioDynamics(model)
        raise ValueError(f"backend must be one of {BACKENDS} or a robot.Dynamics object, "
                         f"got {backend!r}")
    if isinstance(backend, Dynamics):
        return backend
    raise TypeError(f"backend must be one of {BACKENDS} or a robot.Dynamics object, got "
                    f"{type(backend).__name__}")
