"""Load demonstration bags into time-aligned arrays of the learned vector (section V).

A demonstration bag (rosbag2, MCAP or sqlite3, as the recorder writes it) holds the
simulator's topics at their own rates. :func:`load_demonstration` turns one bag into an
array ``(T, 1 + D)``: time in s from the start of the demonstration in column 0, then
the D dimensions of :func:`graspil_ros.demos.vector.dimensions` for the mode, resampled
by linear interpolation onto one clock at ``rate_hz`` over the interval every needed
topic covers.

Sources (the node graph contract):

* ``/hand_sim/joint_targets`` (JointState named by the 9 ACTUATORS, what ``hand_mapper``
  sends the simulator): the **operator's** angles of the grasp's actuators (the pinch's
  five GRASP_ACTUATORS; ``GraspType.actuators``), looked up by name. These are the glove's
  angles mapped onto the hand, as the paper learns them: the human fingers enter the
  virtual object, while the simulator's measured angles (``/hand_sim/joint_states``) stop
  at its surface (docs/learning.md, "Which angles");
* ``/hand_sim/tension`` (GraspTension, mode ``tension``): sigma of each of the grasp's L
  links, found by the two finger names of the link (in either order); a message with no
  link yet means 0 N. A pinch takes the first link if no link names thumb and index (bags
  of an older simulator); any other grasp's link missing is an error;
* ``/hand_sim/contacts`` (ContactState, mode ``fingertip_forces``): normal force of each
  of the grasp's fingers' contacts, 0 N when not in contact;
* ``/hand_sim/palm_pose`` (PoseStamped): position and orientation (x, y, z, w); the
  quaternion is kept on one hemisphere (sign flips removed) and renormalised after
  interpolation.

The grasp (:func:`bag_grasp`): what the bag's metadata says (``grasp``, written by
``graspil record-demos`` from hand_sim's ``grasp`` parameter, the simulator that ran it),
checked against the fingers its GraspTension messages name (the simulator's own account);
without metadata the messages' fingers decide, and a bag from before grasp types (no
``grasp`` key, thumb and index) is a pinch. All bags of one learning call must share it.

Clock: header stamps (simulated time, what the controller runs on); if any needed topic
has unset (zero) stamps, the bag's receive timestamps are used for all topics.

Speed: stamps are read from the serialized header without deserialising; only the
messages that bracket a sample of the output clock are deserialised (linear
interpolation needs no others, so the result is identical). The skipped messages are
still checked for NaN/inf values: the bytes of every 8-byte-aligned word are screened for
the IEEE-754 all-ones exponent, and any message that might hold one is deserialised and
checked like the others. Bags whose recorded type hashes equal ours are opened with
rosbags' rosbag2 ``Reader`` and their needed fields read by :mod:`graspil_ros.bags.cdr`
(the rest through ``AnyReader`` and rosbags' deserialisation); ``bench/learn_bench.py``
times both.

Integrity (:mod:`graspil_ros.demos.integrity`): every needed topic must yield as many
messages as the bag's metadata lists (no fewer, no more), have no gap longer than
``max_gap_periods`` of its own sample period, and every message the resampling uses must
decode; a bag that cannot be read to its end is refused. ``allow_gaps=True`` bridges
missing messages, gaps and undecodable messages by interpolation instead, learns a topic
with more messages than its metadata lists from the file's own messages, and lists each
in :attr:`Demonstration.bridged`. Bags whose metadata gives the role ``reproduction`` (the
controller's records) are refused unless ``allow_reproductions``.

Everything that can be wrong with a bag raises :class:`DemonstrationError` (a
ValueError) whose message names the bag and says what to change.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

from graspil_ros.bags import cdr as fields
from graspil_ros.bags import discovery
from graspil_ros.bags.lock import is_locked
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import bag_metadata, bag_role, BagFileError, REPRODUCTION
from graspil_ros.demos import integrity
from graspil_ros.demos.vector import dimensions, MODES
from graspil_ros.hand.layout import GRASPS, GraspType, MASTER_JOINT, PINCH

JOINT_STATES = '/hand_sim/joint_states'
JOINT_TARGETS = '/hand_sim/joint_targets'
TENSION = '/hand_sim/tension'
CONTACTS = '/hand_sim/contacts'
PALM_POSE = '/hand_sim/palm_pose'

TYPES = {
    JOINT_STATES: 'sensor_msgs/msg/JointState',
    JOINT_TARGETS: 'sensor_msgs/msg/JointState',
    TENSION: 'graspil_interfaces/msg/GraspTension',
    CONTACTS: 'graspil_interfaces/msg/ContactState',
    PALM_POSE: 'geometry_msgs/msg/PoseStamped',
}

#: Topics each mode needs, in the order of the learned vector's blocks.
NEEDED = {
    'kinematic': (JOINT_TARGETS, PALM_POSE),
    'tension': (JOINT_TARGETS, TENSION, PALM_POSE),
    'fingertip_forces': (JOINT_TARGETS, CONTACTS, PALM_POSE),
}

class DemonstrationError(ValueError):
    """A bag cannot be used as a demonstration; the message says why and what to do."""


@dataclass
class Demonstration:
    """One loaded demonstration."""

    data: np.ndarray            # (T, 1 + D), time in s from the start in column 0
    names: list
    types: list
    path: Path
    mode: str
    rate_hz: float
    start_time: float           # s, clock time of the first sample
    message_counts: dict = field(default_factory=dict)
    bridged: list = field(default_factory=list)   # integrity Findings bridged (allow_gaps)
    grasp: GraspType = PINCH    # the grasp the bag's simulator analysed (bag_grasp)


@dataclass
class Demonstrations:
    """Several loaded demonstrations of one mode."""

    arrays: list
    names: list
    types: list
    paths: list
    mode: str
    items: list = field(default_factory=list)
    skipped: list = field(default_factory=list)   # incomplete bags left out
    grasp: GraspType = PINCH    # the grasp every bag carries

    @property
    def bridged(self) -> list:
        """``(path, Finding)`` of everything bridged by interpolation (allow_gaps)."""
        return [(d.path, f) for d in self.items for f in d.bridged]

    def __len__(self):
        return len(self.arrays)


# -- finding bags -------------------------------------------------------------------------
def bag_root(path: Path | str) -> Path:
    """Return the rosbag2 directory of ``path`` (a bag directory or its storage file)."""
    try:
        return discovery.bag_root(path)
    except discovery.BagPathError as err:
        raise DemonstrationError(str(err)) from None


def find_bags(paths_or_dirs: Iterable[Path | str] | Path | str,
              skipped: list | None = None) -> list[Path]:
    """Expand bag paths and directories of bags into a list of complete bags.

    :func:`graspil_ros.bags.discovery.find_bags`: in a directory of bags, incomplete bags
    (still recording, or crashed) are left out; their paths are appended to ``skipped`` if a
    list is given.
    """
    try:
        return discovery.find_bags(paths_or_dirs, skipped=skipped)
    except discovery.BagPathError as err:
        raise DemonstrationError(str(err)) from None


# -- raw-message helpers -------------------------------------------------------------------
def _stamp(raw):
    """Header stamp (ns) of a serialized message whose first field is std_msgs/Header."""
    order = '<' if raw[1] & 1 else '>'
    sec = int.from_bytes(raw[4:8], 'little' if order == '<' else 'big', signed=True)
    nsec = int.from_bytes(raw[8:12], 'little' if order == '<' else 'big')
    return sec * 1_000_000_000 + nsec


def _maybe_nonfinite(raw):
    """Tell whether some 8-aligned word of the payload could be a NaN/inf float64."""
    body = np.frombuffer(raw, dtype=np.uint8)[4:]
    n = len(body) // 8 * 8
    words = body[:n].reshape(-1, 8)
    little = raw[1] & 1
    hi, lo = (words[:, 7], words[:, 6]) if little else (words[:, 0], words[:, 1])
    return bool(np.any(((hi & 0x7F) == 0x7F) & (lo >= 0xF0)))


# -- extracting values ---------------------------------------------------------------------
def _positions(msg, path, topic, wanted, what):
    """Positions of ``msg`` (a JointState) named ``wanted``, in that order."""
    names = list(msg.name)
    out = []
    for name in wanted:
        if name not in names:
            raise DemonstrationError(f'{path}: {topic} has no {name!r}; {what}')
        i = names.index(name)
        if i >= len(msg.position):
            raise DemonstrationError(f'{path}: {topic} names {len(names)} joints but '
                                     f'carries {len(msg.position)} positions')
        out.append(msg.position[i])
    return out


def _target_values(msg, path, grasp):
    return _positions(msg, path, JOINT_TARGETS, grasp.actuators,
                      "record hand_mapper's targets of all 9 ACTUATORS")


def _joint_values(msg, path, grasp):
    return _positions(msg, path, JOINT_STATES, [MASTER_JOINT[a] for a in grasp.actuators],
                      "the master joints of the grasp actuators; record the simulator's "
                      'joint states with all 20 joints')


def _tension_values(msg, path, grasp):
    if not len(msg.sigma):
        return [0.0] * len(grasp.links)            # no link yet
    where = {frozenset(pair): k for k, pair in enumerate(zip(msg.link_a, msg.link_b))}
    out = []
    for a, b in grasp.links:
        k = where.get(frozenset((grasp.fingers[a], grasp.fingers[b])))
        if k is None and grasp == PINCH:
            k = 0                      # an older simulator's first link
        if k is None or k >= len(msg.sigma):
            links = [f'{x}-{y}' for x, y in zip(msg.link_a, msg.link_b)]
            raise DemonstrationError(
                f'{path}: {TENSION} carries the links {links}, not the {grasp.name} '
                f"grasp's {list(grasp.link_names)}; record it with hand_sim's grasp "
                f'{grasp.name!r}, or learn it as the grasp it was recorded with')
        out.append(float(msg.sigma[k]))
    return out


def _contact_values(msg, path, grasp):
    forces = dict.fromkeys(grasp.fingers, 0.0)
    for c in msg.contacts:
        if c.finger in forces and c.in_contact:
            forces[c.finger] = float(c.normal_force)
    return [forces[f] for f in grasp.fingers]


def _pose_values(msg, path, grasp):
    p, q = msg.pose.position, msg.pose.orientation
    return [p.x, p.y, p.z, q.x, q.y, q.z, q.w]


_EXTRACT = {JOINT_STATES: _joint_values, JOINT_TARGETS: _target_values,
            TENSION: _tension_values,
            CONTACTS: _contact_values, PALM_POSE: _pose_values}


# -- loading -------------------------------------------------------------------------------
#: Read the needed fields straight from the bytes (:mod:`graspil_ros.bags.cdr`) when
#: the bag's definitions are ours; False deserialises every message with rosbags.
FIELD_READERS = True


def _deserialize(store, raw, msgtype):
    """Decode one message: :mod:`.fields` when ``store`` is ours, else rosbags."""
    if FIELD_READERS and store is typestore() and msgtype in fields.READERS:
        try:
            return fields.READERS[msgtype](raw)
        except fields.FieldError:
            pass
    return store.deserialize_cdr(raw, msgtype)


def _read_raw(path, topics):
    """Return the decoding typestore and per topic ``(stamps_ns, bag_ns, raws)``.

    The bag is opened with rosbags' rosbag2 ``Reader`` and decoded with our typestore when
    every needed connection's recorded type hash (RIHS01) equals ours: the usual case, and
    ~2x faster than ``AnyReader``, which parses every message definition stored in the bag
    into a new typestore on each open. A bag recorded with other definitions of a needed
    type (or without hashes) is read through ``AnyReader`` with the bag's own definitions.
    """
    store = typestore()
    try:
        with Reader(path) as reader:
            ours = all(c.digest == store.hash_rihs01(c.msgtype)
                       for c in reader.connections
                       if c.topic in topics and c.msgtype == TYPES[c.topic])
            if ours:
                return (store,) + _read_connections(path, reader, topics)
        with AnyReader([path], default_typestore=store) as reader:
            return (reader.typestore,) + _read_connections(path, reader, topics)
    except DemonstrationError:
        raise
    except Exception as error:  # rosbags raises many kinds for damaged files
        raise DemonstrationError(f'{path}: cannot read this bag ({_one_line(error)}); '
                                 're-record it or remove it from the request') from None


def _read_connections(path, reader, topics):
    conns = {}
    for c in reader.connections:
        if c.topic in topics:
            if c.msgtype != TYPES[c.topic]:
                raise DemonstrationError(f'{path}: {c.topic} has type {c.msgtype}, '
                                         f'expected {TYPES[c.topic]}')
            conns.setdefault(c.topic, []).append(c)
    counts = {t: sum(c.msgcount for c in conns.get(t, [])) for t in topics}
    missing = [t for t in topics if counts[t] == 0]
    if len(missing) == len(topics):
        raise DemonstrationError(
            f'{path}: no demonstration in this bag: none of {list(topics)} has '
            'messages; record the simulator topics while demonstrating')
    if missing == [JOINT_TARGETS]:
        raise DemonstrationError(
            f"{path}: the bag has no messages on {JOINT_TARGETS} (the operator's "
            'finger angles, which every mode learns); it was recorded without '
            "hand_mapper's targets: record it again with the recorder's default "
            'topics (config/recorder.yaml)')
    if missing:
        raise DemonstrationError(
            f'{path}: the bag has no messages on {missing[0]} ({TYPES[missing[0]]}),'
            ' which this mode needs; record that topic or choose another mode')
    data = {t: ([], [], []) for t in topics}
    wanted = [c for cs in conns.values() for c in cs]
    first, at, got = reader.start_time, None, 0
    try:
        for conn, bag_ns, raw in reader.messages(connections=wanted):
            at = bag_ns
            raw = bytes(raw)
            stamps, bags, raws = data[conn.topic]
            stamps.append(_stamp(raw))
            bags.append(bag_ns)
            raws.append(raw)
            got += 1
    except Exception as error:  # rosbags raises many kinds for damaged files
        where = f' past {(at - first) / 1e9:.3f} s into the recording' if at else ''
        raise DemonstrationError(
            f'{path}: damaged bag: cannot read this bag{where} ({_one_line(error)}; {got} '
            'messages of the needed topics read before); re-record it or remove it from the '
            'request') from None
    return data, counts


def _one_line(error):
    """``Type: text`` of an exception on one line (rosbags' texts may span several)."""
    return f'{type(error).__name__}: {" ".join(str(error).split())}'


def _first_tension(path):
    """Return the first GraspTension of the bag at ``path`` (decoded), or None if none."""
    store = typestore()
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections
                     if c.topic == TENSION and c.msgtype == TYPES[TENSION]]
            if not conns:           # (no connections would read every topic)
                return None
            if all(c.digest == store.hash_rihs01(c.msgtype) for c in conns):
                for conn, _, raw in reader.messages(connections=conns):
                    return store.deserialize_cdr(raw, conn.msgtype)
                return None
        with AnyReader([path], default_typestore=store) as reader:
            conns = [c for c in reader.connections
                     if c.topic == TENSION and c.msgtype == TYPES[TENSION]]
            for conn, _, raw in reader.messages(connections=conns) if conns else ():
                return reader.deserialize(raw, conn.msgtype)
            return None
    except Exception as error:  # rosbags raises many kinds for damaged files
        raise DemonstrationError(f'{path}: cannot read this bag ({_one_line(error)}); '
                                 're-record it or remove it from the request') from None


