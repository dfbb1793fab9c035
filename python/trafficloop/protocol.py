"""Message framing on the pipes between trafficloop and ``trafficloop.serve``.

A message is a header and a list of named Arrow tables::

    message := u32 LE table count, then per table: u64 LE byte length, IPC stream bytes

Each table is one Arrow IPC stream whose schema metadata holds its name
under ``trafficloop.table``. The header (``kind`` and the message's scalar
fields, as strings) is the rest of the first table's schema metadata; a
message without tables of its own sends an empty table named ``header``.
"""
from __future__ import annotations

import struct
from typing import BinaryIO, Dict, List, Optional, Tuple

import pyarrow as pa

#: Version of the request/reply schema this package speaks.
PROTOCOL_VERSION = 1

TABLE_KEY = b"trafficloop.table"
MAX_TABLES = 64
_EMPTY = pa.RecordBatch.from_arrays([], schema=pa.schema([]))


class ProtocolError(RuntimeError):
    """The bytes on the pipe are not a protocol message."""


class Message:
    """A decoded message: ``kind``, ``header`` fields (strings) and ``tables``."""

    __slots__ = ("header", "tables")

    def __init__(self, header: Dict[str, str], tables: Dict[str, pa.RecordBatch]):
        self.header = header
        self.tables = tables

    @property
    def kind(self) -> str:
        return self.header.get("kind", "")

    def __getitem__(self, name: str) -> pa.RecordBatch:
        return self.tables[name]

    def get(self, name: str) -> Optional[pa.RecordBatch]:
        return self.tables.get(name)


def _read_exact(f: BinaryIO, n: int) -> Optional[bytes]:
    data = f.read(n)
    if data is None or len(data) == n or not data:
        return data if data else None
    chunks = [data]
    left = n - len(data)
    while left:
        b = f.read(left)
        if not b:
            break
        chunks.append(b)
        left -= len(b)
    return b"".join(chunks)


def _decode_table(data: bytes) -> Tuple[pa.Schema, pa.RecordBatch]:
    reader = pa.ipc.open_stream(data)
    schema = reader.schema
    batches = list(reader)
    if len(batches) == 1:
        return schema, batches[0]
    if not batches:
        return schema, schema.empty_table().to_batches()[0] if len(schema) else _EMPTY
    return schema, pa.Table.from_batches(batches).combine_chunks().to_batches()[0]


def read_message(f: BinaryIO) -> Optional[Message]:
    """The next message; ``None`` at the end of the input."""
    head = _read_exact(f, 4)
    if head is None:
        return None
    if len(head) < 4:
        raise ProtocolError("input ended inside a message header")
    (count,) = struct.unpack("<I", head)
    if not 0 < count <= MAX_TABLES:
        raise ProtocolError(f"a message of {count} tables")
    header: Dict[str, str] = {}
    tables: Dict[str, pa.RecordBatch] = {}
    for i in range(count):
        raw = _read_exact(f, 8)
        if raw is None or len(raw) < 8:
            raise ProtocolError("input ended inside a message")
        (n,) = struct.unpack("<Q", raw)
        data = _read_exact(f, n) if n else b""
        if data is None or len(data) < n:
            raise ProtocolError("input ended inside a table")
        try:
            schema, batch = _decode_table(data)
        except pa.ArrowInvalid as e:
            raise ProtocolError(f"not an Arrow IPC stream: {e}") from None
        meta = schema.metadata or {}
        name = meta.get(TABLE_KEY, b"").decode()
        if i == 0:
            header = {k.decode(): v.decode() for k, v in meta.items() if k != TABLE_KEY}
            if name == "header":
                continue
        tables[name] = batch
    return Message(header, tables)


def encode_message(kind: str, fields: Optional[Dict[str, object]] = None,
                   tables: Optional[List[Tuple[str, pa.RecordBatch]]] = None) -> bytes:
    """One message as bytes: header ``kind`` + ``fields``, then ``tables``."""
    tables = list(tables or []) or [("header", _EMPTY)]
    header = {"kind": kind}
    header.update({k: str(v) for k, v in (fields or {}).items()})
    parts = [struct.pack("<I", len(tables))]
    for i, (name, batch) in enumerate(tables):
        meta = dict(batch.schema.metadata or {})
        if i == 0:
            meta.update({k.encode(): v.encode() for k, v in header.items()})
        meta[TABLE_KEY] = name.encode()
        batch = batch.replace_schema_metadata(meta)
        sink = pa.BufferOutputStream()
        with pa.ipc.new_stream(sink, batch.schema) as w:
            w.write_batch(batch)
        buf = sink.getvalue()
        parts.append(struct.pack("<Q", buf.size))
        parts.append(buf.to_pybytes())
    return b"".join(parts)


def write_message(f: BinaryIO, kind: str, fields: Optional[Dict[str, object]] = None,
                  tables: Optional[List[Tuple[str, pa.RecordBatch]]] = None) -> None:
    """Writes one message and flushes."""
    f.write(encode_message(kind, fields, tables))
    f.flush()
