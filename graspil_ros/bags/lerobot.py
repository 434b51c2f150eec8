"""Demonstration bags as a LeRobot dataset, format v3.0, written with pyarrow.

The layout of LeRobot's ``LeRobotDataset`` v3.0 (``codebase_version: v3.0``), one episode
per bag, episodes grouped into Parquet files (an episode never spans two files; a new
file starts past ~100 MB, a new chunk directory every 1000 files)::

    meta/info.json                                  fps, features, path templates, totals
    meta/stats.json                                 {feature: {min, max, mean, std, count,
                                                     q01, q10, q50, q90, q99}} over all frames
    meta/tasks.parquet                              task (the index), task_index
    meta/episodes/chunk-000/file-000.parquet        one row per episode: episode_index,
                                                    tasks, length, data/chunk_index,
                                                    data/file_index, dataset_from_index,
                                                    dataset_to_index, meta/episodes/*,
                                                    stats/<feature>/<stat>
    data/chunk-000/file-000.parquet                 one row per frame
    meta/graspil.json, README.md                    provenance: bags, clock, dropped dimensions

Frame columns (float32 vectors are ``fixed_size_list``; the Parquet footer carries the
Hugging Face ``datasets`` feature description, as LeRobot writes it):

* ``observation.state``: what the hand **measured** - the simulator's joint angles
  (``/hand_sim/joint_states``, ``<joint>.pos``, rad), the internal tension of the
  thumb-index virtual link (``/hand_sim/tension``, ``tension.sigma``, N) and the palm pose
  (``/hand_sim/palm_pose``, ``palm.x|y|z`` m, ``palm.qx|qy|qz|qw``);
* ``action``: what the operator **commanded** - the glove's angles mapped onto the hand's
  actuators (``/hand_sim/joint_targets``, ``<actuator>.pos``, rad) and the tracker's palm
  target (``/hand_sim/palm_target``, ``palm.*``);
* ``timestamp`` (s from the episode start), ``frame_index``, ``episode_index``, ``index``,
  ``task_index``.

Clock: frames are taken every ``1/fps`` s from the moment every topic above has been heard
until the first of them falls silent, on the bag's receive clock (the one clock shared by
the simulator's and the mapper's topics: their header stamps are simulated and wall time
respectively). Each frame holds the latest message of each topic received at or before
it (zero-order hold: what a policy running at ``fps`` would have seen). Quaternions are
kept on one hemisphere.

A dimension that has the same value in every frame of the export (a joint the grasp never
moves, a fixed palm orientation) carries no information and makes normalisation divide by
zero: it is dropped from its feature and listed with its value in README.md and in
``meta/graspil.json`` (provenance: source bags, topics, clock; LeRobot ignores the file).
"""

import json
from pathlib import Path
from typing import Sequence

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from rosbags.highlevel import AnyReader

from graspil_ros import __version__
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import read_sidecar
from graspil_ros.hand.layout import GRASP_FINGERS

CODEBASE_VERSION = 'v3.0'
CHUNKS_SIZE = 1000                 # files per chunk directory
DATA_FILE_SIZE_IN_MB = 100         # a new data file past this size
DATA_PATH = 'data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet'
EPISODES_PATH = 'meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet'
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)

JOINT_STATES = '/hand_sim/joint_states'
TENSION = '/hand_sim/tension'
PALM_POSE = '/hand_sim/palm_pose'
JOINT_TARGETS = '/hand_sim/joint_targets'
PALM_TARGET = '/hand_sim/palm_target'
STATE_TOPICS = (JOINT_STATES, TENSION, PALM_POSE)
ACTION_TOPICS = (JOINT_TARGETS, PALM_TARGET)
POSE_NAMES = ('palm.x', 'palm.y', 'palm.z', 'palm.qx', 'palm.qy', 'palm.qz', 'palm.qw')


class LeRobotExportError(ValueError):
    """The bags cannot be exported as asked; the text says what to change."""