def bag_grasp(path: Path | str) -> GraspType:
    """Return the grasp type a demonstration bag was recorded with.

    The bag's metadata ``grasp`` (hand_sim's parameter, written by ``graspil
    record-demos``), which must agree with the fingers the simulator's first GraspTension
    names; without that key, those fingers (a grasp of :data:`GRASPS` with exactly them);
    a bag with neither is a pinch (recorded before grasp types). DemonstrationError if the
    two disagree or name no grasp.
    """
    path = bag_root(path)
    try:
        said = bag_metadata(path).get('grasp')
    except BagFileError as error:       # a damaged sidecar: its grasp is unknown
        raise DemonstrationError(f'{error}; repair the bag or remove it from the request'
                                 ) from None
    if said is not None and str(said) not in GRASPS:
        raise DemonstrationError(f'{path}: its metadata names the grasp {said!r}, none of '
                                 f'{list(GRASPS)}')
    msg = _first_tension(path)
    fingers = tuple(msg.finger_names) if msg is not None else ()
    seen = next((g for g in GRASPS.values() if g.fingers == fingers), None)
    if said is not None:
        grasp = GRASPS[str(said)]
        if fingers and seen is not grasp:
            raise DemonstrationError(
                f'{path}: its metadata says grasp {grasp.name!r} ({list(grasp.fingers)}) but '
                f"the simulator's {TENSION} names the fingers {list(fingers)}; the bag is "
                'inconsistent: re-record it')
        return grasp
    if seen is None and fingers and fingers[:2] != PINCH.fingers:
        raise DemonstrationError(f'{path}: {TENSION} names the fingers {list(fingers)}, no '
                                 f'grasp of {list(GRASPS)}')
    return seen or PINCH


