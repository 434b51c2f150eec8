"""The controller's period, compiled: equations (4)-(6) over n contacts in one call (numba).

:func:`control_period` is the whole per-period law of the reproduction controller
(:class:`graspil_ros.reproduction.controller.GraspController`), for every grasp (n contacts,
L virtual links) and every mode, on arrays the controller allocates once:

1. the learned trajectory sampled at ``t`` (:func:`sample_into`, linear interpolation, the
   ends held with zero velocity: :class:`graspil_ros.control.trajectory.TrajectorySampler`
   runs the same function);
2. equation (4), the hand's servo: ``q_d = clip(q_base + (C S) x)``, ``dq_d = (C S) dx``,
   ``tau_p* = K_p (q_d - q) - ...`` over the 20 joints (``q`` extrapolated by ``qd lead``
   when ``lead > 0``), summed onto the 9 motors with ``C^T``; the desired actuator angles
   and the palm target of the sample;
3. (force modes) the fingertips and their Jacobian columns
   (:func:`graspil_ros.hand.chain.chain_fk`), each link's unit vector (measured, else
   between the fingertips), each contact's pushing direction, the desired forces
   (``E sigma_d`` in mode tension, the learned per-finger forces along the pushes in mode
   fingertip_forces), ``f_int,a`` (the virtual linkage's internal forces of the state, or,
   the ``per-finger`` departure, each finger's own force along its push), equation (5)
   (:func:`pi_forces`, also :class:`graspil_ros.control.tension.TensionPI`'s), and
   ``C^T sum_i J_i^T F_i``;
4. equation (6): ``u = tau_p + tau_f`` clipped at the motor limits, the clipped actuators
   flagged.

Outputs go to one flat array whose layout :func:`output_layout` gives. Interpreted, the
same law cost 60-120 us per period on this machine (docs/control.md, the profile); compiled,
a few microseconds plus the call. Compiled into the cache by ``make setup``
(``python -m graspil_ros.sim.compile``).
"""

import math

from numba import njit
import numpy as np

from graspil_ros.hand.chain import chain_fk, FK_COLS, FK_WIDTH, PALM_WIDTH

#: mode codes of :func:`control_period`
POSITION, TENSION, FINGERTIP_FORCES = 0, 1, 2

#: rows of the joint table ``joints`` (5, 20): equation (4)'s constants per joint
Q_BASE, Q_LOWER, Q_UPPER, KP, KD = 0, 1, 2, 3, 4

#: offsets into the output row (9 actuators first); the per-contact / per-link tail follows
U, U_RAW, TAU_P, TAU_F, A_DESIRED, SAT_FLAGS = 0, 9, 18, 27, 36, 45
PALM_TARGET, N_SATURATED, TAIL = 54, 61, 62


# -- arrays in two flat buffers ------------------------------------------------------------
#
# A compiled call costs ~0.07 us per argument before it runs (numba checks each argument's
# type; 44 arguments ~3 us, 2 ~0.3 us, measured). The 1 kHz loops therefore keep their
# arrays as views into one float buffer ``F`` and one int buffer ``I`` (:class:`Packed`),
# and their compiled entry points take the two buffers and find each array by the segment
# table at the head of ``I`` (:func:`f1` ... :func:`i2`): the controller's period here
# (:func:`control_period_packed`), the simulator's step in :mod:`graspil_ros.sim.kernels`.


