"""The world's per-step code, compiled: the contacts of one step, and the controllers' reads.

:func:`render_contacts` is the part of :meth:`graspil_ros.sim.world.World.step` between
reading the finger joints and handing torques to PyBullet, run as one numba call on the
world's state arrays (a 1 kHz loop of a few hundred float operations, where interpreted
Python cost ~2x the PyBullet calls around it):

1. for each fingertip that touches the sphere, or may have reached it since it was last
   looked at, the finger's kinematics (:func:`graspil_ros.hand.chain.chain_fk`, cached per
   step in ``fk``/``fk_at`` for the controllers' Jacobians) and its god-object proxy
   (:func:`graspil_ros.sim.haptics.render_proxy`); a far fingertip is looked at again
   only when it could have closed the gap (its joints at the drives' speed limits, the
   palm and the sphere moving as now; the world's ``_tip_bounds``);
2. the rendered force on a touching fingertip as joint torques ``J^T f`` of its body (exact
   for a fixed-base chain), and its reaction with its moment on the sphere;
3. the sphere-ground spring-damper (:func:`graspil_ros.sim.haptics.ground_force`);
4. the sphere's integration (:func:`graspil_ros.sim.sphere.sphere_step`).

:func:`speed_limited` marks the motors a step's command could drive past their speed limit
(the step then hands them to a velocity motor). The reads a controller makes every step
work on the same arrays: :func:`read_masters` (the 9 actuated joints, their limits and
speeds), :func:`finger_jacobian_transpose` (``J^T f``
of one fingertip) and :func:`pair_link` (the thumb-index tension and its direction). The
arrays and their layouts are the world's (``World._build_scene``); ``obj`` is
``O_*``-indexed.

The world keeps those arrays as views of two buffers (:class:`StepBuffers`) and calls the
``*_packed`` entry points, which take the two buffers instead of up to 21 arrays (numba
checks every argument of a call): :func:`prestep_packed` is the whole compiled part of a
step before the engine calls (the speed limit's marks, the contacts and the sphere, what
each finger body hands to the engine), :func:`masters_packed`, :func:`kinematics_packed`,
:func:`jacobian_transpose_packed` and :func:`jacobians_transpose_packed` the reads.
"""

import math

from numba import njit
import numpy as np

from graspil_ros.control.kernels import (
    control_period_packed,
    f1,
    f2,
    f3,
    i1,
    i2,
    P_CF,
    P_E,
    P_FI,
    P_PALM,
    P_Q,
    P_QD,
    Packed,
    pi_forces,
)
from graspil_ros.grasp import virtual_linkage_floats
from graspil_ros.hand.chain import chain_fk, FK_COLS, FK_TIP, PALM_VEL, PALM_W
from graspil_ros.sim.haptics import (
    ground_force,
    MAX_PENETRATION,
    P_FORCE,
    P_IN_CONTACT,
    P_PENETRATION,
    P_POINT,
    P_PROXY,
    release,
    render_proxy,
)
from graspil_ros.sim.sphere import B_POS, B_VEL, sphere_step

_virtual_linkage = njit(cache=True)(virtual_linkage_floats)

# the object row: sphere and fingertip constants
O_RADIUS, O_R_TIP, O_MU, O_C_S, O_D_S, O_MASS, O_INERTIA, O_GRAVITY, O_MAX_SPEED = range(9)
OBJ_WIDTH = 9
#: render_contacts' codes besides a finger index (a fingertip too deep in the sphere)
OK, TOO_FAST, FELL_THROUGH = -1, -2, -3


@njit(cache=True)
def finger_kinematics(specs: np.ndarray, f: int, Q: np.ndarray, QD: np.ndarray, palm: np.ndarray,
                      fk: np.ndarray, fk_at: np.ndarray, steps: int) -> None:
    """Finger ``f``'s kinematics row ``fk[f]`` at step ``steps`` (computed once per step)."""
    if fk_at[f] != steps:
        chain_fk(specs[f], palm, Q[f], QD[f], fk[f])
        fk_at[f] = steps


