# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The walk makes the next chunk's body ahead on a worker thread (``integrity._ChunkBodies``): what it finds
must be exactly what a walk that makes every body where it meets the chunk finds, on whole and damaged
files, and a body made for the wrong place is never used."""

import random
import threading

import pytest

from dct_scenarios.recording import integrity
from dct_scenarios.recording.integrity import RecordingError, walk

from .reference import chunk_contents


def _walked(path):
    """(integrity as a dict, [(offset, the records' bytes)], [(opcode, payload bytes)]) of a walk, or the
    RecordingError's text."""
    chunks, records = [], []

    def on_chunk(body, _start, _end, offset):
        chunks.append((offset, bytes(body)))

    def on_record(opcode, payload):
        records.append((opcode, bytes(payload)))

    try:
        found, _summary = walk(path, on_chunk, on_record)
    except RecordingError as error:
        return str(error)
    return found.as_dict(), chunks, records


def _walked_in_turn(path, monkeypatch):
    made_ahead = integrity._ChunkBodies
    with monkeypatch.context() as patch:
        patch.setattr(integrity, '_ChunkBodies', lambda view, limit, _starts: made_ahead(view, limit, []))
        return _walked(path)


def test_a_walk_with_bodies_made_ahead_finds_exactly_what_one_without_finds(tmp_path, chunked_recording,
                                                                            monkeypatch):
    data = chunked_recording.read_bytes()
    chunks = chunk_contents(chunked_recording)
    rng = random.Random(5)
    # every chunk's opcode, length, CRC and middle, the bytes after it (its message indexes), the summary
    offsets = {chunk.offset + k for chunk in chunks for k in (0, 4, 35)}
    offsets |= {(chunk.offset + chunk.end) // 2 for chunk in chunks} | {chunk.end + 3 for chunk in chunks}
    offsets |= set(rng.sample(range(len(data)), 40)) | {len(data) - k for k in (9, 28, 36)}
    whole = _walked(chunked_recording)
    assert whole == _walked_in_turn(chunked_recording, monkeypatch)
    assert whole[0]['ok'] and len(whole[1]) == len(chunks)
    damaged_seen = 0
    for offset in sorted(o for o in offsets if 0 <= o < len(data)):
        damaged = bytearray(data)
        damaged[offset] ^= rng.randrange(1, 256)
        path = tmp_path / 'damaged.mcap'
        path.write_bytes(bytes(damaged))
        found = _walked(path)
        assert found == _walked_in_turn(path, monkeypatch), f'byte {offset} flipped'
        damaged_seen += isinstance(found, tuple) and not found[0]['ok']
    assert damaged_seen > len(chunks)                    # the damage was seen, so the comparison meant something


def test_a_body_made_ahead_for_another_chunk_is_not_used(chunked_recording):
    data = chunked_recording.read_bytes()
    chunks = chunk_contents(chunked_recording)
    layouts = [integrity._chunk_layout(data, chunk.offset, len(data)) for chunk in chunks]
    # the index's order shuffled: the chunk made ahead is mostly not the one the walk meets next
    starts = [chunk.offset for chunk in chunks]
    random.Random(3).shuffle(starts)
    bodies = integrity._ChunkBodies(data, len(data), starts)
    try:
        for chunk, layout in zip(chunks, layouts):
            assert bodies.body(chunk.offset, layout) == integrity._chunk_body(data, layout)
    finally:
        bodies.close()


def test_a_damaged_chunk_made_ahead_gives_its_reason(chunked_recording):
    data = bytearray(chunked_recording.read_bytes())
    first, second = chunk_contents(chunked_recording)[:2]
    data[(second.offset + second.end) // 2] ^= 0x5A          # in the second chunk's compressed records
    data = bytes(data)
    bodies = integrity._ChunkBodies(data, len(data), [first.offset, second.offset])
    try:
        body, reason = bodies.body(first.offset, integrity._chunk_layout(data, first.offset, len(data)))
        assert body is not None and reason is None
        body, reason = bodies.body(second.offset, integrity._chunk_layout(data, second.offset, len(data)))
    finally:
        bodies.close()
    assert body is None and ('CRC mismatch' in reason or 'decompress' in reason or 'bytes' in reason), reason


@pytest.mark.parametrize('stop_early', [False, True])
def test_the_worker_thread_is_gone_when_the_walk_ends(chunked_recording, stop_early):
    class Enough(Exception):
        pass

    def on_chunk(_body, _start, _end, _offset):
        if stop_early:
            raise Enough

    try:
        walk(chunked_recording, on_chunk, lambda _opcode, _payload: None)
    except Enough:
        pass
    assert not [t for t in threading.enumerate() if t.name.startswith('mcap-chunk')]
