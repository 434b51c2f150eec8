"""``graspil record-demos``: record the demonstration set through the real pipeline.

The node graph of paper Fig. 1 runs as separate processes on an isolated DDS domain
(:class:`graspil_ros.ros.launch.Graph`): emulated CyberGlove, Flock of Birds and
CyberGrasp on pseudo-terminals -> ``cyberglove_driver``, ``fob_driver`` ->
``hand_mapper`` -> ``hand_sim`` in teleoperation mode (position control only) ->
``~/fingertip_forces`` -> ``cybergrasp_driver`` -> the emulated CyberGrasp; the
``recorder`` writes one bag per demonstration through its services.

The operator is a **scripted model of a person, not a person** (every bag says
``synthetic: true`` and ``operator: scripted-operator-<seed>`` in its metadata). One
process wears all three emulated devices, as one person wears glove, tracker and
exoskeleton; per demonstration it draws, from a seeded generator, the variability of a
person. Every parameter is a stated assumption or comes from the literature named; none
was chosen for, or adjusted to, an experiment's outcome (docs/recording.md, "The synthetic
operator"):

* timing (assumption: a slow, deliberate teleoperated pinch and lift, about 8-9 s as the
  paper's demonstrations are several seconds long): reach, grasp, lift and hold durations
  normal around 2.0 / 1.5 / 3.0 / 2.0 s, sd 0.2-0.3 s;
* amplitude (assumption): start position of the arm (+-3 cm), lift height (6-10 cm), how
  far the fingers close before contact (0.9-1.1 of the planned closure), a few mm of aim
  error (and 8-14 mm below the sphere's equator, where a person takes a sphere);
* per-finger variation (assumption): a person does not close two fingers alike; the
  index closes ``1 + b/2`` and the thumb ``1 - b/2`` times the common closure, with ``b``
  normal, sd 0.1 (10 %), clipped to +-0.25, drawn per demonstration. Nothing makes the
  two fingers' forces equal: what they press is what the simulator renders;
* squeeze force: a target grip force (uniform 2.6-3.6 N; grip forces of a few newton
  hold objects of a few hundred grams with a safety margin, Johansson & Westling, Exp
  Brain Res 56, 1984) reached by feel: after contact the operator keeps tightening,
  ``dc/dt = k max(0, F_target - F_felt)``, where ``F_felt`` is the mean of what the
  emulated CyberGrasp applies to thumb and index (the haptic forces the simulator
  rendered) delayed by a human reaction time (uniform 0.12-0.25 s, voluntary responses
  to a touch cue), and does not lift before the grip feels firm (85 % of the target,
  waiting at most 2.0 s);
* tremor: physiological tremor, 8-12 Hz (Elble & Koller, Tremor, 1990), 0.5-1.5 mrad at
  the finger joints and 0.1-0.3 mm at the palm (assumption: the order of physiological
  tremor amplitudes), plus sensor noise (0.2 of the tremor amplitude).

The sets: ``bags/paper/demo_01..04`` (four demonstrations, as in paper section VI) and
``bags/set10/demo_01..10``. ``--max-mb`` (default 8) is checked at the end.
"""

from dataclasses import asdict
import json
import math
from pathlib import Path
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from graspil_ros.operator.model import (
    FollowedClock,
    glove_geometry,
    mapper_ranges,
    MAX_WAIT_S,
    Operator,
    OperatorPlan,
    sample_plan,
)

NAME = 'record-demos'
HELP = ('record the demonstration set (scripted synthetic operator -> emulated devices -> '
        'drivers -> mapper -> simulator -> recorder)')

SETS = (('paper', 4), ('set10', 10))
OBJECT_RADIUS = 0.04
OBJECT_MASS = 0.24
#: hand_sim parameters of the demonstrations: 30 Hz state topics keep the 14 bags under
#: 8 MB; at most 5 physics steps per timer tick, so that on a loaded machine the
#: simulator runs slower than real time (the operator follows its clock) instead of
#: stepping 50 ms at a time against a stale palm target, which shakes the sphere loose.
#: The position control of the demonstrations is the hand's one servo (hand_sim's
#: defaults, control/servo.py), the same as in every reproduction.
SIM_PARAMS = {'state_rate': 30.0, 'marker_rate': 0.0, 'max_catch_up': 5}


