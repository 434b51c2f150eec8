"""Benchmark: the reproduction over DDS, lock-step and free-running, against a ping-pong floor.

Everything runs in one invocation, as separate processes on an isolated domain:

* **lock-step**: hand_sim ``lockstep`` (one physics step per command) and the controller
  ``lockstep`` (one command per new state, in the subscription callback); the rate is the
  answered states per wall second (simulated time runs at this rate x 1 ms), p99 the
  99th percentile of the time between two answers. Twice: strict (``lockstep_delay: 0``,
  each command drives the step after the state it answers: the in-process runner's
  ``delay=0``, what the experiments run) and pipelined (``lockstep_delay: 1``: the step
  runs while the controller computes, each command acts one period later, the runner's
  ``delay=1``), reported side by side;
* **free-running**: hand_sim on the wall clock (1 kHz steps; joints and tension published
  every step, ``joint_rate: 1000``, poses and contacts at ``state_rate: 250``, as lock-step
  sends them; until Dec 17 every topic every step) and the controller on its 1 kHz timer;
  the rate and p99 period are the controller's own measured tick periods;
* **real-time scheduling** (``free_running_rt``, ``lockstep_rt``; ``--priority N``, default
  50): the same reproductions with both nodes' ``thread_priority`` N (every thread of
  hand_sim and of the controller SCHED_FIFO, as ros2_control's controller_manager runs its
  update thread), each node pinned to a CPU of its own (``cpu_affinity``, :func:`_pins`);
  the default-scheduling runs beside them are the labelled peer. Each
  mode's ``scheduling`` says what the nodes' threads ran with, read from ``/proc`` while
  they ran (never what was asked). ``lockstep_rt`` is measured against a floor whose two
  processes run SCHED_FIFO N too, pinned the same way;
* **floor**: a bare two-process ping-pong with the same message types (Float64MultiArray of
  9 efforts out, a 20-joint JointState back), the same QoS and the same executor
  (``ros/run.py``'s EventsExecutor), and beside it the SingleThreadedExecutor: the most
  round trips per second any lock-step loop on these processes could make;
* **wake**: one JointState decode back to back, and after sleeping 1 ms and 5 ms (what a
  callback after a wake-up costs on this machine);
* **codec**: rclpy's serialization against the codec rosbags generates from the ``.msg``
  and ``bags/cdr.py``'s readers and templates, for the per-step messages (``ros/codec.py``
  uses the generated one only where rclpy is >= 1.5x slower; the nodes read and write the
  per-step messages with ``bags/cdr.py``).

Every reproduction is the same learned tension skill on the 4.0 cm / 0.40 kg sphere;
``held`` is the reproduction's success (lifted and held to the end). The machine load
(``/proc/loadavg``) is recorded before and after.

* **profile** (``--profile``, ``--profile-only``): the controller node's lock-step period
  in this process, stage by stage (:func:`node_period_profile`).

    .venv/bin/python bench/controller_bench.py --json bench_out/controller.json [--runs 3]
        [--load N] [--priority N] [--modes ...] [--profile | --profile-only]
"""

import argparse
import json
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

# the in-process profile (--profile) measures this checkout; the reproductions over DDS run
# the installed nodes (make setup)
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

_RATE = re.compile(r'control rate (\d+) Hz, period p50 ([\d.]+) ms, p99 ([\d.]+) ms')


def _load():
    return Path('/proc/loadavg').read_text().split()[:3]


# -- the floor: a bare ping-pong ----------------------------------------------------------
def _realtime(priority, role):
    """Give this process's threads SCHED_FIFO ``priority`` (0: nothing); say what they got.

    Pinned as the real-time reproductions pin the node in ``role``'s place (:func:`_pins`):
    the echo where hand_sim runs, the driver where the controller runs.
    """
    from graspil_ros import scheduling

    if priority:
        cpus = _pins().get(role, {}).get('cpu_affinity', ())
        print(scheduling.realtime_process(priority, tuple(cpus)).describe(), file=sys.stderr,
              flush=True)


