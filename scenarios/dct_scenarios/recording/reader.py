# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""A streaming reader of DCT recordings (MCAP, ROS 2 profile) into numpy time series by the contract's names.

Plain Python, numpy and the ``mcap`` library's record classes; no rclpy, nothing deserialized into message
objects. :func:`read_recording` walks the file once, record by record (one chunk in memory at a time), with
:func:`dct_scenarios.recording.integrity.walk`:

* every chunk's size and CRC, the data section CRC and the summary's CRC are checked there; a damaged
  chunk is skipped (see "Damage" below), the summary is used only when its CRC matched;
* each intact chunk's messages of the four topics used are collected as raw CDR bytes: found by the
  message index records that follow the chunk when those account for the chunk's records exactly
  (:func:`_indexed_messages`: sorted, the offsets tile the records end to end, each a message record of
  the channel it is filed under -- the index has no CRC, the chunk's records have), else by walking the
  records one by one; the result is the same to the bit. Then each topic's batch is decoded **vectorised**: the byte layout
  of a fixed-layout ``sensor_msgs/JointState`` (same frame id, names and array lengths every step, as the
  contract says) or ``sensor_msgs/Joy`` is worked out once from the first message, the batch becomes one
  ``(n, message length)`` uint8 array, every message is checked to have the same names/counts bytes, and
  the wanted float64 columns are sliced out with numpy (a message whose layout differs is decoded on its
  own, so a change of layout is still read correctly);
* the decoded columns go into arrays preallocated from the summary's message counts (when the file has a
  summary) that otherwise grow by doubling and are trimmed in place at the end: memory is the arrays
  themselves plus one chunk.

``/dct/tcu/status`` (a ``diagnostic_msgs/DiagnosticArray``, low rate) is decoded message by message. Its
``dct_tcu: shift`` statuses are kept as their key-value texts (``Recording.shift_records``); its
``dct_tcu: launch`` statuses (one per launch whose clutch locked up; a recording made before the TCU
published them has none) are read back to the types of the TCU's ``LaunchRecord`` fields
(:data:`LAUNCH_RECORD_TYPES`, ``Recording.launch_records``). A launch status without one of those keys or
with a value that does not read back (not an integer, not a finite number) is skipped with a
:class:`MalformedStatusWarning` naming the status's time, the key and the value (also kept in
``Recording.warnings``): the signals are still analysed.

Time base: the plant state's header stamps (simulated time, ``t = stamp - first stamp`` is *not* applied:
``t_s`` is the stamp in seconds). The command and the pedals are stamped with the state they answer and are
put on the state's time base by stamp (NaN where a step has no answer). The TCU status keys ``gear``,
``target_gear`` and ``shift_phase`` are held (zero-order) from each status message onto the state steps.

Bad input raises :class:`RecordingError` (one line naming the file and what is wrong), for any byte
sequence: empty, not an MCAP file (magic), no readable header, a profile other than ``ros2``, no
``/dct/plant/state`` channel or one of another type or encoding, a plant state without one of the contract's
rows. A ``/dct/tcu/status`` message that is not a readable DiagnosticArray raises it too, as a malformed
plant state does.

