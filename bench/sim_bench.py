"""Real-time factor of the simulator: a full scripted grasp vs bare stepSimulation.

A full grasp (close, squeeze to sigma = 3.2 N, lift 10 cm, hold 2 s) of the 0.40 kg, 4 cm
sphere at 1 ms steps, with the haptic rendering and the scripted grasp's controller (the
hand's servo, equation (4), and the PI of equation (5)) in the loop, timed against
PyBullet's bare ``stepSimulation`` on the same scene (the floor) for the same number of
steps, in the same run. The floor replays the grasp's sleep and wake events at the same
steps (the fingers outside the grasp sleep when still, ``WorldParams.sleep_fingers``), so
it has the same bodies asleep for as long; a second floor keeps every finger awake (what
PyBullet costs for this hand without the world's management). Each is repeated and the
best repetition counts (the machine is shared), by wall clock and by process CPU time.
Prints progress; ``--json PATH`` writes ``{"rtf": ..., "floor_rtf": ..., "ratio": ...}``
plus ``floor_awake_rtf`` and ``ratio_awake``, the CPU-time figures (``*_cpu``), the
per-step costs and the load average. It imports the package from this checkout.

The ceiling: the full grasp's own PyBullet calls (every step's torque writes, state reads,
palm target, sleep changes and ``stepSimulation``, recorded once) are replayed with nothing
around them, from the same reset: ``engine_us_per_step`` (``engine_cpu_us_per_step``) is
what the grasp costs in the engine, and ``ratio_ceiling`` (``ratio_ceiling_cpu``) the floor
over it, the most any Python that keeps these calls could reach. Replayed again with the
least Python a step with its state in arrays needs around them (each joint read unpacked
into an array, two compiled calls a step, each torque write's list made from an array):
``glue_us_per_step`` and ``ratio_glue``, the most such a step could reach with no
bookkeeping and no controller at all.

``--profile``: after the timed runs, the same grasp once more with every stage of the step
timed (``bench/step_profile.py``: the engine calls, the state reads, the compiled contact
rendering and sphere, the limits, sleeping, the scripted grasp's servo and equation (5)),
and hand_sim's lock-step step (``SimSession``: the effort command's bounds, the session, the
world step and the state messages, built for every step as in lock-step); each stage's
mean and p99 in us per step are printed and go into the JSON under ``"profile"``.

Usage: ``.venv/bin/python bench/sim_bench.py [--repeats 3] [--json PATH] [--plot PNG]
[--profile]``
"""

import argparse
import json
import os
from pathlib import Path
import sys
import time

# measure this checkout, not whatever copy of the package is installed in the venv
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))      # step_profile

from numba import njit  # noqa: E402
import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402

from graspil_ros.sim import ObjectParams, World  # noqa: E402
from graspil_ros.sim.scripted import plan_grasp, ScriptedGrasp  # noqa: E402
from graspil_ros.sim.world import SLEEP_STATE, WAKE_STATE  # noqa: E402


def full_grasp(world, plan, trace=None):
    """Run one scripted grasp; return (steps, wall s, cpu s, held)."""
    world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
    ctl = ScriptedGrasp(plan)
    t0, c0 = time.perf_counter(), time.process_time()
    step = world.step
    if trace is None:
        while not ctl.done:
            step(ctl(world))
    else:
        while not ctl.done:
            step(ctl(world))
            if world.steps % 10 == 0:
                trace.append((world.time, world.sigma(), world.object_pose()[0][2]))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    held = world.in_contact('thumb') and world.in_contact('index') and \
        world.object_pose()[0][2] > 0.12
    return world.steps, wall, cpu, held


def bare_steps(world, plan, n, events=()):
    """Step the same scene ``n`` times with nothing but stepSimulation.

    ``events``: the full grasp's (step, body, asleep) changes, replayed at the same steps,
    so the floor's bodies sleep when and as long as they did in the grasp.
    """
    world.reset(palm_position=plan.palm_position, q_act=plan.q_inside)
    c = world.client
    ids = world.body_ids
    for body in ids:    # awake, whatever an earlier replay left behind the world's back
        pb.changeDynamics(body, -1, activationState=WAKE_STATE, physicsClientId=c)
    plan_ = {}
    for step, bi, asleep in events:
        plan_.setdefault(step, []).append((ids[bi], SLEEP_STATE if asleep else WAKE_STATE))
    step = pb.stepSimulation
    change = pb.changeDynamics
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(n):
        todo = plan_.get(k)
        if todo:
            for body, state in todo:
                change(body, -1, activationState=state, physicsClientId=c)
        step(physicsClientId=c)
    return time.perf_counter() - t0, time.process_time() - c0


