"""The servo delay study: which gains of equation (4) stay stable with a late state.

The hand has one servo (:mod:`graspil_ros.control.servo`): teleoperation, the simulated
demonstrations and every reproduction use it. The reproduction controller runs in another
process and, in lock-step with the simulator, sees the state exactly one period (1 ms)
late. This study steps the in-process World with the servo's command computed from the
state ``d`` periods old (``d`` = 0, 1, 2) for a grid of gains, in two situations:

* **free**: the palm held high above the sphere, the five grasp actuators commanded from
  the planned open posture (fingertips 2.5 cm outside the sphere) to the pinch (a
  0.1-0.5 rad step each; the one operator model's pinch, :mod:`graspil_ros.operator.model`)
  and held 0.6 s;
* **contact**: the same hand closing on the sphere (the pinch posture of a 4.0 cm sphere
  commanded 0.1 rad beyond its surface, the fingers pressing on it through the god-object
  springs, which stiffen the loop) and held.

A run is **stable** when it did not diverge, no motor torque saturated during the last
0.3 s, and the joint velocities have settled there (RMS of the grasp actuators' velocities
below 0.05 rad/s: a limit cycle keeps them high). The default gains are the stiffest of
the grid stable in both situations at ``d`` = 2 (one period of margin over the lock-step
loop). Nothing here looks at Table II.
"""

import time

import numpy as np

from graspil_ros.experiments import _common as common

NAME = 'servo'
HELP = 'servo delay study: stability of the equation (4) gains with the state 0-2 periods late'

KP = (0.75, 1.5, 3.0, 6.0)
KD = (0.003, 0.006, 0.012, 0.024)
DELAYS = (0, 1, 2)
SETTLE_WINDOW = 0.3      # s at the end where stability is judged
SETTLED_RMS = 0.05       # rad/s
#: m, the pinch line of the study above the sphere's centre.
PINCH_HEIGHT = 0.005

#: s simulated after the step; stability is judged on the last 0.3 s (docs/control.md)
HOLD = 1.0


def add_arguments(parser):
    """Register the study's options."""
    parser.add_argument('--kp', type=float, nargs='+', default=list(KP),
                        help=f'K_p values of the grid, N m/rad (default {list(KP)})')
    parser.add_argument('--kd', type=float, nargs='+', default=list(KD),
                        help=f'K_d values of the grid, N m s/rad (default {list(KD)})')
    parser.add_argument('--delays', type=int, nargs='+', default=list(DELAYS),
                        help=f'state delays in control periods (default {list(DELAYS)})')
    parser.add_argument('--hold', type=float, default=HOLD, help=f's after the step ({HOLD})')


def step_response(world, gains, delay, situation, hold=HOLD):
    """Run one step of the servo with the state ``delay`` periods late; return a dict.

    Keys: ``stable``, ``diverged`` (reason or ''), ``saturated_end`` (periods with a
    clipped torque in the final window), ``rms_qd_end`` (rad/s), ``overshoot`` (rad, the
    largest excursion of a grasp actuator past its target in free motion).
    """
    from graspil_ros.control.actuation import saturate
    from graspil_ros.control.servo import HandServo
    from graspil_ros.hand.layout import ACTUATORS, GRASP_ACTUATORS
    from graspil_ros.operator.model import plan_grasp
    from graspil_ros.reproduction.controller import REST_POSTURE
    from graspil_ros.sim.world import SimulationDivergedError

    kin = world.kin
    idx = [ACTUATORS.index(a) for a in GRASP_ACTUATORS]
    rest = np.zeros(len(ACTUATORS))
    for name, v in REST_POSTURE.items():
        rest[ACTUATORS.index(name)] = v
    plan = plan_grasp(kin, world.obj.radius, height=PINCH_HEIGHT)
    palm, pinch = plan.palm_position, plan.q_touch[idx]
    start, target = rest.copy(), rest.copy()
    start[idx] = plan.q_open[idx]
    if situation == 'free':
        palm = palm + np.array([0.0, 0.0, 0.25])
        target[idx] = pinch
    else:
        target[idx] = pinch + 0.1 * np.array([0.3, 0.3, 1.0, 1.0, 1.0])
    world.reset(palm_position=tuple(palm), q_act=start)
    world.set_palm_target(tuple(palm))
    servo = HandServo.for_hand(kin, gains)
    limits = np.asarray(kin.max_torque, float)
    zero = np.zeros(len(ACTUATORS))
    n = int(round(hold / world.dt))
    window = int(round(SETTLE_WINDOW / world.dt))
    pending, sat_end, qd_end, overshoot = [], 0, [], 0.0
    sign = np.sign(target[idx] - start[idx])
    diverged = ''
    for k in range(n):
        try:
            q, qd = world.joint_positions(), world.joint_velocities()
            u, clipped = saturate(servo.torques(target, zero, q, qd), limits)
            pending.append(u)
            u = pending.pop(0) if len(pending) > delay else np.zeros(len(ACTUATORS))
            a = world.actuator_positions()
            overshoot = max(overshoot, float(np.max(sign * (a[idx] - target[idx]))))
            if k >= n - window:
                sat_end += int(clipped > 0)
                qd_end.append(world.actuator_state_lists()[1])
            world.step(u.tolist())
        except SimulationDivergedError as error:
            diverged = error.reason
            break
    rms = (float(np.sqrt(np.mean(np.square(np.asarray(qd_end)[:, idx]))))
           if qd_end else float('nan'))
    stable = not diverged and sat_end == 0 and rms < SETTLED_RMS
    return {'stable': bool(stable), 'diverged': diverged, 'saturated_end': sat_end,
            'rms_qd_end': rms, 'overshoot': overshoot if situation == 'free' else None}