@njit(cache=True)
def render_contacts(specs: np.ndarray, Q: np.ndarray, QD: np.ndarray, palm: np.ndarray,
                    fk: np.ndarray, fk_at: np.ndarray, tips: np.ndarray, tips_at: np.ndarray,
                    next_check: np.ndarray, proxies: np.ndarray, ball: np.ndarray, obj: np.ndarray,
                    cp: np.ndarray, steps: int, dt: float, finger_body: np.ndarray,
                    finger_cols: np.ndarray, ext: np.ndarray, touched: np.ndarray,
                    ground: np.ndarray, tip_bounds: np.ndarray) -> int:
    """Render every contact of one step and integrate the sphere; return a code.

    ``Q``/``QD`` (5, 4): current joint states per finger; ``tip_bounds`` (5, 2): per
    finger the fastest its fingertip moves relative to the palm under the drives' speed
    limits (m/s) and its farthest reach from the palm origin (m), which bound how soon a
    far fingertip can reach the sphere; ``ext`` (bodies, links): written
    with each touched body's ``J^T f`` joint torques, ``touched`` (bodies,) which bodies
    got any; ``ground`` (3,): the ground's force on the sphere. The code is ``OK``, a
    finger index (its fingertip is deeper than ``max_penetration``; nothing integrated),
    ``TOO_FAST`` or ``FELL_THROUGH`` (the sphere after the integration).
    """
    radius, r_tip, mu = obj[O_RADIUS], obj[O_R_TIP], obj[O_MU]
    rho = radius + r_tip
    cx, cy, cz = ball[B_POS], ball[B_POS + 1], ball[B_POS + 2]
    ext[:] = 0.0
    touched[:] = False
    fx = fy = fz = tx = ty = tz = 0.0
    # how fast a fingertip can close a gap: its joints at their speed limits, plus the
    # palm's motion and the sphere's
    vx, vy, vz = ball[B_VEL], ball[B_VEL + 1], ball[B_VEL + 2]
    moving = math.sqrt(vx * vx + vy * vy + vz * vz)
    vx, vy, vz = palm[PALM_VEL], palm[PALM_VEL + 1], palm[PALM_VEL + 2]
    moving += math.sqrt(vx * vx + vy * vy + vz * vz)
    vx, vy, vz = palm[PALM_W], palm[PALM_W + 1], palm[PALM_W + 2]
    turning = math.sqrt(vx * vx + vy * vy + vz * vz)
    for f in range(len(proxies)):
        s = proxies[f]
        in_contact = s[P_IN_CONTACT] != 0.0
        if not in_contact and steps < next_check[f]:
            continue
        finger_kinematics(specs, f, Q, QD, palm, fk, fk_at, steps)
        k = fk[f]
        px, py, pz = k[0], k[1], k[2]
        tips[f, 0], tips[f, 1], tips[f, 2] = px, py, pz
        tips_at[f] = steps
        if not in_contact:
            dx, dy, dz = px - cx, py - cy, pz - cz
            gap = math.sqrt(dx * dx + dy * dy + dz * dz) - rho
            if gap > 0.0:
                # far away: look again when it could have closed the gap
                closing = tip_bounds[f, 0] + moving + turning * tip_bounds[f, 1]
                next_check[f] = steps + min(int(gap / (closing * dt)), 50)
                if s[P_PENETRATION] != 0.0 or s[P_FORCE] != 0.0:
                    release(s, px, py, pz)
                s[P_PROXY], s[P_PROXY + 1], s[P_PROXY + 2] = px, py, pz
                continue
        if render_proxy(s, px, py, pz, k[3], k[4], k[5], ball, radius, r_tip, mu, cp):
            if s[P_PENETRATION] > cp[MAX_PENETRATION]:
                return f
            f0, f1, f2 = s[P_FORCE], s[P_FORCE + 1], s[P_FORCE + 2]
            bi = finger_body[f]
            touched[bi] = True
            # the force on the fingertip as joint torques J^T f (a fixed-base chain)
            for j in range(4):
                col = finger_cols[f, j]
                if col >= 0:
                    c = FK_COLS + 3 * j
                    ext[bi, col] += k[c] * f0 + k[c + 1] * f1 + k[c + 2] * f2
            rx, ry, rz = s[P_POINT] - cx, s[P_POINT + 1] - cy, s[P_POINT + 2] - cz
            fx -= f0
            fy -= f1
            fz -= f2
            tx -= ry * f2 - rz * f1
            ty -= rz * f0 - rx * f2
            tz -= rx * f1 - ry * f0
        else:
            next_check[f] = steps + 1
    gx, gy, gz, touching = ground_force(ball, radius, obj[O_C_S], obj[O_D_S], cp)
    ground[0], ground[1], ground[2] = gx, gy, gz
    if touching:
        fx += gx
        fy += gy
        fz += gz
        # the tangential ground force acts at (0, 0, -R) from the centre
        tx += radius * gy
        ty -= radius * gx
    sphere_step(ball, fx, fy, fz, tx, ty, tz, dt, obj[O_MASS], obj[O_INERTIA], obj[O_GRAVITY])
    vx, vy, vz = ball[B_VEL], ball[B_VEL + 1], ball[B_VEL + 2]
    if not vx * vx + vy * vy + vz * vz <= obj[O_MAX_SPEED] ** 2:
        return TOO_FAST
    if ball[B_POS + 2] < -radius:
        return FELL_THROUGH
    return OK