#: the PyBullet functions a step calls (World.step and the reads); ``replay_engine_calls``
ENGINE_CALLS = ('stepSimulation', 'getJointStates', 'getBasePositionAndOrientation',
                'getBaseVelocity', 'setJointMotorControlArray', 'setJointMotorControl2',
                'changeConstraint', 'changeDynamics', 'resetBasePositionAndOrientation')


def record_engine_calls(world, plan):
    """Run one scripted grasp and return every PyBullet call it made, in order.

    ``[(function, args, kwargs)]`` of the :data:`ENGINE_CALLS` made after the reset: what
    the grasp asks of the engine, with the torques, targets and reads of each step.
    """
    calls, undo = [], []
    for name in ENGINE_CALLS:
        fn = getattr(pb, name)

        def recorder(*args, _fn=fn, **kwargs):
            calls.append((_fn, args, kwargs))
            return _fn(*args, **kwargs)
        setattr(pb, name, recorder)
        undo.append((name, fn))
    try:
        world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
        calls.clear()                 # the reset's calls are not the steps'
        ctl = ScriptedGrasp(plan)
        while not ctl.done:
            world.step(ctl(world))
    finally:
        for name, fn in undo:
            setattr(pb, name, fn)
    return calls


@njit(cache=False)
def _entry(values, flags):
    """Do nearly nothing with two arrays: the cost of entering one compiled call."""
    total = 0.0
    for k in range(4):
        total += values[k] * flags[k]
    return total


def replay_engine_calls(world, plan, calls, glue=False):
    """Make the recorded engine calls again with nothing else; return (wall s, cpu s).

    The same calls with the same arguments from the same reset give the same physics (the
    engine is deterministic): their time is what the full grasp costs in the engine, the
    ceiling of any Python around it that keeps these calls (``ratio_ceiling``).

    ``glue``: and the least Python a step with its state in arrays needs around them: each
    joint-state read unpacked into a (2, n) array, two compiled calls per step (before and
    after the engine step: :func:`_entry`, entered and left) and each torque write's values
    made a list from an array (``ratio_glue``: the most such a step could reach).
    """
    rows = np.zeros((2, 8))
    values, flags = np.ones(4), np.ones(4, np.int64)
    torques = np.zeros(4)
    _entry(values, flags)                       # compiled before the clock starts
    step, read, write = pb.stepSimulation, pb.getJointStates, pb.setJointMotorControlArray
    world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
    t0, c0 = time.perf_counter(), time.process_time()
    if glue:
        for fn, args, kwargs in calls:
            if fn is step:
                _entry(values, flags)
                fn(*args, **kwargs)
                _entry(values, flags)
            elif fn is read:
                pos, vel, _, _ = zip(*fn(*args, **kwargs))
                rows[:, :len(pos)] = (pos, vel)
            elif fn is write:
                torques.tolist()
                fn(*args, **kwargs)
            else:
                fn(*args, **kwargs)
    else:
        for fn, args, kwargs in calls:
            fn(*args, **kwargs)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    # the engine's palm target is the replay's last one, not the one the world set at the
    # reset: tell the world (else its next reset, to the same start, would not move it back
    # and the hand would stay up, above the sphere); its reads of this state are stale
    last = [args for fn, args, _ in calls if fn is pb.changeConstraint]
    if last:
        world.set_palm_target(last[-1][1], last[-1][2])
    world.invalidate()
    return wall, cpu


def profile_grasp(world, plan):
    """Profile one scripted grasp, stage by stage; return the StageProfile."""
    from step_profile import patch_world_step, StageProfile

    from graspil_ros.control.servo import HandServo
    from graspil_ros.control.tension import TensionPI
    from graspil_ros.sim import analysis, scripted
    from graspil_ros.sim.world import World
    prof = StageProfile()
    with prof.active():
        patch_world_step(prof)
        prof.patch(scripted.ScriptedGrasp, '__call__', 'controller: scripted grasp')
        for name in ('joint_torques', 'motor_torques'):     # numpy before Dec 23, compiled
            if name in HandServo.__dict__:
                prof.patch(HandServo, name, 'controller: servo, equation (4)')
        prof.patch(TensionPI, 'finger_forces6', 'controller: equation (5) PI')
        prof.patch(World, 'jacobian_transpose', 'controller: J^T F (compiled)')
        if 'jacobians_transpose' in World.__dict__:
            prof.patch(World, 'jacobians_transpose', 'controller: J^T F (compiled)')
        if 'pair_tension_torques' in World.__dict__:     # Dec 23 on: eq. (5) with J^T F
            prof.patch(World, 'pair_tension_torques',
                       'controller: equation (5) PI and J^T F (compiled)')
        prof.patch(analysis.GraspAnalysis, 'virtual_link', 'controller: virtual link')
        prof.patch(analysis.GraspAnalysis, 'in_contact', 'controller: contact flags')
        world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
        ctl = ScriptedGrasp(plan)
        step = world.step
        while not ctl.done:
            prof.start()
            step(ctl(world))
            prof.end()
    return prof


