# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Integrity of MCAP recordings: a walk over a file that checks every CRC it has and survives damage.

Plain Python (``zlib-ng``'s CRC-32, ``zstandard``/``lz4`` and the ``mcap`` library's record classes); no
rclpy. The
``mcap`` library checks CRCs too, but it stops at the first damaged chunk with an exception and cannot go
on past a record whose length is wrong. :func:`walk` reads a whole file, as rosbag2's reader does a file
it can only partly trust:

* the **footer and summary** (when the file has them) are read first; the summary is used only if its own
  CRC (``summary_crc``) matches -- its chunk index then says where every chunk starts and what it holds;
* the **data section** is walked record by record from the header on. Every chunk is decompressed, its
  uncompressed size and its CRC (``uncompressed_crc``; 0 means the writer did not compute one: the chunk is
  counted as unverified) are checked, and only then are its records handed to the caller. A chunk that
  fails is skipped and listed as damaged with the reason. While the caller has one chunk, the next one the
  summary's chunk index names is decompressed and checked on a worker thread (:class:`_ChunkBodies`); it
  is used only if the walk meets a chunk of exactly that layout next, so the result is the same;
* a record whose length runs past the end, a chunk header whose lengths do not add up, an opcode that
  this project's writers never put in a data section: the walk **resynchronises** at the next chunk the
  summary's chunk index names (or, without a usable summary, at the next byte position where a record
  with a self-consistent chunk header -- or the data end record -- starts) and lists the bytes in between
  as a damaged region, naming the chunks the index puts there;
* the **data section CRC** (``DataEnd.data_section_crc``, over every byte before the DataEnd record) is
  checked when it is not 0: it also covers what has no CRC of its own (metadata, schemas and channels
  outside chunks, the chunk headers);
* a file that ends before its DataEnd record is **truncated**: everything up to the last complete chunk
  is read, the chunk that was being written is listed as damaged.