Damage: a recording whose chunks do not all check out (or truncated: no ``DataEnd`` record, e.g. a
recorder killed mid-run) is read for its intact chunks, with a :class:`DamagedRecordingWarning` (a
:class:`TruncatedRecordingWarning` for a cut file) naming the damaged chunks, their log-time range and the
simulated-time gap they leave (also kept in ``Recording.warnings``); ``Recording.integrity`` says what was
checked and what was lost, and every result computed from such a recording has to say so. Nothing is
bridged over a gap: a step without its command or pedals has NaN there, and the status values held from
one TCU status to the next are NaN from a gap to the next status.
"""

from __future__ import annotations

import bisect
import math
import struct
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dct_msgs_py import rows, topics

from .integrity import (
    OP_CHANNEL, OP_HEADER, OP_MESSAGE, OP_METADATA, OP_SCHEMA, MESSAGE_HEAD, RECORD_HEAD, ChunkDamage, Integrity,
    RecordingError, parse_record, read_record, walk)

JOINT_STATE = 'sensor_msgs/msg/JointState'
JOY = 'sensor_msgs/msg/Joy'
DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'

_SLOT_OF = {'position': rows.POSITION, 'velocity': rows.VELOCITY, 'effort': rows.EFFORT}

# Plant state columns kept: every slot the contract uses ("row.slot").
STATE_COLUMNS = tuple(f'{row}.{slot}'
                      for row, *fields in rows.PLANT_STATE_LAYOUT
                      for slot, used in zip(rows.SLOT_NAMES, fields) if used is not None)
COMMAND_COLUMNS = tuple(f'{row}.{rows.SLOT_NAMES[slot]}' for row, slot, _f in rows.TCU_COMMAND_LAYOUT)
PEDAL_COLUMNS = rows.PEDAL_AXES + rows.PEDAL_BUTTONS
STATUS_KEYS_HELD = ('gear', 'target_gear', 'shift_phase')
# The key-values of a 'dct_tcu: launch' status, every field of the TCU's LaunchRecord (docs/tcu.md, "TCU node"),
# and the types they read back to. The TCU publishes a launch once its clutch locked, so none is empty.
LAUNCH_RECORD_TYPES = {'gear': int, 'profile': str, 'start_s': float, 'lockup_s': float, 'energy_j': float,
                       'start_throttle': float, 'time_to_lock_s': float}



class DamagedRecordingWarning(UserWarning):
    """Part of the recording is damaged (a chunk CRC, a record, the data section CRC...); the intact part
    was read and the message names what was not (also kept in ``Recording.warnings``)."""


class TruncatedRecordingWarning(DamagedRecordingWarning):
    """The recording ends before its DataEnd record; it was read up to its last complete chunk."""


class MalformedStatusWarning(UserWarning):
    """A ``dct_tcu: launch`` status of the recording does not read back; it was skipped (the message says why)."""


@dataclass
class Recording:
    """The time series of one recording, on the plant state's steps.

    ``state['engine.velocity']`` etc. (every contract row and used slot), ``command['clutch1.effort']`` …,
    ``pedals['throttle']`` …, ``status['target_gear']`` … are float64 arrays of length ``len(t_s)``.
    """

    path: Path
    t_s: np.ndarray
    state: dict
    command: dict
    pedals: dict
    status: dict
    stamp_ns: np.ndarray = None                         # the state's header stamps, integer ns
    shift_records: list = field(default_factory=list)   # [(t_s, {key: text})] of 'dct_tcu: shift'
    launch_records: list = field(default_factory=list)  # [(t_s, {key: typed value})] of 'dct_tcu: launch'
    metadata: dict = field(default_factory=dict)        # metadata records by name
    message_counts: dict = field(default_factory=dict)  # topic -> messages read
    warnings: list = field(default_factory=list)
    truncated: bool = False
    chunks: int = 0
    integrity: Integrity = None                         # what was checked and what is damaged

    def __len__(self):
        return len(self.t_s)

    def position(self, row):
        return self.state[f'{row}.position']

    def velocity(self, row):
        return self.state[f'{row}.velocity']

    def effort(self, row):
        return self.state[f'{row}.effort']


# ----------------------------------------------------------------------------------- storage
class _Columns:
    """float64 columns appended in blocks; capacity doubles, trimmed in place by :meth:`finish`."""

    def __init__(self, width, capacity=4096):
        self.data = np.empty((capacity, width))
        self.stamps = np.empty(capacity, dtype=np.int64)
        self.n = 0

    def reserve(self, m):
        """The next ``m`` rows and their stamps (views, to be filled by the caller): decoded in place, not
        decoded and then copied."""
        start, need = self.n, self.n + m
        if need > len(self.stamps):
            capacity = max(need, 2 * len(self.stamps))
            self.data.resize((capacity, self.data.shape[1]), refcheck=False)
            self.stamps.resize(capacity, refcheck=False)
        self.n = need
        return self.data[start:need], self.stamps[start:need]

    def finish(self):
        self.data.resize((self.n, self.data.shape[1]), refcheck=False)
        self.stamps.resize(self.n, refcheck=False)
        if self.n > 1 and np.any(np.diff(self.stamps) < 0):     # a layout change decoded out of order
            order = np.argsort(self.stamps, kind='stable')
            self.stamps, self.data = self.stamps[order], self.data[order]
        return self.stamps, self.data


# ------------------------------------------------------------------------------ CDR layouts
def _align(at, size):
    return at + (-(at - 4)) % size


def _endian(data, topic):
    if len(data) < 12 or data[0] != 0 or data[1] not in (0, 1):
        raise RecordingError(f'{topic}: message is not CDR (encapsulation header {bytes(data[:4])!r})')
    return '<' if data[1] == 1 else '>'


def _skip_frame_id(data, order):
    at = 12                                             # 4-byte encapsulation + stamp (sec, nanosec)
    (length,) = struct.unpack_from(order + 'I', data, at)
    return _align(at + 4 + length, 4)


def _frame_id_end(data, order):
    (length,) = struct.unpack_from(order + 'I', data, 12)
    return 16 + length


class _JointStateLayout:
    """Byte layout of one JointState shape: where each wanted ``row.slot`` float64 lies."""

    def __init__(self, data, wanted, topic):
        order = _endian(data, topic)
        u32 = struct.Struct(order + 'I')
        at = _skip_frame_id(data, order)
        padding = [(_frame_id_end(data, order), at)]
        (n_names,) = u32.unpack_from(data, at)
        at += 4
        names = []
        for _ in range(n_names):
            padding.append((at, _align(at, 4)))
            at = _align(at, 4)
            (length,) = u32.unpack_from(data, at)
            names.append(bytes(data[at + 4:at + 4 + length - 1]).decode('utf-8', 'replace'))
            at += 4 + length
        starts, counts = [], []
        for _slot in range(3):
            padding.append((at, _align(at, 4)))
            at = _align(at, 4)
            (count,) = u32.unpack_from(data, at)
            at += 4
            if count:
                padding.append((at, _align(at, 8)))
                at = _align(at, 8)
            starts.append(at)
            counts.append(count)
            padding.append((at, at + 8 * count))       # the values: not part of the layout
            at += 8 * count
        self.check_end = starts[2]                      # frame id, names and the three counts
        index = {name: i for i, name in enumerate(names)}
        missing = [c for c in wanted if c.split('.')[0] not in index]
        if missing:
            rows_missing = sorted({c.split('.')[0] for c in missing})
            raise RecordingError(f'{topic}: the JointState lacks the rows {", ".join(rows_missing)} '
                                 f'(it has {len(names)} rows: {", ".join(names[:8])}{" ..." if len(names) > 8 else ""})')
        pairs = [[] for _slot in range(3)]               # per slot: [(wanted column j, value index i)]
        for j, column in enumerate(wanted):
            row, slot = column.split('.')
            s, i = _SLOT_OF[slot], index[row]
            if i >= counts[s]:
                raise RecordingError(f'{topic}: row {row!r} has no {slot} value ({counts[s]} {slot} values '
                                     f'for {len(names)} names)')
            pairs[s].append((j, i))
        # per slot with wanted values: its bytes, and where its values go (slices where they are evenly spaced)
        self.slots = [(starts[s], starts[s] + 8 * counts[s], _index_of(js), _index_of(idx))
                      for s in range(3) if pairs[s] for js, idx in [zip(*pairs[s])]]
        self.length = len(data)
        self.layout_bytes = _LayoutBytes(data, _significant(padding, self.check_end), order)
        self.dtype = np.dtype(order + 'f8')
        self.order = order

    def decode(self, arr, out):
        """(n, length) uint8 -> ``out``, (n, wanted) float64. The values are viewed in place: each row's
        slot is contiguous, so its bytes read as float64 without a copy."""
        for start, end, columns, values in self.slots:
            out[:, columns] = arr[:, start:end].view(self.dtype)[:, values]


class _JoyLayout:
    """Byte layout of a Joy with a given frame id and axes / buttons counts."""

    def __init__(self, data, topic):
        order = _endian(data, topic)
        u32 = struct.Struct(order + 'I')
        at = _skip_frame_id(data, order)
        padding = [(_frame_id_end(data, order), at)]
        (n_axes,) = u32.unpack_from(data, at)
        self.axes_at = at + 4
        padding.append((self.axes_at, self.axes_at + 4 * n_axes))
        at = _align(self.axes_at + 4 * n_axes, 4)
        (n_buttons,) = u32.unpack_from(data, at)
        self.buttons_at = at + 4
        self.check_end = self.buttons_at
        if n_axes < len(rows.PEDAL_AXES) or n_buttons < len(rows.PEDAL_BUTTONS):
            raise RecordingError(f'{topic}: Joy has {n_axes} axes and {n_buttons} buttons, the contract has '
                                 f'{len(rows.PEDAL_AXES)} and {len(rows.PEDAL_BUTTONS)}')
        self.length = len(data)
        self.layout_bytes = _LayoutBytes(data, _significant(padding, self.check_end), order)
        self.f4, self.i4 = np.dtype(order + 'f4'), np.dtype(order + 'i4')
        self.order = order

    def decode(self, arr, out):
        """(n, length) uint8 -> ``out``, (n, axes + buttons) float64."""
        na, nb = len(rows.PEDAL_AXES), len(rows.PEDAL_BUTTONS)
        out[:, :na] = arr[:, self.axes_at:self.axes_at + 4 * na].view(self.f4)
        out[:, na:] = arr[:, self.buttons_at:self.buttons_at + 4 * nb].view(self.i4)


def _index_of(positions):
    """A slice for evenly spaced increasing positions (numpy copies by a slice faster than by a list), else
    the list."""
    positions = list(positions)
    step = positions[1] - positions[0] if len(positions) > 1 else 1
    if step > 0 and positions == list(range(positions[0], positions[-1] + 1, step)):
        return slice(positions[0], positions[-1] + 1, step)
    return positions


def _significant(padding, end):
    """Mask of the bytes 12..end that fix the layout: not values, not alignment padding (CDR writers
    leave padding uninitialised, so it may differ from message to message)."""
    mask = np.ones(end - 12, dtype=bool)
    for a, b in padding:
        lo, hi = max(a, 12), min(b, end)
        if hi > lo:
            mask[lo - 12:hi - 12] = False
    return mask


class _LayoutBytes:
    """The bytes 12..end of a message that fix its layout, with their mask (:func:`_significant`), split into
    8-byte words and a tail: a block of messages is checked a word at a time (masked, then compared),
    not a byte at a time."""

    def __init__(self, data, mask, order):
        end = 12 + len(mask)
        self.order_byte = 1 if order == '<' else 0
        self.words_end = 12 + len(mask) // 8 * 8
        byte_mask = np.where(mask, 0xFF, 0).astype(np.uint8)
        key = np.frombuffer(bytes(data[12:end]), dtype=np.uint8) & byte_mask
        n = self.words_end - 12
        self.word_mask, self.word_key = byte_mask[:n].view(np.uint64), key[:n].view(np.uint64)
        self.tail_mask, self.tail_key = byte_mask[n:], key[n:]
        self.end = end

    def matches(self, block):
        """Per row of ``block`` ((n, length) uint8, rows contiguous): the row has these layout bytes."""
        ok = block[:, 1] == self.order_byte
        if len(self.word_key):
            words = block[:, 12:self.words_end].view(np.uint64)
            ok &= ((words & self.word_mask) == self.word_key).all(axis=1)
        if len(self.tail_key):
            ok &= ((block[:, self.words_end:self.end] & self.tail_mask) == self.tail_key).all(axis=1)
        return ok


def _same_layout(layout, data):
    if len(data) != layout.length:
        return False
    return bool(layout.layout_bytes.matches(np.frombuffer(data, dtype=np.uint8).reshape(1, len(data)))[0])


def _stamps(arr, order):
    sec = np.ascontiguousarray(arr[:, 4:8]).view(np.dtype(order + 'i4'))[:, 0].astype(np.int64)
    nsec = np.ascontiguousarray(arr[:, 8:12]).view(np.dtype(order + 'u4'))[:, 0].astype(np.int64)
    return sec * 1_000_000_000 + nsec


class _Batcher:
    """Collects one topic's raw messages of a chunk and decodes them in one go."""

    def __init__(self, topic, make_layout, width):
        self.topic = topic
        self.make_layout = make_layout
        self.layout = None
        self.pending = []
        self.columns = _Columns(width)
        self.count = 0

    def flush(self):
        """Decode the messages collected (memoryviews or bytes)."""
        if not self.pending:
            return
        pending = self.pending[:]
        self.pending.clear()
        if self.layout is None:
            self.layout = self.make_layout(pending[0])
        length = self.layout.length
        if all(len(d) == length for d in pending):
            block = np.frombuffer(b''.join(pending), dtype=np.uint8).reshape(len(pending), length)
            if self._append_block(block):
                return
        self._one_by_one(pending)

    def take_block(self, block):
        """Decode ``block``, an ``(n, length)`` uint8 array of n messages of one length, in order."""
        if self.layout is None:
            self.layout = self.make_layout(block[0].tobytes())
        if block.shape[1] == self.layout.length and self._append_block(block):
            return
        self._one_by_one([row.tobytes() for row in block])

    def _append_block(self, block):
        """Append the block when every message has the current layout (True), else nothing (False)."""
        layout = self.layout
        if not layout.layout_bytes.matches(block).all():
            return False
        self.count += len(block)
        rows, stamps = self.columns.reserve(len(block))
        stamps[:] = _stamps(block, layout.order)
        layout.decode(block, rows)
        return True

    def _one_by_one(self, messages):
        """A change of layout among the messages: each decoded on its own."""
        self.count += len(messages)
        layout = self.layout
        for data in messages:
            if not _same_layout(layout, data):
                layout = self.layout = self.make_layout(data)
            arr = np.frombuffer(data, dtype=np.uint8).reshape(1, len(data))
            rows, stamps = self.columns.reserve(1)
            stamps[:] = _stamps(arr, layout.order)
            layout.decode(arr, rows)