@njit(cache=True)
def finger_jacobian_transpose(specs: np.ndarray, f: int, Q: np.ndarray, QD: np.ndarray,
                              palm: np.ndarray, fk: np.ndarray, fk_at: np.ndarray, steps: int,
                              coupling: np.ndarray, fx: float, fy: float, fz: float) -> np.ndarray:
    """Actuator torques (9,) ``J_act^T f`` of a force at finger ``f``'s tip, at ``steps``.

    The finger's kinematics as :func:`finger_kinematics`; ``coupling`` (5, 4, 9): the rows
    of the 20 x 9 joint coupling per finger.
    """
    finger_kinematics(specs, f, Q, QD, palm, fk, fk_at, steps)
    c = coupling[f]
    out = np.zeros(c.shape[1])
    for k in range(4):
        j = FK_COLS + 3 * k
        t = fk[f, j] * fx + fk[f, j + 1] * fy + fk[f, j + 2] * fz
        for col in range(c.shape[1]):
            r = c[k, col]
            if r != 0.0:
                out[col] += r * t
    return out


@njit(cache=True)
def pair_link(proxies: np.ndarray, a: int, b: int) -> tuple[float, float, float, float]:
    """Return the virtual link of fingers ``a`` and ``b``: ``(sigma, ex, ey, ez)``.

    sigma (N) and the unit vector e12 from a's contact to b's by the virtual linkage (the
    forces on the object are the negated fingertip forces); all 0 unless both touch.
    """
    s, t = proxies[a], proxies[b]
    if s[P_IN_CONTACT] == 0.0 or t[P_IN_CONTACT] == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    sigma, e = _virtual_linkage((s[P_POINT], s[P_POINT + 1], s[P_POINT + 2]),
                                (t[P_POINT], t[P_POINT + 1], t[P_POINT + 2]),
                                (-s[P_FORCE], -s[P_FORCE + 1], -s[P_FORCE + 2]),
                                (-t[P_FORCE], -t[P_FORCE + 1], -t[P_FORCE + 2]))
    return sigma, e[0], e[1], e[2]


#: a velocity motor keeps driving its joint while the joint runs at least this share of
#: its speed limit (hysteresis: at the limit the prediction alone would flip every step)
SPEED_HOLD = 0.5


@njit(cache=True)
def speed_limited(QD: np.ndarray, prev: np.ndarray, where: np.ndarray, tau: np.ndarray,
                  max_speed: np.ndarray, limit_on: np.ndarray, on: np.ndarray,
                  out: np.ndarray) -> bool:
    """Mark the actuators whose command would drive their joint past its speed limit.

    ``QD`` (5, 4): joint velocities per finger now; ``prev`` (9,): each master's velocity
    at the previous step (updated here); ``where`` (9, 2): (finger, joint) of each master;
    ``tau`` (9,): the step's torques, N m; ``max_speed`` (9,) rad/s; ``limit_on`` (9,):
    nonzero where a joint-limit motor holds the joint (not speed-limited then); ``on``
    (9,): nonzero where a velocity motor drove the joint in the last step.

    The next speed is predicted as what the last step did, done again (``2 w - w_prev``):
    an actuator is marked ``out[k] = +1 / -1`` (its torque's sign) when that or its speed
    now reaches ``max_speed``, or while its motor drives it and it runs faster than
    ``SPEED_HOLD * max_speed``; else 0. A torque jump the prediction misses is caught at
    the next step (one step at full torque adds at most 13-33 rad/s). Return whether any
    actuator is marked.
    """
    marked = False
    for k in range(where.shape[0]):
        w = QD[where[k, 0], where[k, 1]]
        t = tau[k]
        s = 0
        if t != 0.0 and limit_on[k] == 0:
            top = max_speed[k]
            ahead = 2.0 * w - prev[k]
            if (abs(ahead) >= top or abs(w) >= top
                    or (on[k] != 0 and abs(w) >= SPEED_HOLD * top)):
                s = 1 if t > 0.0 else -1
                marked = True
        out[k] = s
        prev[k] = w
    return marked


