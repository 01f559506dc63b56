"""MCAP recording as rosbag2 writes it, from a writer thread: the file side of the recorder.

Plain Python (the ``mcap`` writer), no rclpy; the node that subscribes is
:mod:`dct_scenarios.recorder_node`.

The file follows the MCAP ``ros2`` profile:

* header profile ``ros2``;
* one schema per message type, encoding ``ros2msg``, named ``pkg/msg/Type``, whose data is the full
  concatenated definition (:mod:`dct_scenarios.message_definitions`);
* one channel per topic, message encoding ``cdr``, metadata ``offered_qos_profiles`` (a rosbag2-style
  YAML list, :func:`offered_qos_profiles_yaml`) and ``topic_type_hash``;
* messages: the CDR bytes exactly as given (as received by a raw subscription), log time = the
  receive time given by the caller (nanoseconds, strictly increasing in receive order), publish time
  = the stamp in the message when the type starts with a header or a time (simulated time here),
  else the log time; sequence = 1, 2, ... per channel;
* chunked (``chunk_size`` bytes of records, and at the latest every ``flush_period_s`` of wall time),
  compressed (zstd by default, or lz4), with message indexes, statistics, summary and CRCs of every
  chunk, of the data section and of the summary.

Threads. :meth:`McapRecorder.write` only appends ``(channel, bytes, log time)`` to a deque (thread
safe, no lock, no wake-up): the caller -- a subscription callback inside the lockstep -- never waits
for the file. A writer thread drains the deque every few milliseconds and does the MCAP work;
compression and the file writes release the GIL and run on the second core.

Crash safety. The file is written in place, unbuffered: every finished chunk is in the operating
system's hands as soon as it is written, so after a SIGKILL every chunk written before stays readable
by a sequential reader (at most ``flush_period_s`` of wall time is lost). :meth:`close` (also on SIGINT
through the node or the runner) writes the last chunk, the summary and the footer.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from mcap.writer import CompressionType, Writer

from . import message_definitions as defs
from dct_msgs_py.cdr import stamp_ns

COMPRESSIONS = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4, 'none': CompressionType.NONE}
DEFAULT_CHUNK_SIZE = 1024 * 1024
DEFAULT_FLUSH_PERIOD_S = 1.0
POLL_S = 0.005
_CONTROL = 0                     # channel id 0 in the queue: a callable to run in the writer thread


def _library() -> str:
    try:
        ours = version('dct_scenarios')
    except PackageNotFoundError:
        ours = 'source'
    try:
        theirs = version('mcap')
    except PackageNotFoundError:
        theirs = '?'
    return f'dct_scenarios recorder {ours} (mcap-python {theirs})'


class RecorderError(RuntimeError):
    """The recording cannot be written (the message names the file and the cause)."""


class _UnbufferedFile:
    """The output stream: every write goes to the operating system at once (no user-space buffer)."""

    def __init__(self, path: Path):
        self._file = open(path, 'wb', buffering=0)   # noqa: SIM115 -- closed by McapRecorder.close

    def write(self, data) -> int:
        view = memoryview(data)
        total = len(view)
        while view:
            written = self._file.write(view)
            view = view[written:]
        return total

    def tell(self) -> int:
        return self._file.tell()

    def flush(self) -> None:
        pass

    def close(self) -> None:
        self._file.close()


def _qos_duration(duration) -> dict:
    sec, nsec = divmod(int(duration.nanoseconds), 1_000_000_000)
    return {'sec': sec, 'nsec': nsec}


def _policy(value) -> str:
    return value.name.lower() if hasattr(value, 'name') else str(value)


def offered_qos_profiles_yaml(profiles) -> str:
    """rosbag2's ``offered_qos_profiles`` (metadata version 9: policies as lower-case names) of QoS
    profiles such as ``rclpy.qos.QoSProfile`` (anything with the same attributes)."""
    if not profiles:
        return '[]'
    lines = []
    for p in profiles:
        entries = [('history', _policy(p.history)), ('depth', int(p.depth)),
                   ('reliability', _policy(p.reliability)), ('durability', _policy(p.durability)),
                   ('deadline', _qos_duration(p.deadline)), ('lifespan', _qos_duration(p.lifespan)),
                   ('liveliness', _policy(p.liveliness)),
                   ('liveliness_lease_duration', _qos_duration(p.liveliness_lease_duration)),
                   ('avoid_ros_namespace_conventions', 'true' if p.avoid_ros_namespace_conventions else 'false')]
        for i, (key, value) in enumerate(entries):
            lead = '- ' if i == 0 else '  '
            if isinstance(value, dict):
                lines.append(f'{lead}{key}:')
                lines.extend(f'    {k}: {v}' for k, v in value.items())
            else:
                lines.append(f'{lead}{key}: {value}')
    return '\n'.join(lines) + '\n'


class McapRecorder:
    """One MCAP file being written. ``add_channel`` and ``write`` may be called from any thread."""

    def __init__(self, path, *, compression: str = 'zstd', chunk_size: int = DEFAULT_CHUNK_SIZE,
                 flush_period_s: float = DEFAULT_FLUSH_PERIOD_S):
        if compression not in COMPRESSIONS:
            raise RecorderError(f'compression {compression!r} is not one of {", ".join(COMPRESSIONS)}')
        if chunk_size < 1024:
            raise RecorderError(f'chunk_size {chunk_size!r} is below 1024 bytes')
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._stream = _UnbufferedFile(self.path)
        except OSError as error:
            raise RecorderError(f'{self.path}: cannot create the recording ({error.strerror})') from None
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=COMPRESSIONS[compression],
                              enable_crcs=True, enable_data_crcs=True)
        self._writer.start(profile='ros2', library=_library())
        self.compression = compression
        self.flush_period_s = flush_period_s
        self._queue = deque()
        self._lock = threading.Lock()             # channel registration (ids) only
        self._channels = {}                       # topic -> channel id
        self._schemas = {}                        # type name -> schema id (writer thread)
        self._stamped = {}                        # channel id -> bool (writer thread)
        self._sequence = {}                       # channel id -> last sequence (writer thread)
        self.counts = {}                          # topic -> messages written (writer thread)
        self._topic_of = {}
        self._closing = False
        self._closed = False
        self.error = None
        self._thread = threading.Thread(target=self._run, name=f'mcap writer {self.path.name}', daemon=True)
        self._thread.start()

    # ----------------------------------------------------------------------- caller side
    def add_channel(self, topic: str, type_name: str, offered_qos_profiles: str = '[]') -> int:
        """Register a topic (once); returns its channel id for :meth:`write`."""
        with self._lock:
            if topic in self._channels:
                return self._channels[topic]
            defs.full_definition(type_name)     # fail here, in the caller, when a definition is missing
            channel_id = len(self._channels) + 1
            self._channels[topic] = channel_id
            self._topic_of[channel_id] = topic
        self._queue.append((_CONTROL, lambda: self._register(channel_id, topic, type_name, offered_qos_profiles),
                            0))
        return channel_id

    def channel(self, topic: str):
        """The channel id of a registered topic, or None."""
        return self._channels.get(topic)

    @property
    def topics(self):
        return tuple(self._channels)

    def write(self, channel_id: int, data, log_time_ns: int) -> None:
        """Queue one message (the CDR bytes as received); returns at once."""
        self._queue.append((channel_id, data, log_time_ns))

    def add_metadata(self, name: str, data: dict) -> None:
        """Queue an MCAP metadata record (string keys and values)."""
        record = {str(k): str(v) for k, v in data.items()}
        self._queue.append((_CONTROL, lambda: self._writer.add_metadata(name, record), 0))

    def close(self) -> None:
        """Write what is queued, the summary and the footer; close the file. Idempotent."""
        if self._closed:
            return
        self._closing = True
        self._thread.join()
        self._closed = True
        if self.error is not None:
            raise RecorderError(f'{self.path}: recording failed ({self.error})') from self.error

    @property
    def closed(self) -> bool:
        return self._closed

    # ----------------------------------------------------------------------- writer thread
    def _register(self, channel_id, topic, type_name, offered_qos_profiles):
        writer = self._writer
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            schema_id = writer.register_schema(type_name, 'ros2msg', defs.full_definition(type_name).encode())
            self._schemas[type_name] = schema_id
        metadata = {'offered_qos_profiles': offered_qos_profiles}
        type_hash = defs.type_hash(type_name)
        if type_hash:
            metadata['topic_type_hash'] = type_hash
        registered = writer.register_channel(topic, 'cdr', schema_id, metadata)
        if registered != channel_id:
            raise RecorderError(f'channel {topic}: id {registered} from the writer, {channel_id} expected')
        self._stamped[channel_id] = defs.starts_with_stamp(type_name)
        self._sequence[channel_id] = 0
        self.counts[topic] = 0

    def _drain(self) -> int:
        queue, add = self._queue, self._writer.add_message
        stamped, sequence, counts, topic_of = self._stamped, self._sequence, self.counts, self._topic_of
        done = 0
        while queue:
            channel_id, data, log_time = queue.popleft()
            if channel_id == _CONTROL:
                data()
                continue
            number = sequence[channel_id] + 1
            sequence[channel_id] = number
            publish_time = stamp_ns(data) if stamped[channel_id] else log_time
            add(channel_id, log_time, data, publish_time, number)
            counts[topic_of[channel_id]] = number
            done += 1
        return done

    def _run(self):
        last_flush = time.monotonic()
        pending = 0
        try:
            while True:
                closing = self._closing           # read before draining: nothing queued before close is missed
                written = self._drain()
                pending += written
                now = time.monotonic()
                if pending and now - last_flush >= self.flush_period_s:
                    self._writer.flush()          # ends the chunk: on disk within flush_period_s
                    pending, last_flush = 0, now
                if closing:
                    break
                if not written:
                    time.sleep(POLL_S)
            self._writer.finish()
        except BaseException as error:            # noqa: BLE001 -- reported by close()
            self.error = error
            while not self._closing:              # keep the queue from growing until close()
                self._queue.clear()
                time.sleep(POLL_S)
        finally:
            try:
                self._stream.close()
            except OSError:
                pass
            self._queue.clear()


def default_output(scenario_name: str, directory='runs') -> Path:
    """``runs/<scenario>.mcap``."""
    return Path(directory) / f'{scenario_name}.mcap'


__all__ = ['McapRecorder', 'RecorderError', 'offered_qos_profiles_yaml', 'COMPRESSIONS', 'default_output']