# -- the operator model lives in graspil_ros.operator.model ----------------------------------
def operator_main(argv):
    """Operator process: the three emulated devices on pty links; plans, clock on stdin."""
    from graspil_ros.devices.cyberglove import SENSORS_22
    from graspil_ros.devices.emulators import (
        FobEmulator,
        GloveEmulator,
        GraspEmulator,
        PtyEndpoint,
    )
    from graspil_ros.mapping.calibration import Calibration
    glove_link, fob_link, grasp_link, geometry_json = argv
    geometry = json.loads(geometry_json)
    grasp = GraspEmulator(PtyEndpoint(grasp_link), rate_hz=50.0)
    clock = FollowedClock()
    operator = Operator.from_geometry(geometry, SENSORS_22, felt=lambda: grasp.applied[:2],
                                      clock=clock.now)
    operator.on_firm = lambda wait: print(f'FIRM {wait:.4f}', flush=True)
    glove = GloveEmulator(PtyEndpoint(glove_link), operator, Calibration.load(), rate_hz=50.0)
    fob = FobEmulator(PtyEndpoint(fob_link), operator, rate_hz=100.0)
    for emulator in (grasp, glove, fob):
        emulator.start_thread()
    print('READY', flush=True)
    try:
        for line in sys.stdin:
            msg = json.loads(line)
            if msg.get('quit'):
                break
            if 'clock' in msg:
                clock.update(msg['clock'], msg['wall'])
                continue
            plan = OperatorPlan.from_dict(msg['plan'])
            operator.set_plan(plan, msg['t0'])
            print(f'PLAN {plan.seed}', flush=True)
    finally:
        for emulator in (glove, fob, grasp):
            emulator.stop()
    return 0


# -- the command -----------------------------------------------------------------------------
def add_arguments(parser):
    """Register the options of ``graspil record-demos``."""
    parser.add_argument('--out', default='bags', help='output directory (default bags/)')
    parser.add_argument('--seed', type=int, default=2026, help='operator model seed')
    parser.add_argument('--sets', default='paper:4,set10:10',
                        help='NAME:COUNT list of sets (default paper:4,set10:10)')
    parser.add_argument('--storage', default='mcap', choices=('mcap', 'sqlite3'))
    parser.add_argument('--compression', default='zstd', choices=('none', 'zstd'))
    parser.add_argument('--max-mb', type=float, default=8.0,
                        help='fail if all bags together exceed this (default 8)')
    parser.add_argument('--sim-param', action='append', default=[], metavar='K:=V',
                        help='extra hand_sim parameter (repeatable)')
    parser.add_argument('--logs', default='', help='keep node logs in this directory')


def _parse_sets(text):
    sets = []
    for item in text.split(','):
        name, _, count = item.partition(':')
        if not name or not count.isdigit() or int(count) < 1:
            raise ValueError(f'bad set {item!r}; write NAME:COUNT, e.g. paper:4')
        sets.append((name, int(count)))
    return sets


def _sim_params(items):
    out = {}
    for item in items:
        key, sep, value = item.partition(':=')
        if not sep:
            raise ValueError(f'bad --sim-param {item!r}; write key:=value')
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def run(args):
    """Record every set; return 0 when all bags were written and fit the size limit."""
    try:
        sets = _parse_sets(args.sets)
        sim_params = _sim_params(args.sim_param)
    except ValueError as err:
        print(f'graspil record-demos: {err}')
        return 2
    out = Path(args.out)
    clash = [out / name for name, _ in sets if (out / name).exists()]
    if clash:
        print(f'graspil record-demos: {clash[0]} exists; bags are never overwritten '
              '(remove it or choose --out)')
        return 2
    logs = Path(args.logs) if args.logs else Path(tempfile.mkdtemp(prefix='graspil_demos_'))
    rng = np.random.default_rng(args.seed)
    plans = {name: [sample_plan(rng, args.seed * 1000 + 100 * k + i)
                    for i in range(count)] for k, (name, count) in enumerate(sets)}
    attempts = []
    try:
        results = record_sets(out, plans, logs, storage=args.storage,
                              compression=args.compression, sim_params=sim_params,
                              operator_command=[sys.executable, '-m', __name__, '--operator'],
                              object_radius=OBJECT_RADIUS, object_mass=OBJECT_MASS,
                              log=attempts)
    except RuntimeError as err:
        print(f'graspil record-demos: {err}\n(node logs in {logs})')
        return 1
    from graspil_ros import __version__
    manifest = {
        'generator': f'graspil record-demos (graspil_ros {__version__})',
        'synthetic': True,
        'operator': 'scripted model of a person (graspil_ros.commands.record_demos), '
                    'not a person',
        'seed': args.seed, 'sets': dict(sets),
        'object': {'radius': OBJECT_RADIUS, 'mass': OBJECT_MASS},
        'hand_sim': {**SIM_PARAMS, **sim_params},
        'attempts': attempts,
    }
    (out / 'record_demos.json').write_text(json.dumps(manifest, indent=1))
    total = sum(f.stat().st_size for f in out.rglob('*') if f.is_file()) / 1e6
    for bags in results.values():
        for bag, count, duration in bags:
            print(f'{bag}: {count} messages, {duration:.2f} s')
    print(f'{sum(len(b) for b in results.values())} bags, {total:.2f} MB in {out}')
    if not args.logs:
        shutil.rmtree(logs, ignore_errors=True)
    if total > args.max_mb:
        print(f'graspil record-demos: the bags take {total:.2f} MB > --max-mb {args.max_mb}')
        return 1
    return 0


