"""``graspil record-demos``: record the demonstration set through the real pipeline.

A thin command over the graph ``config/launch/record_demos.yaml``, started on an isolated
DDS domain (:class:`graspil_ros.ros.launch.Graph`): ``operator_emulator`` (the operator
model wearing an emulated CyberGlove, Flock of Birds and CyberGrasp on pseudo-terminals)
-> ``cyberglove_driver``, ``fob_driver`` -> ``hand_mapper`` -> ``hand_sim`` in
teleoperation mode (position control only) -> ``~/fingertip_forces`` ->
``cybergrasp_driver`` -> the emulated CyberGrasp, whose forces the operator feels; the
``recorder`` writes one bag per demonstration. Per demonstration the command resets the
simulator, calls ``/operator_emulator/perform`` with the plan, starts the recorder 0.3 s
before the reach (on the simulator's clock) and stops it when ``/operator_emulator/phase``
says ``done``.

The operator is a **model of a person, not a person** (every bag says ``synthetic: true``
and ``operator: scripted-operator-<seed>`` in its metadata): the variability of each
demonstration is drawn by :func:`graspil_ros.operator.model.sample_plan` from one seeded
generator, every parameter a stated assumption or sourced (docs/recording.md, "The
synthetic operator"). A demonstration in which the sphere was not lifted and held is
discarded and repeated with a new draw (at most three attempts).

The sphere is the paper's demonstrated one (:func:`demo_sphere`: the ``ObjectParams``
defaults, 4.0 cm, 0.40 kg). Before the graph starts, the command measures the slip force
of the operator's practised grasp of it in an in-process simulation
(:func:`graspil_ros.reproduction.demonstrate.slip_force`), and gives it to the operator,
whose grip target is a safety margin above it; every bag's metadata says both.

The sets: ``bags/paper/demo_01..04`` (four demonstrations, as in paper section VI) and
``bags/set10/demo_01..10``. ``--grasp`` (pinch, tripod, five; default the paper's pinch)
is the grasp type the operator performs and hand_sim analyses (its ``grasp`` parameter:
``/hand_sim/tension`` carries that grasp's links); another grasp than the pinch records
``bags/<grasp>/demo_01..04`` by default, with its manifest ``record_demos_<grasp>.json``.
Each bag's metadata ``grasp`` is read from hand_sim's parameter, the simulator that ran
it. ``--max-mb`` (default 8) is checked at the end, over the sets written.
"""

from dataclasses import asdict
import json
import math
from pathlib import Path
import shutil
import signal
import tempfile
import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from graspil_ros.hand.layout import GRASPS, GraspType, PINCH
from graspil_ros.operator.model import (
    FollowedClock,
    glove_geometry,
    load_mapping,
    mapper_ranges,
    OperatorPlan,
    sample_plan,
)

NAME = 'record-demos'
HELP = ('record the demonstration set (emulated operator -> emulated devices -> drivers -> '
        'mapper -> simulator -> recorder)')

SETS = (('paper', 4), ('set10', 10))
GRAPH = 'record_demos'
#: hand_sim parameters of the demonstrations (also in the graph file, which says why).
SIM_PARAMS = {'state_rate': 30.0, 'marker_rate': 0.0, 'max_catch_up': 5}
RECORDED = ('/cyberglove/joint_states', '/hand_sim/joint_targets', '/hand_sim/palm_target',
            '/hand_sim/palm_pose', '/hand_sim/joint_states',
            '/hand_sim/contacts', '/hand_sim/tension', '/hand_sim/fingertip_forces',
            '/hand_sim/object_pose')
LEAD_S = 1.2          # s of rest in the start pose before each reach (the sim settles)
RECORD_BEFORE_S = 0.3  # s before the reach at which the recording starts


# -- the command -----------------------------------------------------------------------------
def demo_sphere():
    """Return the sphere of the demonstrations: the paper's (``ObjectParams`` defaults).

    :data:`graspil_ros.reproduction.demonstrate.DEMO_OBJECT`, the sphere the simulated
    demonstrations of the experiments use too (imported here: it loads PyBullet).
    """
    from graspil_ros.reproduction.demonstrate import DEMO_OBJECT
    return DEMO_OBJECT


def measure_slip_force(sphere, progress: Callable[[str], None] = print,
                       grasp: GraspType = PINCH) -> float:
    """Slip force (N) of the operator's practised ``grasp`` of ``sphere``, measured in-process."""
    from graspil_ros.reproduction.demonstrate import slip_force
    progress(f'measuring the slip force of the practised {grasp.name} grasp of the '
             f'{sphere.mass:.2f} kg, {sphere.radius * 100:.1f} cm sphere (in-process '
             'simulation)')
    value = slip_force(sphere, grasp=grasp)
    progress(f'slip force {value:.3f} N per finger')
    return value