@njit(cache=True)
def read_masters(Q: np.ndarray, QD: np.ndarray, where: np.ndarray, lower: np.ndarray,
                 upper: np.ndarray, max_speed: float, qa: np.ndarray,
                 qda: np.ndarray) -> tuple[float, bool, bool]:
    """Gather the actuated (master) joints into ``qa``/``qda`` and check them.

    ``where`` (9, 2): (finger, joint) of each master in ``Q``/``QD``. Return ``(top, bad,
    beyond)``: the largest speed (rad/s), whether one is faster than ``max_speed`` or not
    finite, and whether a position lies outside ``lower``/``upper``.
    """
    top = 0.0
    bad = beyond = False
    for k in range(where.shape[0]):
        f, j = where[k, 0], where[k, 1]
        x, v = Q[f, j], QD[f, j]
        qa[k] = x
        qda[k] = v
        if not abs(v) <= max_speed:
            bad = True
        if abs(v) > top:
            top = abs(v)
        if x > upper[k] or x < lower[k]:
            beyond = True
    return top, bad, beyond


# -- the world's step state in two flat buffers ------------------------------------------
#
# A compiled call costs ~0.1-0.2 us per argument before it runs (numba checks each
# argument's type): render_contacts' 21 arrays cost ~2-5 us a step, as much as the
# rendering. The World therefore keeps its per-step arrays as views into one float buffer
# ``F`` and one int buffer ``I`` (:class:`StepBuffers`, the controller's
# :class:`~graspil_ros.control.kernels.Packed`); the ``*_packed`` entry points take the two
# buffers and find each array by the segment table at the head of ``I``.

#: the step state's segments: the World's array of each, in buffer order (floats first)
SEGMENTS = ('_specs', '_Q', '_QD', '_palm_row', '_fk_rows', '_tip_rows', '_px', '_ball_row',
            '_obj', '_cp', '_ext', '_ground', '_tip_bounds', '_tau_arr', '_qda_prev',
            '_max_speed', '_lower', '_upper', '_qa_arr', '_qda_arr', '_finger_coupling',
            '_calm_tau', '_torque_out',
            '_fk_at', '_tips_at', '_next_check', '_finger_bi_arr', '_finger_cols_arr',
            '_touched', '_master_fj', '_limit_on', '_speed_on', '_drive', '_calm_since',
            '_asleep_arr', '_body_plan', '_master_pos', '_body_act')
(S_SPECS, S_Q, S_QD, S_PALM, S_FK, S_TIPS, S_PROXIES, S_BALL, S_OBJ, S_CP, S_EXT, S_GROUND,
 S_TIP_BOUNDS, S_TAU, S_QDA_PREV, S_MAX_SPEED, S_LOWER, S_UPPER, S_QA, S_QDA, S_COUPLING,
 S_CALM, S_OUT,
 S_FK_AT, S_TIPS_AT, S_NEXT_CHECK, S_FINGER_BODY, S_FINGER_COLS, S_TOUCHED, S_MASTER_FJ,
 S_LIMIT_ON, S_SPEED_ON, S_DRIVE, S_CALM_SINCE, S_ASLEEP, S_BODY_PLAN, S_MASTER_POS,
 S_ACT) = range(len(SEGMENTS))
