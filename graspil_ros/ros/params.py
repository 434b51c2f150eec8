"""Declare node parameters up front, with descriptors, from one table per node; keep them live.

A node lists its parameters as :class:`Param` rows; :func:`declare` declares all of them
with a ``ParameterDescriptor`` (description, type, range, read-only) and returns their
values as attributes (``object.radius`` -> ``p.object_radius``). ``config/<node>.yaml``
files are checked against the same table by the tests.

Live parameters: every row that is not ``read_only`` can be set while the node runs
(``ros2 param set``, the SetParameters service). :func:`declare` installs one
on-set-parameters callback that checks each new value against its row (type, range,
choices, length, finite), then the node's own ``validate(candidate)`` (cross-field rules,
e.g. ``ControllerParams.check``) on a copy of the values with the change applied; a bad
value is refused with its reason and changes nothing. Only then are the values stored and
the node's ``apply(names)`` called, which makes them take effect (rebuild a gain set,
re-time a timer). A parameter a node reads only while it is built must be ``read_only``.
"""

from dataclasses import dataclass, fields
import math
from types import SimpleNamespace
from typing import Any, Callable, Iterable, Optional

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.exceptions import ParameterException

from graspil_ros.ranges import Rule

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
}


@dataclass(frozen=True)
class Param(Rule):
    """One parameter: name, default, description, read-only, and its declared range.

    The range is a :class:`graspil_ros.ranges.Rule` (keywords ``low``, ``high``,
    ``choices``, ``length``, ``special``, ``pattern``): ``low`` / ``high`` bound a number,
    or each element of a number array (one bound for all, or a sequence of one per
    element). Cross-field rules are the node's ``validate`` (see :func:`declare`).
    """

    name: str
    default: Any
    description: str
    read_only: bool = False

    @property
    def attr(self):
        """The attribute name in :func:`declare`'s namespace (dots become underscores)."""
        return self.name.replace('.', '_')

    def descriptor(self):
        """Build the ROS ParameterDescriptor of this parameter.

        A per-element range goes into ``additional_constraints`` (the descriptor's
        ``floating_point_range`` holds one range, and rclpy applies it to scalars only).
        """
        d = ParameterDescriptor(name=self.name, description=self.description,
                                read_only=self.read_only)
        d.type = _param_type(self.default)
        d.additional_constraints = self.constraints()
        lo, hi = self.envelope()
        scalar = not isinstance(self.default, (list, tuple))
        if (lo is not None or hi is not None) and scalar \
                and not isinstance(self.default, bool):
            # the range holds the sentinels too (rclpy refuses what lies outside it)
            numbers = [s for s in self.special if isinstance(s, (int, float))
                       and not isinstance(s, bool) and math.isfinite(s)]
            lo = min([lo, *numbers]) if lo is not None else -1e300
            hi = max([hi, *numbers]) if hi is not None else 1e300
            if isinstance(self.default, int):
                d.integer_range = [IntegerRange(from_value=int(max(lo, -2**62)),
                                                to_value=int(min(hi, 2**62)), step=0)]
            elif isinstance(self.default, float):
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(lo), to_value=float(hi), step=0.0)]
        return d

    def check(self, value):
        """Return an error text if ``value`` violates the constraints, else None."""
        return Rule.check(self, value, f'parameter {self.name!r}')

    def missing(self) -> Optional[str]:
        """Say what of this row's range is undeclared (None: every value has a rule)."""
        gap = self.undeclared(self.default)
        return f'{self.name}: {gap}' if gap else None


def _param_type(default):
    if isinstance(default, (list, tuple)):
        inner = type(default[0]) if default else str
        return {
            bool: ParameterType.PARAMETER_BOOL_ARRAY,
            int: ParameterType.PARAMETER_INTEGER_ARRAY,
            float: ParameterType.PARAMETER_DOUBLE_ARRAY,
            str: ParameterType.PARAMETER_STRING_ARRAY,
        }[inner]
    return _TYPES[type(default)]


