# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The ``/diagnostics`` of a TCU seat -- the TCU node and the TCU FMU node report alike through it.

:class:`SeatDiagnostics` holds the seat's named statuses (``dct_tcu: state``, ``dct_tcu: pedals``,
``dct_tcu: lockstep`` ...), publishes each change at once and all of them with the seat's summary at each
heartbeat. An input problem (``dct_tcu: state``, ``dct_tcu: pedals``) is logged and goes to ERROR once
per distinct key; its repeats are counted and summed up in one log line at the next heartbeat, so a
flood of bad inputs gives one line a heartbeat, not one a message. :func:`pairing_values` are the summary's
keys of the lockstep pairing, in the same order in both seats (docs/tcu.md, "TCU node").

Shell code: it builds ``diagnostic_msgs`` messages and publishes them on the node's publisher.
"""

from __future__ import annotations

import json

from dct_msgs_py import conversions as conv
from dct_msgs_py import qos, rows, topics

OK, ERROR = 0, 2
INPUT_STATUSES = (rows.DIAG_TCU_STATE, rows.DIAG_TCU_PEDALS)


def value_text(value) -> str:
    """Key-value text: str as is; bool 'true'/'false'; int; float as repr (reads back exactly);
    None ''; list, tuple and dict as JSON."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if value is None:
        return ''
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value)
    return str(value)


class SeatDiagnostics:
    """The statuses ``names`` of ``node`` (all OK at first) and its ``/diagnostics`` publisher."""

    def __init__(self, node, names):
        from diagnostic_msgs.msg import DiagnosticArray

        self._array_type = DiagnosticArray
        self._logger = node.get_logger()
        self._publisher = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.DIAGNOSTICS_QOS)
        self.statuses = {name: conv.diagnostic_status(name, OK, 'ok', hardware_id=rows.TCU_HARDWARE_ID)
                         for name in names}
        self._error_key = dict.fromkeys(INPUT_STATUSES)
        self._suppressed = dict.fromkeys(INPUT_STATUSES, 0)

    def in_error(self, name) -> bool:
        """The input status ``name`` is in ERROR (reported and not cleared since)."""
        return self._error_key[name] is not None

    def report(self, name, ns, text, values=(), key=None):
        """An input problem: logged and ERROR once per distinct ``key`` (default: the text); a repeat is
        counted for the heartbeat's summing-up line."""
        key = text if key is None else key
        if key != self._error_key[name]:
            self._error_key[name] = key
            self._logger.error(text)
            self.set_status(name, ERROR, text, values, ns)
        else:
            self._suppressed[name] += 1

    def clear(self, name, ns, text, values=()):
        """The input ``name`` valid again: logged and OK, once after a report."""
        if self._error_key[name] is not None:
            self._error_key[name] = None
            self._logger.info(text)
            self.set_status(name, OK, text, values, ns)

    def set_status(self, name, level, message, values, ns):
        status = conv.diagnostic_status(name, level, message, [(k, value_text(v)) for k, v in dict(values).items()],
                                        hardware_id=rows.TCU_HARDWARE_ID)
        self.statuses[name] = status
        self.publish([status], ns)

    def worst(self) -> int:
        return max(conv.status_level(status) for status in self.statuses.values())

    def summary(self, values) -> object:
        """The seat's summary status ``dct_tcu`` (the worst level of its statuses) with ``values``."""
        worst = self.worst()
        return conv.diagnostic_status(rows.DIAG_TCU, worst, 'ok' if worst == OK else 'see the dct_tcu: statuses',
                                      [(k, value_text(v)) for k, v in values.items()],
                                      hardware_id=rows.TCU_HARDWARE_ID)

    def heartbeat(self, summary_values, ns):
        """The summing-up lines of the repeats since the last heartbeat; the summary and every status."""
        for name in INPUT_STATUSES:
            if self._suppressed[name]:
                self._logger.error(f'{name}: {self._suppressed[name]} more of the same: {self._error_key[name]}')
                self._suppressed[name] = 0
        self.publish([self.summary(summary_values), *self.statuses.values()], ns)

    def publish(self, statuses, ns):
        array = self._array_type()
        conv.set_stamp(array.header.stamp, ns)
        array.status = statuses
        self._publisher.publish(array)


def pairing_values(pairing, states_rejected) -> dict:
    """The summary keys of the lockstep pairing (and the seat's count of states rejected), in order."""
    return {'answered': pairing.answered, 'resent_answered': pairing.resent_answered,
            'states_rejected': states_rejected, 'pedals_rejected': pairing.pedals_rejected,
            **dict(pairing.admission['state'].key_values()), **dict(pairing.admission['pedals'].key_values()),
            'answered_without_pedals': pairing.answered_without_pedals, 'lockstep_gaps': pairing.lockstep_gaps}