N_SEGMENTS = len(SEGMENTS)
N_FLOAT = S_FK_AT              # the float segments come first
#: a body's row of ``_body_plan``: its actuators ``a:b``, sleepable, links, masters
BP_A, BP_B, BP_CAN, BP_LINKS, BP_MASTERS = range(5)
#: :func:`prestep_packed`'s action flags per body (``_body_act``)
ACT_APPLY, ACT_WAKE, ACT_TORQUE, ACT_HIT = 1, 2, 4, 8


class StepBuffers(Packed):
    """The float buffer ``F`` and the int buffer ``I`` of a world's step state.

    :class:`~graspil_ros.control.kernels.Packed` with the :data:`SEGMENTS`; :meth:`view`
    gives segment ``S_*`` as a numpy view (the world keeps these as its arrays, so
    everything it writes is where the ``*_packed`` kernels read it).
    """

    def __init__(self, shapes: list) -> None:
        if len(shapes) != N_SEGMENTS:
            raise ValueError(f'expected {N_SEGMENTS} segment shapes, got {len(shapes)}')
        super().__init__(shapes, N_FLOAT)


@njit(cache=True)
def contacts_packed(fb: np.ndarray, ib: np.ndarray, steps: int, dt: float) -> int:
    """:func:`render_contacts` on the step state's buffers (see :class:`StepBuffers`)."""
    return render_contacts(f3(fb, ib, S_SPECS), f2(fb, ib, S_Q), f2(fb, ib, S_QD),
                           f1(fb, ib, S_PALM), f2(fb, ib, S_FK), i1(ib, S_FK_AT),
                           f2(fb, ib, S_TIPS), i1(ib, S_TIPS_AT), i1(ib, S_NEXT_CHECK),
                           f2(fb, ib, S_PROXIES), f1(fb, ib, S_BALL), f1(fb, ib, S_OBJ),
                           f1(fb, ib, S_CP), steps, dt, i1(ib, S_FINGER_BODY),
                           i2(ib, S_FINGER_COLS), f2(fb, ib, S_EXT), i1(ib, S_TOUCHED),
                           f1(fb, ib, S_GROUND), f2(fb, ib, S_TIP_BOUNDS))


@njit(cache=True)
def prestep_packed(fb: np.ndarray, ib: np.ndarray, steps: int, dt: float,
                   wake_torque: float) -> tuple[int, bool]:
    """Run the compiled part of a step before the engine calls; return ``(code, limited)``.

    With this step's torques in ``_tau_arr`` and the joints read: the speed limit's marks
    (:func:`speed_limited`, ``limited`` = any), the contacts and the sphere
    (:func:`render_contacts`, ``code`` as it returns; for a finger index nothing else is
    done), and per finger body what to hand to the engine (``_body_act``, ``ACT_*``
    flags): ``ACT_APPLY`` unless it sleeps on under an unchanged command; ``ACT_WAKE``
    when a contact or a changed command (by more than ``wake_torque`` on an actuator of a
    sleepable body, whose command is then noted in ``_calm_tau`` / ``_calm_since``) wakes
    it; ``ACT_HIT`` with ``_torque_out[bi, :links]`` its rendered ``J^T f`` plus its
    motors' torques, or ``ACT_TORQUE`` with ``_torque_out[bi, :masters]`` its motors'
    torques when any is nonzero (TORQUE_CONTROL lasts one step: zero needs no call). A
    motor the speed limit marked contributes 0 (a velocity motor drives it).
    """
    tau = f1(fb, ib, S_TAU)
    drive = i1(ib, S_DRIVE)
    limited = speed_limited(f2(fb, ib, S_QD), f1(fb, ib, S_QDA_PREV), i2(ib, S_MASTER_FJ),
                            tau, f1(fb, ib, S_MAX_SPEED), i1(ib, S_LIMIT_ON),
                            i1(ib, S_SPEED_ON), drive)
    code = contacts_packed(fb, ib, steps, dt)
    if code >= 0:
        return code, limited
    ext, out = f2(fb, ib, S_EXT), f2(fb, ib, S_OUT)
    calm, calm_since = f1(fb, ib, S_CALM), i1(ib, S_CALM_SINCE)
    touched, asleep, act = i1(ib, S_TOUCHED), i1(ib, S_ASLEEP), i1(ib, S_ACT)
    plan, mpos = i2(ib, S_BODY_PLAN), i1(ib, S_MASTER_POS)
    for bi in range(plan.shape[0]):
        a, b = plan[bi, BP_A], plan[bi, BP_B]
        hit = touched[bi] != 0
        flags = 0
        sleeping = asleep[bi] != 0
        if hit and sleeping:
            flags |= ACT_WAKE
            sleeping = False
        if plan[bi, BP_CAN] != 0:     # a changed command wakes it; an unchanged one is moot
            changed = False
            for k in range(a, b):
                x, y = tau[k], calm[k]
                if x - y > wake_torque or y - x > wake_torque:
                    changed = True
                    break
            if changed:
                for k in range(a, b):
                    calm[k] = tau[k]
                calm_since[bi] = steps
                if sleeping:
                    flags |= ACT_WAKE
                    sleeping = False
            elif sleeping:
                act[bi] = 0
                continue
        flags |= ACT_APPLY
        if hit:       # the rendered force's J^T f, plus the motors' torques
            for j in range(plan[bi, BP_LINKS]):
                out[bi, j] = ext[bi, j]
            for k in range(a, b):
                if drive[k] == 0:
                    out[bi, mpos[k]] += tau[k]
                else:
                    out[bi, mpos[k]] += 0.0
            flags |= ACT_HIT
        else:
            nonzero = False
            for k in range(a, b):
                v = tau[k] if drive[k] == 0 else 0.0
                out[bi, k - a] = v
                if v != 0.0:
                    nonzero = True
            if nonzero:
                flags |= ACT_TORQUE
        act[bi] = flags
    return code, limited