def _indexed_messages(body, index):
    """The messages of a chunk's records by its message index, or None when the index does not account
    for the records exactly.

    ``index``: ``{channel id: offsets}`` (:func:`~.integrity.message_index_after`, unchecked). It is used
    only when, with the offsets sorted, the first record starts at 0, each is a message record (opcode,
    length >= 22) of the channel the index files it under, and each ends where the next one starts, the
    last at the end of the records: then every record of the chunk is a message the index names, and the
    result is exactly what a walk record by record finds. A chunk that also holds a schema or channel
    record, or whose index is damaged, gives None (the caller walks it). Returns ``(u8, offsets, lengths,
    owners)``: the records as uint8, each message record's offset, length and channel id, in file order."""
    u8 = np.frombuffer(body, dtype=np.uint8)
    size = len(u8)
    channels = list(index)
    counts = [len(index[c]) for c in channels]
    if not channels or sum(counts) == 0:
        return None
    offsets = np.concatenate([index[c] for c in channels])
    if int(offsets.max()) > size - 9 - 22:
        return None
    owners = np.repeat(np.array(channels, dtype=np.int64), counts)
    order = np.argsort(offsets, kind='stable')
    offsets, owners = offsets[order].astype(np.int64), owners[order]
    if offsets[0] != 0:
        return None
    heads = u8[offsets[:, None] + np.arange(11)]         # opcode, length (u64), channel id (u16)
    lengths = np.ascontiguousarray(heads[:, 1:9]).view('<u8')[:, 0]
    if (heads[:, 0] != OP_MESSAGE).any() or (lengths < 22).any() or (lengths > size).any():
        return None
    lengths = lengths.astype(np.int64)
    ends = offsets + 9 + lengths
    if (ends[:-1] != offsets[1:]).any() or ends[-1] != size:
        return None
    if (np.ascontiguousarray(heads[:, 9:11]).view('<u2')[:, 0] != owners).any():
        return None
    return u8, offsets, lengths, owners


