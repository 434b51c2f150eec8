"""A minimal Apache Parquet writer (and reader for its own output), pure Python + numpy.

LeRobot datasets keep their frames in Parquet files. pyarrow is not a dependency of this
package, so :func:`write_table` writes the subset of the format those files need: one row
group, one uncompressed PLAIN-encoded data page (v1) per column, columns of INT64,
FLOAT, DOUBLE or BOOLEAN, either flat and required, or fixed-length lists of such values
(the standard three-level ``LIST`` layout: ``required group name (LIST) { repeated group
list { required <type> element; } }``), and key/value metadata in the footer (where
Hugging Face ``datasets`` keeps its feature description). Readers such as pyarrow,
DuckDB, polars and ``datasets`` read these files (checked with pyarrow 26: schema
``list<element: float not null>``, values and footer metadata identical).

:func:`read_table` reads files written by :func:`write_table` back (used by the tests
and to check an export without pyarrow); it is not a general Parquet reader.

The footer is Thrift compact protocol; the field ids below are those of
``parquet.thrift`` (FileMetaData, SchemaElement, RowGroup, ColumnChunk, ColumnMetaData,
PageHeader, DataPageHeader, KeyValue).
"""

from io import BytesIO
import json
from pathlib import Path
import struct

import numpy as np

MAGIC = b'PAR1'
# parquet.thrift enums
_PHYSICAL = {'bool': 0, 'int32': 1, 'int64': 2, 'float32': 4, 'float64': 5}
_PHYSICAL_NAME = {v: k for k, v in _PHYSICAL.items()}
_REQUIRED, _REPEATED = 0, 2
_CONVERTED_LIST = 3
_PLAIN, _RLE = 0, 3
_UNCOMPRESSED = 0
_DATA_PAGE = 0
# thrift compact types
_T_TRUE, _T_FALSE, _T_I32, _T_I64, _T_BINARY, _T_LIST, _T_STRUCT = 1, 2, 5, 6, 8, 9, 12


class ParquetError(Exception):
    """A table cannot be written or a file cannot be read."""


# -- thrift compact protocol -----------------------------------------------------------------
def _varint(n):
    out = bytearray()
    while True:
        byte = n & 0x7F
        n >>= 7
        if n:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def _zigzag(n):
    return (n << 1) ^ (n >> 63)


class _Struct:
    """Thrift compact encoder of one struct: add fields in increasing id order."""

    def __init__(self):
        self.buf = BytesIO()
        self.last = 0

    def _head(self, fid, ftype):
        delta = fid - self.last
        if 0 < delta <= 15:
            self.buf.write(bytes([(delta << 4) | ftype]))
        else:
            self.buf.write(bytes([ftype]) + _varint(_zigzag(fid)))
        self.last = fid

    def i32(self, fid, value):
        self._head(fid, _T_I32)
        self.buf.write(_varint(_zigzag(int(value))))
        return self

    def i64(self, fid, value):
        self._head(fid, _T_I64)
        self.buf.write(_varint(_zigzag(int(value))))
        return self

    def string(self, fid, value):
        data = value.encode() if isinstance(value, str) else bytes(value)
        self._head(fid, _T_BINARY)
        self.buf.write(_varint(len(data)) + data)
        return self

    def struct(self, fid, inner):
        self._head(fid, _T_STRUCT)
        self.buf.write(inner.bytes())
        return self

    def list(self, fid, elem_type, items):
        self._head(fid, _T_LIST)
        n = len(items)
        self.buf.write(bytes([(n << 4) | elem_type]) if n < 15
                       else bytes([0xF0 | elem_type]) + _varint(n))
        for item in items:
            if elem_type == _T_STRUCT:
                self.buf.write(item.bytes())
            elif elem_type == _T_BINARY:
                data = item.encode()
                self.buf.write(_varint(len(data)) + data)
            elif elem_type in (_T_I32, _T_I64):
                self.buf.write(_varint(_zigzag(int(item))))
            else:
                raise ParquetError(f'unsupported thrift list element type {elem_type}')
        return self

    def bytes(self):
        return self.buf.getvalue() + b'\x00'


