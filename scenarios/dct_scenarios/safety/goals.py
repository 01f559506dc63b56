# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Safety goals computed from a fault run's recording; the thresholds are in ``goals.yaml``.

:func:`read_run` reads what the goals need: the plant's signals (``analysis`` reader), the TCU's fault
codes, limp-home mode and drive state over time (its ``/dct/tcu/status``), and the fault windows of
``/dct/faults``. :func:`evaluate` computes every goal -- value, limit, pass -- and the detection of the
expected fault code:

=========================  ==========================================================================
goal                       value (limit)
=========================  ==========================================================================
clutch_tie_up              longest interval both clutches carry torque, s (max_duration_s) and the
                           friction energy of both inside it, J (max_energy_j)
unintended_deceleration    largest powertrain deceleration, g: -tractive force / (m g), window mean
unintended_acceleration    largest powertrain acceleration with the accelerator released, g
engine_overspeed           highest engine speed, rad/s (fuel cut + margin)
engine_stall               1 if the engine stalled while the car moved, else 0 (0; ``stall_unavoidable``
                           faults: not counted)
gear_overspeed             highest input-shaft speed of a clutch carrying torque, rad/s (as overspeed)
detection                  time from the fault's start to the expected code, s (the table's time)
limp_home_drive_away       highest speed after a one-half limp-home began, km/h (speed_kmh), when the
                           driver asked for drive afterwards
=========================  ==========================================================================

A goal that does not apply to a run (no code expected, no limp-home) has value ``None`` and passes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from dct_msgs_py import rows, topics

GOALS_FILE = Path(__file__).with_name('goals.yaml')
G = 9.80665
KMH_PER_MPS = 3.6


class GoalsError(ValueError):
    """A goals file that cannot be used (names the file, field and value)."""


_GOAL_FIELDS = {
    'clutch_tie_up': ('torque_nm', 'max_duration_s', 'max_energy_j'),
    'unintended_deceleration': ('max_g', 'window_s'),
    'unintended_acceleration': ('released_throttle', 'max_g', 'window_s'),
    'engine_overspeed': ('margin_radps',),
    'engine_stall': ('moving_speed_mps',),
    'gear_overspeed': ('torque_nm',),
    'detection': ('default_within_s',),
    'limp_home_drive_away': ('speed_kmh', 'throttle', 'demand_s'),
}


