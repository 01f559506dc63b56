"""Reading a few fields straight from serialized CDR bytes (raw subscriptions), without deserializing.

Plain Python, no rclpy. Used where a node needs only the stamp of a message, or two numbers of the
40-row plant state, on the lockstep's hot path: deserializing a full ``sensor_msgs/JointState`` costs
about 20 us in rclpy, these reads well under 2 us.

CDR (XCDR1, as ROS 2 uses it): a 4-byte encapsulation header (``00 01`` little endian, ``00 00`` big
endian, two option bytes), then the fields, each aligned to its own size relative to the end of that
header; strings are a uint32 length including the terminating NUL, then the bytes; sequences a uint32
count, then the elements.
"""

from __future__ import annotations

import struct

NS_PER_S = 1_000_000_000
_HEADER = 4
_LE_STAMP = struct.Struct('<iI')
_BE_STAMP = struct.Struct('>iI')


def is_little_endian(data) -> bool:
    if len(data) < _HEADER or data[0] != 0 or data[1] not in (0, 1):
        raise ValueError(f'not CDR data: encapsulation header {bytes(data[:4])!r}')
    return data[1] == 1


def stamp_ns(data) -> int:
    """Stamp (integer ns) of a message whose first field is a ``builtin_interfaces/Time`` (a
    ``std_msgs/Header`` or ``rosgraph_msgs/Clock``)."""
    sec, nanosec = (_LE_STAMP if is_little_endian(data) else _BE_STAMP).unpack_from(data, _HEADER)
    return sec * NS_PER_S + nanosec


def _align(offset: int, size: int) -> int:
    relative = offset - _HEADER
    return offset + (-relative) % size


class JointStateFields:
    """Reads chosen ``(row name, slot)`` values of a raw ``sensor_msgs/JointState``; slot 0 position,
    1 velocity, 2 effort.

    The byte layout is worked out from the first message and kept while the header's frame id, the row
    names and the array lengths stay the same (a plant sends the same names every step), so a call is a
    bytes comparison and one unpack per value. ``KeyError`` for a row the message does not have.
    """

    def __init__(self, fields):
        self.fields = tuple(fields)
        self._length = None
        self._prefix = b''
        self._counts_at = ()
        self._counts = ()
        self._offsets = ()
        self._format = None

    def __call__(self, data) -> tuple:
        if not self._cached(data):
            self._learn(data)
        unpack = self._format.unpack_from
        return tuple(unpack(data, offset)[0] for offset in self._offsets)

    def _cached(self, data) -> bool:
        if len(data) != self._length or data[8 + _HEADER:8 + _HEADER + len(self._prefix)] != self._prefix:
            return False
        count = self._count.unpack_from
        return all(count(data, at)[0] == n for at, n in zip(self._counts_at, self._counts))

    def _learn(self, data) -> None:
        order = '<' if is_little_endian(data) else '>'
        u32 = struct.Struct(order + 'I')
        self._count = u32
        at = _HEADER + 8                                   # after the stamp
        (length,) = u32.unpack_from(data, at)              # header.frame_id
        at += 4 + length
        at = _align(at, 4)
        (n_names,) = u32.unpack_from(data, at)
        at += 4
        names = []
        for _ in range(n_names):
            at = _align(at, 4)
            (length,) = u32.unpack_from(data, at)
            names.append(bytes(data[at + 4:at + 4 + length - 1]).decode())
            at += 4 + length
        prefix_end = at
        starts, counts_at, counts = [], [], []
        for _slot in range(3):
            at = _align(at, 4)
            (count,) = u32.unpack_from(data, at)
            counts_at.append(at)
            counts.append(count)
            at += 4
            if count:
                at = _align(at, 8)
            starts.append(at)
            at += 8 * count
        index = {name: i for i, name in enumerate(names)}
        offsets = []
        for row, slot in self.fields:
            i = index[row]
            if i >= counts[slot]:
                raise KeyError(f'row {row!r}: slot {slot} has only {counts[slot]} values')
            offsets.append(starts[slot] + 8 * i)
        self._length = len(data)
        self._prefix = bytes(data[8 + _HEADER:prefix_end])
        self._counts_at, self._counts = tuple(counts_at), tuple(counts)
        self._offsets = tuple(offsets)
        self._format = struct.Struct(order + 'd')