# ------------------------------------------------------------------------- DiagnosticArray
def decode_diagnostic_array(data, only=None):
    """(stamp_ns, [(level, name, message, hardware_id, {key: value})]) of a raw DiagnosticArray.

    ``only``: ``{status name: keys}`` -- of a status of that name only those keys are decoded (the others are
    skipped unread), of every other status all of them. One loop over the strings, inlined: a recording of
    the whole WLTC has 2,956 TCU statuses of 25 key-values each, and a helper call per string was most of
    their decoding time; reading the three keys :func:`read_recording` holds of each, not all 25, takes a
    third of the time again."""
    order = _endian(data, 'DiagnosticArray')
    data = bytes(data)
    u32 = struct.Struct(order + 'I').unpack_from
    sec, nsec = struct.unpack_from(order + 'iI', data, 4)
    at = _skip_frame_id(data, order)
    (n_status,) = u32(data, at)
    at += 4
    wanted_of = {name: {key.encode(): key for key in keys} for name, keys in (only or {}).items()}
    statuses = []
    for _ in range(n_status):
        level = data[at]
        at += 1
        texts = []                                   # name, message, hardware id
        for _text in range(3):
            at += (-(at - 4)) % 4
            (length,) = u32(data, at)
            texts.append(data[at + 4:at + 3 + length].decode('utf-8', 'replace'))
            at += 4 + length
        at += (-(at - 4)) % 4
        (n_values,) = u32(data, at)
        at += 4
        values = {}
        wanted = wanted_of.get(texts[0])
        for _value in range(n_values):
            at += (-(at - 4)) % 4
            (length,) = u32(data, at)
            raw_key = data[at + 4:at + 3 + length]
            at += 4 + length
            at += (-(at - 4)) % 4
            (length,) = u32(data, at)
            if wanted is None:
                values[raw_key.decode('utf-8', 'replace')] = data[at + 4:at + 3 + length].decode('utf-8', 'replace')
            else:
                key = wanted.get(raw_key)
                if key is not None:
                    values[key] = data[at + 4:at + 3 + length].decode('utf-8', 'replace')
            at += 4 + length
        statuses.append((level, *texts, values))
    return sec * 1_000_000_000 + nsec, statuses


