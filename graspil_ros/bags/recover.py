"""Make a bag readable again after its recorder was killed (``ros2 bag reindex`` for us).

A recording that ends without :meth:`BagWriter.close` (SIGKILL, power loss, OOM killer)
leaves a bag directory without ``metadata.yaml``, and for MCAP a file without its summary
section and footer. Because the recorder flushes at least once per second
(:meth:`graspil_ros.bags.writer.BagWriter.flush`: the MCAP chunk being filled is written
whole; the sqlite3 transaction is committed), everything up to the last flush is on disk.

:func:`recover`:

* MCAP: walks the records from the start and keeps every complete chunk (each is checked
  to decompress to its stated size); a torn last record is dropped. The schemas, channels
  (with their offered QoS) and messages of those chunks are re-issued, in file order, to
  rosbags' MCAP writer, which writes a complete file with summary, chunk indexes and
  statistics; it replaces the damaged file. (A footer without summary is not enough:
  messages of different topics arrive slightly out of receive-time order, and readers
  refuse unindexed files that are not sorted.)
* sqlite3: opening the database rolls back an interrupted transaction; the committed
  messages stay.
* Both: writes ``metadata.yaml`` (rosbag2 version 9, the same fields rosbags writes) from
  what is in the file, with the demonstration metadata of the sidecar in ``custom_data``,
  and marks the sidecar ``status: recovered``.

A complete bag is left untouched. Recovery never deletes a readable message.

One writer per bag (:mod:`graspil_ros.bags.lock`): recovery takes the bag's lock first and
refuses a bag whose lock is held (:class:`BagInUseError`: it is being recorded, the
recording is not interrupted), so a second recorder or ``graspil export`` on the same
directory never touches a running recording. The repaired MCAP file is written beside
the original and swapped in under the lock; when a torn tail was cut off, the original
bytes stay beside it as ``<file>.interrupted`` (a hard link: no copy, no extra space).
"""

from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import sqlite3
import struct

from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos
from rosbags.rosbag2.storage_mcap import decompress, get_qos, McapReader
import yaml

from graspil_ros.bags.lock import BagLock, BagLockedError, is_locked, locked_text
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import custom_data, read_sidecar, SIDECAR, write_yaml_atomic

MAGIC = b'\x89MCAP0\r\n'
_OP_HEADER, _OP_FOOTER, _OP_CHUNK, _OP_DATA_END = 0x01, 0x02, 0x06, 0x0F


class RecoverError(Exception):
    """The bag cannot be recovered; the text says why."""


class BagInUseError(RecoverError):
    """The bag's lock is held: it is being recorded (or recovered) by someone else."""


@dataclass
class Recovery:
    """What :func:`recover` did."""

    bag: Path
    storage: str
    recovered: bool          # False: the bag was complete, nothing was changed
    message_count: int
    truncated_bytes: int = 0  # bytes of a torn last record that were cut off
    kept: Path = None         # the original file kept beside the repaired one, if any

    @property
    def text(self):
        """What recovery did, in one sentence."""
        if not self.recovered:
            return f'{self.bag}: complete, nothing to do ({self.message_count} messages)'
        text = (f'{self.bag}: recovered {self.message_count} messages (everything flushed '
                'before the recording was interrupted); wrote metadata.yaml')
        if self.truncated_bytes:
            text += (f'; dropped a torn tail of {self.truncated_bytes} bytes (the original '
                     f'file is kept as {self.kept})')
        return text


def is_complete(bag):
    """Return True if ``bag`` has its metadata.yaml (it was closed or already recovered)."""
    return (Path(bag) / 'metadata.yaml').exists()