def _value(param, value):
    if isinstance(param.default, (list, tuple)) and value is not None:
        return list(value)
    if isinstance(param.default, float) and isinstance(value, int) \
            and not isinstance(value, bool):
        return float(value)
    return value


def _reason(validate: Callable, values: SimpleNamespace) -> Optional[str]:
    """Run a cross-field ``validate``; return its error text (raised or returned), or None."""
    try:
        return validate(values)
    except ValueError as error:
        return str(error)


def declare(node, params: Iterable[Param],
            validate: Optional[Callable[[SimpleNamespace], Optional[str]]] = None,
            apply: Optional[Callable[[set], None]] = None) -> SimpleNamespace:
    """Declare every :class:`Param` on ``node``; return their values as attributes.

    Raises ValueError naming the parameter when a configured value breaks its constraints
    (a choice outside the list, a number outside its range). ``validate(candidate)``:
    a cross-field check of the values (a namespace like the returned one) that raises
    ValueError or returns an error text (None when fine); it runs on the configured values
    here (its text raised as ValueError) and on every set at run time. ``apply(names)``:
    called with the attribute names that changed after a set at run time was accepted and
    stored.
    """
    params = list(params)
    values = {}
    for p in params:
        default = list(p.default) if isinstance(p.default, tuple) else p.default
        try:
            declared = node.declare_parameter(p.name, default, p.descriptor())
        except ParameterException as error:   # a configured value of the wrong type / range
            text = str(error.args[0]) if error.args else str(error)
            raise ValueError(f'{node.get_name()}: parameter {p.name!r}: {text}') from None
        value = _value(p, declared.value)
        error = p.check(value)
        if error:
            raise ValueError(f'{node.get_name()}: {error}')
        values[p.attr] = value
    ns = SimpleNamespace(**values)
    if validate is not None:
        error = _reason(validate, ns)
        if error:
            raise ValueError(f'{node.get_name()}: {error}')
    table = {p.name: p for p in params}

    def on_set(changes):
        from rcl_interfaces.msg import SetParametersResult

        candidate = SimpleNamespace(**vars(ns))
        changed = set()
        for change in changes:
            p = table.get(change.name)
            if p is None:
                continue
            if p.read_only:
                return SetParametersResult(
                    successful=False, reason=f'parameter {p.name!r} is read-only: set it '
                    'at start (--ros-args -p or the params file)')
            value = _value(p, change.value)
            error = p.check(value)
            if error:
                return SetParametersResult(successful=False, reason=error)
            setattr(candidate, p.attr, value)
            changed.add(p.attr)
        if changed and validate is not None:
            error = _reason(validate, candidate)
            if error:
                return SetParametersResult(successful=False, reason=error)
        for name in changed:
            setattr(ns, name, getattr(candidate, name))
        if changed and apply is not None:
            apply(changed)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return ns


#: Parameters every node declares besides its table: rclpy's own two, and ros/run.py's executor.
COMMON = ('use_sim_time', 'start_type_description_service', 'executor')


def _kind(template: Any) -> str:
    """Return what a value of ``template``'s type is called in a refusal."""
    if isinstance(template, (list, tuple)):
        return 'a list'
    return {bool: 'true or false', int: 'an integer', float: 'a number',
            str: 'a string'}[type(template)]


def _as_type(template: Any, v: Any) -> Any:
    """``v`` as ``template``'s scalar type, as rclpy would take it; None if it cannot be."""
    if isinstance(template, bool):
        return v if isinstance(v, bool) else None
    if isinstance(template, int):
        return v if isinstance(v, int) and not isinstance(v, bool) else None
    if isinstance(template, float):
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
    if v is None or isinstance(v, (list, tuple, dict)):
        return None
    return str(v).lower() if isinstance(v, bool) else str(v)


