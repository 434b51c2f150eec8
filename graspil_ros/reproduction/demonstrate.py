"""Scripted demonstrations recorded in the simulator, as the teleoperation would record them.

A scripted operator (in place of the human with glove and tracker) commands, by PD position
control only (the paper's demonstration phase), a reach-grasp-lift-hold of the sphere: the
palm approaches a pre-grasp pose, thumb and index close to a pinch posture *beyond* the
sphere surface (as a glove does: the human fingers go into the virtual object, the haptic
rendering pushes back), the palm lifts and holds. What is recorded is what the simulator
measured, at 100 Hz: the actual angles of the 5 GRASP_ACTUATORS, the internal tension,
the two normal forces and the palm pose - the learned vector of
:mod:`graspil_ros.demos.vector` in every mode. Demonstrations vary in speed (+-15 %),
squeeze (0.12-0.14 rad beyond the pinch), lift height (7.5-8.5 cm) and palm placement
(1 mm sd), stated assumptions of how one person repeats a pinch, never adjusted to an
outcome; the recorded angles are the operator's commanded ones (``learned_vector``).

The pinch posture for a sphere is found by least squares on the hand's forward kinematics
(:func:`pinch_posture`): fingertips on opposite sides of the sphere's horizontal
equator, palm facing down.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from graspil_ros.demos.vector import dimensions
from graspil_ros.hand.layout import ACTUATORS, FINGERS, GRASP_ACTUATORS, GRASP_FINGERS
from graspil_ros.reproduction.controller import ControllerParams, GraspController, REST_POSTURE
from graspil_ros.reproduction.runner import hand_state
from graspil_ros.reproduction.skill import SkillTrajectory
from graspil_ros.sim.world import ObjectParams, PALM_DOWN, SimulationDivergedError, World

#: The demonstrated sphere: the paper's 4.0 cm, 0.40 kg; fingertip friction 1.0, the one
#: value of every sphere (FRICTION in experiments/_common.py says why).
DEMO_OBJECT = ObjectParams(radius=0.04, mass=0.40, friction=1.0)

#: Opening (rad) of the grasp actuators before the fingers close.
OPENING = np.array([-0.15, -0.1, -0.45, -0.45, -0.35])
_IDX = [ACTUATORS.index(a) for a in GRASP_ACTUATORS]


def pinch_posture(kin, radius, gap=0.0, height=0.005, orientation=PALM_DOWN):
    """Palm position (3,) and GRASP_ACTUATORS angles (5,) of a pinch of a resting sphere.

    The fingertip centres end ``gap`` (m) outside the contact sphere of radius
    ``radius + fingertip_radius`` (negative = penetrating), on a horizontal line through
    ``(0, 0, radius + height)``, a little above the centre ``(0, 0, radius)``: fingers that
    close on the upper half press the sphere onto the ground instead of squeezing it
    away sideways.
    """
    R = Rotation.from_quat(orientation).as_matrix()
    rest = np.zeros(len(ACTUATORS))
    for name, v in REST_POSTURE.items():
        rest[ACTUATORS.index(name)] = v
    rho = radius + kin.fingertip_radius + gap
    centre = np.array([0.0, 0.0, radius + height])
    f = [FINGERS.index(g) for g in GRASP_FINGERS]

    def tips(x):
        a = rest.copy()
        a[_IDX] = x[3:]
        return kin.fingertips(kin.coupled(a), x[:3], R)[f]

    def residual(x):
        th, ix = tips(x)
        d = ix - th
        return np.concatenate([(0.5 * (th + ix) - centre) * 10.0,
                               [np.linalg.norm(d) - 2 * rho, 3.0 * d[2]],
                               0.01 * (x[3:] - 0.5)])

    lo = [-0.4, -0.4, 0.0] + [kin.joints[kin_row(kin, a)].lower for a in GRASP_ACTUATORS]
    hi = [0.4, 0.4, 0.5] + [kin.joints[kin_row(kin, a)].upper for a in GRASP_ACTUATORS]
    x0 = np.array([-0.14, 0.06, radius + 0.05, 0.3, 0.0, 0.45, 0.3, 0.3])
    sol = least_squares(residual, np.clip(x0, lo, hi), bounds=(lo, hi))
    return sol.x[:3], sol.x[3:]


def kin_row(kin, actuator):
    """Row in JOINTS of an actuator's master joint."""
    from graspil_ros.hand.layout import JOINTS, MASTER_JOINT
    return JOINTS.index(MASTER_JOINT[actuator])