@njit(cache=True)
def masters_packed(fb: np.ndarray, ib: np.ndarray,
                   max_speed: float) -> tuple[float, bool, bool]:
    """:func:`read_masters` on the step state's buffers (into ``S_QA`` / ``S_QDA``)."""
    return read_masters(f2(fb, ib, S_Q), f2(fb, ib, S_QD), i2(ib, S_MASTER_FJ),
                        f1(fb, ib, S_LOWER), f1(fb, ib, S_UPPER), max_speed,
                        f1(fb, ib, S_QA), f1(fb, ib, S_QDA))


@njit(cache=True)
def kinematics_packed(fb: np.ndarray, ib: np.ndarray, f: int, steps: int) -> None:
    """:func:`finger_kinematics` of finger ``f`` on the step state's buffers."""
    finger_kinematics(f3(fb, ib, S_SPECS), f, f2(fb, ib, S_Q), f2(fb, ib, S_QD),
                      f1(fb, ib, S_PALM), f2(fb, ib, S_FK), i1(ib, S_FK_AT), steps)


@njit(cache=True)
def jacobian_transpose_packed(fb: np.ndarray, ib: np.ndarray, f: int, steps: int, fx: float,
                              fy: float, fz: float) -> np.ndarray:
    """:func:`finger_jacobian_transpose` of finger ``f`` on the step state's buffers."""
    return finger_jacobian_transpose(f3(fb, ib, S_SPECS), f, f2(fb, ib, S_Q), f2(fb, ib, S_QD),
                                     f1(fb, ib, S_PALM), f2(fb, ib, S_FK), i1(ib, S_FK_AT),
                                     steps, f3(fb, ib, S_COUPLING), fx, fy, fz)


@njit(cache=True)
def jacobians_transpose_packed(fb: np.ndarray, ib: np.ndarray, fingers: np.ndarray,
                               forces: np.ndarray, steps: int) -> np.ndarray:
    """Actuator torques (9,) ``sum_i J_act(f_i)^T F_i`` of forces (n, 3) at fingers (n,).

    Each finger's ``J^T fb`` is :func:`finger_jacobian_transpose`'s, and they are added in
    the order given, as numpy adds the separate vectors.
    """
    out = jacobian_transpose_packed(fb, ib, fingers[0], steps, forces[0, 0], forces[0, 1],
                                    forces[0, 2])
    for i in range(1, fingers.shape[0]):
        out += jacobian_transpose_packed(fb, ib, fingers[i], steps, forces[i, 0], forces[i, 1],
                                         forces[i, 2])
    return out