def coerce(p: Param, value: Any) -> tuple[Any, Optional[str]]:
    """Return ``(value, None)`` with ``value`` made ``p``'s type, or ``(None, reason)``.

    ``value`` as ``-p name:=value`` or a params file gives it, read as YAML (a bool, an
    int, a float, a string or a list of them). As rclpy accepts them: a float parameter
    takes an int (made float), a string parameter takes any scalar (as its text); every
    other mismatch, and a value outside the row's range, choices or lengths, is the
    reason, one line: what a node starting with ``value`` would refuse, said before it
    starts (``graspil launch``).
    """
    if isinstance(p.default, (list, tuple)):
        template = p.default[0] if len(p.default) else ''
        out = [_as_type(template, v) for v in value] \
            if isinstance(value, (list, tuple)) else None
        if out is None or any(v is None for v in out):
            return None, (f'parameter {p.name!r} is {value!r}; it takes a list of '
                          f'{_kind(template).removeprefix("a ").removeprefix("an ")}s, '
                          f'e.g. {list(p.default)}')
    else:
        out = _as_type(p.default, value)
        if out is None:
            return None, f'parameter {p.name!r} is {value!r}; it takes {_kind(p.default)}'
    error = p.check(out)
    return (None, error) if error else (out, None)


def closest(name: str, table: Iterable[Param], n: int = 3) -> list:
    """Return the declared names (``table``, :data:`COMMON`) nearest to ``name``, best first."""
    import difflib

    names = [p.name for p in table] + list(COMMON)
    found = difflib.get_close_matches(name, names, n=n, cutoff=0.5)
    if not found:       # nothing similar: those sharing its first part (object.*, can.*)
        head = name.split('.')[0]
        found = [m for m in names if m.split('.')[0] == head][:n]
    return found


def retime(timer, period: float) -> None:
    """Give a running rclpy ``timer`` the new ``period`` (s) from now on (a live rate).

    Setting ``timer_period_ns`` alone lets the period already under way run out first
    (measured here on both executors: a 1 s diagnostics timer set to 0.1 s kept its next
    call up to 1 s away); the reset starts the new period now.
    """
    timer.timer_period_ns = int(round(period * 1e9))
    timer.reset()


# -- the tables of the two 1 kHz nodes ------------------------------------------------------
from graspil_ros.control.servo import SERVO_RANGES  # noqa: E402
from graspil_ros.control.tension import TENSION_RANGES  # noqa: E402
from graspil_ros.hand import kinematics as _kinematics  # noqa: E402
from graspil_ros.hand.layout import ACTUATORS  # noqa: E402
from graspil_ros.reproduction.controller import ControllerParams, F_INT_CHOICES  # noqa: E402
from graspil_ros.reproduction.session import Watchdog  # noqa: E402

_G = ControllerParams()     # its defaults: control/servo.py, control/tension.py, reproduction/
_REST = tuple(_G.rest_posture)
_KIN = _kinematics.load()
#: rad, each actuator's range inside every joint it moves (ACTUATORS order)
ACTUATOR_LOW, ACTUATOR_HIGH = (tuple(float(v) for v in b) for b in _KIN.actuator_limits())
#: N m, each motor's torque limit (ACTUATORS order)
MAX_TORQUE = tuple(float(v) for v in _KIN.max_torque)


def _servo(name, default, text):
    low, high, unit = SERVO_RANGES[name]
    return {'default': default, 'description': f'{text}, {unit}', 'low': low, 'high': high}


def _actuators(names):
    idx = [ACTUATORS.index(n) for n in names]
    return {'low': tuple(ACTUATOR_LOW[i] for i in idx),
                'high': tuple(ACTUATOR_HIGH[i] for i in idx)}

def _thread_priority(loop):
    return Param('thread_priority', 0, f'SCHED_FIFO priority (1-99) of every thread of this '
                 f"process ({loop}), as ros2_control's controller_manager thread_priority; 0 "
                 '= default scheduling. Set at start; refused by the OS (no CAP_SYS_NICE, '
                 'rtprio limit too low), the node warns and runs on with default scheduling. '
                 'The log line and /diagnostics say what the threads got', low=0, high=99,
                 read_only=True)