def _minjerk(s):
    s = np.clip(s, 0.0, 1.0)
    return s ** 3 * (10.0 - 15.0 * s + 6.0 * s * s)


@dataclass
class Operator:
    """One scripted demonstration: phase durations (s), squeeze (rad), placement (m)."""

    reach: float = 1.2
    grasp: float = 1.0
    lift: float = 1.0
    hold: float = 0.8
    squeeze: float = 0.13       # rad beyond the pinch posture, on each flexion joint
    lift_height: float = 0.08
    approach: tuple = (-0.03, 0.0, 0.06)   # start offset of the palm from its grasp pose
    offset: tuple = (0.0, 0.0, 0.0)        # palm placement error
    height: float = 0.005                  # m, pinch line above the sphere's centre

    @classmethod
    def random(cls, rng):
        """Return a varied operator drawn from ``rng``."""
        speed = rng.uniform(0.85, 1.15)
        return cls(reach=1.2 / speed * rng.uniform(0.9, 1.1),
                   grasp=1.0 / speed * rng.uniform(0.9, 1.1),
                   lift=1.0 / speed * rng.uniform(0.9, 1.1), hold=0.8,
                   squeeze=float(rng.uniform(0.12, 0.14)),
                   lift_height=float(rng.uniform(0.075, 0.085)),
                   offset=tuple(rng.normal(0.0, 0.001, 3)))

    @classmethod
    def quick(cls, rng, scale=0.6):
        """Return a varied operator whose phases are ``scale`` times as long (tests)."""
        op = cls.random(rng)
        op.reach, op.grasp, op.lift = op.reach * scale, op.grasp * scale, op.lift * scale
        op.hold = op.hold * scale
        return op

    @property
    def duration(self):
        """Demonstration length, s."""
        return self.reach + self.grasp + self.lift + self.hold

    def targets(self, kin, radius, rate=200.0):
        """Return the operator's commanded trajectory (a kinematic-mode SkillTrajectory)."""
        palm, pinch = pinch_posture(kin, radius, height=self.height)
        palm = palm + np.asarray(self.offset)
        t = np.arange(0.0, self.duration + 0.5 / rate, 1.0 / rate)
        reach = _minjerk(t / self.reach)
        grasp = _minjerk((t - self.reach) / self.grasp)
        lift = _minjerk((t - self.reach - self.grasp) / self.lift)
        closed = pinch + self.squeeze * np.array([0.3, 0.3, 1.0, 1.0, 1.0])
        a = (pinch + OPENING)[None, :] + grasp[:, None] * (closed - pinch - OPENING)[None, :]
        start = palm + np.asarray(self.approach)
        pos = start[None, :] + reach[:, None] * (palm - start)[None, :]
        pos[:, 2] += self.lift_height * lift
        quat = np.tile(PALM_DOWN, (len(t), 1))
        names = dimensions('kinematic')[0]
        return SkillTrajectory(t, np.column_stack([a, pos, quat]), names)


#: The demonstration's position control: the hand's one servo (control/servo.py), as in
#: teleoperation and in every reproduction.
DEMO_GAINS = ControllerParams()