def storage_file(bag):
    """Return (storage name, path) of the single storage file of ``bag``."""
    bag = Path(bag)
    mcaps = sorted(bag.glob('*.mcap'))
    dbs = sorted(bag.glob('*.db3'))
    if mcaps and not dbs:
        return 'mcap', mcaps[0]
    if dbs and not mcaps:
        return 'sqlite3', dbs[0]
    if not mcaps and not dbs:
        raise RecoverError(f'{bag} holds no .mcap or .db3 file; it is not a rosbag2 bag')
    raise RecoverError(f'{bag} holds both .mcap and .db3 files; recover it by hand')


def recover(bag):
    """Make ``bag`` readable if its recording was interrupted; return a :class:`Recovery`.

    Raises :class:`BagInUseError` (and changes nothing) when a writer holds the bag's
    lock, :class:`RecoverError` when the bag cannot be recovered.
    """
    bag = Path(bag)
    try:
        if bag.is_dir() and is_locked(bag):
            raise BagInUseError(locked_text(bag))
        if is_complete(bag) and read_sidecar(bag).get('status') != 'recording':
            return Recovery(bag, storage_file(bag)[0], False, _metadata_count(bag))
        if not bag.is_dir():
            raise RecoverError(f'{bag} is not a bag directory')
        with BagLock(bag, 'recovery'):
            return _recover(bag)
    except BagLockedError:
        raise BagInUseError(locked_text(bag)) from None
    except OSError as err:
        hint = ' (free space on that disk, or copy the bag to one with space)' \
            if err.errno == 28 else ''
        raise RecoverError(f'cannot recover {bag}: {err.strerror or err}{hint}') from err


def _recover(bag):
    if not bag.is_dir():
        raise RecoverError(f'{bag} is not a bag directory')
    storage, path = storage_file(bag)
    if is_complete(bag):
        sidecar = read_sidecar(bag)
        if sidecar.get('status') == 'recording':   # killed between metadata and sidecar
            sidecar['status'] = 'complete'
            write_yaml_atomic(bag / SIDECAR, sidecar)
        return Recovery(bag, storage, False, _metadata_count(bag))
    kept = None
    if storage == 'mcap':
        cut = repair_mcap(path)
        kept = path.with_name(path.name + '.interrupted') if cut else None
        topics, start, end = _mcap_contents(path)
    else:
        cut = 0
        topics, start, end = _sqlite_contents(path)
    sidecar = read_sidecar(bag)
    count = sum(t['message_count'] for t in topics)
    sidecar.update({'status': 'recovered', 'message_count': count,
                    'duration': round(max(0, end - start) * 1e-9, 6) if count else 0.0,
                    'topics': {t['name']: t['message_count'] for t in topics}})
    _write_metadata(bag, storage, path, topics, start, end, sidecar)
    if sidecar.get('name'):
        write_yaml_atomic(bag / SIDECAR, sidecar)
    return Recovery(bag, storage, True, count, cut, kept)


def ensure_readable(bag):
    """Recover ``bag`` if needed (a no-op for complete bags); return its path."""
    recover(bag)
    return Path(bag)


# -- MCAP ----------------------------------------------------------------------------
def _records(f, size):
    """Yield (offset, opcode, length) of the complete records after the magic."""
    pos = len(MAGIC)
    while pos + 9 <= size:
        f.seek(pos)
        head = f.read(9)
        op, length = head[0], struct.unpack_from('<Q', head, 1)[0]
        if pos + 9 + length > size:
            return
        yield pos, op, length
        pos += 9 + length


def _chunk_records(f, offset, length):
    """Return the decompressed records of the chunk at ``offset``, or None if torn."""
    f.seek(offset + 9)
    rec = f.read(length)
    try:
        _, _, uncompressed, _crc = struct.unpack_from('<QQQI', rec, 0)
        (clen,) = struct.unpack_from('<I', rec, 28)
        compression = rec[32:32 + clen].decode()
        (size,) = struct.unpack_from('<Q', rec, 32 + clen)
        data = rec[40 + clen:40 + clen + size]
        if len(data) != size:
            return None
        return decompress(data, compression, uncompressed, _crc), compression
    except Exception:  # noqa: BLE001 - any parse failure means a torn chunk
        return None