#: cpu_affinity: the CPUs every thread of the node is pinned to (ros2_control's cpu_affinity)
CPU_AFFINITY = Param('cpu_affinity', [-1], "CPU numbers every thread of this process is pinned "
                     "to, as ros2_control's controller_manager cpu_affinity (two real-time "
                     'nodes that need more than one CPU between them, each on its own CPU, '
                     'are never throttled together); [-1] = no pinning. Set at start',
                     low=0, high=4095, length=range(1, 4097), special=([-1],),
                     read_only=True)


#: controller (nodes/controller.py)
CONTROLLER = [
    Param('rate', 1000.0, 'control rate, Hz (free-running)', low=10.0, high=5000.0,
          read_only=True),
    Param('lockstep', False, 'true (with hand_sim lockstep): one command per new simulator '
          'state, sent as soon as the state arrives', read_only=True),
    Param('sim_namespace', '/hand_sim', 'prefix of the simulator topics and services',
          read_only=True, pattern='topic'),
    Param('model_directory', 'models', 'where model names are looked up (<dir>/<name>.npz)',
          pattern='path'),
    Param('bag_directory', 'reproductions', 'where the bag of every reproduction is written',
          pattern='path'),
    Param('record', True, 'write a bag of every reproduction'),
    Param('kp', **_servo('kp', _G.kp, 'PD K_p of the thumb and index joints')),
    Param('kd', **_servo('kd', _G.kd, 'PD K_d of the thumb and index joints')),
    Param('kp_rest', **_servo('kp_rest', _G.kp_rest, 'PD K_p of the other fingers')),
    Param('kd_rest', **_servo('kd_rest', _G.kd_rest, 'PD K_d of the other fingers')),
    Param('force_gain', _G.force_gain, 'proportional gain on the internal-force error',
          low=TENSION_RANGES['kp'][0], high=TENSION_RANGES['kp'][1]),
    Param('ki', _G.ki, 'integral gain of equation (5), 1/s', low=TENSION_RANGES['ki'][0],
          high=TENSION_RANGES['ki'][1]),
    Param('integral_limit', _G.integral_limit or 0.0, 'optional anti-windup clamp of each '
          'force-integral component, N s; 0 = none, as equation (5)',
          low=TENSION_RANGES['integral_limit'][0], high=TENSION_RANGES['integral_limit'][1],
          special=(0.0,)),
    Param('f_int', _G.f_int, "what equation (5) compares each finger's desired force with: "
          "'virtual linkage' (the paper's f_int,a, section IV) or 'per-finger' (each "
          "finger's own measured force along e12; a departure)", choices=F_INT_CHOICES),
    Param('torque_limits', [0.0], "motor torque limits, N m, 9 in ACTUATORS order, each "
          "at most the motor's own; [0.0] = the hand model's limits", low=0.001,
          high=MAX_TORQUE, length=(len(ACTUATORS),), special=([0.0],)),
    Param('rest_posture', [float(_G.rest_posture[k]) for k in _REST],
          f'rad, the actuators outside the grasp: {", ".join(_REST)}, each inside its range',
          length=(len(_REST),), **_actuators(_REST)),
    Param('max_dt', _G.max_dt, 's, a longer measured period is clamped', low=1e-4, high=1.0),
    Param('predict', _G.predict, 's, joint positions extrapolated by qd * predict', low=0.0,
          high=0.1),
    Param('watchdog_timeout', 0.05, 'a joint state older than this (s) trips the watchdog',
          low=0.001, high=10.0),
    Param('watchdog_action', 'hold', 'hold: repeat the last command; zero: command 0 N m',
          choices=Watchdog.ACTIONS),
    Param('abort_after', 1.0, 's of stale state after which the reproduction fails',
          low=0.01, high=60.0),
    Param('resend_after', 0.1, 'lockstep: s without an answer before the last command is '
          'sent again', low=0.001, high=1.0),
    Param('approach_time', 0.5, 's from the reset posture to the skill start', low=0.0,
          high=10.0),
    Param('hold_time', 1.5, 's of hold after the learned trajectory', low=0.0, high=60.0),
    Param('object_friction', -1.0, "fingertip-sphere friction set with each object; < 0 "
          "(default): keep the simulator's (hand_sim object.friction, the paper's sphere's "
          'unless set there)', low=-1.0, high=10.0),
    Param('lift_height', 0.02, 'success: the sphere ends this high above its rest, m',
          low=0.0, high=1.0),
    Param('hold_window', 0.5, 'success: s at the end in which both fingers hold it', low=0.0,
          high=60.0),
    Param('steady_window', 1.0, 'mean sigma: s at the end averaged over', low=0.01, high=60.0),
    Param('service_timeout', 5.0, 's to wait for a simulator service', low=0.1, high=120.0),
    Param('diagnostics_period', 1.0, 's between /diagnostics reports (and one as each phase '
          'of a reproduction starts)', low=0.05, high=60.0),
    _thread_priority('the 1 kHz control loop and its DDS threads'),
    CPU_AFFINITY,
]
#: the parameters that are fields of ControllerParams
GAINS = {f.name for f in fields(ControllerParams)}