class Packed:
    """A float buffer ``F`` and an int buffer ``I`` holding a list of arrays (segments).

    ``shapes``: each segment's shape, the ``n_float`` float ones first, then the int ones.
    :meth:`view` gives segment ``k`` as a numpy view; the head of ``I`` holds per segment
    its offset and up to 3 dimensions.
    """

    def __init__(self, shapes: list, n_float: int) -> None:
        head_size = 4 * len(shapes)
        head, offsets = np.zeros(head_size, np.int64), []
        n_f, n_i = 0, head_size
        for k, shape in enumerate(shapes):
            size = int(np.prod(shape))
            if k < n_float:
                offsets.append(n_f)
                n_f += size
            else:
                offsets.append(n_i)
                n_i += size
            head[4 * k] = offsets[-1]
            head[4 * k + 1:4 * k + 1 + len(shape)] = shape
        self.n_float = int(n_float)
        self.shapes = [tuple(int(d) for d in s) for s in shapes]
        self.F = np.zeros(n_f)
        self.I = np.zeros(n_i, np.int64)
        self.I[:head_size] = head

    def view(self, k: int) -> np.ndarray:
        """Return segment ``k`` as a view of its buffer, in its shape."""
        buf = self.F if k < self.n_float else self.I
        o = int(self.I[4 * k])
        shape = self.shapes[k]
        return buf[o:o + int(np.prod(shape))].reshape(shape)

    def pack(self, arrays: list) -> list:
        """Copy ``arrays`` (one per segment, in order) in; return their views."""
        views = [self.view(k) for k in range(len(self.shapes))]
        for view, a in zip(views, arrays):
            view[...] = a
        return views


@njit(cache=True)
def f1(fb: np.ndarray, ib: np.ndarray, k: int) -> np.ndarray:
    """Float segment ``k`` of :class:`Packed` buffers, 1-d."""
    o = ib[4 * k]
    return fb[o:o + ib[4 * k + 1]]


@njit(cache=True)
def f2(fb: np.ndarray, ib: np.ndarray, k: int) -> np.ndarray:
    """Float segment ``k`` of :class:`Packed` buffers, 2-d."""
    o, a, b = ib[4 * k], ib[4 * k + 1], ib[4 * k + 2]
    return fb[o:o + a * b].reshape((a, b))


@njit(cache=True)
def f3(fb: np.ndarray, ib: np.ndarray, k: int) -> np.ndarray:
    """Float segment ``k`` of :class:`Packed` buffers, 3-d."""
    o, a, b, c = ib[4 * k], ib[4 * k + 1], ib[4 * k + 2], ib[4 * k + 3]
    return fb[o:o + a * b * c].reshape((a, b, c))


@njit(cache=True)
def i1(ib: np.ndarray, k: int) -> np.ndarray:
    """Int segment ``k`` of :class:`Packed` buffers, 1-d."""
    o = ib[4 * k]
    return ib[o:o + ib[4 * k + 1]]


@njit(cache=True)
def i2(ib: np.ndarray, k: int) -> np.ndarray:
    """Int segment ``k`` of :class:`Packed` buffers, 2-d."""
    o, a, b = ib[4 * k], ib[4 * k + 1], ib[4 * k + 2]
    return ib[o:o + a * b].reshape((a, b))


#: :func:`control_period`'s arrays in the controller's :class:`Packed` buffers, in order
#: (floats first; ``scalars``: max_dt, kf, ki, limit; ``flags``: mode, per_finger)
PERIOD_SEGMENTS = ('times', 'inv', 'means', 'steps', 'velocities', 'CS', 'C', 'joints',
                   'a_base', 'limits', 'specs', 'q', 'qd', 'palm', 'contact_forces',
                   'internal_forces', 'e_measured', 'pi_state', 'work', 'out', 'scalars',
                   'learned', 'forces_from', 'palm_from', 'rows', 'links', 'flags')
(P_TIMES, P_INV, P_MEANS, P_STEPS, P_VELOCITIES, P_CS, P_C, P_JOINTS, P_A_BASE, P_LIMITS,
 P_SPECS, P_Q, P_QD, P_PALM, P_CF, P_FI, P_E, P_PI, P_WORK, P_OUT, P_SCALARS,
 P_LEARNED, P_FORCES_FROM, P_PALM_FROM, P_ROWS, P_LINKS, P_FLAGS) = range(len(PERIOD_SEGMENTS))
PERIOD_FLOATS = P_LEARNED      # the float segments come first


