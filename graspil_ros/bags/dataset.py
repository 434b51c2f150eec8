"""Export demonstration bags for other tools: per-topic CSV, or a LeRobot v2.1 dataset.

CSV (:func:`export_csv`): one directory per bag with one ``<topic>.csv`` per topic (every
message flattened to columns: ``bag_time_ns``, ``stamp`` for messages with a header, then
each field; JointState arrays are keyed by joint name, other arrays by index), the
time-aligned learned vector ``vector_<mode>.csv`` (from
:func:`graspil_ros.demos.loading.load_demonstration`) and ``metadata.json`` (the
demonstration metadata that travelled with the bag).

LeRobot (:func:`export_lerobot`): the layout of LeRobot's ``LeRobotDataset`` format
version 2.1, one episode per bag::

    meta/info.json            codebase_version v2.1, fps, features, path templates
    meta/episodes.jsonl       {"episode_index", "tasks", "length"} per episode
    meta/tasks.jsonl          {"task_index", "task"}
    meta/episodes_stats.jsonl {"episode_index", "stats": {feature: min/max/mean/std/count}}
    data/chunk-000/episode_000000.parquet
    README.md                 provenance (what the data are, how they were made)

Frames are the learned vector of the mode at ``fps`` (``observation.state``); ``action``
is the next frame's state (the demonstrations are teleoperated position control, so the
next desired state is the action a policy must output); the last frame repeats its state
and has ``next.done`` true. Parquet files come from :mod:`graspil_ros.bags.parquet`
(no pyarrow needed).
"""

import csv
import json
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from graspil_ros import __version__
from graspil_ros.bags.discovery import BagPathError, find_bags
from graspil_ros.bags.parquet import hf_features_metadata, write_table
from graspil_ros.bags.recover import ensure_readable, RecoverError
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import read_sidecar

CODEBASE_VERSION = 'v2.1'
CHUNKS_SIZE = 1000
DATA_PATH = 'data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet'
DEFAULT_TASK = ('two-finger precision grasp of a sphere with thumb and index: reach, '
                'grasp, lift and hold')


class ExportError(Exception):
    """The export cannot be done; the text says what to change."""


def find_bag_dirs(paths):
    """Bag directories among ``paths`` (bags, or directories holding bags), recovered.

    :func:`graspil_ros.bags.discovery.find_bags` with incomplete bags included: each is
    made readable (:func:`graspil_ros.bags.recover.ensure_readable`) before export.
    """
    try:
        bags = find_bags(paths, complete=False)
    except BagPathError as err:
        raise ExportError(str(err)) from None
    for bag in bags:
        try:
            ensure_readable(bag)
        except RecoverError as err:
            raise ExportError(str(err)) from err
    return bags


def _check_out(out):
    out = Path(out)
    if out.exists() and any(out.iterdir()):
        raise ExportError(f'{out} exists and is not empty; exports never overwrite, give a '
                          'new --out directory')
    out.mkdir(parents=True, exist_ok=True)
    return out


# -- CSV -------------------------------------------------------------------------------------
def flatten(msg, prefix=''):
    """Flatten a deserialised rosbags message into an ordered {column: value} dict."""
    out = {}
    msgtype = getattr(msg, '__msgtype__', '')
    if msgtype == 'sensor_msgs/msg/JointState':
        out.update(flatten(msg.header, prefix + 'header.'))
        for field in ('position', 'velocity', 'effort'):
            values = getattr(msg, field)
            for name, value in zip(msg.name, values):
                out[f'{prefix}{field}.{name}'] = float(value)
        return out
    for name in msg.__dataclass_fields__:
        value = getattr(msg, name)
        key = prefix + name
        if hasattr(value, '__dataclass_fields__'):
            out.update(flatten(value, key + '.'))
        elif isinstance(value, np.ndarray):
            for i, v in enumerate(value.tolist()):
                out[f'{key}[{i}]'] = v
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                if hasattr(v, '__dataclass_fields__'):
                    out.update(flatten(v, f'{key}[{i}].'))
                else:
                    out[f'{key}[{i}]'] = v
        else:
            out[key] = value
    return out


def _slug(topic):
    return topic.strip('/').replace('/', '__') or 'root'


def export_csv(bags, out, mode='tension', fps=100.0):
    """Write per-topic CSVs, the aligned vector and metadata of every bag; return paths."""
    from graspil_ros.demos.loading import DemonstrationError, load_demonstration
    out = _check_out(out)
    written = []
    store = typestore()
    for bag in find_bag_dirs(bags):
        target = out / bag.name
        target.mkdir()
        rows = {}
        with AnyReader([bag], default_typestore=store) as reader:
            for conn, stamp, raw in reader.messages():
                msg = reader.deserialize(raw, conn.msgtype)
                row = {'bag_time_ns': stamp}
                header = getattr(msg, 'header', None)
                if header is not None and hasattr(header, 'stamp'):
                    row['stamp'] = header.stamp.sec + header.stamp.nanosec * 1e-9
                row.update(flatten(msg))
                rows.setdefault(conn.topic, []).append(row)
        for topic, items in rows.items():
            columns = list(dict.fromkeys(k for r in items for k in r))
            path = target / f'{_slug(topic)}.csv'
            with open(path, 'w', newline='') as f:
                w = csv.DictWriter(f, fieldnames=columns, restval='')
                w.writeheader()
                w.writerows(items)
            written.append(path)
        try:
            demo = load_demonstration(bag, mode, rate_hz=fps)
        except DemonstrationError as err:
            print(f'graspil export: {bag.name}: no {mode} vector ({err})')
        else:
            path = target / f'vector_{mode}.csv'
            with open(path, 'w', newline='') as f:
                w = csv.writer(f)
                w.writerow(['time'] + list(demo.names))
                w.writerows(demo.data.tolist())
            written.append(path)
        meta = {'bag': bag.name, 'graspil_ros_version': __version__,
                'demonstration': read_sidecar(bag)}
        path = target / 'metadata.json'
        path.write_text(json.dumps(meta, indent=2, default=str))
        written.append(path)
    return written