def add_arguments(parser) -> None:
    """Register the options of ``graspil record-demos``."""
    parser.add_argument('--out', default='bags', help='output directory (default bags/)')
    parser.add_argument('--seed', type=int, default=2026, help='operator model seed')
    parser.add_argument('--grasp', default=PINCH.name, choices=tuple(GRASPS),
                        help="grasp type the operator performs and hand_sim analyses "
                             "(default pinch, the paper's)")
    parser.add_argument('--sets', default='',
                        help='NAME:COUNT list of sets (default paper:4,set10:10 for the '
                             'pinch, <grasp>:4 for another grasp)')
    parser.add_argument('--storage', default='mcap', choices=('mcap', 'sqlite3'))
    parser.add_argument('--compression', default='zstd', choices=('none', 'zstd'))
    parser.add_argument('--max-mb', type=float, default=8.0,
                        help='fail if all bags together exceed this (default 8)')
    parser.add_argument('--sim-param', action='append', default=[], metavar='K:=V',
                        help='extra hand_sim parameter (repeatable)')
    parser.add_argument('--logs', default='', help='keep node logs in this directory')


def _parse_sets(text: str) -> List[Tuple[str, int]]:
    sets = []
    for item in text.split(','):
        name, _, count = item.partition(':')
        if not name or not count.isdigit() or int(count) < 1:
            raise ValueError(f'bad set {item!r}; write NAME:COUNT, e.g. paper:4')
        sets.append((name, int(count)))
    return sets


def _sim_params(items: List[str]) -> dict:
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


def draw_plans(seed: int, sets: List[Tuple[str, int]]) -> Dict[str, List[OperatorPlan]]:
    """Return ``{set: [plan, ...]}``, every plan drawn in order from one generator.

    The generator is ``numpy.random.default_rng(seed)``; the plan seeds are
    ``seed * 1000 + 100 k + i`` for set ``k``, demonstration ``i``.
    """
    rng = np.random.default_rng(seed)
    return {name: [sample_plan(rng, seed * 1000 + 100 * k + i) for i in range(count)]
            for k, (name, count) in enumerate(sets)}


def run(args) -> int:
    """Record every set; return 0 when all bags were written and fit the size limit."""
    grasp = GRASPS[args.grasp]
    try:
        sets = _parse_sets(args.sets or ('paper:4,set10:10' if grasp == PINCH
                                         else f'{grasp.name}:4'))
        sim_params = _sim_params(args.sim_param)
    except ValueError as err:
        print(f'graspil record-demos: {err}')
        return 2
    out = Path(args.out)
    manifest_path = out / ('record_demos.json' if grasp == PINCH
                           else f'record_demos_{grasp.name}.json')
    if 'grasp' in sim_params:
        print('graspil record-demos: give the grasp as --grasp, not as a --sim-param')
        return 2
    clash = [out / name for name, _ in sets if (out / name).exists()]
    if clash:
        print(f'graspil record-demos: {clash[0]} exists; bags are never overwritten '
              '(remove it or choose --out)')
        return 2
    logs = Path(args.logs) if args.logs else Path(tempfile.mkdtemp(prefix='graspil_demos_'))
    plans = draw_plans(args.seed, sets)
    attempts = []
    sphere = demo_sphere()
    try:
        slip_n = measure_slip_force(sphere, grasp=grasp)
        results = record_sets(out, plans, logs, storage=args.storage,
                              compression=args.compression, sim_params=sim_params,
                              sphere=sphere, slip_n=slip_n, log=attempts, grasp=grasp)
    except (RuntimeError, TimeoutError) as err:
        print(f'graspil record-demos: {err}\n(node logs in {logs})')
        return 1
    from graspil_ros import __version__
    manifest = {
        'generator': f'graspil record-demos (graspil_ros {__version__})',
        'synthetic': True,
        'operator': 'model of a person (graspil_ros.operator.model, in the operator_emulator '
                    'node), not a person',
        'seed': args.seed, 'sets': dict(sets),
        'grasp': {'name': grasp.name, 'fingers': list(grasp.fingers),
                  'links': list(grasp.link_names)},
        'object': asdict(sphere),
        'slip_force_n': slip_n,
        'hand_sim': {**SIM_PARAMS, **sim_params},
        'attempts': attempts,
    }
    manifest_path.write_text(json.dumps(manifest, indent=1))
    total = sum(f.stat().st_size for name, _ in sets for f in (out / name).rglob('*')
                if f.is_file()) / 1e6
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