def launch_record(values):
    """The key-values of a ``dct_tcu: launch`` status read back to :data:`LAUNCH_RECORD_TYPES` (keys the TCU
    may add later stay text); ValueError naming the key and the value."""
    record = dict(values)
    for key, kind in LAUNCH_RECORD_TYPES.items():
        if key not in values:
            raise ValueError(f'no {key!r} key')
        text = values[key]
        try:
            value = kind(text)
        except ValueError:
            raise ValueError(f'{key} {text!r} is not {"an integer" if kind is int else "a number"}') from None
        if kind is float and not math.isfinite(value):
            raise ValueError(f'{key} {text!r} is not a finite number')
        record[key] = value
    return record


def _hold(n, indices, values):
    """Length-n array holding values[i] from step indices[i] on (zero-order hold; NaN before the first; of
    several values for one step the last)."""
    out = np.full(n, np.nan)
    if not indices:
        return out
    indices, values = np.asarray(indices), np.asarray(values, dtype=float)
    keep = indices < n
    indices, values = indices[keep], values[keep]
    if len(indices) == 0:
        return out
    last = np.r_[indices[1:] != indices[:-1], True]          # the last value of each step
    indices, values = indices[last], values[last]
    which = np.full(n, -1)
    which[indices] = np.arange(len(indices))
    which = np.maximum.accumulate(which)
    set_ = which >= 0
    out[set_] = values[which[set_]]
    return out