class _Reader:
    """Generic thrift compact decoder: a struct becomes {field id: value}."""

    def __init__(self, data, pos=0):
        self.data = data
        self.pos = pos

    def byte(self):
        b = self.data[self.pos]
        self.pos += 1
        return b

    def varint(self):
        shift = result = 0
        while True:
            b = self.byte()
            result |= (b & 0x7F) << shift
            if not b & 0x80:
                return result
            shift += 7

    def zigzag(self):
        n = self.varint()
        return (n >> 1) ^ -(n & 1)

    def value(self, ftype):
        if ftype in (_T_TRUE, _T_FALSE):
            return ftype == _T_TRUE
        if ftype in (3, 4, _T_I32, _T_I64):
            return self.zigzag() if ftype != 3 else self.byte()
        if ftype == 7:
            v = struct.unpack_from('<d', self.data, self.pos)[0]
            self.pos += 8
            return v
        if ftype == _T_BINARY:
            n = self.varint()
            v = self.data[self.pos:self.pos + n]
            self.pos += n
            return v
        if ftype in (_T_LIST, 10):
            head = self.byte()
            n, etype = head >> 4, head & 0x0F
            if n == 15:
                n = self.varint()
            if etype in (_T_TRUE, _T_FALSE):
                return [self.byte() == 1 for _ in range(n)]
            return [self.value(etype) for _ in range(n)]
        if ftype == _T_STRUCT:
            return self.struct()
        raise ParquetError(f'unsupported thrift type {ftype}')

    def struct(self):
        out, last = {}, 0
        while True:
            head = self.byte()
            if head == 0:
                return out
            ftype, delta = head & 0x0F, head >> 4
            fid = last + delta if delta else self.zigzag()
            last = fid
            out[fid] = self.value(ftype)


# -- RLE / bit-packed hybrid levels (bit width 1) --------------------------------------------
def _levels(values):
    """Encode 0/1 levels as RLE runs, prefixed by their byte length (data page v1)."""
    out = bytearray()
    i, n = 0, len(values)
    while i < n:
        j = i
        while j < n and values[j] == values[i]:
            j += 1
        out += _varint((j - i) << 1) + bytes([values[i]])
        i = j
    return struct.pack('<I', len(out)) + bytes(out)


def _read_levels(data, pos, count):
    (length,) = struct.unpack_from('<I', data, pos)
    r = _Reader(data, pos + 4)
    end = pos + 4 + length
    out = []
    while r.pos < end and len(out) < count:
        header = r.varint()
        if header & 1:                      # bit-packed groups of 8
            groups = header >> 1
            raw = data[r.pos:r.pos + groups]
            r.pos += groups
            for b in raw:
                out += [(b >> k) & 1 for k in range(8)]
        else:
            run = header >> 1
            out += [r.byte()] * run
    return out[:count], end


# -- writing ----------------------------------------------------------------------------------
def _dtype_name(array):
    kind = array.dtype
    if kind == np.bool_:
        return 'bool'
    for name in ('int64', 'int32', 'float32', 'float64'):
        if kind == np.dtype(name):
            return name
    raise ParquetError(f'unsupported column dtype {kind}; use int64, int32, float32, '
                       'float64 or bool')


def _plain(array, name):
    if name == 'bool':
        return np.packbits(array.astype(np.uint8), bitorder='little').tobytes()
    return np.ascontiguousarray(array, dtype=np.dtype(name).newbyteorder('<')).tobytes()


def write_table(path, columns, metadata=None, created_by='graspil_ros'):
    """Write ``columns`` ({name: 1-D array, or 2-D array = fixed-length list}) to ``path``.

    All columns need the same number of rows. ``metadata`` ({str: str}) goes into the
    footer's key/value metadata.
    """
    cols = {name: np.asarray(values) for name, values in columns.items()}
    if not cols:
        raise ParquetError('no columns to write')
    rows = {len(v) for v in cols.values()}
    if len(rows) != 1:
        raise ParquetError(f'columns have different lengths: '
                           f'{ {k: len(v) for k, v in cols.items()} }')
    for name, values in cols.items():
        if values.ndim not in (1, 2):
            raise ParquetError(f'column {name!r} has {values.ndim} dimensions; 1 or 2 only')
        _dtype_name(values)
    return _write_python(path, cols, metadata or {}, rows.pop(), created_by)