# -- reading one bag ------------------------------------------------------------------------
def _joints(msg, names, topic, bag):
    index = {n: i for i, n in enumerate(msg.name)}
    missing = [n for n in names if n not in index]
    if missing or len(msg.position) < len(msg.name):
        raise LeRobotExportError(f'{bag}: a {topic} message lacks the positions of '
                                 f'{missing or "its named joints"}; the joint set must not '
                                 'change within a recording')
    return [float(msg.position[index[n]]) for n in names]


def _sigma(msg):
    """Tension (N) of the thumb-index virtual link; 0 before the grasp has both contacts."""
    for k, pair in enumerate(zip(msg.link_a, msg.link_b)):
        if set(pair) == set(GRASP_FINGERS) and k < len(msg.sigma):
            return [float(msg.sigma[k])]
    return [0.0]


def _pose(msg):
    p, q = msg.pose.position, msg.pose.orientation
    return [p.x, p.y, p.z, q.x, q.y, q.z, q.w]


def read_series(bag: Path | str) -> tuple:
    """Read the exported topics of ``bag``: ``{topic: (receive_ns (N,), values (N, d))}``.

    Also return ``{topic: dimension names}``. Raise :class:`LeRobotExportError` naming a
    topic the bag does not hold.
    """
    store = typestore()
    wanted = STATE_TOPICS + ACTION_TOPICS
    times = {t: [] for t in wanted}
    values = {t: [] for t in wanted}
    names = {}
    with AnyReader([Path(bag)], default_typestore=store) as reader:
        present = {c.topic for c in reader.connections}
        missing = [t for t in wanted if t not in present]
        if missing:
            raise LeRobotExportError(
                f'{bag}: no {", ".join(missing)} in this bag; a LeRobot export needs what '
                'the hand measured and what the operator commanded: record '
                f'{", ".join(wanted)} (the recorder\'s default topics)')
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, stamp, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            topic = conn.topic
            if topic in (JOINT_STATES, JOINT_TARGETS):
                if topic not in names:
                    names[topic] = [f'{n}.pos' for n in msg.name]
                row = _joints(msg, [n[:-4] for n in names[topic]], topic, bag)
            elif topic == TENSION:
                names[topic] = ['tension.sigma']
                row = _sigma(msg)
            else:
                names[topic] = list(POSE_NAMES)
                row = _pose(msg)
            times[topic].append(stamp)
            values[topic].append(row)
    empty = [t for t in wanted if not times[t]]
    if empty:
        raise LeRobotExportError(f'{bag}: {", ".join(empty)} recorded no message')
    series = {}
    for t in wanted:
        ns = np.asarray(times[t], dtype=np.int64)
        order = np.argsort(ns, kind='stable')
        series[t] = (ns[order], np.asarray(values[t], dtype=np.float64)[order])
    return series, names


def _hemisphere(q):
    """Flip quaternions (N, 4) so that consecutive ones lie on one hemisphere."""
    if len(q) < 2:
        return q
    flips = np.sum(q[1:] * q[:-1], axis=1) < 0
    sign = np.concatenate([[1.0], np.cumprod(np.where(flips, -1.0, 1.0))])
    return q * sign[:, None]