# -- talking to the graph ---------------------------------------------------------------------
def _set_parameter(graph, node: str, name: str, value: str) -> None:
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    param = Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                      string_value=value))
    res = graph.call(SetParameters, f'/{node}/set_parameters',
                     SetParameters.Request(parameters=[param]), resend=5.0)
    if not res.results[0].successful:
        raise RuntimeError(f'{node}: cannot set {name}: {res.results[0].reason}')


def sim_grasp(graph) -> str:
    """Return hand_sim's ``grasp`` parameter: the grasp its tension analyses (GetParameters)."""
    from rcl_interfaces.srv import GetParameters
    res = graph.call(GetParameters, '/hand_sim/get_parameters',
                     GetParameters.Request(names=['grasp']), resend=5.0)
    if len(res.values) != 1 or res.values[0].string_value not in GRASPS:
        raise RuntimeError(f'hand_sim did not tell its grasp: {list(res.values)}')
    return res.values[0].string_value


def _recorder_ready(graph) -> bool:
    for topic in RECORDED:
        infos = graph.node.get_subscriptions_info_by_topic(topic)
        if not any(i.node_name == 'recorder' for i in infos):
            return False
    return True


#: What the operator's devices feed hand_sim through the hand_mapper, and from which driver:
#: a demonstration starts only while every one of them streams (:meth:`GraphWatch.silent`).
STREAMS = {'/hand_sim/joint_targets': 'cyberglove_driver', '/hand_sim/palm_target': 'fob_driver'}
STREAM_FRESH_S = 0.5   # s (wall): a stream whose last message is older is silent


class GraphWatch:
    """What the command follows in the graph: ``/clock``, ``~/phase``, the teleop streams.

    ``clock`` follows the simulator's clock; ``phase`` is the latest phase published;
    ``last[topic]`` the monotonic time (s) of the latest message of each stream of
    :data:`STREAMS`.
    """

    def __init__(self, graph):
        from geometry_msgs.msg import PoseStamped
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from std_msgs.msg import String

        from graspil_ros.ros import qos
        self.clock = FollowedClock()
        self.phase = None
        self.last = dict.fromkeys(STREAMS, -math.inf)
        graph.node.create_subscription(Clock, '/clock', self._on_clock, qos.RELIABLE)
        graph.node.create_subscription(String, '/operator_emulator/phase', self._on_phase,
                                       qos.LATCHED)
        kinds = {'/hand_sim/joint_targets': JointState, '/hand_sim/palm_target': PoseStamped}
        for topic in STREAMS:     # only a message's arrival counts: kept undecoded
            graph.node.create_subscription(kinds[topic], topic, self._stamper(topic),
                                           qos.SENSOR, raw=True)

    def _stamper(self, topic: str) -> Callable:
        def on_message(_msg) -> None:
            self.last[topic] = time.monotonic()
        return on_message

    def silent(self) -> List[str]:
        """Return the streams with no message in the last :data:`STREAM_FRESH_S` (s)."""
        now = time.monotonic()
        return [t for t, at in self.last.items() if now - at > STREAM_FRESH_S]

    def _on_clock(self, msg) -> None:
        self.clock.update(msg.clock.sec + msg.clock.nanosec * 1e-9)

    def _on_phase(self, msg) -> None:
        self.phase = msg.data


def start_graph(graph, out: Path, sphere, slip_n: float, storage: str = 'mcap',
                compression: str = 'zstd', sim_params: Optional[dict] = None,
                run_dir: Optional[Path] = None, grasp: GraspType = PINCH) -> list:
    """Start the ``record_demos`` graph on ``graph``; return its processes.

    The operator performs a ``grasp`` of ``sphere`` (an ObjectParams) knowing its slip
    force ``slip_n`` (N) in that grasp; hand_sim analyses the same grasp. The hand_mapper's
    limits are widened so that no planned glove posture of the operator for the sphere is
    clipped (:func:`mapper_ranges`).
    """
    object_radius = sphere.radius
    from graspil_ros.ros import graphs
    mapping = load_mapping('')
    geometry = glove_geometry(object_radius, mapping, grasp=grasp)
    overrides = {f'hand_mapper.{k}': v for k, v in mapper_ranges(mapping, geometry).items()}
    overrides.update({f'hand_sim.{k}': v for k, v in (sim_params or {}).items()})
    overrides.update({'recorder.storage': storage, 'recorder.compression': compression,
                      'operator_emulator.object_radius': float(object_radius),
                      'operator_emulator.object_mass': float(sphere.mass),
                      'operator_emulator.slip_force': float(slip_n),
                      'operator_emulator.grasp': grasp.name, 'hand_sim.grasp': grasp.name})
    entries = graphs.resolve(graphs.load(GRAPH), {'output_dir': str(out)}, overrides,
                             run_dir or Path(graph.log_dir))
    return graphs.start_entries(graph, entries, timeout=90)