def output_layout(n: int, n_links: int) -> dict[str, slice]:
    """Slices of :func:`control_period`'s output row for ``n`` contacts and ``n_links`` links.

    ``u``, ``u_raw``, ``tau_p``, ``tau_f``, ``a_desired`` (9 each, N m / rad),
    ``saturated_flags`` (9: 1.0 where ``|u_raw|`` exceeds its limit), ``palm`` (7: position,
    unit quaternion x y z w), ``saturated`` (1: the count of clipped actuators),
    ``force_desired``, ``force_actual``, ``integral_force`` (n each, N, along each push),
    ``e12`` (3 L, each link's unit vector), ``tips`` (3 n, m).
    """
    fd = TAIL
    fa, integral, e, tips = fd + n, fd + 2 * n, fd + 3 * n, fd + 3 * n + 3 * n_links
    return {'u': slice(U, U + 9), 'u_raw': slice(U_RAW, U_RAW + 9),
            'tau_p': slice(TAU_P, TAU_P + 9), 'tau_f': slice(TAU_F, TAU_F + 9),
            'a_desired': slice(A_DESIRED, A_DESIRED + 9),
            'saturated_flags': slice(SAT_FLAGS, SAT_FLAGS + 9),
            'palm': slice(PALM_TARGET, PALM_TARGET + 7),
            'saturated': slice(N_SATURATED, N_SATURATED + 1),
            'force_desired': slice(fd, fa), 'force_actual': slice(fa, integral),
            'integral_force': slice(integral, e), 'e12': slice(e, tips),
            'tips': slice(tips, tips + 3 * n), 'size': tips + 3 * n}


def work_size(n: int, n_links: int, n_dims: int) -> int:
    """Length of :func:`control_period`'s scratch array."""
    return 2 * n_dims + FK_WIDTH + PALM_WIDTH + 8 + 24 * n + 3 * n_links


@njit(cache=True)
def sample_into(times: np.ndarray, inv: np.ndarray, means: np.ndarray, steps: np.ndarray,
                velocities: np.ndarray, t: float, value: np.ndarray, rate: np.ndarray) -> None:
    """Sample a trajectory at ``t`` (s from its start) into ``value`` and ``rate`` (D,).

    ``times`` (K,), ``inv`` (K - 1,) ``1 / diff(times)``, ``means`` (K, D), ``steps``
    (K - 1, D) ``diff(means)``, ``velocities`` (K, D). Before the first time the first row
    is held, after the last the last row, with zero velocity; between, ``means[i] + w
    steps[i]`` with the segment's velocity.
    """
    t = t + times[0]
    k = times.shape[0]
    d = means.shape[1]
    if t <= times[0]:
        for c in range(d):
            value[c] = means[0, c]
            rate[c] = 0.0
    elif t >= times[k - 1]:
        for c in range(d):
            value[c] = means[k - 1, c]
            rate[c] = 0.0
    else:
        i = np.searchsorted(times, t, side='right') - 1
        w = (t - times[i]) * inv[i]
        for c in range(d):
            value[c] = means[i, c] + w * steps[i, c]
            rate[c] = velocities[i, c]


@njit(cache=True)
def servo_joint(kp: float, kd: float, q_d: float, dq_d: float, q: float, qd: float,
                C: np.ndarray, j: int, out: np.ndarray, o: int) -> None:
    """Equation (4) at joint ``j``, summed onto the motors: ``out[o + a] += C[j, a] tau_j``.

    ``tau_j = kp (q_d - q) + kd (dq_d - qd)`` (N m); ``C`` (20, 9) the coupling. The one
    evaluation of the servo: :func:`control_period` and :func:`servo_torques` call it.
    """
    tau = kp * (q_d - q) + kd * (dq_d - qd)
    for a in range(C.shape[1]):
        out[o + a] += C[j, a] * tau