def sample_episode(series: dict, fps: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Zero-order-hold ``series`` onto frames every ``1/fps`` s; return (state, action).

    Frames run from the first moment every topic has been heard to the last moment
    before one of them stops (see the module docstring). Shapes (T, D_state), (T, D_action).
    """
    start = max(ns[0] for ns, _ in series.values())
    stop = min(ns[-1] for ns, _ in series.values())
    if stop < start:
        return None
    n = int(np.floor((stop - start) * 1e-9 * fps + 1e-9)) + 1
    clock = start + np.round(np.arange(n) * 1e9 / fps).astype(np.int64)

    def held(topic):
        ns, vals = series[topic]
        return vals[np.searchsorted(ns, clock, side='right') - 1]

    state, action = [], []
    for topics, out in ((STATE_TOPICS, state), (ACTION_TOPICS, action)):
        for t in topics:
            block = held(t)
            if t in (PALM_POSE, PALM_TARGET):
                block = np.hstack([block[:, :3], _hemisphere(block[:, 3:])])
            out.append(block)
    return np.hstack(state), np.hstack(action)


# -- statistics -----------------------------------------------------------------------------
def feature_stats(values: np.ndarray) -> dict:
    """LeRobot's per-feature statistics of ``values`` (N,) or (N, d): lists per stat key."""
    v = np.asarray(values, dtype=np.float64)
    if v.ndim == 1:
        v = v[:, None]
    stats = {'min': v.min(0), 'max': v.max(0), 'mean': v.mean(0), 'std': v.std(0)}
    for q in QUANTILES:
        stats[f'q{int(round(q * 100)):02d}'] = np.quantile(v, q, axis=0)
    out = {k: [float(x) for x in s] for k, s in stats.items()}
    out['count'] = [int(v.shape[0])]
    return out


# -- writing --------------------------------------------------------------------------------
def _hf_feature(feature):
    value = {'dtype': feature['dtype'], '_type': 'Value'}
    if feature['shape'] == [1]:
        return value
    return {'feature': value, 'length': feature['shape'][0], '_type': 'Sequence'}


def _frame_schema(features):
    """Arrow schema of the frame table, with the ``datasets`` feature description."""
    fields = []
    for key, ft in features.items():
        scalar = pa.from_numpy_dtype(np.dtype(ft['dtype']))
        fields.append(pa.field(key, scalar if ft['shape'] == [1] else
                               pa.list_(scalar, ft['shape'][0])))
    hf = {'info': {'features': {k: _hf_feature(v) for k, v in features.items()}}}
    return pa.schema(fields, metadata={'huggingface': json.dumps(hf)})


def _vector_column(array, dtype):
    a = np.ascontiguousarray(array, dtype=dtype)
    return pa.FixedSizeListArray.from_arrays(pa.array(a.reshape(-1)), a.shape[1])


def _frames_table(schema, columns):
    arrays = []
    for f in schema:
        col = columns[f.name]
        if pa.types.is_fixed_size_list(f.type):
            arrays.append(_vector_column(col, np.float32))
        else:
            arrays.append(pa.array(col, type=f.type))
    return pa.Table.from_arrays(arrays, schema=schema)


def _tasks_table(tasks):
    """meta/tasks.parquet: ``task_index`` with the task text as the (pandas) index."""
    pandas_meta = {
        'index_columns': ['task'], 'column_indexes': [],
        'columns': [
            {'name': 'task_index', 'field_name': 'task_index', 'pandas_type': 'int64',
             'numpy_type': 'int64', 'metadata': None},
            {'name': 'task', 'field_name': 'task', 'pandas_type': 'unicode',
             'numpy_type': 'object', 'metadata': None}],
        'creator': {'library': 'graspil_ros', 'version': __version__},
        'pandas_version': '2.2.0'}
    schema = pa.schema([pa.field('task_index', pa.int64()), pa.field('task', pa.string())],
                       metadata={'pandas': json.dumps(pandas_meta)})
    return pa.Table.from_arrays([pa.array(range(len(tasks)), pa.int64()),
                                 pa.array(list(tasks), pa.string())], schema=schema)


def _constant_dims(arrays, names):
    """Return the indices to keep and {name: value} of the dims constant over ``arrays``."""
    stacked = np.vstack(arrays).astype(np.float32)
    constant = np.all(stacked == stacked[:1], axis=0)
    keep = [i for i in range(stacked.shape[1]) if not constant[i]]
    return keep, {names[i]: float(stacked[0, i]) for i in range(stacked.shape[1])
                  if constant[i]}


def export(bags: Sequence[Path | str], out: Path | str, task: str, fps: int = 50,
           robot_type: str = 'elumotion_hand_sim') -> Path:
    """Write ``bags`` (bag directories) as a LeRobot v3.0 dataset in directory ``out``.

    ``task`` is the task text of every episode; ``fps`` a whole number of frames per s.
    ``out`` must exist and be empty (the caller checks). Return ``out``.
    """
    if not float(fps).is_integer() or fps <= 0:
        raise LeRobotExportError(f'fps must be a positive whole number for LeRobot (got '
                                 f'{fps}); LeRobot stores fps as an integer')
    fps = int(fps)
    out = Path(out)
    episodes, names = [], None
    for bag in bags:
        series, bag_names = read_series(bag)
        these = ([n for t in STATE_TOPICS for n in bag_names[t]],
                 [n for t in ACTION_TOPICS for n in bag_names[t]])
        if names is None:
            names = these
        elif these != names:
            raise LeRobotExportError(f"{bag}: its joints differ from {bags[0]}'s; export "
                                     'bags of one hand together')
        sampled = sample_episode(series, fps)
        if sampled is None or len(sampled[0]) < 2:
            raise LeRobotExportError(f'{bag}: its topics do not overlap for two frames at '
                                     f'{fps} fps; it holds no demonstration to export')
        episodes.append(sampled)
    if not episodes:
        raise LeRobotExportError('no bags to export')
    keep_s, const_s = _constant_dims([e[0] for e in episodes], names[0])
    keep_a, const_a = _constant_dims([e[1] for e in episodes], names[1])
    if not keep_s or not keep_a:
        raise LeRobotExportError('every dimension of the state or of the action is constant '
                                 'over these bags: nothing was demonstrated')
    features = {
        'observation.state': {'dtype': 'float32', 'shape': [len(keep_s)],
                              'names': [names[0][i] for i in keep_s]},
        'action': {'dtype': 'float32', 'shape': [len(keep_a)],
                   'names': [names[1][i] for i in keep_a]},
        'timestamp': {'dtype': 'float32', 'shape': [1], 'names': None},
        'frame_index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'episode_index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'task_index': {'dtype': 'int64', 'shape': [1], 'names': None},
    }
    schema = _frame_schema(features)
    frames = [_episode_columns(ep, s[:, keep_s], a[:, keep_a], fps)
              for ep, (s, a) in enumerate(episodes)]
    rows = _write_data(out, schema, frames)
    _write_episodes(out, frames, rows, task)
    totals = {k: np.concatenate([f[k] for f in frames]) for k in features}
    (out / 'meta' / 'stats.json').write_text(json.dumps(
        {k: feature_stats(v) for k, v in totals.items()}, indent=4))
    pq.write_table(_tasks_table([task]), out / 'meta' / 'tasks.parquet')
    n_frames = int(sum(len(f['index']) for f in frames))
    info = {
        'codebase_version': CODEBASE_VERSION,
        'robot_type': robot_type,
        'total_episodes': len(frames),
        'total_frames': n_frames,
        'total_tasks': 1,
        'chunks_size': CHUNKS_SIZE,
        'data_files_size_in_mb': DATA_FILE_SIZE_IN_MB,
        'video_files_size_in_mb': 200,
        'fps': fps,
        'splits': {'train': f'0:{len(frames)}'},
        'data_path': DATA_PATH,
        'video_path': None,
        'features': features,
    }
    (out / 'meta' / 'info.json').write_text(json.dumps(info, indent=4))
    provenance = {'graspil_ros_version': __version__,
                  'source_bags': [str(b) for b in bags],
                  'clock': 'bag receive time; each frame holds the latest message',
                  'topics': {'observation.state': list(STATE_TOPICS),
                             'action': list(ACTION_TOPICS)},
                  'constant_dimensions': {'observation.state': const_s, 'action': const_a}}
    (out / 'meta' / 'graspil.json').write_text(json.dumps(provenance, indent=4))
    (out / 'README.md').write_text(_readme(bags, fps, features, task, const_s, const_a))
    return out


def _episode_columns(ep, state, action, fps):
    n = len(state)
    frame = np.arange(n, dtype=np.int64)
    return {'observation.state': state.astype(np.float32),
            'action': action.astype(np.float32),
            'timestamp': (frame / fps).astype(np.float32),
            'frame_index': frame,
            'episode_index': np.full(n, ep, dtype=np.int64),
            'task_index': np.zeros(n, dtype=np.int64)}


def _write_data(out, schema, frames):
    """Write the frame tables grouped into data files; return per-episode placement."""
    row_bytes = sum(4 * f.type.list_size if pa.types.is_fixed_size_list(f.type) else 8
                    for f in schema)
    limit = DATA_FILE_SIZE_IN_MB * 1e6
    placement, writer, path = [], None, None
    chunk, file_, in_file, index = 0, 0, 0, 0
    try:
        for cols in frames:
            n = len(cols['frame_index'])
            if writer is not None and (in_file + n) * row_bytes > limit:
                writer.close()
                writer = None
                file_ += 1
                if file_ == CHUNKS_SIZE:
                    chunk, file_ = chunk + 1, 0
                in_file = 0
            if writer is None:
                path = out / DATA_PATH.format(chunk_index=chunk, file_index=file_)
                path.parent.mkdir(parents=True, exist_ok=True)
                writer = pq.ParquetWriter(path, schema, compression='snappy')
            cols['index'] = np.arange(index, index + n, dtype=np.int64)
            writer.write_table(_frames_table(schema, cols))
            placement.append({'data/chunk_index': chunk, 'data/file_index': file_,
                              'dataset_from_index': index, 'dataset_to_index': index + n})
            in_file += n
            index += n
    finally:
        if writer is not None:
            writer.close()
    return placement


def _write_episodes(out, frames, placement, task):
    """meta/episodes/chunk-000/file-000.parquet: one row per episode, with its stats."""
    rows = []
    for ep, (cols, place) in enumerate(zip(frames, placement)):
        row = {'episode_index': ep, 'tasks': [task], 'length': len(cols['index']), **place,
               'meta/episodes/chunk_index': 0, 'meta/episodes/file_index': 0}
        for key, values in cols.items():
            for stat, v in feature_stats(values).items():
                row[f'stats/{key}/{stat}'] = v
        rows.append(row)
    path = out / EPISODES_PATH.format(chunk_index=0, file_index=0)
    path.parent.mkdir(parents=True, exist_ok=True)
    types = {'tasks': pa.list_(pa.string())}
    table = pa.table({k: pa.array([r[k] for r in rows], type=types.get(k) or (
        pa.list_(pa.int64()) if k.endswith('/count') else
        pa.list_(pa.float64()) if k.startswith('stats/') else pa.int64()))
        for k in rows[0]})
    pq.write_table(table, path)


def _readme(bags, fps, features, task, const_s, const_a):
    synthetic = [Path(b).name for b in bags
                 if str(read_sidecar(b).get('metadata', {}).get('synthetic', '')).lower()
                 in ('true', '1', 'yes')]
    lines = [
        '# graspil_ros demonstrations (LeRobot dataset v3.0)', '',
        f'Exported by graspil_ros {__version__} (`graspil export --format lerobot`).', '',
        f'- task: {task}',
        f'- fps: {fps}; one episode per demonstration bag; frames hold the latest message '
        'of each topic (bag receive clock)',
        '- observation.state (what the hand measured: /hand_sim/joint_states, '
        '/hand_sim/tension, /hand_sim/palm_pose): '
        + ', '.join(features['observation.state']['names']),
        '- action (what the operator commanded: /hand_sim/joint_targets, '
        '/hand_sim/palm_target): ' + ', '.join(features['action']['names']),
        '- units: rad, N, m; quaternions x, y, z, w', '',
        '## Constant dimensions (dropped)', '',
        'The same value in every frame, so left out of the features:', '']
    for feature, const in (('observation.state', const_s), ('action', const_a)):
        lines.append(f'- {feature}: ' + (', '.join(f'{k} = {v:g}' for k, v in const.items())
                                        or 'none'))
    lines += ['', '## Source bags', '']
    lines += [f'- {Path(b).name}' + (' (synthetic operator)' if Path(b).name in synthetic
                                     else '') for b in bags]
    if synthetic:
        lines += ['', 'Bags marked synthetic were demonstrated by a scripted operator model '
                  'with human-like variability, not by a person.']
    return '\n'.join(lines) + '\n'
