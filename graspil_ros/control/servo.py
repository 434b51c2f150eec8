"""The hand's one joint servo: PD position control, equation (4), with its gain set.

The paper's hand has one position controller: equation (4) over the 20 joints with
diagonal gains, whose joint torques are summed onto the 9 motors (section V-C, the sum of
related torques is ``C^T`` with the coupling ``q = C a``). The same servo makes the
simulated hand follow the operator during teleoperation (``hand_sim`` in position mode,
the simulated demonstrations) and is the position part of every reproduction, with force
control ON and OFF (:class:`graspil_ros.reproduction.controller.GraspController`). Its
gains live here, once: :data:`SERVO_GAINS`.

How the gains were chosen (``graspil experiment servo`` reprints the study): the
reproduction controller runs in another process and sees the simulator's state exactly
one control period (1 ms) late (lock-step, docs/control.md); the phalanges weigh a few
grams, so the derivative gain is bounded by that delay: ``kd * dt / I`` must stay well
below 1 for the joint inertias ``I`` of the hand. The study runs the in-process
reproduction with the state 0, 1 and 2 periods late and keeps the stiffest gains of its
grid that are stable (no saturated limit cycle, no divergence, settled) at 2 periods, one
period of margin over the lock-step loop: kp 3.0 N m/rad, kd 0.012 N m s/rad (the rest
fingers at half the stiffness). Measured (Dec 17): K_d 0.024 and K_p 6 are unstable at
2 periods; the previous reproduction gains (1.5, 0.006) were stable but under-damped
(0.26 rad overshoot of a 0.4 rad step in free motion, against 0.2 here). The choice looks
only at stability of the servo, never at which Table II cells succeed.
"""

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from graspil_ros.control.pd import PDController
from graspil_ros.hand.kinematics import HandKinematics
from graspil_ros.hand.layout import ACTUATORS, GraspType, JOINTS, PINCH

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.hand.kinematics import HandKinematics


@dataclass(frozen=True)
class ServoGains:
    """Diagonal gains of equation (4), per joint group (SI).

    ``kp``/``kd`` act on the joints of the grasp's fingers (those its actuators move: thumb
    and index for the pinch), ``kp_rest``/``kd_rest`` on the joints of the other fingers.
    """

    kp: float = 3.0          # N m/rad
    kd: float = 0.012        # N m s/rad
    kp_rest: float = 1.5     # N m/rad
    kd_rest: float = 0.012   # N m s/rad

    def check(self) -> None:
        """Raise ValueError naming the gain to change if one is negative or not finite."""
        for name in ('kp', 'kd', 'kp_rest', 'kd_rest'):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f'servo gain {name} must be finite and >= 0, got {value}')

    def check_stable(self, inertia: float, dt: float = 1e-3) -> None:
        """Raise ValueError unless both gain pairs are stable at the physics step ``dt`` (s).

        The PD of one joint of inertia ``inertia`` (kg m^2; at least the hand's armature)
        integrated by the simulator's semi-implicit Euler step is stable while
        ``kp dt^2 + 2 kd dt < 4 I``; a pair above :data:`STABLE_SHARE` of that bound is
        refused (beyond it the fingers chatter between their torque limits: measured,
        ``test/test_ranges.py``).
        """
        limit = 4.0 * inertia * STABLE_SHARE
        for kp, kd, which in ((self.kp, self.kd, 'kp/kd'),
                              (self.kp_rest, self.kd_rest, 'kp_rest/kd_rest')):
            load = kp * dt * dt + 2.0 * kd * dt
            if load > limit:
                raise ValueError(
                    f'servo gains {which} = {kp:g}/{kd:g} are too stiff for the fingers at a '
                    f'{dt * 1e3:g} ms step: kp dt^2 + 2 kd dt = {load:.3g} must be <= '
                    f'{limit:.3g} ({STABLE_SHARE:.0%} of the stability bound 4 I, I = '
                    f'{inertia:g} kg m^2); lower kp or kd')


#: Declared ranges of each servo gain (hand_sim's ``servo.*``, the controller's ``kp`` ...
#: ``kd_rest``): name -> (low, high, unit). Each end is stable with the other gain of its
#: pair at its default; a pair must also pass :meth:`ServoGains.check_stable`.
SERVO_RANGES = {
    'kp': (0.0, 60.0, 'N m/rad'),
    'kd': (0.0, 0.04, 'N m s/rad'),
    'kp_rest': (0.0, 60.0, 'N m/rad'),
    'kd_rest': (0.0, 0.04, 'N m s/rad'),
}

#: Share of the discrete PD's stability bound (``4 I``) a gain pair may use.
STABLE_SHARE = 0.75


#: The hand's servo gains: teleoperation, simulated demonstrations and reproduction.
SERVO_GAINS = ServoGains()