def record_one(graph, watch: GraphWatch, plan: OperatorPlan, name: str, set_name: str,
               radius: float, mass: float, slip_n: float) -> Tuple[str, int, float]:
    """Reset the world, have the operator perform ``plan``, record it as bag ``name``.

    ``slip_n`` (N) is the slip force the operator was given (the bag's metadata says it).
    Returns ``(bag path, message count, duration s)``.
    """
    from diagnostic_msgs.msg import KeyValue
    from std_srvs.srv import Trigger

    from graspil_interfaces.srv import (
        PerformDemonstration,
        SetObject,
        StartRecording,
        StopRecording,
    )
    res = graph.call(SetObject, '/hand_sim/set_object', SetObject.Request(
        radius=radius, mass=mass, stiffness=math.nan, damping=math.nan,
        friction=math.nan), resend=5.0)              # NaN keeps (SetObject.srv)
    if not res.success:
        raise RuntimeError(f'hand_sim refused the sphere: {res.message}')
    res = graph.call(Trigger, '/hand_sim/reset', Trigger.Request(), resend=5.0)
    if not res.success:
        raise RuntimeError(f'hand_sim did not reset: {res.message}')
    if not graph.spin_until(lambda: watch.clock.started, 30):
        raise RuntimeError('no /clock from hand_sim')
    # the operator's glove and tracker must reach hand_sim before the plan starts: a
    # tracker still connecting leaves the palm where it is while the fingers close in air
    if not graph.spin_until(lambda: not watch.silent(), 30):
        raise RuntimeError("the operator's devices do not reach hand_sim: nothing on "
                           + ', '.join(f'{t} (from {STREAMS[t]} through hand_mapper)'
                                       for t in watch.silent()) + ' for 30 s')
    watch.phase = None
    request = PerformDemonstration.Request(seed=plan.seed, plan_json=json.dumps(asdict(plan)),
                                           lead_time=LEAD_S)
    deadline = time.monotonic() + 30.0
    while True:
        done = graph.call(PerformDemonstration, '/operator_emulator/perform', request)
        # this command has seen /clock; the operator may not have yet (its subscription
        # is discovered on its own): a refusal for that changes nothing, so ask again
        if done.success or not done.message.startswith('no /clock yet') \
                or time.monotonic() > deadline:
            break
        graph.spin_until(lambda: False, 0.2)
    if not done.success:
        raise RuntimeError(f'operator_emulator: {done.message}')
    t0 = done.start_time
    patience = 60.0 + 20.0 * (LEAD_S + plan.duration + done.max_wait_s)   # a slow simulator
    graph.spin_until(lambda: watch.clock.now() >= t0 - RECORD_BEFORE_S, patience)
    meta = {'synthetic': 'true', 'set': set_name,
            'operator_model': 'graspil_ros.operator.model.Operator',
            'operator.slip_force_n': json.dumps(slip_n), 'grasp': sim_grasp(graph)}
    meta.update({f'plan.{k}': json.dumps(v) for k, v in asdict(plan).items()})
    res = graph.call(StartRecording, '/recorder/start', StartRecording.Request(
        name=name, operator_name=f'scripted-operator-{plan.seed}', object_radius=radius,
        object_mass=mass, metadata=[KeyValue(key=k, value=str(v)) for k, v in meta.items()]))
    if not res.success:
        raise RuntimeError(f'recorder: {res.message}')
    if not graph.spin_until(lambda: watch.phase == 'done', patience):
        raise RuntimeError(f'the operator did not finish {name} within {patience:.0f} s '
                           f'(phase {watch.phase})')
    stop = graph.call(StopRecording, '/recorder/stop', StopRecording.Request())
    if not stop.success:
        raise RuntimeError(f'recorder: {stop.message}')
    return stop.bag_path, int(stop.message_count), float(stop.duration)