@njit(cache=True)
def servo_torques(kp: np.ndarray, kd: np.ndarray, q_d: np.ndarray, dq_d: np.ndarray,
                  q: np.ndarray, qd: np.ndarray, C: np.ndarray, out: np.ndarray) -> None:
    """Write the hand's servo's motor torques into ``out``: equation (4) with ``C^T``.

    ``kp``, ``kd``, ``q_d``, ``dq_d``, ``q``, ``qd`` (20,), ``C`` (20, 9), ``out`` (9,) N m
    (:func:`servo_joint` joint by joint, as :func:`control_period` sums them).
    """
    for a in range(C.shape[1]):
        out[a] = 0.0
    for j in range(C.shape[0]):
        servo_joint(kp[j], kd[j], q_d[j], dq_d[j], q[j], qd[j], C, j, out, 0)


@njit(cache=True)
def pi_forces(f_desired: np.ndarray, f_internal: np.ndarray, state: np.ndarray,
              touching: bool, dt: float, kp: float, ki: float, limit: float,
              out: np.ndarray) -> None:
    """Equation (5) on 3 n components: ``out = kp e + ki integral(e)``, ``e = f_d - f_int``.

    ``state`` (3 n + 1,): the integral (N s) and, last, 1.0 once on: ``touching`` switches
    it on (it stays on until reset); while on and ``dt > 0`` the integral advances by
    ``e dt``, clamped at ``+-limit`` (``inf``: no clamp, the paper's law).
    """
    m = f_desired.shape[0]
    if touching:
        state[m] = 1.0
    if state[m] != 0.0 and dt > 0:
        for k in range(m):
            e = f_desired[k] - f_internal[k]
            v = state[k] + e * dt
            v = limit if v > limit else -limit if v < -limit else v
            state[k] = v
            out[k] = kp * e + ki * v
    else:
        for k in range(m):
            out[k] = kp * (f_desired[k] - f_internal[k]) + ki * state[k]


@njit(cache=True)
def _unit(x: float, y: float, z: float, fx: float, fy: float, fz: float):
    """Return ``(x, y, z)`` scaled to unit length, or ``(fx, fy, fz)`` if it is ~0 (< 1e-9)."""
    n = math.sqrt(x * x + y * y + z * z)
    if n > 1e-9:
        return x / n, y / n, z / n
    return fx, fy, fz