The caller gets an :class:`Integrity`: ``ok`` (nothing damaged, nothing missing), the damaged regions
(byte offsets, the chunk's index and log-time range when known, the reason) and file-level problems.
Every result computed from a file whose integrity is not ``ok`` has to say so (``as_dict()`` is the
``"integrity"`` field of the ``--json`` outputs, ``lines()`` the warning lines).

Bad input raises :class:`RecordingError` (a ``ValueError``), whatever the bytes: an empty file, no MCAP
magic, no readable header record. Nothing else escapes for any byte sequence (the Hypothesis tests in
``tests/recording`` hold the walk to that).
"""

from __future__ import annotations

import mmap
import struct
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from io import BytesIO
from pathlib import Path

# zlib-ng's CRC-32 (the same IEEE polynomial as zlib's, SIMD): a quarter of zlib's time, which keeps the
# checks of a long recording to about 1 % of its reading.
import numpy as np
from zlib_ng.zlib_ng import crc32

from . import completeness

MAGIC = b'\x89MCAP0\r\n'
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
OP_MESSAGE_INDEX, OP_CHUNK_INDEX, OP_ATTACHMENT, OP_ATTACHMENT_INDEX = 0x07, 0x08, 0x09, 0x0A
OP_STATISTICS, OP_METADATA, OP_METADATA_INDEX, OP_SUMMARY_OFFSET, OP_DATA_END = 0x0B, 0x0C, 0x0D, 0x0E, 0x0F

# The records a data section holds (MCAP spec "Data section"); anything else there is damage.
_DATA_SECTION_OPCODES = frozenset((OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_MESSAGE_INDEX, OP_ATTACHMENT,
                                   OP_METADATA))
COMPRESSIONS = ('', 'zstd', 'lz4')
# A chunk that says it decompresses to more than this is taken as damaged rather than allocated.
MAX_CHUNK_BYTES = 1 << 31

RECORD_HEAD = struct.Struct('<BQ')                # opcode, length
MESSAGE_HEAD = struct.Struct('<HIQQ')             # channel id, sequence, log time, publish time
_CHUNK_HEAD = struct.Struct('<QQQII')            # start, end, uncompressed size, crc, compression length
_U32, _U64 = struct.Struct('<I'), struct.Struct('<Q')
_FOOTER = struct.Struct('<BQQQI')                # opcode, length 20, summary start, summary offset start, crc
_FOOTER_SIZE = _FOOTER.size + len(MAGIC)
_DATA_END_HEAD = RECORD_HEAD.pack(OP_DATA_END, 4)


class RecordingError(ValueError):
    """The file is not a recording this project can read; the message names the file and what is wrong."""


class ChunkDamage(Exception):
    """Raised by a chunk consumer of :func:`walk`: the records of a chunk do not parse (the message says
    how). The walk lists the chunk as damaged; the consumer has undone what it took from it."""


@dataclass
class DamagedRegion:
    """Bytes of the file that were not read: a damaged chunk, or a run of bytes the walk skipped."""

    offset: int                       # first byte skipped
    end: int                          # one past the last byte skipped
    reason: str
    chunk: int | None = None          # the chunk's number in the file (0 = first), when known
    chunks: tuple = ()                # the chunk numbers the summary puts inside a skipped run of bytes
    log_start_ns: int | None = None   # message log-time range of what was lost (chunk header or index)
    log_end_ns: int | None = None
    sim_start_s: float | None = None  # simulated-time gap left in the plant state (set by the reader)
    sim_end_s: float | None = None

    def describe(self) -> str:
        what = (f'chunk {self.chunk}' if self.chunk is not None
                else f'chunks {", ".join(map(str, self.chunks))}' if self.chunks else 'bytes')
        text = f'{what} at bytes {self.offset}..{self.end}'
        if self.log_start_ns is not None and self.log_end_ns is not None:
            text += f', log time {_utc(self.log_start_ns)} .. {_utc(self.log_end_ns)}'
        if self.sim_start_s is not None or self.sim_end_s is not None:
            text += f', simulated time {_seconds(self.sim_start_s)} .. {_seconds(self.sim_end_s)}'
        return f'{text}: {self.reason}'

    def as_dict(self) -> dict:
        return {'chunk': self.chunk, 'chunks': list(self.chunks), 'offset': self.offset, 'end': self.end,
                'reason': self.reason,
                'log_start_s': None if self.log_start_ns is None else self.log_start_ns * 1e-9,
                'log_end_s': None if self.log_end_ns is None else self.log_end_ns * 1e-9,
                'sim_start_s': self.sim_start_s, 'sim_end_s': self.sim_end_s}


def _utc(ns: int) -> str:
    try:
        return datetime.fromtimestamp(ns * 1e-9, timezone.utc).strftime('%Y-%m-%dT%H:%M:%S.%fZ')[:-4] + 'Z'
    except (OverflowError, OSError, ValueError):
        return f'{ns} ns'


def _seconds(value) -> str:
    return '?' if value is None else f'{value:.3f} s'


@dataclass
class Integrity:
    """What the walk found: ``ok`` when every chunk and CRC checked out and the file is complete."""

    path: Path
    damaged: list = field(default_factory=list)    # DamagedRegion, in file order
    problems: list = field(default_factory=list)   # file-level: data section / summary CRC, no summary
    truncated: bool = False
    chunks_read: int = 0                           # chunks read whole (CRC matched or absent)
    chunks_unverified: int = 0                     # of those, chunks without a CRC (0 in the file)
    data_section_crc: str = 'absent'               # 'matched', 'mismatch', 'absent' (0 or no DataEnd)
    cut: str = 'no DataEnd record'                 # how a truncated file ends
    lost_sim_time_ranges: list = field(default_factory=list)   # [[from_s, to_s]] the recorder lost (completeness)

    @property
    def ok(self) -> bool:
        return not self.damaged and not self.problems and not self.truncated

    @property
    def damaged_chunks(self) -> list:
        """The numbers of the chunks lost (named by a header or by the summary's chunk index)."""
        found = []
        for region in self.damaged:
            found += [region.chunk] if region.chunk is not None else list(region.chunks)
        return found

    @property
    def time_ranges(self) -> list:
        """[[start_s, end_s]] of message log time lost, one per damaged region whose times are known."""
        return [[r.log_start_ns * 1e-9, r.log_end_ns * 1e-9] for r in self.damaged
                if r.log_start_ns is not None and r.log_end_ns is not None]

    @property
    def sim_time_ranges(self) -> list:
        """[[start_s, end_s]] of simulated time lost: the gaps of the damaged regions, then the steps the
        recorder lost (a :mod:`.completeness` record)."""
        return [[r.sim_start_s, r.sim_end_s] for r in self.damaged
                if r.sim_start_s is not None or r.sim_end_s is not None] + self.lost_sim_time_ranges

    def as_dict(self) -> dict:
        """The ``"integrity"`` field of a ``--json`` output."""
        return {'ok': self.ok, 'damaged_chunks': self.damaged_chunks, 'time_ranges': self.time_ranges,
                'sim_time_ranges': self.sim_time_ranges, 'truncated': self.truncated,
                'damaged': [r.as_dict() for r in self.damaged], 'problems': list(self.problems),
                'chunks_read': self.chunks_read, 'chunks_unverified': self.chunks_unverified,
                'end': self.cut if self.truncated else 'complete',
                'data_section_crc': self.data_section_crc}

    def summary(self) -> str:
        """One line: what is wrong with the file (or that nothing is)."""
        if self.ok:
            return f'{self.path}: intact ({self.chunks_read} chunks, CRCs checked)'
        parts = [f'truncated ({self.cut})'] if self.truncated else []
        lost = [region for region in self.damaged if not region.reason.startswith('truncated')]
        if lost:
            chunks = ', '.join(map(str, self.damaged_chunks)) or 'unknown'
            parts.append(f'{len(lost)} damaged region(s) skipped (chunks {chunks})')
        parts += self.problems
        return (f'{self.path}: {"DAMAGED: " if lost or self.problems else ""}{"; ".join(parts)}; '
                f'read {self.chunks_read} complete chunk(s)')

    def lines(self) -> list:
        """The warning lines: the summary, then one line per damaged region."""
        return [self.summary()] + [f'  {region.describe()}' for region in self.damaged]


@dataclass
class Summary:
    """The parts of a CRC-checked summary section the readers use."""

    schemas: dict                     # id -> mcap Schema
    channels: dict                    # id -> mcap Channel
    chunk_indexes: list               # mcap ChunkIndex, in file order
    statistics: object | None         # mcap Statistics


def read_record(record_class, payload):
    """An mcap record from its payload bytes; ValueError when they do not parse."""
    from mcap.data_stream import ReadDataStream
    from mcap.exceptions import McapError

    try:
        return record_class.read(ReadDataStream(BytesIO(payload)))
    except (McapError, struct.error, UnicodeDecodeError, ValueError, IndexError, OverflowError,
            MemoryError) as error:
        raise ValueError(f'malformed {record_class.__name__} record ({type(error).__name__}: {error})') from None


def parse_record(record_class, payload):
    """:func:`_parse` for the consumers of :func:`walk`: an unparsable record is a damaged chunk."""
    try:
        return read_record(record_class, payload)
    except ValueError as error:
        raise ChunkDamage(str(error)) from None


def _records(view, start, end):
    """(opcode, payload start, payload end) of the records in view[start:end]; ValueError when a length
    runs past the end."""
    at = start
    unpack = RECORD_HEAD.unpack_from
    while at < end:
        if end - at < 9:
            raise ValueError(f'{end - at} byte(s) left where a record starts')
        opcode, length = unpack(view, at)
        if length > end - at - 9:
            raise ValueError(f'record opcode 0x{opcode:02x} of {length} bytes runs past the end')
        yield opcode, at + 9, at + 9 + length
        at += 9 + length


def chunk_records(body):
    """(opcode, payload start, payload end) of the records of a chunk; :class:`ChunkDamage` when a length
    runs past its end."""
    try:
        yield from _records(body, 0, len(body))
    except ValueError as error:
        raise ChunkDamage(str(error)) from None


def _read_summary(view, size, integrity):
    """(Summary or None, data section end or None) from the footer; a problem is noted in ``integrity``."""
    from mcap.records import Channel, ChunkIndex, Schema, Statistics

    if size < 8 + _FOOTER_SIZE or bytes(view[size - 8:]) != MAGIC:
        return None, None                                 # no footer: a truncated file, the walk says so
    footer_at = size - _FOOTER_SIZE
    opcode, length, summary_start, offsets_start, crc = _FOOTER.unpack_from(view, footer_at)
    if opcode != OP_FOOTER or length != 20:
        integrity.problems.append('the footer record is damaged (summary not used)')
        return None, None
    if summary_start == 0:
        return None, None                                 # a file without a summary
    if not 8 < summary_start <= footer_at or not (offsets_start == 0 or summary_start <= offsets_start <= footer_at):
        integrity.problems.append(f'the footer points outside the file (summary at byte {summary_start}; '
                                  'summary not used)')
        return None, None
    if crc != 0 and crc32(view[summary_start:footer_at + 9 + 16]) != crc:
        integrity.problems.append('summary CRC mismatch: the summary section is damaged (not used)')
        return None, None
    schemas, channels, chunk_indexes, statistics = {}, {}, [], None
    try:
        for opcode, a, b in _records(view, summary_start, offsets_start or footer_at):
            if opcode == OP_SCHEMA:
                record = read_record(Schema, view[a:b])
                schemas[record.id] = record
            elif opcode == OP_CHANNEL:
                record = read_record(Channel, view[a:b])
                channels[record.id] = record
            elif opcode == OP_CHUNK_INDEX:
                chunk_indexes.append(read_record(ChunkIndex, view[a:b]))
            elif opcode == OP_STATISTICS:
                statistics = read_record(Statistics, view[a:b])
    except ValueError as error:
        integrity.problems.append(f'summary section unreadable ({error}; not used)')
        return None, None
    chunk_indexes.sort(key=lambda index: index.chunk_start_offset)
    return Summary(schemas, channels, chunk_indexes, statistics), summary_start


def _decompress(compression, data, size):
    """The chunk's records; ValueError (the reason) when they cannot be had."""
    if size > MAX_CHUNK_BYTES:
        raise ValueError(f'uncompressed size {size} bytes is not plausible')
    try:
        if compression == '':
            body = data
        elif compression == 'zstd':
            import zstandard
            declared = zstandard.frame_content_size(data)
            if declared not in (-1, size):
                raise ValueError(f'zstd frame of {declared} bytes, the chunk header says {size}')
            body = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        else:
            import lz4.frame
            body = lz4.frame.decompress(data)
    except ValueError:
        raise
    except Exception as error:                          # noqa: BLE001 -- zstd/lz4 errors of damaged bytes
        raise ValueError(f'{compression} data does not decompress ({type(error).__name__}: {error})') from None
    if len(body) != size:
        raise ValueError(f'{len(body)} bytes uncompressed, the chunk header says {size}')
    return body


def _chunk_body(view, layout):
    """The records of the chunk of this :func:`_chunk_layout`, decompressed and CRC-checked: ``(body, None)``,
    or ``(None, the reason)`` when they cannot be had."""
    _start, _end, size, crc, compression, records_from, records_to, _record_end = layout
    if compression not in COMPRESSIONS:
        return None, f'unknown chunk compression {compression!r}'
    try:
        body = _decompress(compression, view[records_from:records_to], size)
    except ValueError as error:
        return None, str(error)
    if crc != 0:
        actual = crc32(body)
        if actual != crc:
            return None, f'chunk CRC mismatch (CRC 0x{actual:08x}, recorded 0x{crc:08x})'
    return body, None


class _ChunkBodies:
    """:func:`_chunk_body` of each chunk the walk meets, the next one made ahead on a worker thread.

    zstd and CRC-32 release the GIL, so on a second core the next chunk is decompressed and checked while
    the caller decodes this one: about a fifth of reading a whole WLTC recording. The chunk ahead is the
    next one in the summary's chunk index (``starts``; none without a summary: every chunk is then made
    where it is met). A body made ahead is used only for a chunk of exactly the layout it was made from --
    the same bytes of the read-only file map -- so what the walk finds never depends on the guess: a
    damaged file whose chunks are not where the index says simply gets its bodies made in turn."""

    def __init__(self, view, limit, starts):
        self.view, self.limit = view, limit
        self.following = dict(zip(starts, starts[1:]))
        self.pool = None
        if self.following:
            from concurrent.futures import ThreadPoolExecutor

            self.pool = ThreadPoolExecutor(1, thread_name_prefix='mcap-chunk')
        self.ahead = None                                    # (layout, future) of the chunk made ahead

    def body(self, at, layout):
        ahead, self.ahead = self.ahead, None
        following = self.following.get(at)
        if following is not None:
            following_layout = _chunk_layout(self.view, following, self.limit)
            if following_layout is not None:
                self.ahead = following_layout, self.pool.submit(_chunk_body, self.view, following_layout)
        if ahead is not None and ahead[0] == layout:
            return ahead[1].result()
        return _chunk_body(self.view, layout)

    def close(self):
        """Wait for the worker (it reads the file map, which the walk closes next)."""
        self.ahead = None
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


# Records between the chunks whose length follows from their fields: (field kinds), 'n' a u32-prefixed
# string or map, 'u2'/'u4'/'u8' fixed. A flipped length there would otherwise send the walk past chunks.
_SELF_DESCRIBING = {OP_MESSAGE_INDEX: ('u2', 'n'), OP_METADATA: ('n', 'n')}
_WIDTH = {'u2': 2, 'u4': 4, 'u8': 8}


def _fits(view, at, end, kinds):
    for kind in kinds:
        if kind == 'n':
            if end - at < 4:
                return False
            (n,) = _U32.unpack_from(view, at)
            at += 4 + n
        else:
            at += _WIDTH[kind]
        if at > end:
            return False
    return at == end


def _chunk_layout(view, at, limit):
    """The chunk record starting at ``at`` as (start, end, size, crc, compression, records from, records to,
    record end) when its header is self-consistent and it fits before ``limit``; else None."""
    if limit - at < 9 + _CHUNK_HEAD.size + 8 or view[at] != OP_CHUNK:
        return None
    (length,) = _U64.unpack_from(view, at + 1)
    body = at + 9
    if length > limit - body:
        return None
    start, end, size, crc, n = _CHUNK_HEAD.unpack_from(view, body)
    if n > 8 or _CHUNK_HEAD.size + n + 8 > length:
        return None
    compression = bytes(view[body + _CHUNK_HEAD.size:body + _CHUNK_HEAD.size + n])
    records_at = body + _CHUNK_HEAD.size + n + 8
    (records_length,) = _U64.unpack_from(view, records_at - 8)
    if records_at + records_length != body + length or start > end:
        return None
    try:
        compression = compression.decode('ascii')
    except UnicodeDecodeError:
        return None
    return start, end, size, crc, compression, records_at, records_at + records_length, body + length


def message_index_after(view, at, limit) -> dict:
    """The message index records that follow a chunk record ending at ``at``: ``{channel id: the offsets of
    its messages in the chunk's records}`` (uint64, in index order), up to the first record that is not a
    well-formed message index. These records carry no CRC of their own (the data section CRC is checked
    only at the end), so a reader relies on them only after checking them against the chunk's records,
    which the chunk CRC covers (:func:`dct_scenarios.recording.reader.read_recording` does)."""
    found = {}
    while limit - at >= 9 + 6 and view[at] == OP_MESSAGE_INDEX:
        (length,) = _U64.unpack_from(view, at + 1)
        following = at + 9 + length
        if following > limit or length < 6:
            break
        (channel,) = struct.unpack_from('<H', view, at + 9)
        (entries,) = _U32.unpack_from(view, at + 11)
        if entries % 16 or 6 + entries != length or channel in found:
            break
        pairs = np.frombuffer(view, dtype='<u8', count=entries // 8, offset=at + 15).reshape(-1, 2)
        found[channel] = pairs[:, 1].copy()                  # (log time, offset): the offsets
        at = following
    return found


def _resync(view, at, limit, summary):
    """The next offset from ``at`` on where a chunk (or the data end) starts: the summary's chunk index
    when there is one, else the next self-consistent chunk header or DataEnd record; ``limit`` if none."""
    if summary is not None:
        for index in summary.chunk_indexes:
            if at <= index.chunk_start_offset < limit:
                return index.chunk_start_offset
        data_end = limit - len(_DATA_END_HEAD) - 4          # the writer puts the summary right after DataEnd
        return data_end if data_end >= at and view[data_end:limit - 4] == _DATA_END_HEAD else limit
    data_end = view.find(_DATA_END_HEAD, at, limit)
    candidate = at
    while True:
        candidate = view.find(b'\x06', candidate, limit)
        if candidate < 0 or (0 <= data_end < candidate):
            return data_end if data_end >= 0 else limit
        if _chunk_layout(view, candidate, limit) is not None:
            return candidate
        candidate += 1


class Walk:
    """The state of one :func:`walk`."""

    def __init__(self, path, view, size, on_damage):
        self.path, self.view, self.size = path, view, size
        self.on_damage = on_damage
        self.integrity = Integrity(path=path)
        self.summary, self.summary_start = _read_summary(view, size, self.integrity)
        # where the data section's records end at the latest: the summary's start, else the end of the file
        self.limit = self.summary_start if self.summary_start is not None else size
        self.chunk_number = {index.chunk_start_offset: i
                             for i, index in enumerate(self.summary.chunk_indexes)} if self.summary else {}
        self.chunks_seen = 0                                 # chunk records met so far (numbering without index)
        self.last_log_end_ns = None                          # log time of the last intact chunk's end
        self.open_gap = None                                 # a region whose end time the next chunk gives
        self.read, self.lost = set(), set()                  # chunk offsets read whole / listed as damaged
        self.chunk_end = None                                # where the chunk last yielded ends (its indexes follow)
        self.bodies = _ChunkBodies(view, self.limit,
                                   [index.chunk_start_offset for index in self.summary.chunk_indexes]
                                   if self.summary else [])
        self.records = self.run()

    def damage(self, region):
        """Note a lost region; the summary's chunk index (CRC-checked) names its chunks and their times."""
        if self.summary is not None:
            if region.chunk is not None:
                index = self.summary.chunk_indexes[region.chunk]
                region.log_start_ns, region.log_end_ns = index.message_start_time, index.message_end_time
            else:
                inside = [(i, index) for i, index in enumerate(self.summary.chunk_indexes)
                          if region.offset <= index.chunk_start_offset < region.end]
                region.chunks = tuple(i for i, _index in inside)
                if inside:
                    region.log_start_ns = min(index.message_start_time for _i, index in inside)
                    region.log_end_ns = max(index.message_end_time for _i, index in inside)
        elif region.chunk is None or region.log_start_ns is None:
            region.log_start_ns = self.last_log_end_ns      # between the intact chunks around it
            self.open_gap = region
        if self.summary is not None:
            self.lost.update(index.chunk_start_offset for i, index in enumerate(self.summary.chunk_indexes)
                             if i == region.chunk or i in region.chunks)
        self.integrity.damaged.append(region)
        if self.on_damage is not None:
            self.on_damage(region)

    def chunk(self, at, layout):
        start, end, _size, crc, _compression, _records_from, _records_to, record_end = layout
        number = self.chunk_number.get(at, self.chunks_seen if self.summary is None else None)
        self.chunks_seen += 1

        def lost(reason):
            self.damage(DamagedRegion(at, record_end, reason, chunk=number, log_start_ns=start, log_end_ns=end))

        body, reason = self.bodies.body(at, layout)
        if body is None:
            return lost(reason)
        self.chunk_end = record_end
        try:
            yield OP_CHUNK, memoryview(body), start, end, at
        except ChunkDamage as error:
            return lost(f'CRC matched but the records do not parse ({error})' if crc else str(error))
        self.integrity.chunks_read += 1
        self.integrity.chunks_unverified += crc == 0
        self.last_log_end_ns = end
        self.read.add(at)
        if self.open_gap is not None:
            if self.open_gap.log_start_ns is not None:
                self.open_gap.log_end_ns = start
            self.open_gap = None

    def note_losses(self, payload):
        """A metadata record of the recorder's losses (:mod:`.completeness`): the file is complete as a file,
        but the run's recording is not -- a problem of the file, with the simulated times lost."""
        from mcap.records import Metadata

        try:
            record = read_record(Metadata, payload)
        except ValueError:
            return                                          # the consumer reports the record as damaged
        if record.name == completeness.LOSSES_METADATA:
            line, ranges = completeness.read_losses_metadata(record.metadata)
            self.integrity.problems.append(line)
            self.integrity.lost_sim_time_ranges += ranges

    def skip_to_next(self, at, limit, reason):
        """Lose the bytes from ``at`` to the next chunk (or the end); the offset to go on from."""
        following = _resync(self.view, at + 1, limit, self.summary)
        self.damage(DamagedRegion(at, following, reason))
        return following

    def run(self):
        """Yield (OP_CHUNK, records, message start, message end, offset) for every intact chunk and (opcode,
        payload, None, None, offset) for the header and every record outside the chunks but the message indexes (throw
        :class:`ChunkDamage` into it when what it gave does not parse); the Integrity at the end."""
        view, integrity = self.view, self.integrity
        if self.size < len(MAGIC) or bytes(view[:len(MAGIC)]) != MAGIC:
            start = bytes(view[:len(MAGIC)])
            raise RecordingError(f'{self.path}: empty file, not an MCAP recording' if not start else
                                 f'{self.path}: not an MCAP file (starts with {start!r}, not the MCAP magic)')
        limit = self.limit
        at = len(MAGIC)
        if limit - at < 9 or view[at] != OP_HEADER:
            raise RecordingError(f'{self.path}: no MCAP header record after the magic '
                                 + ('(the file is cut there)' if limit - at < 9 else f'(opcode 0x{view[at]:02x})'))
        (length,) = _U64.unpack_from(view, at + 1)
        if length > limit - at - 9:
            raise RecordingError(f'{self.path}: no MCAP header record after the magic (its length, {length} bytes, '
                                 'runs past the end of the file)')
        data_end = None
        while at < limit:
            if limit - at < 9:
                at = self.cut(at, limit, f'{limit - at} byte(s) where a record starts')
                break
            opcode, length = RECORD_HEAD.unpack_from(view, at)
            following = at + 9 + length
            if opcode == OP_DATA_END and length == 4:
                data_end = at
                break
            if opcode == OP_FOOTER and self.summary is None:
                break                                       # a footer without DataEnd: nothing more to read
            if length > limit - at - 9:
                if self.summary is None and _resync(view, at + 1, limit, None) == limit:
                    at = self.cut(at, limit, f'record opcode 0x{opcode:02x} of {length} bytes runs past the end')
                    break
                at = self.skip_to_next(at, limit, f'record opcode 0x{opcode:02x} at byte {at} has a length of '
                                                  f'{length} bytes, past the end of the data')
                continue
            if opcode == OP_CHUNK:
                layout = _chunk_layout(view, at, limit)
                if layout is None:
                    at = self.skip_to_next(at, limit, 'chunk header damaged (its lengths do not add up)')
                    continue
                yield from self.chunk(at, layout)
            elif opcode in _SELF_DESCRIBING and not _fits(view, at + 9, following, _SELF_DESCRIBING[opcode]):
                at = self.skip_to_next(at, limit, f'record opcode 0x{opcode:02x} at byte {at}: its length does not '
                                                  'match its contents')
                continue
            elif opcode in _DATA_SECTION_OPCODES or (opcode == OP_HEADER and at == len(MAGIC)):
                if opcode == OP_METADATA:
                    self.note_losses(view[at + 9:following])
                if opcode != OP_MESSAGE_INDEX:
                    try:
                        yield opcode, view[at + 9:following], None, None, at
                    except ChunkDamage as error:
                        self.damage(DamagedRegion(at, following, f'record opcode 0x{opcode:02x}: {error}'))
            else:
                at = self.skip_to_next(at, limit, f'opcode 0x{opcode:02x} at byte {at} is not a data section record')
                continue
            at = following
        if self.summary is not None:
            for number, index in enumerate(self.summary.chunk_indexes):
                if index.chunk_start_offset not in self.read and index.chunk_start_offset not in self.lost:
                    self.damage(DamagedRegion(index.chunk_start_offset,
                                              index.chunk_start_offset + index.chunk_length,
                                              "not found where the summary's chunk index puts it", chunk=number))
        if data_end is None:
            if self.summary is not None:
                integrity.problems.append('no DataEnd record before the summary')
            else:
                if not integrity.truncated:
                    # Cut right after a complete record: nothing partial to name, but whatever followed is
                    # lost; the region at the end lets the reader say from when (the simulated-time gap).
                    self.damage(DamagedRegion(self.size, self.size,
                                              'truncated: the file ends after a complete record, before DataEnd'))
                integrity.truncated = True
            return
        (recorded,) = _U32.unpack_from(view, data_end + 9)
        if recorded == 0:
            integrity.data_section_crc = 'absent'
        elif _crc_of(view, data_end) == recorded:
            integrity.data_section_crc = 'matched'
        else:
            integrity.data_section_crc = 'mismatch'
            integrity.problems.append('data section CRC mismatch: bytes outside the chunk records are damaged '
                                      '(metadata, schemas, channels, indexes or chunk headers)'
                                      if not integrity.damaged else 'data section CRC mismatch')
        if self.summary is None and (self.size - _FOOTER_SIZE < data_end + 13
                                     or bytes(view[self.size - len(MAGIC):]) != MAGIC):
            integrity.truncated = True                      # every chunk is there, the summary is not
            integrity.cut = 'cut after its data: no footer and MCAP magic at the end'

    def cut(self, at, limit, reason):
        """The file ends inside the record at ``at`` (a recorder killed mid-write): lose the rest."""
        region = DamagedRegion(at, limit, f'truncated: {reason}')
        if self.view[at] == OP_CHUNK and limit - at >= 9 + _CHUNK_HEAD.size:
            start, end, _size, _crc, _n = _CHUNK_HEAD.unpack_from(self.view, at + 9)
            if start <= end:
                region.log_start_ns, region.log_end_ns = start, end
            region.chunk = self.chunk_number.get(at) if self.summary is not None else self.chunks_seen
        self.integrity.truncated = True
        self.damage(region)
        return limit


def _crc_of(view, end):
    """CRC32 of view[:end] without copying it."""
    with memoryview(view) as whole, whole[:end] as part:
        return crc32(part)


@contextmanager
def open_walk(path, on_damage=None):
    """The walk of the recording at ``path`` (see the module docstring) as a context manager of a
    :class:`Walk`: iterate ``walk.records`` (see :meth:`Walk.run`), then read ``walk.integrity``. OSError
    (no such file...) is the caller's to report."""
    path = Path(path)
    with open(path, 'rb') as stream:
        size = stream.seek(0, 2)
        if size == 0:
            raise RecordingError(f'{path}: empty file, not an MCAP recording')
        with mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ) as view:
            walker = Walk(path, view, size, on_damage)
            try:
                yield walker
            finally:
                walker.records.close()
                walker.bodies.close()


def walk(path, on_chunk, on_record, on_damage=None, on_summary=None, message_index=False) -> tuple:
    """Walk the recording at ``path`` with callbacks; returns (Integrity, Summary or None).

    ``on_summary(summary)`` is called first when the file has a summary whose CRC matched;
    ``on_chunk(records, message_start_time, message_end_time, offset)`` gets the records of each intact chunk
    (a memoryview of the uncompressed bytes; with ``message_index``, also the message index records after
    it, :func:`message_index_after`, unchecked), ``on_record(opcode, payload)`` the header and every data-section
    record outside the chunks but the message indexes; either may raise :class:`ChunkDamage` (the chunk or
    record is then listed as damaged). ``on_damage(region)`` is called as each :class:`DamagedRegion` is found.
    """
    with open_walk(path, on_damage) as walker:
        if walker.summary is not None and on_summary is not None:
            on_summary(walker.summary)
        records = walker.records
        item = next(records, None)
        while item is not None:
            opcode, payload, start, end, offset = item
            try:
                if opcode == OP_CHUNK and message_index:
                    on_chunk(payload, start, end, offset,
                             message_index_after(walker.view, walker.chunk_end, walker.limit))
                elif opcode == OP_CHUNK:
                    on_chunk(payload, start, end, offset)
                else:
                    on_record(opcode, payload)
            except ChunkDamage as error:
                item = throw_into(records, error)
            else:
                item = next(records, None)
        return walker.integrity, walker.summary


def throw_into(records, error):
    """Throw ``error`` into the walk's generator: the next item, or None at its end."""
    try:
        return records.throw(error)
    except StopIteration:
        return None