def _write_python(path, cols, metadata, n_rows, created_by):
    out = BytesIO()
    out.write(MAGIC)
    schema = [_Struct().string(4, 'schema').i32(5, len(cols))]
    chunks = []
    total = 0
    for name, values in cols.items():
        dtype = _dtype_name(values)
        ptype = _PHYSICAL[dtype]
        if values.ndim == 2:
            width = values.shape[1]
            schema.append(_Struct().i32(3, _REQUIRED).string(4, name).i32(5, 1)
                          .i32(6, _CONVERTED_LIST))
            schema.append(_Struct().i32(3, _REPEATED).string(4, 'list').i32(5, 1))
            schema.append(_Struct().i32(1, ptype).i32(3, _REQUIRED).string(4, 'element'))
            path_in_schema = [name, 'list', 'element']
            n_values = n_rows * width
            rep = ([0] + [1] * (width - 1)) * n_rows if width else [0] * n_rows
            dfn = [1] * n_values if width else [0] * n_rows
            body = _levels(rep) + _levels(dfn) + _plain(values.reshape(-1), dtype)
            n_levels = len(rep)
        else:
            schema.append(_Struct().i32(1, ptype).i32(3, _REQUIRED).string(4, name))
            path_in_schema = [name]
            n_levels = n_values = n_rows
            body = _plain(values, dtype)
        page = (_Struct().i32(1, _DATA_PAGE).i32(2, len(body)).i32(3, len(body))
                .struct(5, _Struct().i32(1, n_levels).i32(2, _PLAIN).i32(3, _RLE)
                        .i32(4, _RLE)).bytes())
        offset = out.tell()
        out.write(page)
        out.write(body)
        size = len(page) + len(body)
        total += size
        meta = (_Struct().i32(1, ptype).list(2, _T_I32, [_PLAIN, _RLE])
                .list(3, _T_BINARY, path_in_schema).i32(4, _UNCOMPRESSED)
                .i64(5, n_levels).i64(6, size).i64(7, size).i64(9, offset))
        chunks.append(_Struct().i64(2, offset).struct(3, meta))
    row_group = _Struct().list(1, _T_STRUCT, chunks).i64(2, total).i64(3, n_rows)
    footer = (_Struct().i32(1, 1).list(2, _T_STRUCT, schema).i64(3, n_rows)
              .list(4, _T_STRUCT, [row_group]))
    if metadata:
        footer.list(5, _T_STRUCT, [_Struct().string(1, k).string(2, v)
                                   for k, v in metadata.items()])
    footer.string(6, created_by)
    data = footer.bytes()
    out.write(data)
    out.write(struct.pack('<I', len(data)))
    out.write(MAGIC)
    Path(path).write_bytes(out.getvalue())
    return Path(path)


# -- reading (what write_table writes) ----------------------------------------------------------
def read_table(path):
    """Read a file written by :func:`write_table`; return ({name: array}, metadata dict)."""
    data = Path(path).read_bytes()
    if data[:4] != MAGIC or data[-4:] != MAGIC:
        raise ParquetError(f'{path} is not a Parquet file (no PAR1 magic)')
    (flen,) = struct.unpack_from('<I', data, len(data) - 8)
    meta = _Reader(data, len(data) - 8 - flen).struct()
    schema = meta[2]
    n_rows = meta[3]
    leaves = {}                 # top-level name -> (is_list, physical type)
    i = 1
    while i < len(schema):
        el = schema[i]
        name = el[4].decode()
        if el.get(6) == _CONVERTED_LIST:
            leaves[name] = (True, schema[i + 2][1])
            i += 3
        else:
            leaves[name] = (False, el[1])
            i += 1
    columns = {}
    for chunk in meta[4][0][1]:
        cmeta = chunk[3]
        name = cmeta[3][0].decode()
        if cmeta[4] != _UNCOMPRESSED:
            raise ParquetError(f'{path}: column {name} is compressed; not supported here')
        reader = _Reader(data, cmeta[9])
        page = reader.struct()
        pos = reader.pos
        end = pos + page[3]
        is_list, ptype = leaves[name]
        n_levels = page[5][1]
        dtype = _PHYSICAL_NAME[ptype]
        if is_list:
            rep, pos = _read_levels(data, pos, n_levels)
            _, pos = _read_levels(data, pos, n_levels)
            values = np.frombuffer(data[pos:end], dtype=np.dtype(dtype).newbyteorder('<'))
            starts = [k for k, r in enumerate(rep) if r == 0]
            width = n_levels // max(1, len(starts))
            columns[name] = values.reshape(n_rows, width).astype(dtype)
        elif dtype == 'bool':
            bits = np.unpackbits(np.frombuffer(data[pos:end], np.uint8), bitorder='little')
            columns[name] = bits[:n_rows].astype(bool)
        else:
            columns[name] = np.frombuffer(data[pos:end],
                                          dtype=np.dtype(dtype).newbyteorder('<')).astype(dtype)
    kv = {k[1].decode(): k.get(2, b'').decode() for k in meta.get(5, [])}
    return columns, kv


def hf_features_metadata(features):
    """Footer metadata ``huggingface`` describing ``features`` ({name: (dtype, length)}).

    ``length`` None means a scalar ``Value``; an int means a fixed-length ``Sequence``.
    This is how Hugging Face ``datasets`` (and so LeRobot) records column types.
    """
    out = {}
    for name, (dtype, length) in features.items():
        value = {'dtype': dtype, '_type': 'Value'}
        out[name] = value if length is None else {'feature': value, 'length': length,
                                                  '_type': 'Sequence'}
    return {'huggingface': json.dumps({'info': {'features': out}})}