def echo(executor, priority=0):
    """Answer every Float64MultiArray on ``bench/cmd`` with a JointState on ``bench/js``."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from graspil_ros.hand.layout import JOINTS
    from graspil_ros.ros import qos
    from graspil_ros.ros.run import make_executor, spin

    rclpy.init()
    node = rclpy.create_node('bench_echo')
    pub = node.create_publisher(JointState, 'bench/js', qos.SENSOR)
    js = JointState(name=list(JOINTS))

    def on_cmd(msg):
        js.position = [msg.data[0]] * len(JOINTS)
        js.velocity = js.effort = [0.0] * len(JOINTS)
        pub.publish(js)

    node.create_subscription(Float64MultiArray, 'bench/cmd', on_cmd, qos.COMMANDS)
    ex = make_executor(executor)
    ex.add_node(node)
    _realtime(priority, 'hand_sim')
    try:
        spin(ex)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass


def drive(executor, seconds, priority=0):
    """Ping-pong with :func:`echo` for ``seconds``; print ``FLOOR <round trips/s>``."""
    import rclpy
    from rclpy.task import Future
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from graspil_ros.ros import qos
    from graspil_ros.ros.run import make_executor

    rclpy.init()
    node = rclpy.create_node('bench_drive')
    pub = node.create_publisher(Float64MultiArray, 'bench/cmd', qos.COMMANDS)
    msg = Float64MultiArray(data=[0.0] * 9)
    state = {'n': 0, 't0': None, 'sent': 0.0}
    done = Future()

    def send():
        msg.data[0] = float(state['n'])
        state['sent'] = time.monotonic()
        pub.publish(msg)

    def on_js(m):
        if float(m.position[0]) != float(state['n']):
            return                                   # a late answer to a resent ping
        state['n'] += 1
        now = time.monotonic()
        if state['n'] == 200:
            state['t0'] = now
        elif state['t0'] is not None and now - state['t0'] >= seconds:
            done.set_result((state['n'] - 200) / (now - state['t0']))
            return
        send()

    node.create_subscription(JointState, 'bench/js', on_js, qos.SENSOR)
    # best effort: a lost ping is sent again after 50 ms (and at the start, until matched)
    node.create_timer(0.05, lambda: send() if time.monotonic() - state['sent'] > 0.05
                      else None)
    ex = make_executor(executor)
    ex.add_node(node)
    _realtime(priority, 'controller')
    deadline = time.monotonic() + seconds + 30
    while not done.done() and time.monotonic() < deadline:
        ex.spin_until_future_complete(done, timeout_sec=0.5)
    print(f'FLOOR {done.result() if done.done() else float("nan")}')


def floor(env, executor, seconds, priority=0):
    """Round trips per second of the two-process ping-pong on ``executor`` (at ``priority``)."""
    prio = ['--priority', str(priority)]
    e = subprocess.Popen([sys.executable, __file__, '--echo', executor, *prio], env=env)
    try:
        out = subprocess.run([sys.executable, __file__, '--drive', executor,
                              '--seconds', str(seconds), *prio], env=env, capture_output=True,
                             text=True, timeout=seconds + 60).stdout
    finally:
        e.send_signal(signal.SIGINT)
        try:
            e.wait(10)
        except subprocess.TimeoutExpired:
            e.kill()
            e.wait(10)
    return float(out.split('FLOOR')[1].split()[0])


# -- the codec ---------------------------------------------------------------------------
def codec_table(n=2000, repeats=5):
    """Time per message (us), build + encode / decode: rclpy, the generated codec, bags/cdr.py.

    Best of ``repeats`` x ``n`` calls; a cell is None where that path is not measured.
    """
    from geometry_msgs.msg import Point, Vector3
    from rclpy.serialization import deserialize_message, serialize_message

    from graspil_interfaces.msg import Contact, ContactState, GraspTension
    from graspil_ros.hand.layout import FINGERS
    from graspil_ros.ros import codec

    g = codec.generated_types()

    def best(f):
        out = []
        for _ in range(repeats):
            t = time.perf_counter()
            for _ in range(n):
                f()
            out.append((time.perf_counter() - t) / n * 1e6)
        return min(out)

    v = (0.1, 0.2, 0.3)

    def rclpy_contacts():
        cs = ContactState(contacts=[Contact(
            finger=f, in_contact=True, point=Point(x=v[0], y=v[1], z=v[2]),
            proxy_position=Point(x=v[0], y=v[1], z=v[2]), normal=Vector3(x=v[0], y=v[1], z=v[2]),
            normal_force=1.0, friction_force=Vector3(x=v[0], y=v[1], z=v[2]),
            force=Vector3(x=v[0], y=v[1], z=v[2])) for f in FINGERS], ground_force=1.0)
        return serialize_message(cs)

    P, V = g['geometry_msgs/msg/Point'], g['geometry_msgs/msg/Vector3']
    enc = codec.encoder(ContactState, generated=True)

    def generated_contacts():
        return enc(g['graspil_interfaces/msg/ContactState'](
            header=g['std_msgs/msg/Header'](stamp=g['builtin_interfaces/msg/Time'](
                sec=0, nanosec=0), frame_id='world'),
            contacts=[g['graspil_interfaces/msg/Contact'](
                finger=f, in_contact=True, sliding=False, point=P(*v), proxy_position=P(*v),
                normal=V(*v), normal_force=1.0, friction_force=V(*v), force=V(*v))
                for f in FINGERS], object_on_ground=False, ground_force=1.0))

    def rclpy_tension():
        return serialize_message(GraspTension(
            link_a=['thumb'], link_b=['index'], sigma=[1.0], e12=[Vector3(x=1.0)],
            finger_names=['thumb', 'index'], internal_forces=[Vector3(x=1.0), Vector3(x=-1.0)],
            external_force=Vector3(z=1.0)))

    from geometry_msgs.msg import PoseStamped

    enc_t = codec.encoder(GraspTension, generated=True)

    def generated_tension():
        return enc_t(g['graspil_interfaces/msg/GraspTension'](
            header=g['std_msgs/msg/Header'](stamp=g['builtin_interfaces/msg/Time'](
                sec=0, nanosec=0), frame_id=''),
            link_a=['thumb'], link_b=['index'], sigma=np.array([1.0]), e12=[V(1.0, 0.0, 0.0)],
            finger_names=['thumb', 'index'], internal_forces=[V(1.0, 0.0, 0.0),
                                                               V(-1.0, 0.0, 0.0)],
            external_force=V(0.0, 0.0, 1.0)))

    data_cs, data_t = rclpy_contacts(), rclpy_tension()
    data_p = serialize_message(PoseStamped())

    # the per-step messages of the 1 kHz loop: rclpy, the generated codec, bags/cdr.py's
    # readers and templates (hand_sim's JointState, GraspTension, /clock; the commands)
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    from graspil_ros.bags import cdr
    from graspil_ros.bags.typestore import typestore
    from graspil_ros.hand.layout import JOINTS
    q = np.linspace(0.0, 1.0, len(JOINTS))
    u = np.linspace(-0.1, 0.1, 9)
    zeros = [0.0] * len(JOINTS)
    t_js = cdr.joint_state_template(serialize_message(JointState(
        name=list(JOINTS), position=zeros, velocity=zeros, effort=zeros)))
    t_t = cdr.grasp_tension_template(data_t)
    t_cmd = cdr.float64_array_template(serialize_message(Float64MultiArray(data=[0.0] * 9)))
    t_clock = cdr.clock_template(serialize_message(Clock()))

    def rclpy_js():
        js = JointState(name=list(JOINTS), position=q.tolist(), velocity=q.tolist(),
                        effort=q.tolist())
        js.header.stamp.sec, js.header.stamp.nanosec = 1, 2
        return serialize_message(js)

    def generated_js():
        return bytes(g_serialize(g['sensor_msgs/msg/JointState'](
            header=g['std_msgs/msg/Header'](stamp=g['builtin_interfaces/msg/Time'](
                sec=1, nanosec=2), frame_id=''), name=list(JOINTS), position=q, velocity=q,
            effort=q), 'sensor_msgs/msg/JointState'))

    def rclpy_clock():
        c = Clock()
        c.clock.sec, c.clock.nanosec = 1, 2
        return serialize_message(c)

    g_serialize = typestore().serialize_cdr
    data_js, data_cmd = rclpy_js(), serialize_message(Float64MultiArray(data=u.tolist()))
    tension = ((1.0,), ((1.0, 0.0, 0.0),), ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0)), (0.0, 0.0, 1.0))
    rows = {
        'JointState encode': (rclpy_js, generated_js, lambda: t_js.write(
            (1, 2), position=q, velocity=q, effort=q)),
        'JointState decode': (
            lambda: deserialize_message(data_js, JointState),
            lambda: codec.decoder(JointState, generated=True)(data_js),
            lambda: cdr.joint_state(data_js)),
        'Float64MultiArray encode': (
            lambda: serialize_message(Float64MultiArray(data=u.tolist())), None,
            lambda: t_cmd.write(data=u)),
        'Float64MultiArray decode': (
            lambda: deserialize_message(data_cmd, Float64MultiArray), None,
            lambda: cdr.float64_array(data_cmd)),
        'Clock encode': (rclpy_clock, None, lambda: t_clock.write((1, 2))),
        'ContactState encode': (rclpy_contacts, generated_contacts, None),
        'ContactState decode': (
            lambda: deserialize_message(data_cs, ContactState),
            lambda: codec.decoder(ContactState, generated=True)(data_cs),
            lambda: cdr.contact_state(data_cs)),
        'GraspTension encode': (rclpy_tension, generated_tension, lambda: t_t.write(
            (1, 2), sigma=tension[0], e12=tension[1], internal_forces=tension[2],
            external_force=tension[3])),
        'PoseStamped decode': (
            lambda: deserialize_message(data_p, PoseStamped),
            lambda: codec.decoder(PoseStamped, generated=True)(data_p),
            lambda: cdr.pose_stamped(data_p)),
        'GraspTension decode': (
            lambda: deserialize_message(data_t, GraspTension),
            lambda: codec.decoder(GraspTension, generated=True)(data_t),
            lambda: cdr.grasp_tension(data_t)),
    }
    out = {}
    for key, fns in rows.items():
        a, b, c = (None if f is None else round(best(f), 1) for f in fns)
        out[key] = {'rclpy_us': a, 'generated_us': b, 'cdr_us': c,
                    'rclpy_over_generated': None if b is None else round(a / b, 2),
                    'rclpy_over_cdr': None if c is None else round(a / c, 2)}
    return out


# -- what a wake-up costs ------------------------------------------------------------------
def wake_table(n=1500, gaps=(0.0, 0.001, 0.005)):
    """Median us of one 20-joint JointState decode (rclpy) run back to back or after a sleep.

    A loop whose processes sleep between messages runs each callback after a wake-up; on a
    shared (virtual) machine the code then runs slower than a back-to-back microbenchmark
    says. This puts a number on it, in the same run as the reproductions.
    """
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState

    from graspil_ros.hand.layout import JOINTS

    js = JointState(name=list(JOINTS))
    js.position = js.velocity = js.effort = np.linspace(0.0, 1.0, len(JOINTS)).tolist()
    data = serialize_message(js)
    out = {}
    for gap in gaps:
        times = []
        for _ in range(n):
            if gap:
                time.sleep(gap)
            t = time.perf_counter_ns()
            deserialize_message(data, JointState)
            times.append(time.perf_counter_ns() - t)
        key = 'back_to_back' if gap == 0 else f'after_{gap * 1e3:g}ms_asleep'
        out[key] = round(float(np.median(times)) / 1e3, 1)
    return out


# -- the controller's period, stage by stage ------------------------------------------------
#: the stages timed when they exist (the interpreted law before Dec 23 had the last group)
_STAGES = (
    ('graspil_ros.reproduction.messages', 'StateFromMessages', 'joint_states',
     'state read: JointState to arrays'),
    ('graspil_ros.reproduction.messages', 'StateFromMessages', 'grasp_tension',
     'state read: GraspTension taken'),
    ('graspil_ros.reproduction.messages', 'StateFromMessages', 'hand_state',
     'state read: HandState built'),
    ('graspil_ros.reproduction.messages', 'StateFromMessages', 'contacts',
     'state read: contacts, poses taken'),
    ('graspil_ros.reproduction.messages', 'StateFromMessages', 'palm_pose',
     'state read: contacts, poses taken'),
    ('graspil_ros.reproduction.messages', 'StateFromMessages', 'object_pose',
     'state read: contacts, poses taken'),
    ('graspil_ros.reproduction.session', 'ReproductionSession', 'tick',
     'session: trajectory clock, log row kept'),
    ('graspil_ros.reproduction.session', 'ReproductionSession', 'flush_log',
     'session: log row (after the command)'),
    ('graspil_ros.reproduction.session', 'Pacer', 'due', 'pacing'),
    ('graspil_ros.reproduction.session', 'Pacer', 'answer', 'pacing'),
    ('graspil_ros.reproduction.controller', 'GraspController', 'step',
     'law: state copied in, Command (the rest of step)'),
    ('graspil_ros.control.kernels', None, 'control_period',
     'law: eqs. (4)-(6) compiled, all stages'),
    ('graspil_ros.control.kernels', None, 'control_period_packed',
     'law: eqs. (4)-(6) compiled, all stages'),
    ('graspil_ros.reproduction.controller', 'GraspController', 'prepare',
     'law: prepare rest (a_d, palm target)'),
    ('graspil_ros.control.trajectory', 'TrajectorySampler', 'sample', 'law: trajectory sample'),
    ('graspil_ros.control.servo', 'HandServo', 'joint_torques', 'law: eq. (4) PD'),
    ('graspil_ros.control.servo', 'HandServo', 'within_limits', 'law: eq. (4) q_d in limits'),
    ('graspil_ros.reproduction.fingers', 'FingerKinematics', 'tip_and_columns',
     'law: fingertips, J columns'),
    ('graspil_ros.reproduction.controller', 'GraspController', '_link_units',
     'law: eq. (5) link vectors, pushes'),
    ('graspil_ros.reproduction.controller', 'GraspController', '_pushes',
     'law: eq. (5) link vectors, pushes'),
    ('graspil_ros.control.tension', 'TensionPI', 'finger_forces_flat', 'law: eq. (5) PI'),
    ('graspil_ros.reproduction.controller', 'GraspController', '_force_torques',
     'law: eq. (5) E sigma_d, f_int,a; J^T F, C^T'),
    ('graspil_ros.control.actuation', None, 'saturate', 'law: eq. (6) saturation'),
    ('graspil_ros.reproduction.controller', None, 'saturate', 'law: eq. (6) saturation'),
    ('graspil_ros.nodes.controller', None, 'pose', 'message: palm target built'),
    ('graspil_ros.nodes.controller', None, 'doubles', 'message: command data'),
    ('graspil_ros.bags.cdr', 'Template', 'write', 'message: command data'),
)


def _lockstep_messages(n):
    """Return the serialized per-step messages of ``n`` lock-step periods of a pinch.

    The states are the recorded ones of ``test/data/controller_law_states.npz`` (a
    reproduction's 100 periods from before the first contact), cycled; the joints and the
    tension every period, the poses and contacts every 4th (hand_sim's lock-step rates).
    """
    from geometry_msgs.msg import Point, PoseStamped, Vector3
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from graspil_interfaces.msg import Contact, ContactState, GraspTension
    from graspil_ros.hand.layout import JOINTS

    with np.load(Path(__file__).resolve().parents[1] / 'test' / 'data'
                 / 'controller_law_states.npz') as d:
        s = {k: d[f'pinch/state/{k}'] for k in ('q', 'qd', 'palm_position',
                                                 'palm_orientation', 'touching',
                                                 'contact_forces', 'internal_forces',
                                                 'sigma', 'e12')}
    out = []
    for k in range(n):
        i = k % len(s['q'])
        sec, nsec = divmod(10_000_000 + k * 1_000_000, 1_000_000_000)

        def stamp(msg, frame='world', sec=sec, nsec=nsec):
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
            msg.header.frame_id = frame
            return msg
        js = stamp(JointState(name=list(JOINTS), position=[float(v) for v in s['q'][i]],
                              velocity=[float(v) for v in s['qd'][i]],
                              effort=[0.0] * len(JOINTS)))
        e = s['e12'][i][0]
        f = np.nan_to_num(s['internal_forces'][i])
        both = bool(s['touching'][i].all())
        tension = stamp(GraspTension(
            link_a=['thumb'], link_b=['index'], sigma=[float(s['sigma'][i][0])],
            e12=[Vector3(x=float(e[0]), y=float(e[1]), z=float(e[2]))] if both else [],
            finger_names=['thumb', 'index'],
            internal_forces=[Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2])) for v in f],
            external_force=Vector3()))
        step = [('joint_states', serialize_message(js)), ('tension', serialize_message(tension))]
        if k % 4 == 0:
            p, o = s['palm_position'][i], s['palm_orientation'][i]
            palm = stamp(PoseStamped())
            palm.pose.position = Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
            q = palm.pose.orientation
            q.x, q.y, q.z, q.w = (float(v) for v in o)
            # the sphere at rest (these states are from before the first contact): under
            # the palm of the first state. It followed the palm until Dec 24, and jumped
            # back by more than 2 cm when the states cycled, which the session takes for a
            # sphere flung out; unseen while lock-step parsed one pose per 5 ms timer tick
            # (the profile spins no timer: only the first pose was ever taken)
            p0 = s['palm_position'][0]
            sphere = stamp(PoseStamped())
            sphere.pose.position = Point(x=float(p0[0]), y=float(p0[1]), z=float(p0[2]) - 0.05)
            contacts = stamp(ContactState(contacts=[Contact(
                finger=name, in_contact=bool(s['touching'][i][j]),
                force=Vector3(x=-float(s['contact_forces'][i][j][0]),
                              y=-float(s['contact_forces'][i][j][1]),
                              z=-float(s['contact_forces'][i][j][2])))
                for j, name in enumerate(('thumb', 'index'))]))
            step += [('palm_pose', serialize_message(palm)),
                     ('object_pose', serialize_message(sphere)),
                     ('contacts', serialize_message(contacts))]
        out.append(step)
    return out


def node_period_profile(model_path, periods=3000):
    """Profile the controller node's lock-step period in this process, stage by stage.

    The real ``Controller`` node (strict lock-step, not spun: its subscription callback is
    called with the serialized messages hand_sim would send, the command published to DDS
    with no one listening), a tension reproduction of ``model_path`` on the recorded pinch
    states (:func:`_lockstep_messages`). One iteration: the messages of one simulator step
    in, the command out. Each stage is timed by ``bench/step_profile.py``'s wrappers
    (exclusive time); the compiled period is one stage, split below by running it alone
    in position and tension mode. Returns ``(profile as_dict, text, split)``.
    """
    import importlib

    import rclpy
    from step_profile import StageProfile

    from graspil_ros.learning.model import SkillModel
    from graspil_ros.nodes.controller import Controller
    from graspil_ros.reproduction.controller import ControllerParams, GraspController
    from graspil_ros.reproduction.metrics import MetricParams
    from graspil_ros.reproduction.session import ReproductionSession

    rclpy.init(args=['--ros-args', '-p', 'lockstep:=true', '-p', 'record:=false'])
    node = Controller()
    try:
        model = SkillModel.load(model_path)
        request = argparse.Namespace(object_radius=0.04, object_mass=0.4, smoothing=0.0)
        session = ReproductionSession(model, model_path, request, 'tension', GraspController,
                                      node.kin, ControllerParams(), MetricParams(),
                                      approach_time=0.0, hold_time=100.0, start_state=None)
        messages = _lockstep_messages(periods + 200)
        prof = StageProfile()
        with prof.active():
            for module, owner, name, stage in _STAGES:
                try:
                    target = importlib.import_module(module)
                except ModuleNotFoundError:     # a stage of another version of the code
                    continue
                target = getattr(target, owner) if owner else target
                if name in (target.__dict__ if isinstance(target, type) else dir(target)):
                    prof.patch(target, name, stage)
            for key in list(node.inbox.decode):
                node.inbox.decode[key] = prof.timed(
                    'state read: messages decoded' if key != 'joint_states'
                    else 'state read: JointState decoded', node.inbox.decode[key])
            node.pub_cmd.publish = prof.timed('message: command published (rclpy, DDS)',
                                              node.pub_cmd.publish)
            node.pub_palm.publish = prof.timed('message: palm target published',
                                               node.pub_palm.publish)
            node._start(session)
            for k, step in enumerate(messages):
                if k >= 200:                 # the first ones warm up
                    prof.start()
                for key, data in step:
                    node._on_state(key, data)
                if k >= 200:
                    prof.end()
        answered = node.cycles
        ctl = session.ctl
        split = _kernel_split(ctl)
    finally:
        node.close()
        node.destroy_node()
        rclpy.shutdown()
    title = (f"profile: the controller node's lock-step period ({answered} commands for "
             f'{len(messages)} states)')
    return prof.as_dict(), prof.text(title), split


def _kernel_split(ctl, n=3000, repeats=7):
    """Best-of-``repeats`` us of the compiled period alone: position mode, then tension.

    Position mode runs the sample, equation (4), the fingertips and equation (6); tension
    adds equation (5) (link vectors, E sigma_d, f_int,a, the PI) and ``C^T J^T F``.
    """
    import time as _time

    from graspil_ros.control import kernels

    packed = getattr(ctl, 'packed', None)      # Dec 23 on: the period on two buffers
    if packed is None and not hasattr(ctl, '_args'):   # the interpreted law: no compiled one
        return {}
    if packed is not None:
        flags = packed[1][int(packed[1][4 * kernels.P_FLAGS]):][:2]   # (mode, per_finger)
        saved = flags.copy()

        def period(mode):
            flags[0] = mode
            kernels.control_period_packed(0.5, 0.001, 0.0, True, *packed)
    else:
        args = list(ctl._args)

        def period(mode):
            args[1] = mode
            kernels.control_period(0.5, 0.001, 0.0, True, *args)
    out = {}
    state = ctl.pi.state.copy()
    for label, mode in (('position', kernels.POSITION), ('tension', kernels.TENSION)):
        best = []
        for _ in range(repeats):
            t0 = _time.perf_counter()
            for _ in range(n):
                period(mode)
            best.append((_time.perf_counter() - t0) / n * 1e6)
        out[f'{label}_us'] = round(min(best), 2)
    ctl.pi.state[:] = state
    if packed is not None:
        flags[:] = saved
    out['force_part_us'] = round(out['tension_us'] - out['position_us'], 2)
    return out


# -- the reproductions ---------------------------------------------------------------------
def reproductions(work, runs, lockstep, delay=0, record=False, priority=0):
    """Reproduce ``runs`` times; return the rows and the nodes' scheduling.

    Rows: [(rate, p50_ms, p99_ms, held, message, bag path)]. ``delay``: hand_sim's
    ``lockstep_delay`` (lock-step only); ``record``: the controller writes a bag of each
    reproduction (its receive and send times of every state and command:
    :func:`state_delays`); ``priority``: both nodes' ``thread_priority`` (0: default
    scheduling). The scheduling is ``{node: policy of its threads}``, read from ``/proc``
    after the last reproduction, while the nodes run.
    """
    from graspil_interfaces.srv import Reproduce
    from graspil_ros.nodes.hand_sim import LOCKSTEP_PARAMS
    from graspil_ros.ros.launch import Graph
    from graspil_ros.scheduling import Scheduling, thread_scheduling

    # free-running: joints and tension every step, poses and contacts at 250 Hz (the
    # controller parses those every 4th tick), as lock-step sends them
    sim = dict(LOCKSTEP_PARAMS, lockstep_delay=delay) if lockstep else {
        'state_rate': 250.0, 'joint_rate': 1000.0, 'tick_period': 0.001,
        'command_timeout': 0.01, 'marker_rate': 0.0}
    label = (f'lock-step delay {delay}' if lockstep else 'free-running') + (
        f', SCHED_FIFO {priority}' if priority else '')
    out = []
    logs = f'{work}/logs_{"lockstep" if lockstep else "free"}{delay}_p{priority}'
    pins = _pins() if priority else {}
    with Graph(log_dir=logs) as g:
        procs = {'hand_sim': g.start('hand_sim', params=dict(
                     sim, thread_priority=priority, **pins.get('hand_sim', {})),
                     wait_services=['/hand_sim/reset']),
                 'controller': g.start('controller', params={
                     'model_directory': work, 'bag_directory': work, 'record': record,
                     'lockstep': lockstep, 'thread_priority': priority,
                     **pins.get('controller', {})},
                     wait_services=['/controller/reproduce'])}
        for k in range(runs):
            req = Reproduce.Request(model='tension', object_radius=0.04, object_mass=0.4,
                                    force_control=True, smoothing=0.0)
            start = time.monotonic()
            res = g.call(Reproduce, '/controller/reproduce', req, timeout=300)
            m = _RATE.search(res.message)
            row = (float(m.group(1)), float(m.group(2)), float(m.group(3))) if m else (
                float('nan'),) * 3
            out.append(row + (bool(res.success), res.message, res.bag_path))
            print(f'  {label} run {k + 1}: '
                  f'{time.monotonic() - start:.1f} s wall; {res.message}', flush=True)
        sched = {name: Scheduling(priority, thread_scheduling(p.pid)).policy() + (
                     f' on CPU {_affinity(p.pid)}' if pins else '') for name, p in procs.items()}
    print(f"  {label}: the nodes' threads ran {sched}", flush=True)
    return out, sched


def _pins():
    """Return the real-time modes' ``cpu_affinity``: hand_sim and the controller on a CPU each.

    At 1 kHz each needs ~0.8 of a CPU; unpinned, two SCHED_FIFO processes can meet on one
    CPU, whose real-time time then exceeds the kernel's 95 % per second, and it is
    throttled for the rest of the second (up to 50 ms). Seen here (Dec 23): the kernel
    logged "RT throttling activated" during the first unpinned SCHED_FIFO run, and one
    unpinned reproduction at 23:47 lost its sphere after state gaps of 56 and 102 ms.
    With fewer than 2 CPUs nothing is pinned.
    """
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        return {}
    return {'hand_sim': {'cpu_affinity': [cpus[0]]}, 'controller': {'cpu_affinity': [cpus[1]]}}


def _affinity(pid):
    """Return the CPUs every thread of ``pid`` may run on (their union), as ``0`` or ``0,1``."""
    cpus = set()
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            cpus |= os.sched_getaffinity(int(tid))
        except ProcessLookupError:
            continue
    return ','.join(map(str, sorted(cpus)))


def state_delays(bag_path, dt=0.001):
    """Return how late and how long each command of a reproduction bag acted, as counts.

    From the controller's own bag (its receive time of every joint state, its send time of
    every command, in one clock). ``late``: for each command, the newest joint state
    received before it (the state it answers) against the first one received after it;
    the stamp difference in periods, minus 1, is how many simulator steps ran on an older
    command beside the one expected (0: the command reached the next step; a lower bound:
    a command still on its way when the next state is sent counts as 0). ``held``: the
    simulator steps between the states two successive commands answer (1 at a 1 kHz
    controller that keeps up; 3: each command held for 3 steps); ``streak``: the longest
    run of successive commands each held 3 or more steps (a sustained delay beyond the
    servo's 2-period margin, against isolated ones). Return ``({extra periods: commands},
    {steps: commands}, streak)``.
    """
    from rosbags.rosbag2 import Reader

    from graspil_ros.bags.typestore import typestore

    store = typestore()
    newest, answered, pending, late, held = None, None, [], {}, {}
    run = streak = 0
    with Reader(bag_path) as reader:
        conns = [c for c in reader.connections
                 if c.topic.endswith('/joint_states') or c.topic.endswith('/commands')]
        for conn, _, raw in reader.messages(connections=conns):
            if conn.topic.endswith('/commands'):
                if newest is not None:
                    pending.append(newest)
                    if answered is not None and newest != answered:
                        steps = int(round((newest - answered) / dt))
                        held[steps] = held.get(steps, 0) + 1
                        run = run + 1 if steps >= 3 else 0
                        streak = max(streak, run)
                    answered = newest
                continue
            msg = store.deserialize_cdr(raw, conn.msgtype)
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            for state in pending:
                extra = max(int(round((stamp - state) / dt)) - 1, 0)
                late[extra] = late.get(extra, 0) + 1
            pending = []
            newest = stamp
    return dict(sorted(late.items())), dict(sorted(held.items())), streak


def _shares(counts):
    n = sum(counts.values())
    return {'commands': n, 'share': {str(k): round(v / n, 4) for k, v in sorted(counts.items())},
            'share_3_or_more': round(sum(v for k, v in counts.items() if k >= 3) / n, 4),
            'max': max(counts)} if n else {}


def _delay_summary(rows):
    """Return the state-delay distributions over the bags of ``rows`` (shares of commands).

    ``held_steps`` also gives ``steps_share_3_or_more`` (the share of simulator steps driven
    by a command held 3 or more steps: of the simulated time, how much ran on a state older
    than the servo's margin) and ``longest_streak_3_or_more`` (successive such commands).
    """
    late, held, streak = {}, {}, 0
    for row in rows:
        if row[5]:
            a, b, run = state_delays(row[5])
            streak = max(streak, run)
            for total, counts in ((late, a), (held, b)):
                for k, v in counts.items():
                    total[k] = total.get(k, 0) + v
    out = {'late_extra_periods': _shares(late), 'held_steps': _shares(held)}
    steps = sum(k * v for k, v in held.items())
    if steps:
        out['held_steps'].update(
            steps_share_3_or_more=round(sum(k * v for k, v in held.items() if k >= 3) / steps,
                                        4), longest_streak_3_or_more=streak)
    return out


def _burn():
    """Spin one CPU until killed (``--load``)."""
    while True:
        pass


#: the reproductions of a run: key -> (lockstep, lockstep_delay, rate key, real-time, label)
_MODES = {'lockstep': (True, 0, 'states_per_s', False, 'lock-step, delay 0 (states/s)'),
          'lockstep_pipelined': (True, 1, 'states_per_s', False,
                                 'lock-step, delay 1 (states/s)'),
          'free_running': (False, 0, 'hz', False, 'free-running (Hz)'),
          'free_running_rt': (False, 0, 'hz', True, 'free-running, FIFO (Hz)'),
          'lockstep_rt': (True, 0, 'states_per_s', True, 'lock-step 0, FIFO (st/s)')}
#: the modes run by default (lockstep_rt: on request, it needs its own real-time floor)
_DEFAULT_MODES = ('lockstep', 'lockstep_pipelined', 'free_running', 'free_running_rt')


def _summary(rows, rate_key):
    r = np.array([row[:3] for row in rows], float)
    return {rate_key: float(np.nanmedian(r[:, 0])), 'p99_ms': float(np.nanmedian(r[:, 2])),
            'held': all(row[3] for row in rows),
            'range': {rate_key: [float(np.nanmin(r[:, 0])), float(np.nanmax(r[:, 0]))],
                      'p99_ms': [float(np.nanmin(r[:, 2])), float(np.nanmax(r[:, 2]))]},
            'held_runs': f'{sum(row[3] for row in rows)}/{len(rows)}',
            'runs': [{rate_key: row[0], 'p50_ms': row[1], 'p99_ms': row[2], 'held': row[3]}
                     for row in rows]}


def main():
    """Run the benchmark; print a table and write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--json', metavar='PATH', help='write the results as JSON')
    ap.add_argument('--runs', type=int, default=3, help='reproductions per mode (default 3)')
    ap.add_argument('--floor-seconds', type=float, default=5.0)
    ap.add_argument('--load', type=int, default=0, metavar='N',
                    help='N CPU-bound processes beside the graph for the whole run')
    ap.add_argument('--record', action='store_true',
                    help='free-running reproductions write bags: the state-delay distribution '
                         '(always with --load)')
    ap.add_argument('--modes', nargs='+', default=list(_DEFAULT_MODES), choices=list(_MODES),
                    help=f'which reproductions to run (default {" ".join(_DEFAULT_MODES)})')
    ap.add_argument('--priority', type=int, default=50, metavar='N',
                    help='SCHED_FIFO priority of the real-time modes (thread_priority of both '
                         'nodes; default 50, as ros2_control)')
    ap.add_argument('--profile', action='store_true',
                    help="also profile the controller node's lock-step period, stage by stage")
    ap.add_argument('--profile-only', action='store_true',
                    help='only the profile (no reproductions over DDS)')
    ap.add_argument('--echo', help=argparse.SUPPRESS)
    ap.add_argument('--drive', help=argparse.SUPPRESS)
    ap.add_argument('--seconds', type=float, default=5.0, help=argparse.SUPPRESS)
    ap.add_argument('--burn', action='store_true', help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.burn:
        return _burn()
    if args.echo:
        return echo(args.echo, args.priority)
    if args.drive:
        return drive(args.drive, args.seconds, args.priority)
    burners = [subprocess.Popen([sys.executable, __file__, '--burn'])
               for _ in range(args.load)]
    try:
        return _run(args, burners)
    finally:
        for b in burners:
            b.kill()
            b.wait(10)


def _run(args, burners):
    """Run the benchmark proper (``main`` holds the ``--load`` processes around it)."""
    from graspil_ros.reproduction import pipeline
    from graspil_ros.ros.launch import isolated_domain, ros_environment

    load_before = _load()
    work = tempfile.mkdtemp(prefix='controller_bench_')
    print('learning a quick tension skill from 2 simulated demonstrations ...', flush=True)
    demos = pipeline.demonstration_vectors('simulated', n=2, seed=3, scale=0.8)
    pipeline.learn(demos, 'tension', n_states=4).save(f'{work}/tension.npz')
    if args.profile or args.profile_only:
        prof, text, split = node_period_profile(f'{work}/tension.npz')
        print(text, flush=True)
        print(f'compiled period alone, best of 7: {split}', flush=True)
        if args.profile_only:
            if args.json:
                Path(args.json).parent.mkdir(parents=True, exist_ok=True)
                Path(args.json).write_text(json.dumps(
                    {'node_period_profile': prof, 'kernel_split': split, 'load': _load()},
                    indent=2))
            return 0
    print('codec: rclpy against the generated codec and bags/cdr.py ...', flush=True)
    codec = codec_table()
    print(f'{"codec, us per message":<28}{"rclpy":>8}{"generated":>11}{"cdr.py":>8}')
    for key, row in codec.items():
        cells = (row[k] for k in ('rclpy_us', 'generated_us', 'cdr_us'))
        print(f'{key:<28}' + ''.join(f'{"-" if v is None else v:>{w}}'
                                     for v, w in zip(cells, (8, 11, 8))), flush=True)
    wake = wake_table()
    print(f'JointState decode, median us: {wake}', flush=True)
    lease = isolated_domain()
    try:
        env = ros_environment(lease.domain_id, dict(os.environ))
        floors = {ex: floor(env, ex, args.floor_seconds) for ex in ('events', 'single')}
        if 'lockstep_rt' in args.modes:
            floors['events_rt'] = floor(env, 'events', args.floor_seconds, args.priority)
    finally:
        lease.release()
    print(f'floor: {floors}', flush=True)
    runs, scheds = {}, {}
    for key in args.modes:
        lockstep, delay, _, rt, _ = _MODES[key]
        runs[key], scheds[key] = reproductions(
            work, args.runs, lockstep=lockstep, delay=delay, priority=args.priority if rt else 0,
            record=not lockstep and (args.record or args.load > 0))
    result = {key: _summary(rows, _MODES[key][2]) for key, rows in runs.items()}
    for key in runs:
        result[key].update(thread_priority=args.priority if _MODES[key][3] else 0,
                           scheduling=scheds[key])
        if not _MODES[key][0]:
            result[key]['state_delay'] = _delay_summary(runs[key])
    for key in ('lockstep', 'lockstep_pipelined', 'lockstep_rt'):
        if key in result:
            base = 'events_rt' if _MODES[key][3] else 'events'
            result[key].update(lockstep_delay=_MODES[key][1], floor=base,
                               ratio_to_floor=result[key]['states_per_s'] / floors[base])
    result.update({
        'cpu_bound_processes_beside': len(burners),
        'floor': {'round_trips_per_s': floors['events'],
                  'single_threaded_round_trips_per_s': floors['single'],
                  'sched_fifo_round_trips_per_s': floors.get('events_rt'),
                  'executor': 'events (rclpy.experimental.EventsExecutor)',
                  'messages': 'Float64MultiArray (9) -> JointState (20 joints)'},
        'codec': codec,
        'wake_decode_us': wake,
        'sphere': {'radius_m': 0.04, 'mass_kg': 0.40},
        'load': {'before': load_before, 'after': _load()},
        'command': ' '.join([Path(sys.executable).name] + sys.argv),
    })

    def lock_met(r):
        return r['states_per_s'] >= 1000 and r['p99_ms'] <= 2.0 and r['held']

    result['targets_met'] = {key: lock_met(result[key]) for key in
                             ('lockstep', 'lockstep_pipelined', 'lockstep_rt') if key in result}
    for key in ('free_running', 'free_running_rt'):
        if key in result:
            r = result[key]
            result['targets_met'][key] = r['hz'] >= 950 and r['p99_ms'] <= 3.0 and r['held']
    # the loop against its floor: strict lock-step >= 0.40 of it (its own floor for the
    # real-time mode), free-running holding in every run
    result['ratio_targets_met'] = {key: result[key]['ratio_to_floor'] >= 0.40 for key in
                                   ('lockstep', 'lockstep_rt') if key in result}
    for key in ('free_running', 'free_running_rt'):
        if key in result:
            held, runs = result[key]['held_runs'].split('/')
            result['ratio_targets_met'][key] = held == runs != '0'
    print()
    print(f'{"":<28}{"rate":>10}{"p99 ms":>9}{"held":>7}  scheduling (read from /proc)')
    for key, (*_, name) in _MODES.items():
        if key in result:
            r = result[key]
            print(f'{name:<28}{r[_MODES[key][2]]:>10.0f}{r["p99_ms"]:>9.2f}{r["held_runs"]:>7}'
                  f'  {r["scheduling"]}')
    for key in ('free_running', 'free_running_rt'):
        delays = result.get(key, {}).get('state_delay')
        if delays and delays['late_extra_periods']:
            late, held = delays['late_extra_periods'], delays['held_steps']
            print(f'{key}, {late["commands"]} commands: extra periods late (share) '
                  f'{late["share"]}; simulator steps each was held (share) {held["share"]}; '
                  f'held 3 or more steps {held["share_3_or_more"]:.4f} of commands, '
                  f'{held["steps_share_3_or_more"]:.4f} of steps (max {held["max"]}, longest '
                  f'streak {held["longest_streak_3_or_more"]})')
    print(f'{"floor ping-pong (events)":<28}{floors["events"]:>10.0f}')
    print(f'{"floor ping-pong (single)":<28}{floors["single"]:>10.0f}')
    if 'events_rt' in floors:
        print(f'{"floor ping-pong (events, FIFO)":<28}{floors["events_rt"]:>10.0f}')
    ratios = ', '.join(f'{result[k]["ratio_to_floor"]:.2f} ({k})'
                       for k in ('lockstep', 'lockstep_pipelined', 'lockstep_rt')
                       if k in result)
    print(f'lock-step / floor: {ratios or "-"}; load before {" ".join(load_before)}, after '
          f'{" ".join(result["load"]["after"])} ({len(burners)} CPU-bound processes beside)')
    print(f'rate targets met (lock-step >= 1000 states/s and p99 <= 2 ms, free-running >= 950 '
          f'Hz and p99 <= 3 ms, each holding): {result["targets_met"]}')
    print(f'floor targets met (strict lock-step >= 0.40 of its floor, free-running held in '
          f'every run): {result["ratio_targets_met"]}')
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
