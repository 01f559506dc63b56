# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Serialized messages sent as RTPS ``DATA`` submessages over UDP, many to a datagram, in the name of a
writer of this process that discovery has matched to the readers: the flood's way of sending more
messages a second than rclpy's ``publish()`` can on this machine.

Why: through rclpy and Fast DDS, one published message costs its publisher 15 us of CPU with one
matched reader and 29 us with three (``python -m dct_scenarios.bench.publish_cost``), so 20,000 messages
a second on each of the three lockstep topics would take about 1.5 CPU-seconds a second from the
flood alone, more than a 2-core machine has beside the loop. Here one datagram carries up to
:data:`DATAGRAM_BYTES` of messages to every matched reader of a participant at once, which costs the
sender about a microsecond per message.

What the receiving side does with them is what it does with any writer's message: Fast DDS's UDP
transport and reader (its QoS, its history), rmw, rclpy's take and the node's callback. Each message is
one ``DATA`` submessage (OMG DDSI-RTPS 2.3, section 9.4.5.3) addressed to ``ENTITYID_UNKNOWN``, which a
participant delivers to each of its readers matched with the writer; an ``INFO_DST`` submessage (9.4.5.7)
names the participant, so the other participants listening on the same ports ignore the datagram. A
final ``HEARTBEAT`` (9.4.5.6) announces the datagram's own sequence numbers as all the writer has: a
reliable reader that missed an earlier datagram (a full socket buffer) counts those as lost instead of
holding back everything after the gap.

A payload whose length is not a multiple of 4 arrives with the zero bytes that align its submessage
(section 9.4.1; Fast DDS hands them on as part of the message): of the flood's messages, only the
truncated ones and the noise.