@njit(cache=True)
def _link_forces(out: np.ndarray, s: float, ex: float, ey: float, ez: float) -> None:
    """Write a link's two contact forces ``(+s e12, -s e12)`` into ``out`` (6,)."""
    out[0], out[1], out[2] = s * ex, s * ey, s * ez
    out[3], out[4], out[5] = -s * ex, -s * ey, -s * ez


@njit(cache=True)
def pair_state_packed(fb: np.ndarray, ib: np.ndarray, a: int, b: int,
                      position: tuple[float, float, float],
                      orientation: tuple[float, float, float, float], q: np.ndarray,
                      qd: np.ndarray, palm: np.ndarray, forces: np.ndarray,
                      internal: np.ndarray, e: np.ndarray) -> tuple[bool, bool, float]:
    """Write a controller's state of the contacts of fingers ``a`` and ``b`` into its arrays.

    Writes the joints (``q``, ``qd`` (20,), JOINTS order, from the step state's rows), the
    palm pose given (``palm`` (7,): position, quaternion x, y, z, w), the forces each
    finger applies to the object (``forces`` (2, 3): the negated proxy force, 0 off the
    sphere) and, while both touch, the two-contact virtual linkage (:func:`pair_link`):
    ``internal`` (2, 3) ``+sigma e12`` and ``-sigma e12``, ``e`` (1, 3) e12; else
    ``internal`` 0 and ``e`` NaN. Return ``(a touches, b touches, sigma)`` (sigma 0 unless
    both touch). The values are those of ``sim.grasp_state.thumb_index`` /
    ``contact_forces`` (the same operations on the same floats).
    """
    o, n = ib[4 * S_Q], ib[4 * S_Q + 1] * ib[4 * S_Q + 2]
    od = ib[4 * S_QD]
    for i in range(n):
        q[i] = fb[o + i]
        qd[i] = fb[od + i]
    palm[0], palm[1], palm[2] = position
    palm[3], palm[4], palm[5], palm[6] = orientation
    px = f2(fb, ib, S_PROXIES)
    s, t = px[a], px[b]
    ta, tb = s[P_IN_CONTACT] != 0.0, t[P_IN_CONTACT] != 0.0
    for j in range(3):
        forces[0, j] = -s[P_FORCE + j] if ta else 0.0
        forces[1, j] = -t[P_FORCE + j] if tb else 0.0
    if not (ta and tb):
        internal[:] = 0.0
        e[:] = math.nan
        return ta, tb, 0.0
    sigma, ex, ey, ez = pair_link(px, a, b)
    _link_forces(internal.reshape(6), sigma, ex, ey, ez)
    e[0, 0], e[0, 1], e[0, 2] = ex, ey, ez
    return ta, tb, sigma


@njit(cache=True)
def _contact_point_force(fb: np.ndarray, ib: np.ndarray, f: int, steps: int) -> tuple:
    """Finger ``f``'s contact ``(point, force on the object)``, 3-tuples (world, m and N).

    Touching: the contact point and the negated proxy force; else its fingertip (its
    kinematics of this step) and no force.
    """
    p = f2(fb, ib, S_PROXIES)[f]
    if p[P_IN_CONTACT] != 0.0:
        return ((p[P_POINT], p[P_POINT + 1], p[P_POINT + 2]),
                (-p[P_FORCE], -p[P_FORCE + 1], -p[P_FORCE + 2]))
    kinematics_packed(fb, ib, f, steps)
    tip = f2(fb, ib, S_FK)[f]
    return (tip[FK_TIP], tip[FK_TIP + 1], tip[FK_TIP + 2]), (0.0, 0.0, 0.0)


#: :func:`pair_report_packed`'s output (13,): sigma, e12 (3), internal forces (2, 3),
#: external force (3)
R_SIGMA, R_E12, R_INTERNAL, R_EXTERNAL, R_WIDTH = 0, 1, 4, 10, 13