# -- the node graph ---------------------------------------------------------------------------
RECORDED = ('/cyberglove/joint_states', '/hand_sim/joint_targets', '/hand_sim/palm_target',
            '/hand_sim/palm_pose', '/hand_sim/joint_states',
            '/hand_sim/contacts', '/hand_sim/tension', '/hand_sim/fingertip_forces',
            '/hand_sim/object_pose')
LEAD_S = 1.2          # s of rest in the start pose before each reach (the sim settles)


class _Operator:
    """The operator process (three emulated devices) and its plan pipe."""

    def __init__(self, command, links):
        self.proc = subprocess.Popen(command + [str(x) for x in links], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)
        self._expect('READY', 30.0)

    def _expect(self, word, timeout):
        deadline = time.monotonic() + timeout
        line = ''
        while time.monotonic() < deadline:
            ready, _, _ = select.select([self.proc.stdout], [], [],
                                        max(0.0, deadline - time.monotonic()))
            line = self.proc.stdout.readline() if ready else ''
            if line.startswith(word):
                return
            if not line.startswith('FIRM'):
                break
        self.stop()
        raise RuntimeError(f'the operator process did not say {word} (said {line!r})')

    def send_clock(self, sim, wall):
        try:
            self.proc.stdin.write(json.dumps({'clock': sim, 'wall': wall}) + '\n')
            self.proc.stdin.flush()
        except OSError:
            pass

    def perform(self, plan, t0):
        self.wait = None
        self.proc.stdin.write(json.dumps({'plan': asdict(plan), 't0': t0}) + '\n')
        self.proc.stdin.flush()
        self._expect('PLAN', 10.0)

    def poll(self):
        """Read what the operator reported (the wait for a firm grip, s) without blocking."""
        while select.select([self.proc.stdout], [], [], 0)[0]:
            line = self.proc.stdout.readline()
            if not line:
                return
            if line.startswith('FIRM'):
                self.wait = float(line.split()[1])

    def stop(self):
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write(json.dumps({'quit': True}) + '\n')
                self.proc.stdin.flush()
                self.proc.wait(5)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait(5)


def _set_parameter(graph, node, name, value):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    param = Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                      string_value=value))
    res = graph.call(SetParameters, f'/{node}/set_parameters',
                     SetParameters.Request(parameters=[param]))
    if not res.results[0].successful:
        raise RuntimeError(f'{node}: cannot set {name}: {res.results[0].reason}')


def _recorder_ready(graph):
    for topic in RECORDED:
        infos = graph.node.get_subscriptions_info_by_topic(topic)
        if not any(i.node_name == 'recorder' for i in infos):
            return False
    return True