def _decode(store, raw, topic, stamp, start, path, grasp):
    """Deserialise one message (clock ``stamp`` ns); a damaged one raises _UndecodableError."""
    t = (stamp - start) / 1e9
    try:
        return _EXTRACT[topic](_deserialize(store, raw, TYPES[topic]), path, grasp)
    except DemonstrationError:
        raise
    except Exception as error:  # noqa: BLE001 - rosbags raises many kinds for bad bytes
        raise _UndecodableError(integrity.Finding(topic, 'undecodable', t, t, (
            f'{topic} message at {t:.3f} s cannot be decoded ({type(error).__name__}: '
            f'{error})')), stamp) from None


class _UndecodableError(Exception):
    def __init__(self, finding, stamp):
        super().__init__(finding.text)
        self.finding, self.stamp = finding, stamp


def load_demonstration(path: Path | str, mode: str, rate_hz: float = 100.0,
                       allow_gaps: bool = False,
                       max_gap_periods: float = integrity.MAX_GAP_PERIODS,
                       grasp: 'GraspType | str | None' = None) -> 'Demonstration':
    """Load one bag as a :class:`Demonstration` of ``mode`` sampled at ``rate_hz``.

    ``allow_gaps``: bridge missing messages, gaps longer than ``max_gap_periods`` of a
    topic's own period and undecodable messages by interpolation (listed in
    ``bridged``) instead of refusing the bag. ``grasp``: the grasp type expected (a
    GraspType or its name); None takes the bag's (:func:`bag_grasp`); another than the
    bag's is refused.
    """
    if mode not in MODES:
        raise DemonstrationError(f'unknown mode {mode!r}; use one of {list(MODES)}')
    if not rate_hz > 0:
        raise DemonstrationError(f'rate_hz must be > 0, got {rate_hz}')
    path = bag_root(path)
    expected = _grasp_arg(grasp)
    grasp = bag_grasp(path)
    if expected is not None and expected is not grasp:
        raise DemonstrationError(f'{path}: a {grasp.name} demonstration ({"-".join(grasp.fingers)}'
                                 f'), not the {expected.name} asked for')
    names, types = dimensions(mode, grasp)
    topics = NEEDED[mode]
    store, data, counts = _read_raw(path, topics)
    use_bag_clock = any(not any(s != 0 for s in data[t][0]) for t in topics)
    series = {}
    for t in topics:
        stamps, bag_ns, raws = data[t]
        if t == JOINT_TARGETS and not use_bag_clock:
            stamps = _on_simulator_clock(bag_ns, data[PALM_POSE])
        clock = np.asarray(bag_ns if use_bag_clock else stamps, dtype=np.int64)
        order = np.argsort(clock, kind='stable')
        clock = clock[order]
        keep_last = np.append(clock[1:] != clock[:-1], True)  # duplicates: the last wins
        order, clock = order[keep_last], clock[keep_last]
        series[t] = (clock, order, raws)
    start = max(s[0][0] for s in series.values())
    stop = min(s[0][-1] for s in series.values())
    findings = []
    for t in topics:
        # gaps only on the simulator's fixed-rate state topics: the operator's joint
        # targets are event-driven (a pause in them holds the target); counts on all
        gaps = max_gap_periods if t != JOINT_TARGETS else 0
        findings += integrity.check_topic(t, series[t][0], counts[t], start, gaps,
                                          yielded=len(data[t][0]))
    if findings and not allow_gaps:
        raise DemonstrationError(_damaged(path, findings))
    step = 1e9 / rate_hz
    if stop - start < step:
        raise DemonstrationError(
            f'{path}: the needed topics overlap for only {max(stop - start, 0) / 1e9:.3f} s;'
            f' a demonstration needs at least two samples at {rate_hz} Hz')
    grid = start + np.arange(int(np.floor((stop - start) / step)) + 1) * step
    columns = []
    for t in topics:
        clock, order, raws = series[t]
        while True:     # until every message the resampling uses decodes
            try:
                used, values = _used_values(store, t, clock, order, raws, grid, start, path,
                                            grasp)
                break
            except _UndecodableError as bad:
                if not allow_gaps:
                    raise DemonstrationError(_damaged(path, [bad.finding])) from None
                findings.append(bad.finding)
                keep = clock != bad.stamp
                clock, order = clock[keep], order[keep]
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            _check_finite(values[bad][0], t, (clock[used[bad][0]] - start) / 1e9, path)
        if t == PALM_POSE:
            values[:, 3:] = _continuous_quaternions(values[:, 3:], path)
        x = clock[used].astype(float)
        cols = np.column_stack([np.interp(grid, x, values[:, j])
                                for j in range(values.shape[1])])
        if t == PALM_POSE:
            q = cols[:, 3:]
            cols[:, 3:] = q / np.linalg.norm(q, axis=1, keepdims=True)
        columns.append(cols)
    out = np.column_stack([(grid - grid[0]) / 1e9] + columns)
    if out.shape[1] != 1 + len(names):
        raise AssertionError('learned vector layout mismatch')
    return Demonstration(out, names, types, path, mode, float(rate_hz), float(start) / 1e9,
                         counts, findings, grasp)