@njit(cache=True)
def pair_report_packed(fb: np.ndarray, ib: np.ndarray, a: int, b: int, steps: int,
                       out: np.ndarray) -> None:
    """Write the GraspTension of the two contacts of fingers ``a``, ``b`` into ``out`` (13,).

    ``R_*`` layout: sigma (N), e12 (the unit vector from a's point to b's), the internal
    forces (2, 3) ``+sigma e12`` and ``-sigma e12`` (N), the external force (3,), the sum
    of the two forces on the object (N). A touching finger's point is its contact point
    and its force the negated proxy force; a finger off the sphere gives its fingertip (its
    kinematics of this step: its joints read first) and no force. The values of
    ``sim.grasp_state.tension_report`` for a grasp of two contacts (the two-contact rule of
    ``grasp.contact_linkage`` on the same floats).
    """
    pa, fa = _contact_point_force(fb, ib, a, steps)
    pb, fc = _contact_point_force(fb, ib, b, steps)
    sigma, e = _virtual_linkage(pa, pb, fa, fc)
    out[R_SIGMA] = sigma
    out[R_E12], out[R_E12 + 1], out[R_E12 + 2] = e[0], e[1], e[2]
    _link_forces(out[R_INTERNAL:R_INTERNAL + 6], sigma, e[0], e[1], e[2])
    out[R_EXTERNAL] = fa[0] + fc[0]
    out[R_EXTERNAL + 1] = fa[1] + fc[1]
    out[R_EXTERNAL + 2] = fa[2] + fc[2]


@njit(cache=True)
def pair_tension_packed(fb: np.ndarray, ib: np.ndarray, fingers: np.ndarray, steps: int,
                        sigma_d: float, dt: float, kp: float, ki: float, limit: float,
                        pi_state: np.ndarray, work: np.ndarray) -> np.ndarray:
    """Equation (5) on the virtual link of two fingers and its ``J^T F``, actuator torques (9,).

    ``fingers`` (2,): FINGERS indices ``a``, ``b``. The link (:func:`pair_link`: sigma and
    e12, zero unless both touch) gives the desired and the actual internal forces ``(+s
    e12, -s e12)`` for ``s = sigma_d`` and ``sigma``; :func:`~graspil_ros.control.kernels.
    pi_forces` (gains ``kp``, ``ki``, clamp ``limit``, ``pi_state`` its integral, switched on
    while either finger touches) makes the two fingertip forces, and
    :func:`jacobians_transpose_packed` their torques. ``work`` (18,): scratch.
    """
    px = f2(fb, ib, S_PROXIES)
    a, b = fingers[0], fingers[1]
    sigma, ex, ey, ez = pair_link(px, a, b)
    f_des, f_int, force = work[0:6], work[6:12], work[12:18]
    _link_forces(f_des, sigma_d, ex, ey, ez)
    _link_forces(f_int, sigma, ex, ey, ez)
    touching = px[a, P_IN_CONTACT] != 0.0 or px[b, P_IN_CONTACT] != 0.0
    pi_forces(f_des, f_int, pi_state, touching, dt, kp, ki, limit, force)
    return jacobians_transpose_packed(fb, ib, fingers, force.reshape((2, 3)), steps)


@njit(cache=True)
def pair_period_packed(fb: np.ndarray, ib: np.ndarray, a: int, b: int,
                       position: tuple[float, float, float],
                       orientation: tuple[float, float, float, float], t: float, dt: float,
                       lead: float, cfb: np.ndarray,
                       cib: np.ndarray) -> tuple[int, bool, bool, float]:
    """Run a reproduction controller's period on the pinch of this step: state read, law.

    :func:`pair_state_packed` into the controller's :class:`~graspil_ros.control.kernels.
    Packed` buffers ``cfb``/``cib`` (its state segments), then
    :func:`~graspil_ros.control.kernels.control_period_packed` at ``t``, ``dt``, ``lead``
    (s) with the contact flag of either finger. Return ``(code, a touches, b touches,
    sigma)``: the period's code (0, or -1 for a zero palm quaternion), the contacts and the
    link tension (N).
    """
    ta, tb, sigma = pair_state_packed(fb, ib, a, b, position, orientation, f1(cfb, cib, P_Q),
                                      f1(cfb, cib, P_QD), f1(cfb, cib, P_PALM),
                                      f2(cfb, cib, P_CF), f2(cfb, cib, P_FI),
                                      f2(cfb, cib, P_E))
    code = control_period_packed(t, dt, lead, ta or tb, cfb, cib)
    return code, ta, tb, sigma