def run(args):
    """Run the grid; print a table per situation; choose and print the stiffest stable."""
    from graspil_ros.control.servo import SERVO_GAINS, ServoGains
    from graspil_ros.reproduction.demonstrate import DEMO_OBJECT
    from graspil_ros.sim.world import World

    rows = []
    start = time.monotonic()
    with World(DEMO_OBJECT) as world:
        for kp in args.kp:
            for kd in args.kd:
                gains = ServoGains(kp=kp, kd=kd, kp_rest=kp / 2, kd_rest=kd)
                for situation in ('free', 'contact'):
                    for d in args.delays:
                        r = step_response(world, gains, d, situation, args.hold)
                        r.update(kp=kp, kd=kd, delay=d, situation=situation)
                        rows.append(r)
                common.say(f'  kp {kp:g}, kd {kd:g}: ' + ', '.join(
                    f'{r["situation"]} d={r["delay"]} '
                    f'{"stable" if r["stable"] else "UNSTABLE"}'
                    for r in rows if r['kp'] == kp and r['kd'] == kd)
                    + f' ({time.monotonic() - start:.0f} s)')
    stable_at = {}
    for r in rows:
        key = (r['kp'], r['kd'])
        ok = stable_at.setdefault(key, {})
        ok[(r['situation'], r['delay'])] = r['stable']
    dmax = max(args.delays)
    chosen = [k for k, v in stable_at.items()
              if all(v.get((s, d), False) for s in ('free', 'contact')
                     for d in args.delays if d <= dmax)]
    best = max(chosen, key=lambda k: (k[0], k[1])) if chosen else None
    common.say('')
    common.say(f'{"kp":>6} {"kd":>7} | ' + ' '.join(
        f'{s[:4]} d={d}' for s in ('free', 'contact') for d in args.delays))
    for (kp, kd), v in stable_at.items():
        common.say(f'{kp:>6g} {kd:>7g} | ' + ' '.join(
            f'{"ok" if v.get((s, d)) else "--":>8}' for s in ('free', 'contact')
            for d in args.delays))
    common.say('')
    common.say(f'stiffest gains of the grid stable in both situations up to d = {dmax}: '
               + (f'kp {best[0]:g}, kd {best[1]:g}' if best else 'none'))
    common.say(f'the servo in use (control/servo.py): kp {SERVO_GAINS.kp:g}, kd '
               f'{SERVO_GAINS.kd:g}, kp_rest {SERVO_GAINS.kp_rest:g}, kd_rest '
               f'{SERVO_GAINS.kd_rest:g}')
    if args.json:
        common.write_json(args.json, {
            'params': {'kp': args.kp, 'kd': args.kd, 'delays': args.delays,
                       'kp_rest': 'kp / 2', 'kd_rest': 'kd', 'hold_s': args.hold,
                       'settle_window_s': SETTLE_WINDOW, 'settled_rms_rad_s': SETTLED_RMS,
                       'object': {'radius': DEMO_OBJECT.radius, 'mass': DEMO_OBJECT.mass}},
            'rows': rows,
            'stiffest_stable': None if best is None else {'kp': best[0], 'kd': best[1]},
            'servo': {'kp': SERVO_GAINS.kp, 'kd': SERVO_GAINS.kd,
                      'kp_rest': SERVO_GAINS.kp_rest, 'kd_rest': SERVO_GAINS.kd_rest}})
    return 0