def _grasp_arg(grasp):
    """Return a GraspType, its name or None as a GraspType or None (DemonstrationError)."""
    if grasp is None or isinstance(grasp, GraspType):
        return grasp
    if str(grasp) not in GRASPS:
        raise DemonstrationError(f'unknown grasp {grasp!r}; use one of {list(GRASPS)}')
    return GRASPS[str(grasp)]


def _used_values(store, t, clock, order, raws, grid, start, path, grasp):
    """Return the indices of the messages bracketing the grid and their values (checked)."""
    hi = np.clip(np.searchsorted(clock, grid, side='left'), 0, len(clock) - 1)
    exact = clock[hi] == grid  # a sample right on the clock needs no neighbour
    lo = np.clip(hi[~exact] - 1, 0, len(clock) - 1)
    used = np.unique(np.concatenate([lo, hi]))
    for i in np.setdiff1d(np.arange(len(clock)), used):
        raw = raws[order[i]]
        if _maybe_nonfinite(raw):
            _check_finite(_decode(store, raw, t, clock[i], start, path, grasp), t,
                          (clock[i] - start) / 1e9, path)
    values = np.asarray([_decode(store, raws[order[i]], t, clock[i], start, path, grasp)
                         for i in used], dtype=float)
    return used, values


def _damaged(path, findings):
    extra = any(f.kind == 'extra' for f in findings)
    return (f'{path}: damaged demonstration: {integrity.describe(findings)}; re-record it or '
            "leave it out of the request, or set the request's allow_gaps to bridge the gaps "
            'by interpolation' + (" (and learn from the file's own messages)" if extra else ''))


