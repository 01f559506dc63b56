# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Reading configuration files within limits (dct_msgs_py.checked_config): size, encoding, YAML aliases and
nesting, and error messages that quote a short excerpt at most -- never a whole value, never a file's text.

Each test here failed on the code before these limits (issue 11, "What was seen": an alias bomb that takes
minutes and gigabytes, a 50 MB file loading for minutes, non-UTF-8 files as tracebacks, messages printing
whole expanded values and the lines of any file a path points at).
"""

import time
import tracemalloc

import pytest

from dct_msgs_py import checked_config
from dct_msgs_py.checked_config import number, section, table

from dct_plant.model.parameters import ParameterError, load_parameters
from dct_tcu.logic.calibration import CalibrationError, load_calibration


class SetupError(ValueError):
    pass


def alias_bomb(levels=9, width=10) -> str:
    """The "billion laughs": ``width ** levels`` strings from a text of about a kilobyte."""
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for level in range(1, levels):
        lines.append(f'a{level}: &a{level} [' + ', '.join([f'*a{level - 1}'] * width) + ']')
    lines.append(f'top: *a{levels - 1}')
    return '\n'.join(lines) + '\n'


def test_an_alias_bomb_is_refused_in_under_a_second_and_100_mb(tmp_path):
    path = tmp_path / 'bomb.yaml'
    path.write_text(alias_bomb())
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(SetupError, match=r'^bomb.yaml: not valid YAML \(line \d+: more than 100000 values with '
                                             r'its aliases expanded \(an alias bomb\?\)\)$'):
            checked_config.read_yaml(path, 'bomb.yaml', 'test', SetupError)
        elapsed = time.perf_counter() - start
        _now, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert elapsed < 1.0
    assert peak < 100e6


def test_aliases_within_the_limit_still_load():
    document = checked_config.parse_yaml('base: &b {x: 1}\ncopy: *b\nlist: [*b, *b]\n', 'ok.yaml', SetupError)
    assert document == {'base': {'x': 1}, 'copy': {'x': 1}, 'list': [{'x': 1}, {'x': 1}]}


def test_an_alias_that_contains_itself_and_a_deep_nesting_are_refused():
    with pytest.raises(SetupError, match='an alias that contains itself'):
        checked_config.parse_yaml('a: &a [1, *a]\n', 'loop.yaml', SetupError)
    with pytest.raises(SetupError, match='nested deeper than 64 levels'):
        checked_config.parse_yaml('[' * 5000 + ']' * 5000, 'deep.yaml', SetupError)


def test_a_file_above_the_size_limit_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / 'big.yaml'
    with open(path, 'wb') as stream:        # a sparse 50 MB file: refused on its size, nothing read
        stream.truncate(50 * 1000 * 1000)
    start = time.perf_counter()
    with pytest.raises(SetupError, match=r'^big.yaml: test file of 50000000 bytes, above the limit of 1048576 '
                                         r'bytes$'):
        checked_config.read_yaml(path, 'big.yaml', 'test', SetupError)
    assert time.perf_counter() - start < 0.5


def test_a_device_a_folder_and_a_missing_file_are_refused(tmp_path):
    with pytest.raises(SetupError, match=r'^/dev/zero: not a regular file, cannot be a test file$'):
        checked_config.read_yaml('/dev/zero', '/dev/zero', 'test', SetupError)
    with pytest.raises(SetupError, match=r'cannot read test file \(Is a directory\)'):
        checked_config.read_yaml(tmp_path, 'dir', 'test', SetupError)
    with pytest.raises(SetupError, match=r'cannot read test file \(No such file or directory\)'):
        checked_config.read_yaml(tmp_path / 'none.yaml', 'none.yaml', 'test', SetupError)


def test_non_utf8_is_refused_naming_the_byte_and_its_offset(tmp_path):
    path = tmp_path / 'latin1.yaml'
    path.write_bytes('mass_kg: 1.0\nlabel: "Gr\u00f6\u00dfe"\n'.encode('latin-1'))
    with pytest.raises(SetupError, match=r'^latin1.yaml: test file is not UTF-8 text \(byte 0xf6 at offset 23\)$'):
        checked_config.read_yaml(path, 'latin1.yaml', 'test', SetupError)


@pytest.mark.parametrize('source, message', [
    ('when: 2001-13-45\n', r"line 1, column 7: '2001-13-45' cannot be built as timestamp"),  # month 13
    ('a: !!int\n', r"line 1, column 4: '' cannot be built as int"),
    ('a: [1, 2\n', r'line 2, column 1: expected'),                          # no snippet of the text
    ('a: "\x07"\n', r"character '\\x07' at offset 4 is not allowed"),
])
def test_yaml_that_python_cannot_build_or_parse_is_one_error(source, message):
    with pytest.raises(SetupError, match=message) as error:
        checked_config.parse_yaml(source, 'x.yaml', SetupError)
    assert '\n' not in str(error.value)


def test_a_huge_value_is_quoted_as_a_short_excerpt():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Setup:
        gains: tuple = table('1', 0.0, 1.0)

    long_text = 'x' * 100_000
    with pytest.raises(SetupError) as error:
        checked_config.build(Setup, {'gains': long_text}, 'setup', SetupError)
    assert len(str(error.value)) < 120 and str(error.value).endswith('\u2026')
    huge = ['lol'] * 10
    for _level in range(8):                                                  # 10^9 strings, shared
        huge = [huge] * 10
    start = time.perf_counter()
    assert len(checked_config.excerpt(huge)) <= checked_config.EXCERPT_CHARS
    assert time.perf_counter() - start < 0.1
    assert len(checked_config.short_text('k' * 10_000)) == checked_config.EXCERPT_CHARS


def test_a_name_that_is_not_printable_is_quoted_and_escaped_so_the_message_stays_one_line(tmp_path):
    """Found by the slow tier's fuzz: a calibration's schedule_file of '\\n' gave a message on two lines."""
    assert checked_config.short_text('shift') == 'shift'
    assert checked_config.short_text('a\nb') == "'a\\nb'"
    with pytest.raises(SetupError) as error:
        checked_config.read_bytes(tmp_path / '\n', '\n', 'calibration', SetupError)
    assert str(error.value) == "'\\n': cannot read calibration file (No such file or directory)"


def test_an_integer_beyond_the_float_range_is_a_range_error():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Setup:
        mass_kg: float = number('kg', 0.0, 100.0)

    with pytest.raises(SetupError, match=r'^mass_kg: expected a finite number, got 1000000'):
        checked_config.build(Setup, {'mass_kg': 10 ** 400}, '', SetupError)


def test_a_file_of_another_kind_is_named_but_never_quoted(tmp_path):
    """``--calibration /etc/passwd`` (or a parameter file pointing at it): the lines of passwd never appear."""
    passwd = tmp_path / 'passwd'
    passwd.write_text('root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n')
    for load, error_type in ((load_parameters, ParameterError), (load_calibration, CalibrationError)):
        with pytest.raises(error_type) as error:
            load(passwd)
        message = str(error.value)
        assert 'bin/bash' not in message and 'daemon' not in message and 'nologin' not in message
        assert message.endswith('passwd: expected a mapping of parameter groups, got text') or \
            message.endswith('passwd: expected a mapping of fields, got text')


def test_sections_are_checked_too():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Inner:
        x: float = number('1', 0.0, 1.0)

    @dataclass(frozen=True)
    class Outer:
        inner: Inner = section(Inner)

    with pytest.raises(SetupError, match=r"^inner: expected a mapping of fields, got 'a{58}\u2026$"):
        checked_config.build(Outer, {'inner': 'a' * 500}, '', SetupError)
