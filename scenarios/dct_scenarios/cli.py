"""``dct-sim``: the command-line tool of the DCT software-in-the-loop testbench.

Every subcommand runs its nodes inside this one process, so the ROS environment
defaults set here keep all DDS traffic inside the process:

* ``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF`` (nodes in one process still find each other),
* ``ROS_LOG_DIR`` under the repository's ``.ros_log/`` (or a temporary folder when
  the package is installed outside a source checkout),
* no ``ROS_STATIC_PEERS``.

They are set with ``os.environ.setdefault`` when this module is imported, before
anything imports rclpy; a value already exported by the caller is kept.

The work itself lives in :mod:`dct_scenarios.plant_drive`, imported lazily inside
the subcommand handlers so that this module imports without it.
"""

import os
import sys
import tempfile
from pathlib import Path


def _repo_root():
    """Return the source checkout this module lives in, or None when installed elsewhere."""
    here = Path(__file__).resolve()
    # <repo>/scenarios/dct_scenarios/cli.py in a source checkout (editable install).
    candidate = here.parents[2] if len(here.parents) > 2 else None
    if candidate is not None and (candidate / 'scenarios' / 'package.xml').is_file() \
            and (candidate / 'Makefile').is_file():
        return candidate
    return None


def _default_log_dir():
    root = _repo_root()
    if root is not None:
        return str(root / '.ros_log')
    return os.path.join(tempfile.gettempdir(), 'dct_sim_ros_log')


def set_ros_env_defaults(environ=None):
    """Set the loopback-only ROS defaults in ``environ`` (``os.environ`` by default)."""
    env = os.environ if environ is None else environ
    # All nodes of a dct-sim run live in this process: static peers (which DDS
    # contacts whatever the discovery range) are never needed.
    env.pop('ROS_STATIC_PEERS', None)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'OFF')
    env.setdefault('ROS_LOG_DIR', _default_log_dir())
    return env


# Before any import of rclpy, in this process or in a module imported later.
set_ros_env_defaults()

import argparse  # noqa: E402
import importlib  # noqa: E402


def _plant_drive():
    """Import :mod:`dct_scenarios.plant_drive` on demand."""
    try:
        plant_drive = importlib.import_module('dct_scenarios.plant_drive')
    except ModuleNotFoundError as exc:
        if exc.name == 'dct_scenarios.plant_drive':
            print('dct-sim: dct_scenarios.plant_drive is not available in this install.',
                  file=sys.stderr)
            return None
        raise
    return plant_drive


def _cmd_demo(args):
    module = _plant_drive()
    if module is None:
        return 1
    # The options after ``demo`` are handed over unparsed (a list of strings).
    return int(module.run_wot_demo(list(args.options)))


def _cmd_bench(args):
    if not args.plant_only:
        print('dct-sim bench: only the plant-only benchmark exists yet; '
              'run "dct-sim bench --plant-only [--json]".', file=sys.stderr)
        return 2
    module = _plant_drive()
    if module is None:
        return 1
    return int(module.bench_plant_only(as_json=args.json))


def build_parser():
    parser = argparse.ArgumentParser(
        prog='dct-sim',
        description='DCT software-in-the-loop testbench: run the simulated vehicle and '
                    'scenarios in one process (DDS discovery off by default).')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True

    demo = sub.add_parser(
        'demo', help='wide-open-throttle launch demo of the plant',
        description='Wide-open-throttle launch demo of the plant. Any further arguments '
                    'are passed unparsed to dct_scenarios.plant_drive.run_wot_demo.')
    demo.set_defaults(func=_cmd_demo, passthrough=True)

    bench = sub.add_parser('bench', help='measure simulation throughput',
                           description='Measure simulation throughput.')
    bench.add_argument('--plant-only', action='store_true',
                       help='benchmark the physics core alone, without ROS (required for now)')
    bench.add_argument('--json', action='store_true', help='print the result as JSON')
    bench.set_defaults(func=_cmd_bench)
    return parser


def main(argv=None):
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra and not getattr(args, 'passthrough', False):
        parser.error('unrecognized arguments: ' + ' '.join(extra))
    args.options = extra
    return args.func(args)


if __name__ == '__main__':
    sys.exit(main())