def _on_simulator_clock(bag_ns, reference):
    """Stamps (ns) on the simulator's clock for messages received at ``bag_ns``.

    The operator's targets are stamped by the operator station (the glove driver's clock),
    the simulator's topics by the simulator (``/clock``, which runs slower than the wall
    clock on a loaded machine). A target is placed at the simulator time at which it was
    received: the receive times of ``reference`` (a simulator topic, ``(stamps, bag_ns,
    raws)``) map receive time onto simulator time, interpolated between its messages.
    """
    ref_stamps, ref_bag = np.asarray(reference[0], float), np.asarray(reference[1], float)
    order = np.argsort(ref_bag, kind='stable')
    return np.interp(np.asarray(bag_ns, float), ref_bag[order],
                     ref_stamps[order]).astype(np.int64).tolist()


def _check_finite(values, topic, t, path):
    if not np.all(np.isfinite(values)):
        raise DemonstrationError(f'{path}: {topic} has a NaN or infinite value at '
                                 f'{t:.3f} s into the demonstration; fix the recording or '
                                 'drop this bag')


def _continuous_quaternions(q, path):
    norms = np.linalg.norm(q, axis=1)
    if np.any(norms < 1e-9):
        raise DemonstrationError(f'{path}: {PALM_POSE} has a zero quaternion; record a '
                                 'valid palm orientation')
    q = q / norms[:, None]
    if q[0, 3] < 0:
        q[0] = -q[0]
    for i in range(1, len(q)):
        if q[i] @ q[i - 1] < 0:
            q[i] = -q[i]
    return q