def controller_check(p):
    """Check the controller's parameter values ``p``: an error text or None.

    :meth:`ControllerParams.check`, and the PD gains stable at the hand's 1 ms step
    (:meth:`~graspil_ros.control.servo.ServoGains.check_stable`).
    """
    try:
        g = controller_gains(p)
        g.check()
        g.servo.check_stable(_KIN.armature)
    except ValueError as error:
        return str(error)
    return None


def controller_gains(p):
    """ControllerParams from the controller's parameter values ``p``."""
    limits = None if list(p.torque_limits) == [0.0] else tuple(p.torque_limits)
    return ControllerParams(kp=p.kp, kd=p.kd, kp_rest=p.kp_rest, kd_rest=p.kd_rest,
                            force_gain=p.force_gain, ki=p.ki,
                            integral_limit=p.integral_limit or None, torque_limits=limits,
                            rest_posture=dict(zip(_REST, p.rest_posture)), max_dt=p.max_dt,
                            predict=p.predict, f_int=p.f_int)

from graspil_ros.control.servo import SERVO_GAINS as _SG  # noqa: E402
from graspil_ros.control.servo import ServoGains  # noqa: E402
from graspil_ros.hand.layout import GRASPS, PINCH  # noqa: E402
from graspil_ros.sim.bounds import (  # noqa: E402
    check_contact,
    check_object_dynamics,
    CONTACT_RANGES,
    OBJECT_RANGES,
    ObjectParams,
    WORKSPACE,
)
from graspil_ros.sim.haptics import ContactParams  # noqa: E402

#: Parameters for torque control from another process (controller, tests, demo):
#: lock-step stepping, and an effort command older than 5 ms is not reapplied.
HAND_SIM_LOCKSTEP = {'lockstep': True, 'command_timeout': 0.005, 'marker_rate': 0.0}