@njit(cache=True)
def control_period(t: float, dt: float, lead: float, touching: bool, max_dt: float,
                   mode: int, per_finger: bool, kf: float, ki: float, limit: float,
                   times: np.ndarray, inv: np.ndarray, means: np.ndarray, steps: np.ndarray,
                   velocities: np.ndarray, learned: np.ndarray, forces_from: np.ndarray,
                   palm_from: np.ndarray, CS: np.ndarray, C: np.ndarray, joints: np.ndarray,
                   a_base: np.ndarray, limits: np.ndarray, specs: np.ndarray,
                   rows: np.ndarray, links: np.ndarray, q: np.ndarray, qd: np.ndarray,
                   palm: np.ndarray, contact_forces: np.ndarray, internal_forces: np.ndarray,
                   e_measured: np.ndarray, pi_state: np.ndarray, work: np.ndarray,
                   out: np.ndarray) -> int:
    """One control period (module docstring); return 0, or -1 for a zero palm quaternion.

    Scalars: trajectory time ``t`` and the measured period ``dt`` (s, clamped to ``[0,
    max_dt]``), the PD's prediction ``lead`` (s), ``mode`` (:data:`POSITION`,
    :data:`TENSION`, :data:`FINGERTIP_FORCES`), ``per_finger`` (f_int,a departure), the gains
    of equation (5) ``kf``, ``ki`` and its clamp ``limit`` (inf: none), ``touching`` (any
    contact of the grasp touches). Trajectory: :func:`sample_into`'s arrays. Indices:
    ``learned`` (G, 2) (actuator, trajectory column) of the learned angles, ``forces_from``
    the trajectory columns of the learned link tensions (L,) or per-finger forces (n,),
    ``palm_from`` (7,) those of the palm target. Constants: ``CS`` (20, D) = C S, ``C``
    (20, 9), ``joints`` (5, 20) (``Q_BASE`` ... ``KD``), ``a_base`` (9,), ``limits`` (9,),
    ``specs`` (n, 8, 6) and ``rows`` (n, 4) of the contact fingers' chains, ``links`` (L, 2).
    State: ``q``, ``qd`` (20,), ``palm`` (7,) position and quaternion, ``contact_forces``
    and ``internal_forces`` (n, 3) on the object (zeros where unknown), ``e_measured``
    (L, 3), a NaN row where a link is not measured. ``pi_state``: :func:`pi_forces`'.
    Writes ``out`` (:func:`output_layout`) and uses ``work`` (:func:`work_size`).
    """
    n = specs.shape[0]
    n_links = links.shape[0]
    d = means.shape[1]
    n_q = C.shape[0]
    n_a = C.shape[1]
    dt = min(max(dt, 0.0), max_dt)
    # scratch
    value = work[0:d]
    rate = work[d:2 * d]
    o = 2 * d
    fk = work[o:o + FK_WIDTH]
    o += FK_WIDTH
    prow = work[o:o + PALM_WIDTH]
    o += PALM_WIDTH
    q4 = work[o:o + 4]
    still = work[o + 4:o + 8]
    o += 8
    cols = work[o:o + 12 * n]
    o += 12 * n
    units = work[o:o + 3 * n_links]
    o += 3 * n_links
    pushes = work[o:o + 3 * n]
    f_des = work[o + 3 * n:o + 6 * n]
    f_act = work[o + 6 * n:o + 9 * n]
    force = work[o + 9 * n:o + 12 * n]
    fd_out = out[TAIL:TAIL + n]
    fa_out = out[TAIL + n:TAIL + 2 * n]
    int_out = out[TAIL + 2 * n:TAIL + 3 * n]
    e_out = out[TAIL + 3 * n:TAIL + 3 * n + 3 * n_links]
    tips = out[TAIL + 3 * n + 3 * n_links:TAIL + 6 * n + 3 * n_links]

    # the trajectory's sample
    sample_into(times, inv, means, steps, velocities, t, value, rate)

    # equation (4) over the joints, C^T onto the motors
    for a in range(n_a):
        out[TAU_P + a] = 0.0
        out[TAU_F + a] = 0.0
        out[A_DESIRED + a] = a_base[a]
    for j in range(n_q):
        qdes = joints[Q_BASE, j]
        dqdes = 0.0
        for c in range(d):
            qdes += CS[j, c] * value[c]
            dqdes += CS[j, c] * rate[c]
        qdes = min(max(qdes, joints[Q_LOWER, j]), joints[Q_UPPER, j])
        qj = q[j] + qd[j] * lead if lead > 0 else q[j]
        servo_joint(joints[KP, j], joints[KD, j], qdes, dqdes, qj, qd[j], C, j, out, TAU_P)
    for g in range(learned.shape[0]):
        a = learned[g, 0]
        out[A_DESIRED + a] = a_base[a] + value[learned[g, 1]]
    # the palm target
    for c in range(3):
        out[PALM_TARGET + c] = value[palm_from[c]]
    ox, oy, oz, ow = (value[palm_from[3]], value[palm_from[4]], value[palm_from[5]],
                      value[palm_from[6]])
    nq = math.sqrt(ox * ox + oy * oy + oz * oz + ow * ow)
    if nq > 1e-9:
        ox, oy, oz, ow = ox / nq, oy / nq, oz / nq, ow / nq
    else:
        ox, oy, oz, ow = 0.0, 0.0, 0.0, 1.0
    out[PALM_TARGET + 3] = ox
    out[PALM_TARGET + 4] = oy
    out[PALM_TARGET + 5] = oz
    out[PALM_TARGET + 6] = ow

    # the fingertips and their Jacobian columns (every mode: the log's tips)
    x, y, z, w = palm[3], palm[4], palm[5], palm[6]
    nq = math.sqrt(x * x + y * y + z * z + w * w)
    if not nq > 0.0:
        return -1
    x, y, z, w = x / nq, y / nq, z / nq, w / nq
    prow[:] = 0.0
    prow[0], prow[1], prow[2] = palm[0], palm[1], palm[2]
    prow[3], prow[4], prow[5] = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), \
        2.0 * (x * z - y * w)
    prow[6], prow[7], prow[8] = 2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), \
        2.0 * (y * z + x * w)
    prow[9], prow[10], prow[11] = 2.0 * (x * z + y * w), 2.0 * (y * z - x * w), \
        1.0 - 2.0 * (x * x + y * y)
    still[:] = 0.0
    for i in range(n):
        for k in range(4):
            q4[k] = q[rows[i, k]]
        chain_fk(specs[i], prow, q4, still, fk)
        tips[3 * i] = fk[0]
        tips[3 * i + 1] = fk[1]
        tips[3 * i + 2] = fk[2]
        for k in range(12):
            cols[12 * i + k] = fk[FK_COLS + k]

    if mode == POSITION:
        for i in range(n):
            fd_out[i] = 0.0
            fa_out[i] = 0.0
            int_out[i] = 0.0
        for k in range(3 * n_links):
            e_out[k] = 0.0
    else:
        # each link's unit vector: measured between the contact points, else the tips'
        for k in range(n_links):
            a, b = links[k, 0], links[k, 1]
            if e_measured[k, 0] == e_measured[k, 0]:
                ex, ey, ez = e_measured[k, 0], e_measured[k, 1], e_measured[k, 2]
            else:
                ex = tips[3 * b] - tips[3 * a]
                ey = tips[3 * b + 1] - tips[3 * a + 1]
                ez = tips[3 * b + 2] - tips[3 * a + 2]
            ex, ey, ez = _unit(ex, ey, ez, 0.0, 1.0, 0.0)
            units[3 * k], units[3 * k + 1], units[3 * k + 2] = ex, ey, ez
        # each contact's push: +-e12 for two, the unit sum of its links' vectors for more
        if n_links == 1:
            for c in range(3):
                pushes[c] = units[c]
                pushes[3 + c] = -units[c]
        else:
            for k in range(3 * n):
                pushes[k] = 0.0
            for k in range(n_links):
                a, b = links[k, 0], links[k, 1]
                for c in range(3):
                    pushes[3 * a + c] += units[3 * k + c]
                    pushes[3 * b + c] -= units[3 * k + c]
            for i in range(n):
                pushes[3 * i], pushes[3 * i + 1], pushes[3 * i + 2] = _unit(
                    pushes[3 * i], pushes[3 * i + 1], pushes[3 * i + 2], 0.0, 0.0, 0.0)
        # the desired forces
        for k in range(3 * n):
            f_des[k] = 0.0
        if mode == TENSION:
            # f_d = E sigma_d: +sigma e_ab on contact a, -sigma e_ab on contact b
            for k in range(n_links):
                s = max(value[forces_from[k]], 0.0)
                a, b = links[k, 0], links[k, 1]
                for c in range(3):
                    f_des[3 * a + c] += s * units[3 * k + c]
                    f_des[3 * b + c] -= s * units[3 * k + c]
            if n == 2:
                s = max(value[forces_from[0]], 0.0)
                fd_out[0] = s
                fd_out[1] = s
            else:
                for i in range(n):
                    fd_out[i] = (f_des[3 * i] * pushes[3 * i] + f_des[3 * i + 1]
                                 * pushes[3 * i + 1] + f_des[3 * i + 2] * pushes[3 * i + 2])
        else:
            for i in range(n):
                s = max(value[forces_from[i]], 0.0)
                fd_out[i] = s
                for c in range(3):
                    f_des[3 * i + c] = s * pushes[3 * i + c]
        # equation (5)'s f_int,a: the virtual linkage's internal forces (section IV), or
        # (departure 'per-finger') each finger's own contact force along its push
        if mode == TENSION or not per_finger:
            for i in range(n):
                for c in range(3):
                    f_act[3 * i + c] = internal_forces[i, c]
        else:
            for i in range(n):
                ux, uy, uz = pushes[3 * i], pushes[3 * i + 1], pushes[3 * i + 2]
                f = (contact_forces[i, 0] * ux + contact_forces[i, 1] * uy
                     + contact_forces[i, 2] * uz)
                f_act[3 * i], f_act[3 * i + 1], f_act[3 * i + 2] = f * ux, f * uy, f * uz
        pi_forces(f_des, f_act, pi_state, touching, dt, kf, ki, limit, force)
        # C^T sum_i J_i^T F_i, joint by joint
        for i in range(n):
            fx, fy, fz = force[3 * i], force[3 * i + 1], force[3 * i + 2]
            for k in range(4):
                j = rows[i, k]
                wx, wy, wz = cols[12 * i + 3 * k], cols[12 * i + 3 * k + 1], \
                    cols[12 * i + 3 * k + 2]
                tau = wx * fx + wy * fy + wz * fz
                for a in range(n_a):
                    c = C[j, a]
                    if c != 0.0:
                        out[TAU_F + a] += c * tau
        for i in range(n):
            ux, uy, uz = pushes[3 * i], pushes[3 * i + 1], pushes[3 * i + 2]
            fa_out[i] = f_act[3 * i] * ux + f_act[3 * i + 1] * uy + f_act[3 * i + 2] * uz
            int_out[i] = ki * (pi_state[3 * i] * ux + pi_state[3 * i + 1] * uy
                              + pi_state[3 * i + 2] * uz)
        for k in range(3 * n_links):
            e_out[k] = units[k]

    # equation (6): u = tau_p + tau_f, saturated at the motor limits
    clipped = 0
    for a in range(n_a):
        raw = out[TAU_P + a] + out[TAU_F + a]
        lim = limits[a]
        u = min(max(raw, -lim), lim)
        out[U_RAW + a] = raw
        out[U + a] = u
        if u != raw:
            clipped += 1
        out[SAT_FLAGS + a] = 1.0 if abs(raw) > lim else 0.0
    out[N_SATURATED] = clipped
    return 0