def _inner(data):
    """Yield (opcode, content) of the records inside a decompressed chunk."""
    pos = 0
    while pos + 9 <= len(data):
        op = data[pos]
        (length,) = struct.unpack_from('<Q', data, pos + 1)
        content = data[pos + 9:pos + 9 + length]
        if len(content) != length:
            return
        yield op, content
        pos += 9 + length


def _string(buf, pos):
    (n,) = struct.unpack_from('<I', buf, pos)
    return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n


def repair_mcap(path):
    """Rewrite an MCAP file that lost its summary into a complete, indexed one.

    Every complete record is kept, in file order; a torn last record is dropped. The
    result is written with rosbags' MCAP writer (so it has the full index, chunk and
    statistics records) and replaces the file. Return the number of bytes dropped.
    """
    path = Path(path)
    size = path.stat().st_size
    with open(path, 'rb') as f:
        if f.read(len(MAGIC)) != MAGIC:
            raise RecoverError(f'{path} does not start with the MCAP magic; it is not MCAP '
                               'or was destroyed')
        if size >= 2 * len(MAGIC) + 9 + 20:
            f.seek(size - len(MAGIC))
            if f.read(len(MAGIC)) == MAGIC:
                return 0                                 # closed properly
        tmp = path.parent / f'.{path.stem}.recovering'
        if tmp.exists():
            shutil.rmtree(tmp)
        writer = Writer(tmp, version=9, storage_plugin=StoragePlugin.MCAP)
        state = {'schemas': {}, 'connections': {}, 'compressed': None}
        end = len(MAGIC)
        header = False
        try:
            for offset, op, length in _records(f, size):
                if op == _OP_HEADER:
                    header = True
                elif op in (_OP_DATA_END, _OP_FOOTER):
                    break
                elif op == _OP_CHUNK:
                    got = _chunk_records(f, offset, length)
                    if got is None:
                        break
                    data, compression = got
                    if state['compressed'] is None:
                        state['compressed'] = compression
                        if compression:
                            writer.set_compression(CompressionMode.STORAGE,
                                                   CompressionFormat.ZSTD)
                        writer.open()
                    for inner_op, content in _inner(data):
                        _replay(writer, state, inner_op, content)
                end = offset + 9 + length
            if not header:
                raise RecoverError(f'{path} has no complete MCAP header record')
            if state['compressed'] is None:
                writer.open()
            writer.close()
        except BaseException:
            if writer.storage is not None:
                writer.abort()
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    if size > end:      # a torn tail is cut off: keep the original bytes beside it
        kept = path.with_name(path.name + '.interrupted')
        kept.unlink(missing_ok=True)
        os.link(path, kept)
    os.replace(tmp / f'{tmp.name}.mcap', path)      # the swap, under the bag's lock
    shutil.rmtree(tmp, ignore_errors=True)
    return size - end


def _replay(writer, state, op, content):
    """Re-issue one schema / channel / message record of a chunk to ``writer``."""
    if op == 0x03:
        (sid,) = struct.unpack_from('<H', content, 0)
        name, pos = _string(content, 2)
        _encoding, pos = _string(content, pos)
        data, _ = _string(content, pos)
        state['schemas'][sid] = (name, data)
    elif op == 0x04:
        cid, sid = struct.unpack_from('<HH', content, 0)
        topic, pos = _string(content, 4)
        encoding, pos = _string(content, pos)
        (mlen,) = struct.unpack_from('<I', content, pos)
        metadata = content[pos + 4:pos + 4 + mlen]
        msgtype, msgdef = state['schemas'].get(sid, ('', ''))
        state['connections'][cid] = writer.add_connection(
            topic, msgtype, msgdef=msgdef, rihs01=_hash(typestore(), msgtype, '') or 'RIHS01_',
            serialization_format=encoding, offered_qos_profiles=get_qos(metadata))
    elif op == 0x05:
        cid, _seq, log_time = struct.unpack_from('<HIQ', content, 0)
        conn = state['connections'].get(cid)
        if conn is not None:
            writer.write(conn, log_time, content[22:])