#: hand_sim (nodes/hand_sim.py)
HAND_SIM = [
    Param('physics_rate', 1000.0, 'physics steps per second of sim time (1 kHz in the paper)',
          low=100.0, high=10000.0, read_only=True),
    Param('realtime', True, 'lock the simulation to the wall clock (teleoperation); false: '
          'run as fast as possible (reproduction experiments)'),
    Param('tick_period', 0.002, 'wall-clock period of the stepping timer, s', low=0.0005,
          high=0.1),
    Param('max_catch_up', 50, 'most physics steps per tick before the sim falls behind',
          low=1, high=10000),
    Param('fast_batch', 20, 'physics steps per tick when realtime is false', low=1,
          high=10000),
    Param('state_rate', 250.0, 'Hz of sim time for joint_states, poses, contacts, tension, '
          'fingertip_forces and /clock', low=1.0, high=1000.0),
    Param('joint_rate', 0.0, 'Hz of sim time for joint_states, tension and /clock alone, '
          'between the full states of state_rate (0 = at state_rate only): a 1 kHz '
          'controller on the wall clock needs the joints every step, poses and contacts '
          'less often; lock-step publishes joints and tension after every step anyway',
          low=0.0, high=1000.0),
    Param('marker_rate', 20.0, 'Hz of sim time for ~/markers (0 = off)', low=0.0, high=200.0),
    Param('diagnostics_period', 1.0, 'wall seconds between /diagnostics reports', low=0.05,
          high=60.0),
    Param('lockstep', False, 'true: one physics step per accepted effort command on '
          '~/commands, the state published after each (the controller sets the pace, so '
          'scheduling jitter cannot destabilise the loop; sim time stops without commands)',
          read_only=True),
    Param('lockstep_delay', 0, 'lockstep: control periods between the state a command '
          'answers and the step it drives. 0: the next step (strict; the in-process '
          "runner's delay 0). 1: pipelined: each command first releases the state already "
          'stepped to, then drives the step after it, so the physics step and the '
          "controller's law run at once (the runner's delay 1)", low=0, high=1,
          read_only=True),
    Param('command_timeout', 0.5, 'wall seconds an effort command stays valid; then the hand '
          'holds its posture', low=0.001, high=60.0),
    Param('step_count', 1, 'physics steps per ~/step call (while paused)', low=1,
          high=100000),
    Param('start_paused', False, 'start paused (use ~/pause and ~/step)', read_only=True),
    Param('frame_id', 'world', 'frame of every pose, point and marker', pattern='frame'),
    Param('gui', False, "open PyBullet's OpenGL viewer onto the simulation (needs a display; "
          'sim/viewer.py)', read_only=True),
    Param('gui_rate', 30.0, 'Hz of wall time the viewer draws at', low=1.0, high=120.0,
          read_only=True),
    Param('feedback_gain', 1.0, 'scale from rendered fingertip force to the CyberGrasp '
          'command', low=0.0, high=10.0),
    Param('grasp', PINCH.name, 'the grasp type whose contacts ~/tension decomposes: its '
          'L = n (n - 1) / 2 virtual links (sigma, e12 each) and the internal force of each '
          'of its n fingers (hand/layout.py GRASPS: pinch = thumb, index; tripod = thumb, '
          'index, middle; five = all fingertips); its fingers get servo.kp / servo.kd in '
          'position mode, the others servo.kp_rest / servo.kd_rest', choices=tuple(GRASPS)),
    # the sphere: ranges from the one table ~/set_object and ObjectParams.check use too;
    # set live, the sphere is replaced and the world reset
    *(Param(f'object.{k}', float(getattr(ObjectParams(), k)), f'{text}, {unit or "-"}',
            low=low, high=high) for k, (low, high, unit, text) in OBJECT_RANGES.items()),
    # the haptic rendering: ranges from sim/bounds.CONTACT_RANGES, defaults ContactParams'
    *(Param(f'haptics.{k}', float(getattr(ContactParams(), k)), f'{text}, {unit or "-"}',
            low=low, high=high, read_only=True)
      for k, (low, high, unit, text) in CONTACT_RANGES.items()),
    Param('servo.kp', **_servo('kp', _SG.kp, "servo K_p of the joints of the grasp's "
                               'fingers (parameter grasp) for ~/joint_targets (equation '
                               '(4); the reproduction controller uses the same)')),
    Param('servo.kd', **_servo('kd', _SG.kd, "servo K_d of the joints of the grasp's "
                               'fingers')),
    Param('servo.kp_rest', **_servo('kp_rest', _SG.kp_rest, 'servo K_p of the other fingers')),
    Param('servo.kd_rest', **_servo('kd_rest', _SG.kd_rest, 'servo K_d of the other fingers')),
    Param('palm_start', [0.0], 'palm start position [x, y, z] in m, inside the palm '
          'workspace; [0.0] = hover over the sphere with the fingers open (set live: from the '
          'next reset)', length=(3,), low=tuple(lo for lo, _ in WORKSPACE),
          high=tuple(hi for _, hi in WORKSPACE), special=([0.0],)),
    Param('posture_start', [0.0] * 9, 'actuator positions at start and reset, rad, '
          'ACTUATORS order, each inside its range (set live: from the next reset)',
          length=(9,), **_actuators(ACTUATORS)),
    _thread_priority('the physics loop and its DDS threads; only with realtime or '
                     'lockstep: as fast as possible, a real-time thread would hold a core'),
    CPU_AFFINITY,
]