def start_pipeline(graph, links, out, storage, compression, sim_params, sim=True,
                   mapper_params=None):
    """Start drivers, mapper, simulator (teleoperation) and recorder on ``graph``.

    All processes are started at once and then waited for together (each node's
    start-up, ~0.5-2 s, overlaps the others').
    """
    glove, fob, grasp = (str(x) for x in links)
    cal = str(Path(graph.log_dir) / 'no_user_calibration.yaml')   # nominal calibration
    procs = [
        graph.start('cyberglove_driver', params={'port': glove, 'calibration_file': cal}),
        graph.start('fob_driver', params={'port': fob, 'format': 'position_quaternion'}),
        graph.start('hand_mapper', params={'calibration.file': cal, **(mapper_params or {})}),
    ]
    topics = ['/cyberglove/joint_states', '/fob/pose', '/hand_sim/joint_targets',
              '/hand_sim/palm_target']
    services = ['/recorder/start', '/recorder/stop']
    if sim:
        procs.append(graph.start('hand_sim', params=dict(sim_params)))
        topics += ['/hand_sim/joint_states', '/hand_sim/fingertip_forces']
        services += ['/hand_sim/reset', '/hand_sim/set_object']
    procs.append(graph.start('cybergrasp_driver', params={'port': grasp}, ros_args=[
        '-r', '/cybergrasp/command:=/hand_sim/fingertip_forces']))
    procs.append(graph.start('recorder', params={
        'output_dir': str(out), 'storage': storage, 'compression': compression,
        'recover_on_start': False, 'flush_period': 1.0}))
    graph.wait_for(topics=topics, services=services, timeout=90, watch=procs)


class SimClock:
    """The simulator's ``/clock`` as seen by the orchestrator, forwarded to the operator."""

    def __init__(self, graph, operator):
        from rosgraph_msgs.msg import Clock

        from graspil_ros.ros import qos
        self.sim = None
        self.operator = operator
        graph.node.create_subscription(Clock, '/clock', self._on_clock, qos.RELIABLE)
        graph.node.create_timer(0.02, self._forward)

    def _on_clock(self, msg):
        self.sim = msg.clock.sec + msg.clock.nanosec * 1e-9

    def _forward(self):
        if self.sim is not None:
            self.operator.send_clock(self.sim, time.time())

    def now(self):
        """Latest simulator time (s), or wall time without a simulator."""
        return time.time() if self.sim is None else self.sim


def record_one(graph, operator, clock, plan, name, set_name, radius, mass, sim=True):
    """Reset the world, let the operator perform ``plan``, record it as bag ``name``."""
    from diagnostic_msgs.msg import KeyValue
    from std_srvs.srv import Trigger

    from graspil_interfaces.srv import SetObject, StartRecording, StopRecording
    if sim:
        res = graph.call(SetObject, '/hand_sim/set_object', SetObject.Request(
            radius=radius, mass=mass, stiffness=math.nan, damping=math.nan,
            friction=math.nan))                          # NaN keeps (SetObject.srv)
        if not res.success:
            raise RuntimeError(f'hand_sim refused the sphere: {res.message}')
        res = graph.call(Trigger, '/hand_sim/reset', Trigger.Request())
        if not res.success:
            raise RuntimeError(f'hand_sim did not reset: {res.message}')
    if not graph.spin_until(lambda: clock.sim is not None or not sim, 30):
        raise RuntimeError('no /clock from hand_sim')
    t0 = clock.now() + LEAD_S
    operator.perform(plan, t0)
    patience = 60.0 + 20.0 * (LEAD_S + plan.duration + MAX_WAIT_S)   # a slow simulator
    graph.spin_until(lambda: clock.now() >= t0 - 0.3, patience)
    meta = {'synthetic': 'true', 'set': set_name,
            'operator_model': 'graspil_ros.operator.model.Operator'}
    meta.update({f'plan.{k}': json.dumps(v) for k, v in asdict(plan).items()})
    res = graph.call(StartRecording, '/recorder/start', StartRecording.Request(
        name=name, operator_name=f'scripted-operator-{plan.seed}', object_radius=radius,
        object_mass=mass, metadata=[KeyValue(key=k, value=str(v)) for k, v in meta.items()]))
    if not res.success:
        raise RuntimeError(f'recorder: {res.message}')
    def finished():
        operator.poll()
        wait = MAX_WAIT_S if operator.wait is None else operator.wait
        return clock.now() >= t0 + plan.duration + wait + 0.2

    if not graph.spin_until(finished, patience):
        raise RuntimeError(f'the simulator clock did not reach the end of {name} within '
                           f'{patience:.0f} s')
    stop = graph.call(StopRecording, '/recorder/stop', StopRecording.Request())
    if not stop.success:
        raise RuntimeError(f'recorder: {stop.message}')
    return stop.bag_path, int(stop.message_count), float(stop.duration)