def demonstrate(operator, obj=None, world=None, rate=100.0, gains=None):
    """Run one scripted demonstration; return a dict of recorded arrays.

    Keys: ``t`` (T,), ``joints`` (T, 5) GRASP_ACTUATORS angles, ``sigma`` (T,),
    ``forces`` (T, 2) thumb/index normal forces, ``palm_position`` (T, 3),
    ``palm_orientation`` (T, 4), ``object_position`` (T, 3); ``diverged`` (reason or '').
    """
    obj = obj or DEMO_OBJECT
    own = world is None
    world = world or World(obj)
    if not own:
        world.set_object(obj)
    try:
        traj = operator.targets(world.kin, obj.radius)
        ctl = GraspController(traj, world.kin, 'position', gains or DEMO_GAINS)
        a0, p0, q0 = ctl.start_posture()
        world.reset(palm_position=tuple(p0), palm_orientation=tuple(q0), q_act=a0)
        every = max(int(round(1.0 / (rate * world.dt))), 1)
        rec = {k: [] for k in ('t', 'joints', 'commanded', 'sigma', 'forces', 'palm_position',
                               'palm_orientation', 'object_position')}
        diverged = ''
        n = int(round(traj.duration / world.dt))
        for k in range(n):
            state = hand_state(world)
            cmd = ctl.step(world.time, world.dt, state)
            if k % every == 0:
                cs = world.contacts()
                rec['t'].append(world.time)
                rec['joints'].append(world.actuator_positions()[_IDX])
                rec['sigma'].append(state.sigma)
                rec['forces'].append([cs[FINGERS.index(f)].normal_force
                                      for f in GRASP_FINGERS])
                rec['palm_position'].append(state.palm_position)
                rec['palm_orientation'].append(state.palm_orientation)
                rec['object_position'].append(world.object_pose()[0])
                rec['commanded'].append(cmd.a_desired[_IDX])
            world.set_palm_target(tuple(cmd.palm_position), tuple(cmd.palm_orientation))
            try:
                world.step(cmd.u.tolist())
            except SimulationDivergedError as error:
                diverged = error.reason
                break
        out = {k: np.asarray(v, float) for k, v in rec.items()}
        out['diverged'] = diverged
        return out
    finally:
        if own:
            world.close()


def learned_vector(record, mode, angles='commanded'):
    """Return the ``(T, 1 + D)`` learning array of ``mode`` of a :func:`demonstrate` record.

    ``angles='commanded'`` learns the operator's finger angles (what hand_mapper sends on
    ``/hand_sim/joint_targets``: the human's fingers, which go into the virtual sphere);
    ``'measured'`` learns the simulator's actual angles (``/hand_sim/joint_states``), which
    stop at the surface.
    """
    if angles not in ('commanded', 'measured'):
        raise ValueError(f"angles must be 'commanded' or 'measured', not {angles!r}")
    joints = record['commanded'] if angles == 'commanded' else record['joints']
    cols = [record['t'] - record['t'][0], joints]
    if mode == 'tension':
        cols.append(record['sigma'][:, None])
    elif mode == 'fingertip_forces':
        cols.append(record['forces'])
    elif mode != 'kinematic':
        raise ValueError(f'unknown mode {mode!r}')
    q = record['palm_orientation'].copy()
    q *= np.sign(q[:, :1] + 1e-12)           # one hemisphere: continuous quaternions
    cols += [record['palm_position'], q]
    out = np.column_stack([c if c.ndim > 1 else c[:, None] for c in cols])
    assert out.shape[1] == 1 + len(dimensions(mode)[0])
    return out


def succeeded(record, lift=0.02):
    """Return True if a demonstration lifted the sphere and held it squeezed at the end."""
    z = record['object_position'][:, 2]
    return (not record['diverged'] and z[-1] - z[0] >= lift
            and float(np.mean(record['sigma'][-10:])) > 0.5)


def demonstrations(n=4, seed=0, obj=None, progress=None, max_tries=3, scale=1.0):
    """Record ``n`` successful varied demonstrations on ``obj``; return their records.

    A demonstration that dropped the sphere is discarded and tried again with another
    operator (as a human demonstrator would redo it), at most ``max_tries * n`` attempts.
    ``scale`` < 1 makes every phase shorter (quick demonstrations for tests).
    """
    rng = np.random.default_rng(seed)
    obj = obj or DEMO_OBJECT
    records = []
    attempts = 0
    with World(obj) as world:
        while len(records) < n:
            attempts += 1
            if attempts > max_tries * n:
                raise RuntimeError(f'only {len(records)} of {attempts - 1} scripted '
                                   'demonstrations lifted the sphere')
            op = Operator.random(rng) if scale == 1.0 else Operator.quick(rng, scale)
            rec = demonstrate(op, obj, world)
            ok = succeeded(rec)
            if progress:
                progress(f'demonstration attempt {attempts}: {rec["t"][-1]:.2f} s, hold sigma '
                         f'{np.mean(rec["sigma"][-10:]):.2f} N, '
                         f'{"kept" if ok else "dropped the sphere, discarded"}')
            if ok:
                records.append(rec)
    return records