def hand_sim_servo(p):
    """Return the ServoGains of hand_sim's ``servo.*`` parameter values."""
    return ServoGains(p.servo_kp, p.servo_kd, p.servo_kp_rest, p.servo_kd_rest)


def hand_sim_session(p):
    """Return the SessionParams of hand_sim's parameter values ``p``.

    The servo's gains (``servo.*``) and the grasp (``grasp``): the servo gives ``kp``/``kd``
    to the joints of that grasp's fingers, as the reproduction controller does.
    """
    from graspil_ros.sim.session import SessionParams

    return SessionParams(realtime=p.realtime, max_catch_up=p.max_catch_up,
                         fast_batch=p.fast_batch, command_timeout=p.command_timeout,
                         servo=hand_sim_servo(p), grasp=GRASPS[p.grasp])


def hand_sim_object(p):
    """Return the sphere (ObjectParams) of hand_sim's parameter values ``p``."""
    return ObjectParams(radius=p.object_radius, mass=p.object_mass,
                        stiffness=p.object_stiffness, damping=p.object_damping,
                        friction=p.object_friction)


def hand_sim_reset(p):
    """Return World.reset's keyword arguments of ``palm_start`` and ``posture_start``."""
    reset = {'q_act': tuple(p.posture_start)}
    if len(p.palm_start) == 3:
        reset['palm_position'] = tuple(p.palm_start)
    return reset


def hand_sim_check(p):
    """Check hand_sim's parameter values: an error text or None.

    Besides each row's range: a real-time ``thread_priority`` only for a paced loop
    (``realtime`` or ``lockstep``), a fingertip's deepest press must not look like a blow-up,
    the sphere must be simulable with the fingertip springs at the physics step, the servo
    gains stable at it (:func:`~graspil_ros.sim.bounds.check_contact`,
    :func:`~graspil_ros.sim.bounds.check_object_dynamics`,
    :meth:`~graspil_ros.control.servo.ServoGains.check_stable`).
    """
    dt = 1.0 / p.physics_rate
    if p.thread_priority and not (p.realtime or p.lockstep):
        return (f'thread_priority {p.thread_priority} needs realtime or lockstep: stepping '
                'as fast as possible, a SCHED_FIFO thread never sleeps and holds its core')
    try:
        check_contact(p.haptics_c_f, p.haptics_max_penetration)
    except ValueError as error:
        return f'haptics: {error}'
    try:
        obj = hand_sim_object(p)
        obj.check()
        check_object_dynamics(obj.radius, obj.mass, obj.stiffness, obj.damping, dt,
                              p.haptics_c_f, p.haptics_d_f, len(GRASPS[p.grasp].fingers))
    except ValueError as error:
        return f'object: {error}'
    try:
        hand_sim_servo(p).check_stable(_KIN.armature, dt)
    except ValueError as error:
        return f'servo: {error}'
    return None


def hand_sim_world(p):
    """Return a new World of hand_sim's parameter values ``p``."""
    from graspil_ros.sim.haptics import ContactParams
    from graspil_ros.sim.world import World, WorldParams

    contact = ContactParams(c_f=p.haptics_c_f, d_f=p.haptics_d_f,
                            sliding_ratio=p.haptics_sliding_ratio,
                            ground_damping=p.haptics_ground_damping,
                            mu_ground=p.haptics_mu_ground,
                            max_penetration=p.haptics_max_penetration)
    return World(hand_sim_object(p), WorldParams(dt=1.0 / p.physics_rate, contact=contact))

#: The nodes whose tables live in this module (the two 1 kHz nodes); every other node's
#: table is its module's ``PARAMS`` (``graspil_ros.nodes.<node>``). ``graspil launch``
#: checks a graph's parameters against them before it starts anything.
TABLES = {'controller': CONTROLLER, 'hand_sim': HAND_SIM}