# -- LeRobot ---------------------------------------------------------------------------------
def _stats(values):
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 1:
        values = values[:, None]
    return {'min': values.min(0).tolist(), 'max': values.max(0).tolist(),
            'mean': values.mean(0).tolist(), 'std': values.std(0).tolist(),
            'count': [int(values.shape[0])]}


def export_lerobot(bags, out, mode='tension', fps=50.0, task=DEFAULT_TASK,
                   robot_type='elumotion_hand_sim'):
    """Write a LeRobot v2.1 dataset with one episode per bag; return the dataset path."""
    from graspil_ros.demos.loading import DemonstrationError, load_demonstration
    from graspil_ros.demos.vector import dimensions
    if not fps > 0:
        raise ExportError(f'fps must be > 0 (got {fps})')
    bag_dirs = find_bag_dirs(bags)
    demos = []
    for bag in bag_dirs:
        try:
            demos.append(load_demonstration(bag, mode, rate_hz=fps))
        except DemonstrationError as err:
            raise ExportError(str(err)) from err
    out = _check_out(out)
    names, _ = dimensions(mode)
    dim = len(names)
    features = {
        'observation.state': {'dtype': 'float32', 'shape': [dim], 'names': list(names)},
        'action': {'dtype': 'float32', 'shape': [dim], 'names': list(names)},
        'timestamp': {'dtype': 'float32', 'shape': [1], 'names': None},
        'frame_index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'episode_index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'task_index': {'dtype': 'int64', 'shape': [1], 'names': None},
        'next.done': {'dtype': 'bool', 'shape': [1], 'names': None},
    }
    hf = hf_features_metadata({
        k: (v['dtype'], v['shape'][0] if v['names'] else None) for k, v in features.items()})
    (out / 'meta').mkdir()
    episodes, stats_lines = [], []
    index = 0
    for ep, demo in enumerate(demos):
        state = demo.data[:, 1:].astype(np.float32)
        n = len(state)
        action = np.vstack([state[1:], state[-1:]]) if n else state
        frame = np.arange(n, dtype=np.int64)
        columns = {
            'observation.state': state,
            'action': action,
            'timestamp': (frame / fps).astype(np.float32),
            'frame_index': frame,
            'episode_index': np.full(n, ep, dtype=np.int64),
            'index': np.arange(index, index + n, dtype=np.int64),
            'task_index': np.zeros(n, dtype=np.int64),
            'next.done': frame == n - 1,
        }
        path = out / DATA_PATH.format(episode_chunk=ep // CHUNKS_SIZE, episode_index=ep)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_table(path, columns, metadata=hf, created_by=f'graspil_ros {__version__}')
        episodes.append({'episode_index': ep, 'tasks': [task], 'length': n})
        stats_lines.append({'episode_index': ep,
                            'stats': {k: _stats(v) for k, v in columns.items()}})
        index += n
    info = {
        'codebase_version': CODEBASE_VERSION,
        'robot_type': robot_type,
        'total_episodes': len(demos),
        'total_frames': index,
        'total_tasks': 1,
        'total_videos': 0,
        'total_chunks': (len(demos) - 1) // CHUNKS_SIZE + 1 if demos else 0,
        'chunks_size': CHUNKS_SIZE,
        'fps': fps if fps != int(fps) else int(fps),
        'splits': {'train': f'0:{len(demos)}'},
        'data_path': DATA_PATH,
        'video_path': None,
        'features': features,
    }
    (out / 'meta' / 'info.json').write_text(json.dumps(info, indent=4))
    _jsonl(out / 'meta' / 'episodes.jsonl', episodes)
    _jsonl(out / 'meta' / 'tasks.jsonl', [{'task_index': 0, 'task': task}])
    _jsonl(out / 'meta' / 'episodes_stats.jsonl', stats_lines)
    (out / 'README.md').write_text(_readme(bag_dirs, mode, fps, names, task))
    return out


def _jsonl(path, items):
    path.write_text(''.join(json.dumps(i) + '\n' for i in items))


def _readme(bags, mode, fps, names, task):
    synthetic = []
    for bag in bags:
        meta = read_sidecar(bag).get('metadata', {})
        if str(meta.get('synthetic', '')).lower() in ('true', '1', 'yes'):
            synthetic.append(bag.name)
    lines = [
        '# graspil_ros demonstrations (LeRobot v2.1 layout)', '',
        f'Exported by graspil_ros {__version__} (`graspil export --format lerobot`).', '',
        f'- task: {task}',
        f'- mode: `{mode}`; observation.state / action: {", ".join(names)}',
        f'- fps: {fps:g}; one episode per demonstration bag',
        "- action = the next frame's state (teleoperated position control)", '',
        '## Source bags', '',
    ]
    lines += [f'- {b.name}' + (' (synthetic operator)' if b.name in synthetic else '')
              for b in bags]
    if synthetic:
        lines += ['', 'Bags marked synthetic were demonstrated by a scripted operator model '
                  'with human-like variability, not by a person.']
    return '\n'.join(lines) + '\n'