@njit(cache=True)
def control_period_packed(t: float, dt: float, lead: float, touching: bool, fb: np.ndarray,
                          ib: np.ndarray) -> int:
    """:func:`control_period` on the controller's :class:`Packed` buffers (``PERIOD_SEGMENTS``)."""
    sc, fl = f1(fb, ib, P_SCALARS), i1(ib, P_FLAGS)
    return control_period(t, dt, lead, touching, sc[0], fl[0], fl[1] != 0, sc[1], sc[2], sc[3],
                          f1(fb, ib, P_TIMES), f1(fb, ib, P_INV), f2(fb, ib, P_MEANS),
                          f2(fb, ib, P_STEPS), f2(fb, ib, P_VELOCITIES), i2(ib, P_LEARNED),
                          i1(ib, P_FORCES_FROM), i1(ib, P_PALM_FROM), f2(fb, ib, P_CS),
                          f2(fb, ib, P_C), f2(fb, ib, P_JOINTS), f1(fb, ib, P_A_BASE),
                          f1(fb, ib, P_LIMITS), f3(fb, ib, P_SPECS), i2(ib, P_ROWS),
                          i2(ib, P_LINKS), f1(fb, ib, P_Q), f1(fb, ib, P_QD),
                          f1(fb, ib, P_PALM), f2(fb, ib, P_CF), f2(fb, ib, P_FI),
                          f2(fb, ib, P_E), f1(fb, ib, P_PI), f1(fb, ib, P_WORK),
                          f1(fb, ib, P_OUT))
