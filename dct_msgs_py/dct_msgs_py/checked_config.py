# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Typed, range-checked configuration files: the plant's parameter sets and the TCU's calibration.

A configuration section is a frozen dataclass whose fields say what they hold -- a number with its SI unit
and range, a whole number, a table of numbers (optionally increasing), a text, a nested section, a mapping
of names to sections, or a set of named curves::

    @dataclass(frozen=True)
    class ClutchParameters:
        max_pressure_pa: float = number('Pa', 0.0, 1e8, low_open=True)
        map_speeds_radps: tuple[float, ...] = table('rad/s', 0.0, 1200.0, increasing=True)

:func:`build` validates a mapping read from YAML against such a class and builds it; a missing, unknown,
mistyped or out-of-range value raises the caller's error class with the dotted field path and the value,
e.g. ``engine.map_speeds_radps[3]: value 90.0 does not increase on 100.0``. A value is quoted as a short
excerpt (:func:`excerpt`, at most ``EXCERPT_CHARS`` characters), never whole.

Files (:func:`read_text`, :func:`read_yaml`, :func:`parse_yaml`) are read within limits, so that no file makes
a loader take minutes or gigabytes: a regular file of at most ``MAX_CONFIG_BYTES`` (a CSV table
``MAX_TABLE_BYTES``), UTF-8 (else refused naming the byte offset), a YAML document of at most ``MAX_YAML_NODES``
nodes counted with every alias expanded and nested at most ``MAX_YAML_DEPTH`` deep (:class:`LimitedSafeLoader`:
an alias bomb is refused before anything is built). Errors never quote a file's text: a YAML syntax error
names line and column, a document that is not a mapping names what it is.