def grasp_check(bag, plan):
    """Did the demonstration lift the sphere and hold it? Read back from the bag."""
    from rosbags.highlevel import AnyReader

    from graspil_ros.bags.typestore import typestore
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == '/hand_sim/object_pose']
        z = np.array([reader.deserialize(raw, c.msgtype).pose.position.z
                      for c, _, raw in reader.messages(connections=conns)])
    if len(z) < 10:
        return {'ok': False, 'reason': 'no object poses recorded'}
    rise = float(z.max() - z[0])
    end = float(z[-len(z) // 10:].mean() - z[0])
    out = {'rise_m': round(rise, 4), 'final_rise_m': round(end, 4)}
    if rise < 0.5 * plan.lift_height:
        out.update(ok=False, reason=f'the sphere rose only {rise * 100:.1f} cm')
    elif end < 0.5 * plan.lift_height:
        out.update(ok=False, reason='the sphere was dropped before the end of the hold')
    else:
        out.update(ok=True, reason='lifted and held')
    return out


def record_sets(out, plans, logs, storage='mcap', compression='zstd', sim_params=None,
                operator_command=None, object_radius=OBJECT_RADIUS, object_mass=OBJECT_MASS,
                sim=True, progress=print, attempts=3, log=None):
    """Run the whole pipeline once and record every plan of every set; return the bags.

    A demonstration in which the sphere was not lifted and held is discarded and tried
    again with a new draw of the operator's variability (at most ``attempts`` times; the
    last attempt is kept either way). Every attempt is appended to ``log``.
    """
    log = [] if log is None else log
    from graspil_ros.ros.launch import Graph
    out = Path(out)
    links_dir = Path(tempfile.mkdtemp(prefix='graspil_ptys_'))
    links = [links_dir / 'glove.tty', links_dir / 'fob.tty', links_dir / 'grasp.tty']
    import yaml

    from graspil_ros.ros.launch import config_file
    mapping = yaml.safe_load(config_file('hand_mapper').read_text())[
        'hand_mapper']['ros__parameters']['mapping']
    geometry = glove_geometry(object_radius, mapping)
    command = operator_command or [sys.executable, '-m', __name__, '--operator']
    operator = _Operator(command, links + [json.dumps(
        {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in geometry.items()})])
    results = {}
    try:
        with Graph(log_dir=logs) as graph:
            signal.signal(signal.SIGINT, signal.default_int_handler)   # Ctrl-C stops it all
            clock = SimClock(graph, operator)
            start_pipeline(graph, links, out, storage, compression,
                           {**SIM_PARAMS, **(sim_params or {})}, sim,
                           mapper_ranges(mapping, geometry))
            if not graph.spin_until(lambda: _recorder_ready(graph) or not sim, 30):
                raise RuntimeError('the recorder did not subscribe to every demonstration '
                                   f'topic {list(RECORDED)}')
            for set_name, set_plans in plans.items():
                (out / set_name).mkdir(parents=True, exist_ok=True)
                _set_parameter(graph, 'recorder', 'output_dir', str((out / set_name).resolve()))
                for i, plan in enumerate(set_plans):
                    name = f'demo_{i + 1:02d}'
                    for attempt in range(1, attempts + 1):
                        if attempt > 1:            # the person tries again, differently
                            plan = sample_plan(np.random.default_rng(plan.seed + 7919),
                                               plan.seed + 7919)
                        progress(f'{set_name}/{name} (attempt {attempt}): '
                                 f'{plan.duration:.1f} s, squeeze {plan.squeeze_n:.2f} N, '
                                 f'closure {plan.closure:.2f}, tremor '
                                 f'{plan.tremor_rad * 1000:.1f} mrad')
                        bag, count, duration = record_one(
                            graph, operator, clock, plan, name, set_name, object_radius,
                            object_mass, sim)
                        check = grasp_check(bag, plan) if sim else {'ok': True}
                        log.append({'set': set_name, 'name': name, 'attempt': attempt,
                                    'kept': check['ok'], 'check': check,
                                    'plan': asdict(plan)})
                        if check['ok'] or attempt == attempts:
                            if not check['ok']:
                                progress(f'  kept although {check["reason"]}')
                            results.setdefault(set_name, []).append(
                                (bag, count, duration))
                            break
                        progress(f'  discarded: {check["reason"]}')
                        shutil.rmtree(bag)
            graph.interrupt_all()
    finally:
        operator.stop()
        shutil.rmtree(links_dir, ignore_errors=True)
    return results


if __name__ == '__main__':
    if len(sys.argv) > 1 and sys.argv[1] == '--operator':
        sys.exit(operator_main(sys.argv[2:]))