def grasp_joint_mask(coupling: np.ndarray, grasp: GraspType = PINCH) -> np.ndarray:
    """Boolean (20,) mask of the joints of ``grasp``'s fingers (moved by its actuators)."""
    C = np.asarray(coupling, float)
    moved = [ACTUATORS.index(a) for a in grasp.actuators]
    mask = np.abs(C[:, moved]).sum(axis=1) > 0
    return mask | np.array([j.startswith(tuple(grasp.fingers)) for j in JOINTS])


def joint_gains(coupling: np.ndarray, gains: ServoGains = SERVO_GAINS,
                grasp: GraspType = PINCH) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint ``(kp (20,), kd (20,))`` of ``gains`` for the hand with ``coupling``.

    ``kp``/``kd`` on the joints of ``grasp``'s fingers, the rest gains elsewhere.
    """
    mask = grasp_joint_mask(coupling, grasp)
    return (np.where(mask, gains.kp, gains.kp_rest), np.where(mask, gains.kd, gains.kd_rest))


def joint_limits(kin: 'HandKinematics') -> tuple:
    """``(lower (20,), upper (20,))`` joint limits of a HandKinematics, rad."""
    return (np.array([j.lower for j in kin.joints], float),
            np.array([j.upper for j in kin.joints], float))


class HandServo:
    """Equation (4) over the 20 joints for actuator targets, summed onto the 9 motors.

    ``torques(a_d, da_d, q, qd)``: ``C^T [K_p (q_d - q) + K_d (C da_d - qd)]`` with
    ``q_d = C a_d`` inside the joint limits (a target beyond a joint's range would press
    that joint into its stop against the coupling), ``a_d``/``da_d`` (9,) actuator targets
    (rad, rad/s), ``q``/``qd`` (20,) joint positions and velocities; returns (9,) motor
    torques, N m (not saturated: the caller applies the motor limits, equation (6)).
    Evaluated by the compiled :func:`graspil_ros.control.kernels.servo_torques`, the servo
    of the reproduction controller's period (one implementation).
    """

    def __init__(self, coupling: np.ndarray, gains: ServoGains = SERVO_GAINS,
                 limits: tuple | None = None, grasp: GraspType = PINCH) -> None:
        gains.check()
        self.gains = gains
        self.grasp = grasp
        self.C = np.ascontiguousarray(coupling, float)
        self.pd = PDController(*joint_gains(self.C, gains, grasp))   # its per-joint gains
        from graspil_ros.control.kernels import servo_torques  # numba: loaded by who runs it
        self._servo = servo_torques
        n = self.C.shape[0]
        self.lower, self.upper = ((np.full(n, -np.inf), np.full(n, np.inf)) if limits is None
                                  else (np.asarray(limits[0], float),
                                        np.asarray(limits[1], float)))

    @classmethod
    def for_hand(cls, kin: 'HandKinematics', gains: ServoGains = SERVO_GAINS,
                 grasp: GraspType = PINCH) -> 'HandServo':
        """Return the servo of a HandKinematics: its coupling and joint limits.

        ``grasp``: whose fingers get ``kp``/``kd`` (the pinch's thumb and index by default).
        """
        return cls(kin.coupling, gains, joint_limits(kin), grasp)

    def within_limits(self, q: ArrayLike) -> np.ndarray:
        """Joint angles ``q`` (20,) clipped to the joint limits, rad."""
        return np.clip(q, self.lower, self.upper)

    def joint_targets(self, a_d: ArrayLike) -> np.ndarray:
        """``q_d = C a_d`` (20,) inside the joint limits, rad."""
        return self.within_limits(self.C @ np.asarray(a_d, float))

    def motor_torques(self, q_d: ArrayLike, qd_d: ArrayLike, q: ArrayLike,
                      qd: ArrayLike) -> np.ndarray:
        """Motor torques (9,) ``C^T tau_p*`` of equation (4) for joint targets, N m.

        ``q_d``, ``qd_d``, ``q``, ``qd`` (20,), rad and rad/s. One compiled call
        (:func:`graspil_ros.control.kernels.servo_torques`, the servo the controller's
        period evaluates too); a new array.
        """
        out = np.empty(self.C.shape[1])
        self._servo(self.pd.kp, self.pd.kd, np.asarray(q_d, float), np.asarray(qd_d, float),
                    np.asarray(q, float), np.asarray(qd, float), self.C, out)
        return out

    def torques(self, a_d: ArrayLike, da_d: ArrayLike, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Motor torques (9,) of equation (4) for actuator targets; see the class doc."""
        return self.motor_torques(self.joint_targets(a_d), self.C @ np.asarray(da_d, float), q,
                                  qd)
