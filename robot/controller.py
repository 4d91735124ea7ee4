"""Velocity–acceleration control (速度—加速度控制, Section 4): Q from (4.4), φ̇ from (4.9).

Sign convention as in (4.5): e = p* − p.

The class here is the paper's law: it computes, at a state, the arrays the two laws of
:mod:`robot.law` take, and calls them. A change of the law (the remedies of
:mod:`robot.studies.variants`) is a part the controller holds in its ``changes``: an
object that gives another reference for (4.4), another θ̈ for the torques (another
position law: the alternatives of :mod:`robot.studies.alternatives`), another dead-zone
level or rate for (4.9), another sample's output or another sampled law, each through the
one method of :class:`Change` it replaces; the controller asks its parts in turn. A
subclass of the controller counts as another law: the runs that need the paper's own rule
refuse it, and its sample is not compiled. A change of what
the law sees or what its output does (a sensor, a delay, a saturation) is a
:class:`~robot.sampling.ControllerWrapper`.

Conventions: the parameters that keep one meaning in every method here, and that the
methods' own Parameters do not repeat (N arm joints, three gripper angles):

``t``
    The time (s).
``theta``
    θ, the joint angles (rad), an array (N,).
``dtheta``
    θ̇, the joint speeds (rad/s), an array (N,).
``phi``
    φ, the gripper's angles (rad), an array (3,).
``frames``
    The forward pass at (θ, θ̇), where it is already at hand; computed when None.
``J``
    The Jacobian at θ, an array (3, N), where it is already at hand.
``law``
    In a :class:`Change`'s methods: the controller that holds the change.
``period``
    The sampling period T (s); None where the caller has none (the paper's law does not
    use it; some changes do).
``was_active``
    Whether the orientation law set φ̇ at the previous sample (for changes with memory).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from theory.hurwitz import check_hurwitz

from .backends import Dynamics, make_dynamics
from .kinematics import least_norm
from .law import MIN_GAIN, GripperSingularity, direction_drift, gripper_law, position_law
from .model import ArmModel
from .paper import D_S, LAM1, LAM2, MU1
from .sampling import ControllerWrapper, SampledLaw
from .targets import PAPER_CIRCLE

__all__ = ["Change", "ControllerSingularity", "VelocityAccelerationController", "ControlOutput",
           "conditioning", "law_choice", "LAWS"]

#: the modes of the dead-zone rule in continuous time (:meth:`VelocityAccelerationController.
#: continuous_gripper_rates`)
CONTINUOUS_MODES = ("active", "sliding", "dead")
#: cond J is read from the eigenvalues of JJᵀ up to this value, the SVD of J above it: the
#: eigenvalue route costs half the SVD, and its relative error, about ε·cond², stays below
#: 1e-12 there (measured on random 3×6 Jacobians, tests/test_robot_controller.py)
COND_BY_EIGENVALUES = 20.0


def conditioning(J, JJt=None) -> float:
    """cond J = σ_max/σ_min, from the eigenvalues λ of JJᵀ (cond J = √(λ_max/λ_min)) while
    that is below :data:`COND_BY_EIGENVALUES`, else from the SVD (as ``np.linalg.cond``).

    Parameters
    ----------
    JJt : array (3, 3), optional
        JJᵀ, if already at hand.

    Returns
    -------
    float

    Examples
    --------
    The ratio of J's largest to its smallest singular value:

    >>> import numpy as np
    >>> conditioning(np.diag([1.0, 2.0, 4.0]))
    4.0
    """
    lam = np.linalg.eigvalsh(J @ J.T if JJt is None else JJt)
    if lam[0] > 0 and lam[-1] < COND_BY_EIGENVALUES**2 * lam[0]:
        return math.sqrt(lam[-1] / lam[0])
    return float(np.linalg.cond(J))


class ControllerSingularity(ValueError):
    """The control law is undefined at this state (singular J, n* = ±n, gimbal lock, p = p*)."""


@dataclass(frozen=True)
class ControlOutput:
    """What the controller computes at one instant (and what the run logs of it)."""

    Q: np.ndarray            # joint torques (4.4)
    ddtheta: np.ndarray      # the commanded θ̈ = J⁺(…) (what (4.4) makes the arm do)
    dphi: np.ndarray         # gripper rates (4.9) or 0 in the dead zone
    D: float                 # ½ ‖n* − n‖²
    active: bool             # orientation law active (D ≥ D_s)
    cond_J: float
    J: np.ndarray            # ∂p/∂θ at this state
    p: np.ndarray            # p(θ)
    p_star: np.ndarray       # p*(t), what the log measures ‖p* − p‖ against


class Change:
    """A change of the paper's law that a controller holds in ``changes``: each method is
    the paper's rule as it stands (it returns what it is given); a change replaces the one
    it changes. The controller calls its changes in order, each on what the one before
    gave. The compiled sample (:mod:`robot.compiled_law`) honours :meth:`reference`,
    :meth:`dead_zone_level` and :meth:`dead_zone_rate`; a change of :meth:`output` or
    :meth:`sampled` runs the reference implementation.
    """

    def reference(self, law, t, period, jet):
        """What (4.4) tracks at ``t``, given the target's ``jet``.

        Parameters
        ----------
        jet : tuple of three arrays (3,)
            p*, ṗ*, p̈* as the changes before this one give them.

        Returns
        -------
        tuple of three arrays (3,)
        """
        return jet

    def acceleration(self, law, t, theta, dtheta, frames, J, dd):
        """The θ̈ that the torques Q = A(θ)θ̈ + B(θ, θ̇) of (4.4) realise.

        Parameters
        ----------
        dd : array (N,)
            θ̈ as (4.4) (and the changes before this one) give it.

        Returns
        -------
        array (N,)
            Another shape stops the law with a ValueError that names the change.
        """
        return dd

    def dead_zone_level(self, law, was_active, level):
        """The D below which φ̇ stays in the dead zone.

        Parameters
        ----------
        level : float
            The level as the changes before this one give it (D_s).

        Returns
        -------
        float
        """
        return level

    def dead_zone_rate(self, law, rate):
        """The Ḋ that φ̇ asks for inside the dead zone.

        Parameters
        ----------
        rate : float or None
            The rate as the changes before this one give it (None: φ̇ = 0).

        Returns
        -------
        float or None
        """
        return rate

    def output(self, law, out, t, theta, dtheta, phi, n_star, period, was_active):
        """The sample's output.

        Parameters
        ----------
        out : ControlOutput
            The output as the paper's law (and the changes before this one) give it.
        n_star
            As in :meth:`VelocityAccelerationController.__call__`.

        Returns
        -------
        ControlOutput
        """
        return out

    def sampled(self, law, period):
        """Another sampled law for a run.

        Returns
        -------
        SampledLaw or None
            None: the controller's own.
        """
        return None

    def bound(self, law):
        """This change as it acts on ``law``: a default that depends on the law's fields
        filled in, and checked.

        Returns
        -------
        Change
        """
        return self


@dataclass(frozen=True)
class VelocityAccelerationController:
    """The paper's controller with its parameters as defaults (Section 5).

    Parameters
    ----------
    model : ArmModel
    lam1, mu1 : float
        Gains of (4.4); z² + λ1 z + μ1 must be Hurwitz.
    lam2 : float
        Rate of (4.7), Ḋ + λ2 D = 0, λ2 > 0.
    D_s : float
        Dead zone: φ̇ = 0 while D < D_s.
    target : object with ``jet(t)`` → (p*, ṗ*, p̈*)
    backend : {"generated", "llvm", "numpy", "pinocchio"}, robot.Dynamics or None
        Where A, B and the kinematics of (4.4) come from (:mod:`robot.backends`; None:
        :func:`robot.backends.default_backend`, LLVM where it loads); chosen
        once here (:attr:`dynamics` is the object): :func:`robot.simulate.simulate`
        integrates the same object as the plant unless given another. A
        :class:`~robot.backends.Dynamics` object of another model of the same sizes
        makes the law use that model (model error).
    max_cond : float
        The run's safety bound on J: cond(J) beyond it stops the law with
        :class:`ControllerSingularity`.
    max_speed : float
        The run's safety bound on θ̇: a joint speed above it (rad/s) stops the run as
        diverged.
    null_damping : float
        k ≥ 0 of the null-space damping θ̈ −= k (I − J⁺J)θ̇ (0: the paper's law; a remedy of
        :mod:`robot.studies.variants`).
    changes : tuple of Change
        Changes of the law, asked in order (empty: the paper's law).
    """

    model: ArmModel
    lam1: float = LAM1
    mu1: float = MU1
    lam2: float = LAM2
    D_s: float = D_S
    target: object = PAPER_CIRCLE
    backend: object = None
    max_cond: float = 1e6
    max_speed: float = 1e3
    null_damping: float = 0.0
    changes: tuple = ()

    def __post_init__(self):
        check_hurwitz((self.lam1, self.mu1), name="(lam1, mu1)")
        if not self.null_damping >= 0:
            raise ValueError(f"null_damping must be >= 0, got {self.null_damping}")
        changes = tuple(self.changes)
        if not all(isinstance(c, Change) for c in changes):
            raise TypeError(f"changes must be robot.controller.Change objects, got {changes!r}")
        if len(set(map(type, changes))) != len(changes):
            raise ValueError(f"changes: one kind appears twice in {changes!r}")
        own = [type(c).__name__ for c in changes if type(c).sampled is not Change.sampled]
        if len(own) > 1:
            raise ValueError(f"changes: {own} each replace the sampled law and cannot be "
                             f"combined")
        if not self.lam2 > 0:
            raise ValueError(f"lam2 must be > 0 (4.7), got {self.lam2}")
        if not self.D_s > 0:
            raise ValueError(f"D_s must be > 0 (the dead zone), got {self.D_s}")
        if not self.max_speed > 0:
            raise ValueError(f"max_speed must be > 0 (rad/s), got {self.max_speed!r}")
        dynamics = make_dynamics(self.model, self.backend)
        if (dynamics.model.dof, dynamics.model.gripper_dof) != (self.model.dof,
                                                                 self.model.gripper_dof):
            raise ValueError(
                f"backend: its model has {dynamics.model.dof} arm and "
                f"{dynamics.model.gripper_dof} gripper joints; the controller's model has "
                f"{self.model.dof} and {self.model.gripper_dof}")
        object.__setattr__(self, "_dynamics", dynamics)
        object.__setattr__(self, "changes", tuple(c.bound(self) for c in changes))

    def __getattr__(self, name):
        # a change's own parameters read as the controller's (``D_on``, ``grasp_radius``)
        if not name.startswith("_"):
            for change in self.__dict__.get("changes", ()):
                if name in getattr(change, "__dataclass_fields__", {}):
                    return getattr(change, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def dynamics(self) -> Dynamics:
        """The :class:`~robot.backends.Dynamics` object the law computes with."""
        return self._dynamics

    # --- (4.4): the torques ---------------------------------------------------------------

    def _checked_cond(self, t, theta, cond):
        if not cond < self.max_cond:
            raise ControllerSingularity(
                f"J is singular at t = {t:.4f} s (cond J = {cond:.3g} > {self.max_cond:.3g}), "
                f"θ = {np.round(theta, 4).tolist()}")
        return cond

    def reference(self, t, period=None):
        """What (4.4) tracks at ``t``: p*, ṗ*, p̈* of the target (as the changes give it: the
        remedies of :mod:`robot.studies.variants` move or drop p̈*).

        Returns
        -------
        (p*, ṗ*, p̈*)
            Three arrays (3,).
        """
        jet = self.target.jet(t)
        for change in self.changes:
            jet = change.reference(self, t, period, jet)
        return jet

    def commanded_acceleration(self, t, theta, dtheta, frames=None, period=None):
        """θ̈ of (4.4): J⁺(p̈* + λ1(ṗ* − Jθ̇) + μ1(p* − p) − h1), J⁺ = Jᵀ(JJᵀ)⁻¹.

        Returns
        -------
        (dd, J, frames, cond)
            θ̈_cmd (N,), J (3, N), the forward pass and cond J. A J with cond J
            above ``max_cond`` raises :class:`ControllerSingularity` with the time
            and θ.
        """
        f = frames or self._dynamics.frames(theta, dtheta)
        J = self._dynamics.jacobian(theta, f)
        cond = self._checked_cond(t, theta, conditioning(J))
        h1 = self._dynamics.h1(theta, dtheta, f)
        dd = position_law(J, h1, f.p, dtheta, *self.reference(t, period), self.lam1, self.mu1)
        if self.null_damping:
            dd = dd - self.null_damping * ((np.eye(self.model.dof) - least_norm(J, J)) @ dtheta)
        for change in self.changes:
            dd = change.acceleration(self, t, theta, dtheta, f, J, dd)
            if np.shape(dd) != (self.model.dof,):
                raise ValueError(f"{type(change).__name__}.acceleration returned an array of "
                                 f"shape {np.shape(dd)}; θ̈ has shape ({self.model.dof},)")
        return dd, J, f, cond

    def torques(self, t, theta, dtheta, period=None, frames=None):
        """Q of (4.4, corrected; docs/errata.md, erratum 3): Q = A(θ) θ̈_cmd + B(θ, θ̇).

        A and B come from :attr:`dynamics` (by default the generated code of
        :mod:`robot.codegen`; every backend agrees with :mod:`robot.dynamics` to rounding).

        Returns
        -------
        (Q, dd, J, frames, cond)
            The torques, then what :meth:`commanded_acceleration` returns.
        """
        dd, J, f, cond = self.commanded_acceleration(t, theta, dtheta, frames, period)
        A, B = self._dynamics.mass_and_bias(theta, dtheta)
        # (4.4): Q = A(θ) J⁺(p̈* + λ1(ṗ* − Jθ̇) + μ1(p* − p) − h1) + B(θ, θ̇)
        return A @ dd + B, dd, J, f, cond

    # --- (4.6)–(4.9): the gripper --------------------------------------------------------

    def orientation_terms(self, t, theta, dtheta, phi, J=None, frames=None, n_star=None):
        """n*, ṅ*, n, ∂n/∂θ, ∂n/∂φ and D at one instant (Section 4, (4.6)).

        ``n_star`` (a unit vector) replaces the paper's n* = (p* − p)/‖p* − p‖ by a fixed
        direction (ṅ* = 0), as :class:`robot.studies.variants.GraspRadius` does near the
        target.

        Parameters
        ----------
        n_star : array (3,), optional
            A fixed orientation target; default n* = (p* − p)/‖p* − p‖.

        Returns
        -------
        (n_star, dn_star, n, dn_dtheta, dn_dphi, D)
            Arrays (3,), (3,), (3,), (3, N), (3, 3) and the float D = ½‖n* − n‖².
        """
        f = frames or self._dynamics.frames(theta, dtheta, phi)
        if J is None:
            J = self._dynamics.jacobian(theta, f)
        if n_star is None:
            ps, dps, _ = self.target.jet(t)
            d = ps - f.p
            dist = np.linalg.norm(d)
            self._check_distance(t, dist)
            ns = d / dist
            dd = dps - J @ dtheta
            dns = dd / dist - (d @ dd) / dist**3 * d
        else:
            ns = np.asarray(n_star, dtype=float)
            if ns.shape != (3,) or not np.isclose(np.linalg.norm(ns), 1.0):
                raise ValueError(f"n_star must be a unit 3-vector, got {n_star!r}")
            dns = np.zeros(3)
        n, dn_dth, dn_dphi = self._dynamics.pointing(theta, phi, f)
        D = 0.5 * float((ns - n) @ (ns - n))
        return ns, dns, n, dn_dth, dn_dphi, D

    @staticmethod
    def _check_distance(t, dist):
        if not dist > 1e-12:
            raise ControllerSingularity(f"p = p* at t = {t:.4f} s: the direction n* is undefined")

    def drift_and_gain(self, t, theta, dtheta, phi, J=None, frames=None, n_star=None):
        """D, its rate with φ̇ = 0, Ḋ₀ = −nᵀṅ* − n*ᵀ(∂n/∂θ)θ̇, and b = (∂n/∂φ)ᵀ n*, so that
        (4.6) reads Ḋ = Ḋ₀ − bᵀφ̇.

        Parameters
        ----------
        t, theta, dtheta, phi, J, frames, n_star
            As in :meth:`orientation_terms`.

        Returns
        -------
        (D, drift, b)
            D, Ḋ₀ and b (3,).
        """
        ns, dns, n, dn_dth, dn_dphi, D = self.orientation_terms(t, theta, dtheta, phi, J, frames,
                                                                n_star)
        return D, direction_drift(n, ns, dns, dn_dth, dtheta), dn_dphi.T @ ns

    def dead_zone_level(self, was_active):
        """The D below which (4.9) keeps φ̇ in its dead zone: D_s (as the changes give it:
        the hysteresis of the studies raises it while the previous sample, ``was_active``,
        was in the zone).

        Returns
        -------
        float
        """
        level = self.D_s
        for change in self.changes:
            level = change.dead_zone_level(self, was_active, level)
        return level

    @property
    def dead_zone_rate(self):
        """The Ḋ that φ̇ asks for inside the dead zone: None, the paper's φ̇ = 0 (a remedy of
        the studies asks Ḋ = 0)."""
        rate = None
        for change in self.changes:
            rate = change.dead_zone_rate(self, rate)
        return rate

    def _gripper_law(self, t, phi, terms, D_s, **rule):
        """:func:`robot.law.gripper_law` on ``terms`` = (n, n*, ṅ*, ∂n/∂θ, ∂n/∂φ, θ̇, D), its
        singularity told with the time and φ."""
        try:
            return gripper_law(*terms, self.lam2, D_s, **rule)
        except GripperSingularity as exc:
            raise self._gripper_singularity(t, phi, exc.gain, exc.D) from None

    @staticmethod
    def _gripper_singularity(t, phi, gain, D):
        what = "n* = −n" if D > 1.9 else "a gimbal configuration of the gripper"
        return ControllerSingularity(
            f"(4.9) is singular at t = {t:.4f} s: ‖(∂n/∂φ)ᵀ n*‖ = {gain:.3g} ({what}), "
            f"D = {D:.4g}, φ = {np.round(phi, 4).tolist()}")

    def gripper_rates(self, t, theta, dtheta, phi, J=None, frames=None, n_star=None,
                      was_active=True):
        """φ̇ of (4.9) with the dead zone: returns (φ̇, D, active).

        Parameters
        ----------
        t, theta, dtheta, phi, J, frames, n_star
            As in :meth:`orientation_terms`.
        was_active : bool
            Whether the orientation law was active at the previous sample (the paper's
            rule ignores it).

        Returns
        -------
        (dphi, D, active)
            φ̇ (3,), D, and whether the law (not the dead zone) set φ̇.

        Notes
        -----
        .. math::

            \\dot\\varphi = \\frac{(\\partial n/\\partial\\varphi)^T n^*}
            {\\|(\\partial n/\\partial\\varphi)^T n^*\\|^2}
            \\Big(\\lambda_2 D - n^{*T}\\frac{\\partial n}{\\partial\\theta}\\dot\\theta
            - n^T \\dot n^*\\Big), \\quad D \\ge D_s; \\qquad \\dot\\varphi = 0, \\quad D < D_s.
        """
        ns, dns, n, dn_dth, dn_dphi, D = self.orientation_terms(t, theta, dtheta, phi, J, frames,
                                                                n_star)
        dphi, active = self._gripper_law(t, phi, (n, ns, dns, dn_dth, dn_dphi, dtheta, D),
                                         self.dead_zone_level(was_active),
                                         inside=self.dead_zone_rate)
        return dphi, D, active

    def continuous_gripper_rates(self, t, theta, dtheta, phi, mode, J=None, frames=None):
        """φ̇ of (4.9) and its dead zone read in continuous time, where the rule slides on
        D = D_s (Filippov; :mod:`robot.continuous`): returns (φ̇, D, Ḋ₀).

        ``mode`` is ``"active"`` ((4.9), Ḋ = −λ2 D), ``"dead"`` (φ̇ = 0) or ``"sliding"``
        (the equivalent control bᵀφ̇ = Ḋ₀ + λ2 (D − D_s), so Ḋ = 0 up to the numerical
        drift that the second term removes).

        Parameters
        ----------
        mode : {"active", "sliding", "dead"}
            The mode of the continuous run.

        Returns
        -------
        (dphi, D, drift)
            φ̇ (3,), D and Ḋ₀.
        """
        if mode not in CONTINUOUS_MODES:
            raise ValueError(f"mode must be one of {CONTINUOUS_MODES}, got {mode!r}")
        ns, dns, n, dn_dth, dn_dphi, D = self.orientation_terms(t, theta, dtheta, phi, J, frames)
        drift = direction_drift(n, ns, dns, dn_dth, dtheta)
        if mode == "dead":
            return np.zeros(self.model.gripper_dof), D, drift
        # (4.9) with no dead zone of its own: the mode decides; sliding holds D at D_s
        wanted = None if mode == "active" else -self.lam2 * (D - self.D_s)
        dphi, _ = self._gripper_law(t, phi, (n, ns, dns, dn_dth, dn_dphi, dtheta, D), 0.0,
                                    wanted=wanted)
        return dphi, D, drift

    # --- one sample ----------------------------------------------------------------------

    def __call__(self, t, theta, dtheta, phi, n_star=None, period=None,
                 was_active=True) -> ControlOutput:
        """Q of (4.4) and φ̇ of (4.9) at one sample (then each change's
        :meth:`Change.output`).

        Parameters
        ----------
        n_star : array (3,), optional
            A fixed orientation target (see :meth:`orientation_terms`).
        was_active : bool
            The orientation law's mode at the previous sample (for variants with memory).

        Returns
        -------
        ControlOutput
        """
        # one kinematics pass at (θ, θ̇, φ): p, J, h1 and the gripper's n for both laws
        f = self._dynamics.frames(theta, dtheta, phi)
        Q, dd, J, f, cond = self.torques(t, theta, dtheta, period, f)
        dphi, D, active = self.gripper_rates(t, theta, dtheta, phi, J, f, n_star, was_active)
        out = ControlOutput(Q, dd, dphi, D, active, cond, J, f.p, self.target.jet(t)[0])
        for change in self.changes:
            out = change.output(self, out, t, theta, dtheta, phi, n_star, period, was_active)
        return out

    def sampled(self, period) -> "SampledLaw":
        """The law as the sampled loop of :func:`robot.simulate.simulate` calls it, once per
        sample, for one run of sampling period ``period``: a change's own sampled law
        where one gives it (:meth:`Change.sampled`); the paper's law on the LLVM backend as
        one compiled call per sample (:mod:`robot.compiled_law`, unless
        ``ZH_LAW=reference``); else through :meth:`__call__`.

        Parameters
        ----------
        period : float
            The sampling period T (s).

        Returns
        -------
        SampledLaw
        """
        for change in self.changes:
            law = change.sampled(self, period)
            if law is not None:
                return law
        if compiles_its_law(self):
            return CompiledSampledLaw(self, period)
        return SampledLaw(self, period)


#: the law's implementations in a sampled run: "compiled" (:mod:`robot.compiled_law`, where
#: the controller is the paper's on the LLVM backend) or "reference" (numpy, robot.law);
#: ``ZH_LAW`` chooses, "compiled" by default
LAWS = ("compiled", "reference")


def law_choice() -> str:
    """The environment's ``ZH_LAW``, else "compiled"; checked against :data:`LAWS`.

    Returns
    -------
    str
    """
    law = os.environ.get("ZH_LAW") or LAWS[0]
    if law not in LAWS:
        raise ValueError(f"ZH_LAW must be one of {LAWS}, got {law!r}")
    return law


def compiles_its_law(controller) -> bool:
    """Whether a sampled run of ``controller`` computes the law by one compiled call: the
    paper's controller itself (not a subclass, not a wrapper) on the LLVM backend,
    ``ZH_LAW`` not "reference", and no change among its parts that the compiled call cannot
    honour (another θ̈, another sample's output, another sampled law). It honours the
    changes of what (4.4) tracks (:meth:`Change.reference`), of the dead zone's level and
    rate (:meth:`Change.dead_zone_level`, :meth:`Change.dead_zone_rate`), and
    ``null_damping``: the remedies NoFeedforward, MidFeedforward, Hysteresis, DriftDeadZone
    and NullSpaceDamping of :mod:`robot.studies.variants` compile too.

    Parameters
    ----------
    controller : VelocityAccelerationController

    Returns
    -------
    bool
    """
    from .backends import GeneratedDynamics
    dyn = controller.dynamics
    if type(controller) is not VelocityAccelerationController or not (
            law_choice() == "compiled" and isinstance(dyn, GeneratedDynamics)
            and dyn.name == "llvm"):
        return False
    return not {"commanded_acceleration", "__call__", "sampled"} & set(
        _changed_rules(controller.changes))


class CompiledSampledLaw(SampledLaw):
    """:class:`SampledLaw` of the paper's controller with (4.4) and (4.9) computed by one
    compiled call (:func:`robot.compiled_law.compiled_law`); the singularity tests, cond J
    and the dead zone's test stay here, in the order and with the messages of the
    reference."""

    def __init__(self, controller, period):
        from .compiled_law import compiled_law
        super().__init__(controller, period)
        self.code = compiled_law(controller.dynamics.model)
        self.gains = np.array([controller.lam1, controller.mu1, controller.lam2,
                               controller.null_damping])
        # the paper's reference is the target's jet itself: one call of it a sample
        self.own_reference = "reference" in _changed_rules(controller.changes)

    def __call__(self, k, t, theta, dtheta, phi):
        c = self.controller
        jet = c.target.jet(t)
        ps, dps = jet[0], jet[1]
        Q, dd, J, p, JJt, b, drift, D, gain2, dist2 = self.code(
            theta, phi, dtheta, c.reference(t, self.period) if self.own_reference else jet,
            (ps, dps), self.gains)
        cond = c._checked_cond(t, theta, conditioning(J, JJt))
        c._check_distance(t, math.sqrt(dist2))
        # (4.9) as robot.law.gripper_law writes it, on the compiled b, Ḋ₀ and ‖b‖²
        active = not D < c.dead_zone_level(self.was_active)
        rate = -c.lam2 * D if active else c.dead_zone_rate
        if rate is None:
            dphi = np.zeros(c.model.gripper_dof)
        elif not gain2 > MIN_GAIN**2:
            raise c._gripper_singularity(t, phi, math.sqrt(max(gain2, 0.0)), D)
        else:
            dphi = b * ((drift - rate) / gain2)
        self.was_active = active
        return ControlOutput(Q, dd, dphi, float(D), active, cond, J, p, ps)


#: the method of a :class:`Change`, and the controller's rule it changes
_CHANGE_RULES = {"reference": "reference", "acceleration": "commanded_acceleration",
                 "dead_zone_level": "dead_zone_level", "dead_zone_rate": "dead_zone_rate",
                 "output": "__call__", "sampled": "sampled"}


def _changed_rules(changes) -> list:
    """The controller's rules that ``changes`` replace (by the methods they define)."""
    return [rule for change in changes for hook, rule in _CHANGE_RULES.items()
            if getattr(type(change), hook) is not getattr(Change, hook)]


def papers_rules(controller) -> tuple:
    """The rules of :class:`VelocityAccelerationController` that ``controller`` changes
    among those that fix (4.4) and (4.9) with its dead zone, by its :class:`Change` parts:
    () for the paper's law. A run that needs the paper's own rule (the continuous sliding
    mode, the python-control systems) refuses a controller by what this returns.

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper

    Returns
    -------
    tuple of str
        The names of the changed rules; a wrapper, or a subclass of the controller (another
        law, whatever it overrides), counts as changing ``sampled``.
    """
    if isinstance(controller, ControllerWrapper) or (
            type(controller) is not VelocityAccelerationController):
        return ("sampled",)
    return tuple(dict.fromkeys(_changed_rules(controller.changes)))