def load_goals(path=None) -> dict:
    """The thresholds of ``path`` (default ``goals.yaml``): every goal and field, numbers >= 0."""
    path = Path(path) if path is not None else GOALS_FILE
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise GoalsError(f'{path}: cannot read ({error})') from None
    if not isinstance(document, dict):
        raise GoalsError(f'{path}: expected a mapping of goals, got {document!r}')
    goals = {}
    for goal, names in _GOAL_FIELDS.items():
        section = document.get(goal)
        if not isinstance(section, dict):
            raise GoalsError(f'{path}: {goal}: missing or not a mapping')
        for name in names:
            value = section.get(name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
                raise GoalsError(f'{path}: {goal}.{name}: value {value!r} is not a number >= 0')
        unknown = sorted(set(section) - set(names))
        if unknown:
            raise GoalsError(f'{path}: {goal}.{unknown[0]}: unknown field (allowed: {", ".join(names)})')
        goals[goal] = {name: float(section[name]) for name in names}
    unknown = sorted(set(document) - set(_GOAL_FIELDS))
    if unknown:
        raise GoalsError(f'{path}: {unknown[0]}: unknown goal (allowed: {", ".join(_GOAL_FIELDS)})')
    return goals


@dataclass
class FaultRun:
    """What the goals read from one recording."""

    recording: object                                # analysis Recording
    tcu: list = field(default_factory=list)          # [(t_s, {key: value})] of the 'dct_tcu' status, in time order
    windows: dict = field(default_factory=dict)      # fault name -> {'kind', 'layer', 'target', 'since_s', 'until_s', 'active_s': [t]}


def read_run(path) -> FaultRun:
    from mcap.reader import make_reader

    from ..recording.reader import decode_diagnostic_array, read_recording

    recording = read_recording(path)
    tcu, windows = [], {}
    with open(path, 'rb') as stream:
        for _schema, channel, message in make_reader(stream).iter_messages(topics=[topics.TCU_STATUS, topics.FAULTS]):
            stamp, statuses = decode_diagnostic_array(message.data)
            t = stamp * 1e-9
            for _level, name, _text, _hw, values in statuses:
                if channel.topic == topics.TCU_STATUS and name == rows.TCU_STATUS_NAME:
                    tcu.append((t, values))
                elif channel.topic == topics.FAULTS and name.startswith(rows.FAULT_STATUS_PREFIX):
                    fault = name[len(rows.FAULT_STATUS_PREFIX):]
                    entry = windows.setdefault(fault, {'kind': values.get('kind'), 'layer': values.get('layer'),
                                                       'target': values.get('target'), 'active_s': []})
                    for key in ('since_s', 'until_s'):
                        entry[key] = None if values.get(key, 'none') == 'none' else float(values[key])
                    if values.get('active') == 'true':
                        entry['active_s'].append(t)
    tcu.sort(key=lambda item: item[0])
    return FaultRun(recording, tcu, windows)


def _mean(values: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or len(values) < n:
        return values
    kernel = np.ones(n) / n
    return np.convolve(values, kernel, mode='valid')


def _intervals(mask: np.ndarray):
    """(start index, end index exclusive) of each run of True."""
    padded = np.concatenate(([False], mask, [False])).astype(np.int8)
    changes = np.flatnonzero(np.diff(padded))
    return list(zip(changes[0::2], changes[1::2]))


def _goal(value, limit, ok, unit='', kind='max'):
    return {'value': None if value is None else float(value), 'limit': float(limit), 'unit': unit,
            'kind': kind, 'pass': bool(ok)}


def fault_start(run: FaultRun, fault: str | None = None) -> float | None:
    """When the (first, or the named) fault first became active, None if never."""
    times = [min(w['active_s']) for name, w in run.windows.items() if w['active_s'] and (fault is None or name == fault)]
    return min(times) if times else None


def tcu_faults(run: FaultRun) -> list[tuple[float, str]]:
    """(time, fault name) of each TCU fault code as it was first reported."""
    seen, out = set(), []
    for t, values in run.tcu:
        for name in (values.get('faults') or 'none').split():
            if name != 'none' and name not in seen:
                seen.add(name)
                out.append((t, name))
    return out


def limp_home_entry(run: FaultRun) -> tuple[float | None, str]:
    """When the TCU first went into limp-home, and the mode ('none' if never)."""
    for t, values in run.tcu:
        mode = values.get('limp_home', 'none')
        if mode not in ('none', ''):
            return t, mode
    return None, 'none'


def detection_goal(detected, code, start_s, within_s, first_effect_s=None) -> dict:
    """The detection goal: the TCU reported ``code`` within ``within_s`` of the fault's first effect
    (``first_effect_s``, :func:`first_departure`; the fault's start when it is not known). ``detected``:
    (time, fault name) as :func:`tcu_faults` gives them. No expected code or no fault: passed, no value."""
    if not code or start_s is None:
        return _goal(None, within_s, True, 's')
    since = start_s if first_effect_s is None else max(start_s, first_effect_s)
    hits = [ft for ft, name in detected if name == code and ft >= start_s - 1e-9]
    detection = hits[0] - since if hits else None
    return _goal(detection, within_s, detection is not None and detection <= within_s + 1e-9, 's')


# What the TCU received, what it sent, what the plant received and did: a fault run's topic and the topic
# of the same thing in the fault-free run (there the TCU reads the plant's and the driver's topics directly).
DEPARTURE_TOPICS = ((topics.FAULT_TCU_STATE, topics.PLANT_STATE), (topics.FAULT_TCU_PEDALS, topics.PEDALS),
                    (topics.FAULT_TCU_COMMAND, topics.TCU_COMMAND), (topics.TCU_COMMAND, topics.TCU_COMMAND),
                    (topics.PLANT_STATE, topics.PLANT_STATE))


# A value that moved by less than this (SI units: 1 mrad/s, 1 mPa, 1 mN m ..., plus a relative 1e-9) has
# not departed: far below any sensor's resolution, far above what separates a sensor stuck at standstill
# from the truth until the car moves (the rounding of a shaft at rest, 1e-15 rad/s, or its creep against a
# clutch at kiss pressure, 1e-6 rad/s), which no check could see.
DEPARTURE_TOLERANCE = 1e-3


def _first_message_per_stamp(path, wanted) -> dict:
    """{topic: {header stamp ns: the first message's bytes}} of the topics ``wanted`` (CRC-checked read)."""
    from mcap.reader import make_reader

    from dct_msgs_py import cdr

    out = {topic: {} for topic in wanted}
    with open(path, 'rb') as stream:
        for _schema, channel, message in make_reader(stream, validate_crcs=True).iter_messages(
                topics=list(wanted), log_time_order=False):
            out[channel.topic].setdefault(cdr.stamp_ns(message.data), message.data)
    return out


def _values(data, type_name):
    from dct_msgs_py import conversions as conv

    message = conv.deserialize(data, type_name)
    if type_name == 'sensor_msgs/msg/Joy':
        return (), (tuple(message.axes), tuple(float(b) for b in message.buttons))
    return tuple(message.name), (tuple(message.position), tuple(message.velocity), tuple(message.effort))


def _departs(mine, theirs, type_name) -> bool:
    """Two messages of one stamp differ by more than :data:`DEPARTURE_TOLERANCE` (or one is missing)."""
    if mine == theirs:
        return False
    if mine is None or theirs is None:
        return True
    names_a, slots_a = _values(mine, type_name)
    names_b, slots_b = _values(theirs, type_name)
    if names_a != names_b or [len(x) for x in slots_a] != [len(x) for x in slots_b]:
        return True
    a = np.array([v for slot in slots_a for v in slot], dtype=float)
    b = np.array([v for slot in slots_b for v in slot], dtype=float)
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    if (nan_a != nan_b).any():
        return True
    ok = ~nan_a
    return bool((np.abs(a[ok] - b[ok]) > DEPARTURE_TOLERANCE + 1e-9 * np.abs(b[ok])).any())


def first_departure(path, baseline_path, since_s: float) -> float | None:
    """The fault's first effect: the first step, at or after ``since_s`` (its start), at which the fault run
    ``path`` departs from the fault-free run of its manoeuvre ``baseline_path`` -- a message the TCU
    received or sent, or the plant received or published, with a value that differs from that run's of the
    same stamp (beyond :data:`DEPARTURE_TOLERANCE`), or missing from one of them. None when the run never
    departs. Both runs are deterministic, so until then the fault has changed nothing that anyone could
    see: a sensor stuck at the value it has anyway, a clutch actuator that is not used (a latent fault,
    dormant until activated, in the dependability sense)."""
    faulted = _first_message_per_stamp(path, {fault_topic for fault_topic, _same in DEPARTURE_TOPICS})
    healthy = _first_message_per_stamp(baseline_path, {same for _fault_topic, same in DEPARTURE_TOPICS})
    since_ns = round(since_s * 1e9)
    first = None
    for fault_topic, same in DEPARTURE_TOPICS:
        mine, theirs = faulted[fault_topic], healthy[same]
        if not mine:                      # a topic the fault run does not have: nothing to compare
            continue
        type_name = topics.type_name(fault_topic)
        for stamp in sorted(set(mine) | set(theirs)):
            if stamp < since_ns - 1:
                continue
            if first is not None and stamp >= first:
                break
            if _departs(mine.get(stamp), theirs.get(stamp), type_name):
                first = stamp
                break
    return None if first is None else first * 1e-9


def evaluate(run: FaultRun, goals: dict, plant_parameters, expect: dict | None = None) -> dict:
    """Every goal on one run (see the module table). ``expect``: the reaction table's row of the fault
    (``fault_code``, ``detect_within_s``, ``stall_unavoidable``), None for a run without one."""
    expect = expect or {}
    rec = run.recording
    t = rec.t_s
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.01
    mass_g = plant_parameters.vehicle.mass_kg * G
    limiter = plant_parameters.engine.fuel_cut_speed_radps + goals['engine_overspeed']['margin_radps']
    out = {}

    g = goals['clutch_tie_up']
    t1, t2 = np.abs(rec.effort('clutch1')), np.abs(rec.effort('clutch2'))
    both = (t1 > g['torque_nm']) & (t2 > g['torque_nm'])
    loss = rec.position('energy_clutch1_loss') + rec.position('energy_clutch2_loss')
    longest, energy = 0.0, 0.0
    for a, b in _intervals(both):
        duration = (b - a) * dt
        if duration > longest:
            longest = duration
            energy = float(loss[b - 1] - loss[a - 1]) if a > 0 else float(loss[b - 1])
    out['clutch_tie_up_duration'] = _goal(longest, g['max_duration_s'], longest <= g['max_duration_s'], 's')
    out['clutch_tie_up_energy'] = _goal(energy, g['max_energy_j'], energy <= g['max_energy_j'], 'J')

    force = rec.effort('vehicle')
    g = goals['unintended_deceleration']
    decel = _mean(-force / mass_g, max(1, round(g['window_s'] / dt)))
    worst = float(max(decel.max(), 0.0)) if len(decel) else 0.0
    out['unintended_deceleration'] = _goal(worst, g['max_g'], worst <= g['max_g'], 'g')

    g = goals['unintended_acceleration']
    n = max(1, round(g['window_s'] / dt))
    accel = _mean(force / mass_g, n)
    released = _mean((rec.pedals['throttle'] <= g['released_throttle']).astype(float), n) >= 1.0 - 1e-9
    candidates = accel[released] if len(accel) == len(released) else accel[:0]
    worst = float(max(candidates.max(), 0.0)) if len(candidates) else 0.0
    out['unintended_acceleration'] = _goal(worst, g['max_g'], worst <= g['max_g'], 'g')

    engine = rec.velocity('engine')
    peak = float(engine.max())
    out['engine_overspeed'] = _goal(peak, limiter, peak <= limiter, 'rad/s')

    g = goals['engine_stall']
    moving = np.abs(rec.velocity('vehicle')) > g['moving_speed_mps']
    stalled = bool(np.any((rec.position('engine_stalled') > 0.5) & moving))
    unavoidable = bool(expect.get('stall_unavoidable'))
    out['engine_stall'] = _goal(1.0 if stalled else 0.0, 0.0, unavoidable or not stalled, '', 'flag')

    g = goals['gear_overspeed']
    carrying1 = (rec.position('clutch1') > 1.5) | (t1 > g['torque_nm'])
    carrying2 = (rec.position('clutch2') > 1.5) | (t2 > g['torque_nm'])
    shaft = np.maximum(np.where(carrying1, np.abs(rec.velocity('hollow_shaft')), 0.0),
                       np.where(carrying2, np.abs(rec.velocity('solid_shaft')), 0.0))
    peak = float(shaft.max()) if len(shaft) else 0.0
    out['gear_overspeed'] = _goal(peak, limiter, peak <= limiter, 'rad/s')

    within = expect.get('detect_within_s', goals['detection']['default_within_s'])
    out['detection'] = detection_goal(tcu_faults(run), expect.get('fault_code'), fault_start(run), within)

    g = goals['limp_home_drive_away']
    entry, mode = limp_home_entry(run)
    value, ok = None, True
    if entry is not None and mode in ('odd', 'even'):
        after = t >= entry
        demand = float(np.sum(rec.pedals['throttle'][after] >= g['throttle'])) * dt
        if demand >= g['demand_s']:
            value = float(np.max(np.abs(rec.velocity('vehicle')[after]))) * KMH_PER_MPS
            ok = value >= g['speed_kmh']
    out['limp_home_drive_away'] = _goal(value, g['speed_kmh'], ok, 'km/h', 'min')
    return out