def grasp_check(bag, plan: OperatorPlan) -> dict:
    """Did the demonstration lift the sphere and hold it? Read back from the bag.

    Returns ``{'ok': bool, 'reason': str}`` with the rise of the sphere (``rise_m``, its
    height at the end over its first, ``final_rise_m``), the palm's from its lowest
    (``palm_rise_m``, m) and the largest internal tension of the grasp (``max_tension_n``,
    N): a reason that says how a grasp failed (the fingers never squeezed, the palm did
    not rise, the sphere slipped).
    """
    from rosbags.highlevel import AnyReader

    from graspil_ros.bags.typestore import typestore
    series = {'/hand_sim/object_pose': [], '/hand_sim/palm_pose': [], '/hand_sim/tension': []}
    with AnyReader([Path(bag)], default_typestore=typestore()) as reader:
        conns = [c for c in reader.connections if c.topic in series]
        for c, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, c.msgtype)
            series[c.topic].append(max(msg.sigma, default=0.0) if c.topic.endswith('tension')
                                   else msg.pose.position.z)
    z = np.array(series['/hand_sim/object_pose'])
    if len(z) < 10:
        return {'ok': False, 'reason': 'no object poses recorded'}
    palm = np.array(series['/hand_sim/palm_pose'] or [math.nan])
    rise = float(z.max() - z[0])
    end = float(z[-len(z) // 10:].mean() - z[0])
    out = {'rise_m': round(rise, 4), 'final_rise_m': round(end, 4),
           'palm_rise_m': round(float(palm[int(np.argmin(palm)):].max() - palm.min()), 4),
           'max_tension_n': round(float(max(series['/hand_sim/tension'], default=0.0)), 3)}
    how = (f' (largest tension {out["max_tension_n"]:.2f} N; the palm rose '
           f'{out["palm_rise_m"] * 100:.1f} cm from its lowest)')
    if rise < 0.5 * plan.lift_height:
        out.update(ok=False, reason=f'the sphere rose only {rise * 100:.1f} cm' + how)
    elif end < 0.5 * plan.lift_height:
        out.update(ok=False, reason='the sphere was dropped before the end of the hold' + how)
    else:
        out.update(ok=True, reason='lifted and held')
    return out


def record_sets(out, plans: Dict[str, List[OperatorPlan]], logs, storage: str = 'mcap',
                compression: str = 'zstd', sim_params: Optional[dict] = None,
                sphere=None, slip_n: Optional[float] = None,
                progress: Callable[[str], None] = print, attempts: int = 3,
                log: Optional[list] = None,
                grasp: GraspType = PINCH) -> Dict[str, List[Tuple[str, int, float]]]:
    """Start the graph once and record every plan of every set; return the bags per set.

    ``sphere`` (an ObjectParams, default :func:`demo_sphere`) is the sphere grasped;
    ``slip_n`` the slip force the operator knows (default :func:`measure_slip_force`).
    A demonstration in which the sphere was not lifted and held is discarded and tried
    again with a new draw of the operator's variability (at most ``attempts`` times; the
    last attempt is kept either way). Every attempt is appended to ``log``.
    """
    from graspil_ros.operator.model import grip_target
    from graspil_ros.ros.launch import Graph
    sphere = sphere or demo_sphere()
    slip_n = (measure_slip_force(sphere, progress, grasp) if slip_n is None
              else float(slip_n))
    log = [] if log is None else log
    out = Path(out)
    run_dir = Path(tempfile.mkdtemp(prefix='graspil_ptys_'))
    results = {}
    try:
        with Graph(log_dir=logs) as graph:
            signal.signal(signal.SIGINT, signal.default_int_handler)   # Ctrl-C stops it all
            watch = GraphWatch(graph)
            start_graph(graph, out, sphere, slip_n, storage, compression, sim_params, run_dir,
                        grasp)
            if not graph.spin_until(lambda: _recorder_ready(graph), 30):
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
                        target = grip_target(slip_n, plan.safety_margin)
                        progress(f'{set_name}/{name} (attempt {attempt}): '
                                 f'{plan.duration:.1f} s, grip target {target:.2f} N '
                                 f'(safety margin {plan.safety_margin:.2f}), closure '
                                 f'{plan.closure:.2f}, tremor {plan.tremor_rad * 1000:.1f} mrad')
                        bag, count, duration = record_one(graph, watch, plan, name, set_name,
                                                          sphere.radius, sphere.mass, slip_n)
                        check = grasp_check(bag, plan)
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
        shutil.rmtree(run_dir, ignore_errors=True)
    return results