def warm_up() -> None:
    """Build the typestore and rosbags' deserialisers of the needed types now.

    Both happen on first use otherwise (about 0.6 s together): a long-running node calls
    this at start-up so its first request is as fast as the next ones.
    """
    store = typestore()
    blank = b'\x00\x01\x00\x00' + bytes(64)
    for msgtype in TYPES.values():
        try:
            store.deserialize_cdr(blank, msgtype)
        except Exception:  # noqa: S110 - the blank message is invalid; the code is built
            pass


def incomplete_reason(path: Path | str) -> str:
    """Say why an incomplete bag (no metadata.yaml) was left out."""
    if is_locked(path):
        return f'{path} (being recorded: its lock is held)'
    return f'{path} (interrupted recording: graspil reindex recovers it)'


def load_demonstrations(paths_or_dirs: Iterable[Path | str] | Path | str, mode: str,
                        rate_hz: float = 100.0, allow_gaps: bool = False,
                        allow_reproductions: bool = False,
                        max_gap_periods: float = integrity.MAX_GAP_PERIODS,
                        grasp: 'GraspType | str | None' = None) -> 'Demonstrations':
    """Load every bag named (or found in the directories named) as :class:`Demonstrations`.

    Bags with the role ``reproduction`` are refused unless ``allow_reproductions``;
    ``allow_gaps`` and ``max_gap_periods``: see :func:`load_demonstration`. Every bag must
    carry the same grasp type (:func:`bag_grasp`), ``grasp`` if one is given (a GraspType
    or its name); the learned vector is that grasp's (``demos.vector.dimensions``).
    """
    if mode not in MODES:
        raise DemonstrationError(f'unknown mode {mode!r}; use one of {list(MODES)}')
    skipped = []
    bags = find_bags(paths_or_dirs, skipped)
    if not allow_reproductions:
        try:
            records = [p for p in bags if bag_role(p) == REPRODUCTION]
        except BagFileError as error:       # a damaged sidecar: its role is unknown
            raise DemonstrationError(f'{error}; repair the bag or remove it from the '
                                     'request') from None
        if records:
            shown = ', '.join(str(p) for p in records[:5])
            more = f' and {len(records) - 5} more' if len(records) > 5 else ''
            raise DemonstrationError(
                f'{len(records)} of the {len(bags)} bags are records of reproductions (role '
                f'reproduction in their metadata), not demonstrations: {shown}{more}; name '
                'demonstration bags, or set allow_reproductions to learn from them anyway')
    expected = _grasp_arg(grasp)
    grasps = {p: bag_grasp(p) for p in bags}
    kinds = sorted({g.name for g in grasps.values()})
    if len(kinds) > 1 or (expected is not None and kinds and kinds != [expected.name]):
        shown = '; '.join(f'{g.name}: ' + ', '.join(str(p) for p, h in grasps.items()
                                                     if h is g)
                          for g in dict.fromkeys(grasps.values()))
        want = f'{expected.name} was asked for; ' if expected is not None else ''
        raise DemonstrationError(f'the bags are of different grasps ({shown}); {want}learn '
                                 'the demonstrations of one grasp at a time')
    common = next(iter(grasps.values()), expected or PINCH)
    items = [load_demonstration(p, mode, rate_hz, allow_gaps, max_gap_periods, common)
             for p in bags]
    names, types = dimensions(mode, common)
    return Demonstrations([d.data for d in items], names, types, [d.path for d in items],
                          mode, items, skipped, common)