The writer itself (an rclpy publisher of the right type and QoS, created by the caller) must never
publish: its sequence numbers are this module's. Linux only for finding the ports (``/proc/net/udp``);
elsewhere every port a participant of the domain may use is tried.
"""

from __future__ import annotations

import os
import socket
import struct
from pathlib import Path

# OMG DDSI-RTPS 2.3, section 9.6.1.1: the well-known port of a participant's default unicast locator
# is PB + DG * domain + d3 + PG * participantId.
PORT_BASE, DOMAIN_GAIN, PARTICIPANT_GAIN, USER_UNICAST_OFFSET = 7400, 250, 2, 11
MAX_PARTICIPANTS = 120          # Fast DDS tries participant ids upwards from 0; far more than a machine runs

DATAGRAM_BYTES = 16_384         # small enough for a loopback socket buffer to hold a burst of several
PROTOCOL_VERSION = (2, 3)
VENDOR_UNKNOWN = (0, 0)         # section 9.3.1.5: this is not a DDS implementation
ENTITYID_UNKNOWN = b'\x00\x00\x00\x00'
INFO_DST, HEARTBEAT, DATA = 0x0E, 0x07, 0x15
FLAG_LITTLE_ENDIAN, FLAG_FINAL, FLAG_DATA = 0x01, 0x02, 0x04

_SUBMESSAGE = struct.Struct('<BBH')
_DATA_FIELDS = struct.Struct('<HH4s4siI')               # extraFlags, octetsToInlineQos, readerId, writerId, SN
_HEARTBEAT_FIELDS = struct.Struct('<4s4siIiIi')         # readerId, writerId, first SN, last SN, count
_INLINE_QOS_OFFSET = 16                                  # from after octetsToInlineQos to the payload


def participant_ports(domain_id: int) -> list[int]:
    """The default-unicast ports of the domain's participants in other processes of this machine: those
    bound on UDP by a socket this process does not hold (``/proc/net/udp``; sending to its own ports would
    only make this process's participant read and drop every datagram), or every candidate port when that
    cannot be read."""
    first = PORT_BASE + DOMAIN_GAIN * domain_id + USER_UNICAST_OFFSET
    candidates = [first + PARTICIPANT_GAIN * k for k in range(MAX_PARTICIPANTS)]
    try:
        lines = Path('/proc/net/udp').read_text().splitlines()[1:]
        descriptors = os.listdir('/proc/self/fd')
    except OSError:
        return candidates
    own = set()
    for descriptor in descriptors:
        try:
            own.add(os.readlink(f'/proc/self/fd/{descriptor}'))
        except OSError:              # the descriptor listdir itself used, closed since
            pass
    bound = set()
    for fields in (line.split() for line in lines):
        # fields: slot, local address:port (hex), remote, state, queues, timer, retransmits, uid, timeout, inode
        if len(fields) > 9 and f'socket:[{fields[9]}]' not in own:
            bound.add(int(fields[1].rsplit(':', 1)[1], 16))
    return [port for port in candidates if port in bound]


def writer_gid(node, topic: str) -> bytes:
    """The GUID (16 bytes) of ``node``'s publisher of ``topic``, from its graph."""
    gids = [bytes(info.endpoint_gid) for info in node.get_publishers_info_by_topic(topic)
            if info.node_name == node.get_name() and info.node_namespace == node.get_namespace()]
    if len(gids) != 1:
        raise ValueError(f'{topic}: {len(gids)} publishers of node {node.get_name()!r} in its graph, not 1')
    return gids[0]


def reader_participants(node, topic: str, own_gid: bytes) -> set[bytes]:
    """The GUID prefixes of the participants, other than that of ``own_gid``, with a reader of ``topic``
    in ``node``'s graph (by the endpoints' GUIDs: their node names may not have been discovered yet)."""
    return {bytes(info.endpoint_gid)[:12] for info in node.get_subscriptions_info_by_topic(topic)} - {own_gid[:12]}


def _sequence(sn: int) -> tuple[int, int]:
    return sn >> 32, sn & 0xFFFFFFFF


class RtpsInjector:
    """Send serialized messages (CDR with their encapsulation header, as rclpy's raw take gives them) as
    the writer ``writer_gid`` (16 bytes: GUID prefix and entity id) to every reader of the participants
    ``destinations`` (GUID prefixes) matched with it, over UDP to ``ports`` on 127.0.0.1."""

    def __init__(self, writer_gid: bytes, destinations, ports, datagram_bytes: int = DATAGRAM_BYTES):
        if len(writer_gid) != 16:
            raise ValueError(f'writer_gid: {len(writer_gid)} bytes, not 16')
        self.writer_id = writer_gid[12:]
        self.header = b'RTPS' + bytes(PROTOCOL_VERSION) + bytes(VENDOR_UNKNOWN) + writer_gid[:12]
        self.destinations = [_SUBMESSAGE.pack(INFO_DST, FLAG_LITTLE_ENDIAN, 12) + bytes(prefix)
                             for prefix in destinations]
        self.ports = list(ports)
        self.datagram_bytes = datagram_bytes
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sequence_number = 0
        self.heartbeat_count = 0
        self.datagrams = 0

    def _data(self, payload: bytes) -> bytes:
        self.sequence_number += 1
        padding = -len(payload) % 4        # submessages start on 4-byte boundaries (section 9.4.1)
        fields = _DATA_FIELDS.pack(0, _INLINE_QOS_OFFSET, ENTITYID_UNKNOWN, self.writer_id,
                                   *_sequence(self.sequence_number))
        length = len(fields) + len(payload) + padding
        return b''.join((_SUBMESSAGE.pack(DATA, FLAG_LITTLE_ENDIAN | FLAG_DATA, length), fields, payload,
                         b'\x00' * padding))

    def _heartbeat(self, first: int, last: int) -> bytes:
        self.heartbeat_count += 1
        fields = _HEARTBEAT_FIELDS.pack(ENTITYID_UNKNOWN, self.writer_id, *_sequence(first), *_sequence(last),
                                        self.heartbeat_count)
        return _SUBMESSAGE.pack(HEARTBEAT, FLAG_LITTLE_ENDIAN | FLAG_FINAL, len(fields)) + fields

    def send(self, payloads) -> None:
        """Send ``payloads`` in order, in as few datagrams as :attr:`datagram_bytes` allows."""
        batch, size = [], 0
        for payload in payloads:
            submessage = self._data(payload)
            if batch and size + len(submessage) > self.datagram_bytes:
                self._flush(batch, self.sequence_number - 1)
                batch, size = [], 0
            batch.append(submessage)
            size += len(submessage)
        if batch:
            self._flush(batch, self.sequence_number)

    def _flush(self, batch, last: int) -> None:
        body = b''.join(batch) + self._heartbeat(last - len(batch) + 1, last)
        for destination in self.destinations:
            datagram = self.header + destination + body
            for port in self.ports:
                self.socket.sendto(datagram, ('127.0.0.1', port))
        self.datagrams += 1

    def close(self) -> None:
        self.socket.close()
