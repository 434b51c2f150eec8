"""Subcommands of the ``graspil`` CLI, one module each (see ``graspil_ros.cli``).

A command module has ``NAME`` and ``HELP`` (plain constants: they are read from its source,
so ``graspil --help`` imports no command), ``add_arguments(parser)`` (or
``add_arguments(parser, argv)`` to be told the words after its name, as ``experiment`` is:
it imports only the experiment named) and ``run(args)``.
"""

import ast
import importlib
import importlib.util
from pathlib import Path


def module_constants(module_name: str) -> tuple[str, str]:
    """``NAME`` and ``HELP`` of a command (or experiment) module, read from its source.

    The module is imported only when they are not plain constants.
    """
    spec = importlib.util.find_spec(module_name)
    origin = getattr(spec, 'origin', None)
    if origin and origin.endswith('.py') and Path(origin).is_file():
        found = {}
        for node in ast.parse(Path(origin).read_text()).body:
            if (isinstance(node, ast.Assign) and len(node.targets) == 1
                    and isinstance(node.targets[0], ast.Name)
                    and node.targets[0].id in ('NAME', 'HELP')):
                try:
                    found[node.targets[0].id] = ast.literal_eval(node.value)
                except ValueError:
                    break
        if set(found) == {'NAME', 'HELP'}:
            return found['NAME'], found['HELP']
    module = importlib.import_module(module_name)     # not plain constants: import it
    return module.NAME, module.HELP


def chosen(argv: list[str], names: dict) -> str | None:
    """Return the subcommand named in ``argv`` (its first word that is not an option)."""
    for word in argv:
        if not word.startswith('-'):
            return word if word in names else None
    return None