def _mcap_contents(path):
    reader = McapReader(Path(path))
    reader.open()
    try:
        store = typestore()
        topics = []
        for conn in reader.connections:
            topics.append({
                'name': conn.topic, 'type': conn.msgtype,
                'serialization_format': conn.ext.serialization_format,
                'offered_qos_profiles': dump_qos_v9(conn.ext.offered_qos_profiles),
                'type_description_hash': _hash(store, conn.msgtype, conn.digest),
                'message_count': conn.msgcount,
            })
        meta = reader.metadata
        start = meta.start_time if meta.message_count else 0
        end = meta.end_time - 1 if meta.message_count else 0
        return topics, start, end
    finally:
        reader.close()


def _hash(store, msgtype, digest):
    if digest:
        return digest
    try:
        return store.hash_rihs01(msgtype)
    except Exception:  # noqa: BLE001 - an unknown type has no hash to offer
        return ''


# -- sqlite3 ---------------------------------------------------------------------------
def _sqlite_contents(path):
    try:
        conn = sqlite3.connect(f'file:{path}', uri=True)
    except sqlite3.Error as err:
        raise RecoverError(f'cannot open {path}: {err}') from err
    try:
        rows = conn.execute('SELECT id, name, type, serialization_format, '
                            'offered_qos_profiles, type_description_hash FROM topics '
                            'ORDER BY id').fetchall()
        counts = dict(conn.execute('SELECT topic_id, COUNT(*) FROM messages '
                                   'GROUP BY topic_id').fetchall())
        start, end = conn.execute('SELECT MIN(timestamp), MAX(timestamp) '
                                  'FROM messages').fetchone()
    except sqlite3.Error as err:
        raise RecoverError(f'{path} is not a readable rosbag2 sqlite3 database: {err}') from err
    finally:
        conn.close()
    topics = [{
        'name': name, 'type': msgtype, 'serialization_format': fmt,
        'offered_qos_profiles': dump_qos_v9(parse_qos(qos)),
        'type_description_hash': digest, 'message_count': int(counts.get(tid, 0)),
    } for tid, name, msgtype, fmt, qos, digest in rows]
    return topics, int(start or 0), int(end or 0)


# -- metadata.yaml -----------------------------------------------------------------------
def _metadata_count(bag):
    info = yaml.safe_load((Path(bag) / 'metadata.yaml').read_text())
    return int(info['rosbag2_bagfile_information'].get('message_count', 0))


def _write_metadata(bag, storage, path, topics, start, end, sidecar):
    count = sum(t['message_count'] for t in topics)
    duration = max(0, end - start) if count else 0
    message_mode = storage == 'sqlite3' and sidecar.get('compression') == 'zstd'
    custom = custom_data(sidecar) if sidecar else None
    info = {
        'version': 9,
        'storage_identifier': storage,
        'relative_file_paths': [path.name],
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [{
            'topic_metadata': {k: t[k] for k in (
                'name', 'type', 'serialization_format', 'offered_qos_profiles',
                'type_description_hash')},
            'message_count': t['message_count'],
        } for t in topics],
        'compression_format': 'zstd' if message_mode else '',
        'compression_mode': 'message' if message_mode else '',
        'files': [{'path': path.name, 'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration}, 'message_count': count}],
        'custom_data': custom or None,
        'ros_distro': 'rosbags',
    }
    tmp = Path(bag) / 'metadata.yaml.tmp'
    tmp.write_text(yaml.safe_dump({'rosbag2_bagfile_information': info},
                                  default_flow_style=False))
    os.replace(tmp, Path(bag) / 'metadata.yaml')