def _hold_with_gaps(n, indices, values, gaps):
    """:func:`_hold` that does not hold a value across a gap left by a damaged chunk: from each step in
    ``gaps`` (the first step after the gap) on the value is NaN until the next status."""
    if not gaps:
        return _hold(n, indices, values)
    merged = sorted([(k, 0, i, math.nan) for i, k in enumerate(gaps)]
                    + [(k, 1, i, v) for i, (k, v) in enumerate(zip(indices, values))])
    return _hold(n, [k for k, *_rest in merged], [v for *_rest, v in merged])


def read_recording(path) -> Recording:
    """Read a recording into a :class:`Recording` (see the module docstring for what is checked)."""
    from mcap.records import Channel, Header, Metadata, Schema

    path = Path(path)
    schemas, channels = {}, {}
    handlers = {}                                       # channel id -> callable(data)
    targets = {}                                        # channel id -> its _Batcher or the status list
    metadata, recording_warnings = {}, []
    status_messages = []
    state = _Batcher(topics.PLANT_STATE, lambda d: _JointStateLayout(d, STATE_COLUMNS, topics.PLANT_STATE),
                     len(STATE_COLUMNS))
    command = _Batcher(topics.TCU_COMMAND,
                       lambda d: _JointStateLayout(d, COMMAND_COLUMNS, topics.TCU_COMMAND), len(COMMAND_COLUMNS))
    pedals = _Batcher(topics.PEDALS, lambda d: _JoyLayout(d, topics.PEDALS), len(PEDAL_COLUMNS))
    batchers = {topics.PLANT_STATE: (state, JOINT_STATE), topics.TCU_COMMAND: (command, JOINT_STATE),
                topics.PEDALS: (pedals, JOY)}
    header = None
    read_up_to = []                                     # (chunk offset, plant states read up to its end)

    def register(channel):
        channels[channel.id] = channel
        schema = schemas.get(channel.schema_id)
        type_name = schema.name if schema is not None else '?'
        if channel.topic in batchers:
            batcher, expected = batchers[channel.topic]
            if type_name != expected or channel.message_encoding != 'cdr':
                raise RecordingError(f'{path}: {channel.topic} is {type_name} in {channel.message_encoding!r}, '
                                     f'expected {expected} in cdr')
            handlers[channel.id] = batcher.pending.append
            targets[channel.id] = batcher
        elif channel.topic == topics.TCU_STATUS and type_name == DIAGNOSTIC_ARRAY:
            # a copy: a view would keep the whole decompressed chunk alive
            handlers[channel.id] = lambda data: status_messages.append(bytes(data))
            targets[channel.id] = status_messages

    def on_summary(summary):
        """Channels known before the chunks (a chunk that defined one may be lost); arrays preallocated from
        the statistics, no larger than the chunks could hold (a message record is at least 31 bytes)."""
        schemas.update(summary.schemas)
        for channel in summary.channels.values():
            register(channel)
        if summary.statistics is None:
            return
        most = sum(index.uncompressed_size for index in summary.chunk_indexes) // 31
        for channel_id, count in summary.statistics.channel_message_counts.items():
            channel = summary.channels.get(channel_id)
            if channel is not None and channel.topic in batchers and 0 < count <= most:
                batcher = batchers[channel.topic][0]
                batcher.columns = _Columns(batcher.columns.data.shape[1], capacity=count)

    def records(data):
        at, end = 0, len(data)
        unpack_head, unpack_message = RECORD_HEAD.unpack_from, MESSAGE_HEAD.unpack_from
        while at < end:
            if end - at < 9:
                raise ChunkDamage(f'{end - at} byte(s) left where a record starts')
            opcode, length = unpack_head(data, at)
            at += 9
            if length > end - at:
                raise ChunkDamage(f'a record of {length} bytes runs past the end of the chunk')
            if opcode == OP_MESSAGE:
                if length < 22:
                    raise ChunkDamage(f'a message record of {length} bytes')
                handler = handlers.get(unpack_message(data, at)[0])
                if handler is not None:
                    handler(data[at + 22:at + length])
            elif opcode == OP_SCHEMA:
                schema = parse_record(Schema, data[at:at + length])
                schemas[schema.id] = schema
            elif opcode == OP_CHANNEL:
                register(parse_record(Channel, data[at:at + length]))
            at += length

    def take(data):
        """The records of a chunk (or one record outside the chunks), all or none of its messages."""
        before = [len(b.pending) for b, _t in batchers.values()], len(status_messages)
        try:
            records(data)
        except ChunkDamage:
            for (batcher, _type), count in zip(batchers.values(), before[0]):
                del batcher.pending[count:]
            del status_messages[before[1]:]
            raise
        for batcher, _type in batchers.values():
            batcher.flush()

    def on_record(opcode, payload):
        nonlocal header
        if opcode == OP_HEADER:
            try:
                header = read_record(Header, payload)
            except ValueError as error:
                raise RecordingError(f'{path}: the MCAP header record is unreadable ({error})') from None
            if header.profile != 'ros2':
                raise RecordingError(f'{path}: MCAP profile {header.profile[:40]!r}, not a ROS 2 recording '
                                     f"(profile 'ros2')")
        elif header is None:
            raise RecordingError(f'{path}: no MCAP header record before the data')
        elif opcode == OP_METADATA:
            record = parse_record(Metadata, payload)
            metadata[record.name] = dict(record.metadata)
        elif opcode in (OP_SCHEMA, OP_CHANNEL, OP_MESSAGE):
            take(memoryview(RECORD_HEAD.pack(opcode, len(payload)) + payload))

    def take_indexed(body, index):
        """The chunk's messages by its message index, in one go per topic (no walk record by record);
        False when the index cannot be used (:func:`_indexed_messages`)."""
        found = _indexed_messages(body, index)
        if found is None:
            return False
        u8, offsets, lengths, owners = found
        for channel_id, target in targets.items():
            mine = owners == channel_id
            if not mine.any():
                continue
            starts, sizes = offsets[mine] + 9 + 22, lengths[mine] - 22
            if target is status_messages:
                status_messages.extend(bytes(body[a:a + n]) for a, n in zip(starts.tolist(), sizes.tolist()))
            elif (sizes == sizes[0]).all():
                # rows of a no-copy window view: one copy of each message, no index array per byte (as_strided
                # itself: sliding_window_view checks its arguments for ~30 us a call, some 2,000 calls a file)
                size = int(sizes[0])
                windows = np.lib.stride_tricks.as_strided(u8, shape=(len(u8) - size + 1, size),
                                                          strides=(u8.strides[0], u8.strides[0]), writeable=False)
                target.take_block(windows[starts])
            else:
                target.pending.extend(body[a:a + n] for a, n in zip(starts.tolist(), sizes.tolist()))
                target.flush()
        return True

    def on_chunk(body, _start, _end, offset, index):
        if not take_indexed(body, index):
            take(body)
        read_up_to.append((offset, state.columns.n))

    try:
        integrity, _summary = walk(path, on_chunk, on_record, on_summary=on_summary, message_index=True)
    except (struct.error, IndexError, UnicodeDecodeError, OverflowError) as error:
        raise RecordingError(f'{path}: malformed record or message ({type(error).__name__}: {error})') from None

    if header is None:
        raise RecordingError(f'{path}: no MCAP header record (the file is cut before it)')
    topics_found = sorted({c.topic for c in channels.values()})
    if not any(c.topic == topics.PLANT_STATE for c in channels.values()):
        raise RecordingError(f'{path}: no {topics.PLANT_STATE} channel: not a DCT recording '
                             f'(topics: {", ".join(topics_found) or "none"})')
    stamps, data = state.columns.finish()
    offsets = [offset for offset, _n in read_up_to]
    gaps = []                                           # (region, the plant states read before it)
    for region in integrity.damaged:
        before = bisect.bisect_left(offsets, region.offset)
        gaps.append((region, read_up_to[before - 1][1] if before else 0))
    for region, k in gaps:                              # the simulated time between the states around a gap
        region.sim_start_s = float(stamps[k - 1] * 1e-9) if 0 < k <= len(stamps) else None
        region.sim_end_s = float(stamps[k] * 1e-9) if k < len(stamps) else None
    if not integrity.ok:
        message = '\n'.join(integrity.lines()) + (f'\n  read {len(stamps)} plant states'
                                                  + (f', up to t = {stamps[-1] * 1e-9:.3f} s' if len(stamps) else ''))
        recording_warnings.append(message)
        warnings.warn(message, TruncatedRecordingWarning if integrity.truncated else DamagedRecordingWarning,
                      stacklevel=2)
    if len(stamps) == 0:
        raise RecordingError(f'{path}: no {topics.PLANT_STATE} message' +
                             ('' if integrity.ok else f' in an intact chunk ({integrity.summary()})'))

    def on_state(batcher, names):
        s, d = batcher.columns.finish()
        out = {name: np.full(len(stamps), np.nan) for name in names}
        if len(s):
            index = np.searchsorted(stamps, s)
            ok = (index < len(stamps)) & (stamps[np.minimum(index, len(stamps) - 1)] == s)
            for j, name in enumerate(names):
                out[name][index[ok]] = d[ok, j]
        return out

    held = {key: ([], []) for key in STATUS_KEYS_HELD}     # key -> (step indices, values) in time order
    shift_records, launch_records = [], []
    try:
        only = {rows.TCU_STATUS_NAME: STATUS_KEYS_HELD}
        decoded = sorted((decode_diagnostic_array(d, only) for d in status_messages), key=lambda x: x[0])
    except (struct.error, IndexError) as error:
        raise RecordingError(f'{path}: malformed {topics.TCU_STATUS} message ({error})') from error
    for stamp, statuses in decoded:
        for _level, name, _message, _hw, values in statuses:
            if name == rows.TCU_STATUS_NAME:
                k = int(np.searchsorted(stamps, stamp))
                for key in STATUS_KEYS_HELD:
                    try:
                        value = float(values[key])
                    except (KeyError, ValueError):
                        continue
                    held[key][0].append(k)
                    held[key][1].append(value)
            elif name == rows.TCU_SHIFT_STATUS:
                shift_records.append((stamp * 1e-9, values))
            elif name == rows.TCU_LAUNCH_STATUS:
                try:
                    launch_records.append((stamp * 1e-9, launch_record(values)))
                except ValueError as error:
                    message = f'{path}: {name!r} status at t = {stamp * 1e-9:.3f} s skipped: {error}'
                    recording_warnings.append(message)
                    warnings.warn(message, MalformedStatusWarning, stacklevel=2)
    gap_steps = [k for _region, k in gaps]
    status = {key: _hold_with_gaps(len(stamps), *held[key], gap_steps) for key in STATUS_KEYS_HELD}

    return Recording(
        path=path, t_s=stamps * 1e-9, stamp_ns=stamps,
        state={name: data[:, j] for j, name in enumerate(STATE_COLUMNS)},
        command=on_state(command, COMMAND_COLUMNS), pedals=on_state(pedals, PEDAL_COLUMNS), status=status,
        shift_records=shift_records, launch_records=launch_records, metadata=metadata,
        message_counts={topics.PLANT_STATE: state.count, topics.TCU_COMMAND: command.count,
                        topics.PEDALS: pedals.count, topics.TCU_STATUS: len(status_messages)},
        warnings=recording_warnings, truncated=integrity.truncated, chunks=integrity.chunks_read,
        integrity=integrity)