The plant (``dct_plant.model.parameters``) and the TCU (``dct_tcu.logic.calibration``) must not depend
on each other -- a TCU is told about the hardware, it does not read the plant's files -- so the checking
they share lives here, beside the contract both packages build on. Plain Python, no rclpy.
"""

from __future__ import annotations

import dataclasses
import math
import os
import reprlib
import stat
from dataclasses import field
from pathlib import Path
from typing import Any, Mapping

import yaml

MAX_CONFIG_BYTES = 1 << 20        # a parameter, calibration, gate or scenario file (the shipped ones: < 8 kB)
MAX_TABLE_BYTES = 16 << 20        # a scenario's CSV table (the longest shipped cycle: 41 kB)
MAX_YAML_NODES = 100_000          # nodes of one document, every alias expanded (the largest shipped one: 289)
MAX_YAML_DEPTH = 64               # nesting of collections
EXCERPT_CHARS = 60                # longest quotation of a value in an error message
LABEL_CHARS = 200                 # ... and of a file's name


# ----------------------------------------------------------------------------------- field kinds
def number(unit: str, low: float, high: float, *, low_open: bool = False) -> Any:
    """A finite number in ``[low, high]`` (``(low, high]`` with ``low_open``), in ``unit``."""
    return field(metadata={'kind': 'number', 'unit': unit, 'low': low, 'high': high, 'low_open': low_open})


def integer(low: int, high: int) -> Any:
    """A whole number in ``[low, high]``."""
    return field(metadata={'kind': 'int', 'unit': '1', 'low': low, 'high': high})


def table(unit: str, low: float, high: float, *, increasing: bool = False) -> Any:
    """A non-empty list of numbers in ``[low, high]``, strictly increasing if ``increasing``."""
    return field(metadata={'kind': 'table', 'unit': unit, 'low': low, 'high': high, 'increasing': increasing})


def text() -> Any:
    """A non-empty string."""
    return field(metadata={'kind': 'text'})


def section(cls: type) -> Any:
    """A nested section of ``cls``."""
    return field(metadata={'kind': 'section', 'cls': cls})


def named(cls: type) -> Any:
    """A non-empty mapping of names to sections of ``cls`` (named profile sets)."""
    return field(metadata={'kind': 'named', 'cls': cls})


def curves(names: tuple[str, ...], unit: str, low: float, high: float) -> Any:
    """Exactly the curves ``names``, each a table in ``[low, high]``."""
    return field(metadata={'kind': 'curves', 'names': names, 'unit': unit, 'low': low, 'high': high})


# ------------------------------------------------------------------------------------ messages
class _ShortRepr(reprlib.Repr):
    """``reprlib`` that also shortens subclasses of dict and list (YAML loaders build such) instead of
    falling back to their full ``repr``."""

    def repr1(self, x, level):
        if isinstance(x, dict) and type(x) is not dict:
            return self.repr_dict(x, level)
        if isinstance(x, list) and type(x) is not list:
            return self.repr_list(x, level)
        return super().repr1(x, level)


_SHORT = _ShortRepr()
_SHORT.maxstring = _SHORT.maxother = _SHORT.maxlong = 4 * EXCERPT_CHARS   # cut at the end, below
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxdict = _SHORT.maxset = 6
_SHORT.maxlevel = 3


def excerpt(value: Any, limit: int = EXCERPT_CHARS) -> str:
    """``repr(value)`` cut to at most ``limit`` characters (an ellipsis marks a cut): its cost and length do
    not grow with the value, however large or deeply shared it is."""
    try:
        text = _SHORT.repr(value)
    except (ValueError, RecursionError):          # an int too long to print, a structure too deep
        text = f'<{type(value).__name__}>'
    return text if len(text) <= limit else text[:limit - 1] + '\u2026'


def short_text(key: Any, limit: int = EXCERPT_CHARS) -> str:
    """A name (a field in a dotted path, a file) unquoted, cut like :func:`excerpt`; quoted and escaped, like
    a value, when it is not printable text (a newline in a file name must not break the one-line message)."""
    if not isinstance(key, str) or not key.isprintable():
        return excerpt(key, limit)
    return key if len(key) <= limit else key[:limit - 1] + '\u2026'


def kind_of(value: Any) -> str:
    """What a YAML value is, in words (for a document whose content must not be quoted)."""
    if isinstance(value, bool):
        return 'a boolean'
    if isinstance(value, (int, float)):
        return 'a number'
    if isinstance(value, str):
        return 'text'
    if isinstance(value, Mapping):
        return 'a mapping'
    if isinstance(value, (list, tuple)):
        return 'a list'
    if value is None:
        return 'nothing (an empty document)'
    return f'a {type(value).__name__}'


# ------------------------------------------------------------------------------------ checking
def build(cls: type, raw: Any, path: str, error: type[Exception], noun: str = 'field') -> Any:
    """Validate the mapping ``raw`` against the dataclass ``cls`` and build it.

    Errors are ``error(message)`` naming ``path.field`` and the value; ``noun`` is what the file calls a
    field (``'parameter'``, ``'field'``) in the messages.
    """
    if not isinstance(raw, Mapping):
        if not path:                              # the whole document: say what it is, quote none of it
            raise error(f'expected a mapping of {noun}s, got {kind_of(raw)}')
        raise error(f'{path}: expected a mapping of {noun}s, got {excerpt(raw)}')
    known = {f.name: f for f in dataclasses.fields(cls)}
    prefix = f'{path}.' if path else ''
    unknown = sorted(set(raw) - set(known), key=str)
    if unknown:
        raise error(f'{prefix}{short_text(unknown[0])}: unknown {noun} (value {excerpt(raw[unknown[0]])})')
    values = {}
    for name, fdef in known.items():
        fpath = prefix + name
        if name not in raw:
            raise error(f'{fpath}: missing')
        values[name] = _value(fpath, fdef.metadata, raw[name], error, noun)
    return cls(**values)


def _value(path: str, meta: Mapping[str, Any], value: Any, error: type[Exception], noun: str) -> Any:
    kind = meta['kind']
    if kind == 'number':
        checked = _number(path, value, error)
        _check_range(path, checked, meta, error)
        return checked
    if kind == 'int':
        if isinstance(value, bool) or not isinstance(value, int):
            raise error(f'{path}: expected a whole number, got {excerpt(value)}')
        _check_range(path, value, meta, error)
        return value
    if kind == 'table':
        return _numbers(path, value, meta, error)
    if kind == 'text':
        if not isinstance(value, str) or not value:
            raise error(f'{path}: expected a non-empty string, got {excerpt(value)}')
        return value
    if kind == 'section':
        return build(meta['cls'], value, path, error, noun)
    if kind == 'named':
        if not isinstance(value, Mapping) or not value:
            raise error(f'{path}: expected a mapping of names to sets, got {excerpt(value)}')
        return {str(k): build(meta['cls'], v, f'{path}.{short_text(k)}', error, noun)
                for k, v in value.items()}
    if kind == 'curves':
        if not isinstance(value, Mapping):
            raise error(f'{path}: expected a mapping of shift curves, got {excerpt(value)}')
        extra = sorted(set(value) - set(meta['names']), key=str)
        if extra:
            raise error(f'{path}.{short_text(extra[0])}: unknown shift curve '
                        f'(expected {list(meta["names"])})')
        missing = [curve for curve in meta['names'] if curve not in value]
        if missing:
            raise error(f'{path}.{missing[0]}: missing')
        return {curve: _numbers(f'{path}.{curve}', value[curve], meta, error) for curve in meta['names']}
    raise AssertionError(f'{path}: unknown field kind {kind!r}')   # a programming error in the section class


def _number(path: str, value: Any, error: type[Exception]) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error(f'{path}: expected a number, got {excerpt(value)}')
    try:
        checked = float(value)
    except OverflowError:                         # an integer beyond the largest float
        checked = math.inf
    if not math.isfinite(checked):
        raise error(f'{path}: expected a finite number, got {excerpt(value)}')
    return checked


def _check_range(path: str, value: float, meta: Mapping[str, Any], error: type[Exception]) -> None:
    low, high, unit = meta['low'], meta['high'], meta['unit']
    too_low = value <= low if meta.get('low_open') else value < low
    if too_low or value > high:
        bracket = '(' if meta.get('low_open') else '['
        raise error(f'{path}: value {excerpt(value)} is outside {bracket}{low}, {high}] {unit}')


def _numbers(path: str, seq: Any, meta: Mapping[str, Any], error: type[Exception]) -> tuple[float, ...]:
    if isinstance(seq, (str, bytes)) or not isinstance(seq, (list, tuple)) or not seq:
        raise error(f'{path}: expected a non-empty list of numbers, got {excerpt(seq)}')
    values = tuple(_number(f'{path}[{i}]', v, error) for i, v in enumerate(seq))
    for i, value in enumerate(values):
        _check_range(f'{path}[{i}]', value, meta, error)
    if meta.get('increasing'):
        for i in range(1, len(values)):
            if values[i] <= values[i - 1]:
                raise error(f'{path}[{i}]: value {values[i]!r} does not increase on {values[i - 1]!r}')
    return values


def same_length(path: str, values: tuple, length: int, against: str, error: type[Exception]) -> None:
    """Tables indexed alike must be as long as the one that indexes them."""
    if len(values) != length:
        raise error(f'{path}: has {len(values)} values, {against} has {length}')


def as_document(obj: Any) -> Any:
    """A built section back as the plain mapping it was built from (tuples as lists)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: as_document(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {k: as_document(v) for k, v in obj.items()}
    if isinstance(obj, tuple):
        return list(obj)
    return obj


def with_changes(document: Mapping[str, Any], changes: Mapping[str, Mapping[str, Any]], error: type[Exception],
                 noun: str = 'field') -> dict:
    """A copy of ``document`` (as :func:`as_document` gives it) with some fields of some sections changed,
    ``{section: {field: value}}``, to be built again; an unknown section or field raises ``error``."""
    changed = dict(document)
    for name, fields in changes.items():
        if not isinstance(document.get(name), dict):
            raise error(f'{short_text(name)}: unknown section')
        changed[name] = dict(document[name])
        for key, value in fields.items():
            if key not in changed[name]:
                raise error(f'{name}.{key}: unknown {noun} (value {excerpt(value)})')
            changed[name][key] = value
    return changed


# ------------------------------------------------------------------------------------- files
def read_bytes(path: Path, label: str, what: str, error: type[Exception], max_bytes: int = MAX_CONFIG_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them (a larger file, a device, a pipe
    or a folder is refused without reading it); errors name the file as ``label``, a ``what`` file."""
    label = short_text(label, LABEL_CHARS)
    try:
        with open(path, 'rb') as stream:
            status = os.fstat(stream.fileno())
            if not stat.S_ISREG(status.st_mode):
                raise error(f'{label}: not a regular file, cannot be a {what} file')
            if status.st_size > max_bytes:
                raise error(f'{label}: {what} file of {status.st_size} bytes, above the limit of {max_bytes} bytes')
            data = stream.read(max_bytes + 1)
    except OSError as failure:
        raise error(f'{label}: cannot read {what} file ({failure.strerror or failure})') from failure
    if len(data) > max_bytes:                     # it grew while being read
        raise error(f'{label}: {what} file above the limit of {max_bytes} bytes')
    return data


def decode_utf8(data: bytes, label: str, what: str, error: type[Exception]) -> str:
    """``data`` as UTF-8 text, else ``error`` naming the offset of the first byte that is not."""
    label = short_text(label, LABEL_CHARS)
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as failure:
        raise error(f'{label}: {what} file is not UTF-8 text (byte 0x{data[failure.start]:02x} at offset '
                    f'{failure.start})') from None


def read_text(path: Path, label: str, what: str, error: type[Exception], max_bytes: int = MAX_CONFIG_BYTES) -> str:
    """The UTF-8 text of ``path`` within ``max_bytes`` (:func:`read_bytes`, :func:`decode_utf8`)."""
    return decode_utf8(read_bytes(path, label, what, error, max_bytes), label, what, error)


def read_yaml(path: Path, label: str, what: str, error: type[Exception]) -> Any:
    """The YAML document of ``path``; errors name the file as ``label`` and say it is a ``what`` file."""
    return parse_yaml(read_text(Path(path), label, what, error), label, error)


class YamlLimitError(yaml.YAMLError):
    """A YAML document beyond :data:`MAX_YAML_NODES` (aliases expanded) or :data:`MAX_YAML_DEPTH`."""


class LimitedSafeLoader(yaml.SafeLoader):
    """PyYAML's safe loader within limits: at most ``max_nodes`` nodes once every alias is expanded, nested
    at most ``max_depth`` deep, no alias that contains itself. Checked on the composed node graph (whose size
    grows only with the text), before any value is constructed: a "billion laughs" of 1 kB is refused in
    microseconds instead of being built or printed."""

    max_nodes = MAX_YAML_NODES
    max_depth = MAX_YAML_DEPTH

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > self.max_depth:
                mark = self.peek_event().start_mark
                raise YamlLimitError(f'line {mark.line + 1}: nested deeper than {self.max_depth} levels')
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_object(self, node, deep=False):
        """A scalar that YAML accepts but Python cannot build (a timestamp of month 13, an integer of 5,000
        digits, an empty ``!!int`` or ``!!timestamp``: PyYAML's constructors raise plain Python errors) is a
        YAML error at its line."""
        if not isinstance(node, yaml.ScalarNode):
            return super().construct_object(node, deep)
        try:
            return super().construct_object(node, deep)
        except (ValueError, OverflowError, IndexError, AttributeError, TypeError):
            tag = node.tag.rsplit(':', 1)[-1]
            raise yaml.constructor.ConstructorError(
                None, None, f'{excerpt(node.value)} cannot be built as {tag}', node.start_mark) from None

    def construct_document(self, node):
        self._check_expanded_size(node)
        return super().construct_document(node)

    def _check_expanded_size(self, root) -> None:
        sizes = {}                                # id(node) -> nodes below it, itself included
        open_nodes = set()                        # the nodes on the current path (an alias to one: a cycle)
        pending = [(root, False)]
        while pending:
            node, children_done = pending.pop()
            key = id(node)
            children = _children(node)
            if children_done:
                open_nodes.discard(key)
                size = 1 + sum(sizes[id(child)] for child in children)
                if size > self.max_nodes:
                    raise YamlLimitError(f'line {node.start_mark.line + 1}: more than {self.max_nodes} values '
                                         f'with its aliases expanded (an alias bomb?)')
                sizes[key] = size
                continue
            if key in sizes:
                continue
            if key in open_nodes:
                raise YamlLimitError(f'line {node.start_mark.line + 1}: an alias that contains itself')
            open_nodes.add(key)
            pending.append((node, True))
            pending.extend((child, False) for child in children if id(child) not in sizes)


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [part for pair in node.value for part in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def yaml_error_text(failure: Exception) -> str:
    """A YAML error in one line, with its line and column, without the snippet of the text PyYAML adds."""
    if isinstance(failure, yaml.MarkedYAMLError):
        mark = failure.problem_mark or failure.context_mark
        where = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark is not None else ''
        return f'{where}{failure.problem or failure.context}'
    if isinstance(failure, yaml.reader.ReaderError):
        character = chr(failure.character) if isinstance(failure.character, int) else failure.character
        return f'character {character!r} at offset {failure.position} is not allowed'
    return str(failure).splitlines()[0] if str(failure) else type(failure).__name__


def load_yaml(source: str, loader: type = LimitedSafeLoader) -> Any:
    """``yaml.load`` with ``loader`` (a :class:`LimitedSafeLoader` or a subclass)."""
    return yaml.load(source, Loader=loader)       # noqa: S506 -- a SafeLoader subclass


def parse_yaml(source: str, label: str, error: type[Exception]) -> Any:
    try:
        return load_yaml(source)
    except yaml.YAMLError as failure:
        raise error(f'{short_text(label, LABEL_CHARS)}: not valid YAML ({yaml_error_text(failure)})') from None


def config_directory(package: str, package_root: Path, marker: str, error: type[Exception]) -> Path:
    """A package's ``config/`` folder: ``package_root/config`` in a source tree (if it holds ``marker``),
    else ``share/<package>/config`` found through the ament index after ``colcon build``."""
    source_tree = package_root / 'config'
    if (source_tree / marker).is_file():
        return source_tree
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    except ImportError as failure:  # pragma: no cover - only outside a ROS environment
        raise error(f'{package}: no config folder in the source tree and no ament index') from failure
    try:
        return Path(get_package_share_directory(package)) / 'config'
    except PackageNotFoundError as failure:
        raise error(f'{package}: no config folder in the source tree or the ament index') from failure