def profile_hand_sim(world, plan, steps):
    """Profile hand_sim's lock-step step: the command, the session's step, the messages.

    The efforts come from the scripted grasp's controller (timed apart, not part of
    hand_sim); every step builds the state messages as lock-step does (the full state at
    hand_sim's 250 Hz ``state_rate``, joints, tension and /clock between).
    """
    from step_profile import patch_world_step, StageProfile

    from graspil_ros.ros import messages
    from graspil_ros.sim import analysis, session
    from graspil_ros.sim.schedule import StateSchedule
    prof = StageProfile()
    sim = session.SimSession(world, session.SessionParams(realtime=False))
    state = messages.SimState()
    due = StateSchedule()
    due.set_rates(1.0 / world.dt, 250.0, 0.0, 0.0)

    def build(full):
        return list(state.build(world, sim.clock, 'world', full))
    with prof.active():
        patch_world_step(prof)
        prof.patch(session.SimSession, 'command_efforts', 'hand_sim: bounds of the command')
        prof.patch(session.SimSession, 'torques', 'hand_sim: servo or efforts')
        prof.patch(session.SimSession, 'step', 'hand_sim: session step')
        prof.patch(analysis.GraspAnalysis, 'contacts', 'messages: contact records')
        prof.patch(messages, 'tension_report', 'messages: tension report')
        build = prof.timed('messages: building', build)
        sim.reset(palm_position=plan.palm_position, q_act=plan.q_open)
        ctl = ScriptedGrasp(plan)
        ctl_step = prof.timed('(controller, not hand_sim)', ctl)
        for _ in range(steps):
            if ctl.done:
                break
            prof.start()
            ok, why = sim.command_efforts(ctl_step(world), 0.0)
            if not ok:
                raise RuntimeError(why)
            if sim.step(0.0):
                raise RuntimeError(sim.last_blowup)
            due.step(world.steps)
            build(due.state)
            due.clear()
            prof.end()
    return prof


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--json', metavar='PATH')
    parser.add_argument('--plot', metavar='PATH', help='PNG of the traced grasp (timed apart)')
    parser.add_argument('--profile', action='store_true',
                        help="also time every stage of the step and of hand_sim's step")
    args = parser.parse_args(argv)
    world = World(ObjectParams(radius=0.04, mass=0.40, friction=1.0))
    plan = plan_grasp(world.kin, 0.04)
    full, floor, awake, replay, glued = [], [], [], [], []
    calls = None
    for rep in range(args.repeats):
        steps, wall, cpu, held = full_grasp(world, plan)
        full.append((wall, cpu))
        print(f'[{rep + 1}/{args.repeats}] full grasp: {steps} steps in {wall:.2f} s '
              f'(rtf {steps * world.dt / wall:.1f}, held={held})', flush=True)
        if not held:
            print('error: the scripted grasp did not hold the sphere', file=sys.stderr)
            return 1
        events = list(world.sleep_events)
        bw, bc = bare_steps(world, plan, steps, events)
        floor.append((bw, bc))
        aw, ac = bare_steps(world, plan, steps)
        awake.append((aw, ac))
        if calls is None:
            calls = record_engine_calls(world, plan)
        replay.append(replay_engine_calls(world, plan, calls))
        glued.append(replay_engine_calls(world, plan, calls, glue=True))
        print(f'[{rep + 1}/{args.repeats}] bare stepSimulation: {steps} steps in {bw:.2f} s '
              f'(rtf {steps * world.dt / bw:.1f}; every finger awake: rtf '
              f'{steps * world.dt / aw:.1f}); its {len(calls)} engine calls replayed '
              f'alone: rtf {steps * world.dt / replay[-1][0]:.1f}, with the least glue: rtf '
              f'{steps * world.dt / glued[-1][0]:.1f}', flush=True)
    sim_time = steps * world.dt
    rtf = sim_time / min(w for w, _ in full)
    floor_rtf = sim_time / min(w for w, _ in floor)
    result = {
        'rtf': round(rtf, 2), 'floor_rtf': round(floor_rtf, 2),
        'ratio': round(rtf / floor_rtf, 3),
        'rtf_cpu': round(sim_time / min(c for _, c in full), 2),
        'floor_rtf_cpu': round(sim_time / min(c for _, c in floor), 2),
        'us_per_step': round(1e6 * min(w for w, _ in full) / steps, 1),
        'floor_us_per_step': round(1e6 * min(w for w, _ in floor) / steps, 1),
        'cpu_us_per_step': round(1e6 * min(c for _, c in full) / steps, 1),
        'floor_cpu_us_per_step': round(1e6 * min(c for _, c in floor) / steps, 1),
        'floor_awake_rtf': round(sim_time / min(w for w, _ in awake), 2),
        'floor_awake_rtf_cpu': round(sim_time / min(c for _, c in awake), 2),
        'steps': steps, 'dt': world.dt, 'repeats': args.repeats,
        'load_average': round(os.getloadavg()[0], 2),
    }
    result['ratio_cpu'] = round(result['rtf_cpu'] / result['floor_rtf_cpu'], 3)
    # the grasp's own engine calls replayed with nothing around them: the most any Python
    # making the same calls could reach (by wall clock and CPU time, best repetition)
    result['engine_calls_per_step'] = round(len(calls) / steps, 2)
    result['engine_us_per_step'] = round(1e6 * min(w for w, _ in replay) / steps, 1)
    result['engine_cpu_us_per_step'] = round(1e6 * min(c for _, c in replay) / steps, 1)
    result['ratio_ceiling'] = round(min(w for w, _ in floor) / min(w for w, _ in replay), 3)
    result['ratio_ceiling_cpu'] = round(min(c for _, c in floor) / min(c for _, c in replay),
                                        3)
    # and with the least Python a step needs around them (replay_engine_calls, glue)
    result['glue_us_per_step'] = round(1e6 * min(w for w, _ in glued) / steps, 1)
    result['glue_cpu_us_per_step'] = round(1e6 * min(c for _, c in glued) / steps, 1)
    result['ratio_glue'] = round(min(w for w, _ in floor) / min(w for w, _ in glued), 3)
    result['ratio_glue_cpu'] = round(min(c for _, c in floor) / min(c for _, c in glued), 3)
    result['ratio_awake'] = round(rtf / result['floor_awake_rtf'], 3)
    result['ratio_awake_cpu'] = round(result['rtf_cpu'] / result['floor_awake_rtf_cpu'], 3)
    if args.profile:
        grasp = profile_grasp(world, plan)
        print(grasp.text('profile: the full scripted grasp, per step'), flush=True)
        node = profile_hand_sim(world, plan, steps)
        print(node.text("profile: hand_sim's lock-step step (SimSession), per step"),
              flush=True)
        result['profile'] = {'full_grasp': grasp.as_dict(), 'hand_sim': node.as_dict()}
    print(json.dumps({k: v for k, v in result.items() if k != 'profile'}))
    if args.plot:
        trace = []
        full_grasp(world, plan, trace)
        _plot(trace, result, args.plot)
    if args.json:
        with open(args.json, 'w') as fh:
            json.dump(result, fh, indent=2)
    world.close()
    return 0


def _plot(trace, result, path):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    t, sigma, z = np.array(trace).T
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6))
    a.plot(t, sigma, label='sigma (N)')
    a.plot(t, 10 * (z - z[0]), label='sphere lift (dm)')
    a.axhline(3.2, ls=':', c='k')
    a.set_xlabel('sim time (s)')
    a.legend()
    a.set_title('scripted grasp: close, squeeze, lift, hold')
    b.bar(['full grasp', 'bare step,\nsame sleep', 'bare step,\nall awake'],
          [result['rtf'], result['floor_rtf'], result['floor_awake_rtf']],
          color=['C0', 'C7', 'C7'])
    b.axhline(10.0, ls='--', c='C3', label='target rtf 10')
    b.set_ylabel('real-time factor')
    b.legend()
    b.set_title(f"ratio {result['ratio']:.2f} (all awake: {result['ratio_awake']:.2f})")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    print(f'plot: {path}')


if __name__ == '__main__':
    sys.exit(main())
