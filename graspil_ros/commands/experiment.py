"""``graspil experiment NAME [--json PATH] [--plot PATH]``: the paper's experiments."""

import importlib
import pkgutil

from graspil_ros import experiments

NAME = 'experiment'
HELP = "reproduce one of the paper's experiments (table1, fig7, table2, ...)"


def _experiments():
    found = {}
    for info in pkgutil.iter_modules(experiments.__path__):
        if not info.name.startswith('_'):
            module = importlib.import_module(f'{experiments.__name__}.{info.name}')
            found[module.NAME] = module
    return dict(sorted(found.items()))


def add_arguments(parser):
    """Register one sub-subcommand per experiment module."""
    sub = parser.add_subparsers(dest='experiment', metavar='NAME', required=True)
    for name, module in _experiments().items():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        p.add_argument('--json', metavar='PATH', help='write the results as JSON')
        p.add_argument('--plot', metavar='PATH', help='write the figure as PNG')
        module.add_arguments(p)
        p.set_defaults(_experiment=module.run)


def run(args):
    """Run the chosen experiment."""
    return args._experiment(args)
