"""The ``graspil`` command line: one subcommand per module in ``graspil_ros.commands``.

A command module defines ``NAME`` (the subcommand, e.g. ``'record-demos'``), ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``. Adding a module adds a subcommand.
"""

import argparse
import importlib
import pkgutil
import sys

from graspil_ros import __version__, commands


def _command_modules():
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if not info.name.startswith('_'):
            yield importlib.import_module(f'{commands.__name__}.{info.name}')


def build_parser():
    """Parser with every discovered subcommand."""
    parser = argparse.ArgumentParser(
        prog='graspil', description='Imitation learning of grasping skills from motion '
        'and force data (graspil_ros command line).')
    parser.add_argument('--version', action='version', version=f'graspil_ros {__version__}')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    for module in _command_modules():
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv=None):
    """Entry point of the ``graspil`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, '_run', None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        print('graspil: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
