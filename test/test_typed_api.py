"""The core's public API is typed (PEP 484 hints on every public function) and says so.

Public: a module-level function or class of a core module whose name does not start with
``_``, and a method of such a class (``__init__`` and ``__call__`` included). Each of its
parameters but ``self`` / ``cls`` has an annotation, and so does its return (``__init__``
aside). ``py.typed`` ships with the package (PEP 561).
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / 'graspil_ros'
#: The core: the units of ARCHITECTURE.md's table below the ROS shell and the CLI.
CORE = ('bags', 'control', 'demos', 'devices', 'grasp', 'hand', 'learning', 'mapping',
        'operator', 'reproduction', 'sim')


def _is_static(fn):
    return any(isinstance(d, ast.Name) and d.id == 'staticmethod' for d in fn.decorator_list)


def unannotated(tree):
    """``(qualified name, line, [what lacks a hint])`` of every public function in ``tree``."""
    out = []

    def visit(body, prefix, in_class):
        for node in body:
            if isinstance(node, ast.ClassDef) and not node.name.startswith('_'):
                visit(node.body, f'{prefix}{node.name}.', True)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if node.name.startswith('_') and node.name not in ('__init__', '__call__'):
                    continue
                a = node.args
                args = a.posonlyargs + a.args + a.kwonlyargs
                if in_class and args and not _is_static(node) and args[0].arg in ('self',
                                                                                  'cls'):
                    args = args[1:]
                args += [x for x in (a.vararg, a.kwarg) if x is not None]
                missing = [x.arg for x in args if x.annotation is None]
                if node.returns is None and node.name != '__init__':
                    missing.append('return')
                if missing:
                    out.append((f'{prefix}{node.name}', node.lineno, missing))
    visit(tree.body, '', False)
    return out


def test_every_public_function_of_the_core_is_annotated():
    problems = []
    for unit in CORE:
        for path in sorted((PKG / unit).glob('*.py')):
            for name, line, missing in unannotated(ast.parse(path.read_text())):
                problems.append(f'{path.relative_to(ROOT)}:{line} {name}: no hint for '
                                f'{", ".join(missing)}')
    assert not problems, f'{len(problems)} public functions lack hints:\n' + '\n'.join(
        problems)


def test_the_check_finds_what_lacks_a_hint():
    tree = ast.parse('def f(a: int, b) -> int: ...\n'
                     'def g(a: int): ...\n'
                     'def _private(x): ...\n'
                     'class C:\n'
                     '    def __init__(self, x: int): ...\n'
                     '    def m(self, *args, **kw: int) -> None: ...\n'
                     '    @staticmethod\n'
                     '    def s(self) -> None: ...\n'
                     '    def _p(self, y): ...\n')
    assert unannotated(tree) == [('f', 1, ['b']), ('g', 2, ['return']),
                                 ('C.m', 6, ['args']), ('C.s', 8, ['self'])]


def test_py_typed_ships_with_the_package():
    assert (PKG / 'py.typed').is_file()
    setup = (ROOT / 'setup.py').read_text()
    assert "'py.typed'" in setup
    from importlib.metadata import files
    installed = [str(f) for f in files('graspil_ros') or []]
    assert 'graspil_ros/py.typed' in installed, 'the installed package lacks py.typed'
