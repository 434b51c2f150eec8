"""Setuptools entry of graspil_ros: works with colcon (ament_python) and with pip."""

import os
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = 'graspil_ros'
HERE = Path(__file__).resolve().parent


def node_names():
    """Every module in graspil_ros/nodes/ that is not private is a node executable."""
    return sorted(
        p.stem for p in (HERE / PACKAGE / 'nodes').glob('*.py')
        if not p.stem.startswith('_'))


def ros2_run_wrappers(nodes):
    """Write `lib/graspil_ros/<node>` executables, the layout `ros2 run` looks in.

    colcon installs the console scripts there through setup.cfg; pip ignores setup.cfg's
    install_scripts, so for pip they are shipped as data files (pip keeps the run bit).
    """
    out = HERE / 'build' / 'ros2_run'
    out.mkdir(parents=True, exist_ok=True)
    interpreter = os.environ.get('GRASPIL_PYTHON') or __import__('sys').executable
    paths = []
    for name in nodes:
        path = out / name
        path.write_text(
            f'#!{interpreter}\n'
            f'"""ros2 run {PACKAGE} {name}."""\n'
            'import sys\n\n'
            f'from {PACKAGE}.nodes.{name} import main\n\n'
            "if __name__ == '__main__':\n"
            '    sys.exit(main())\n')
        path.chmod(0o755)
        paths.append(str(path.relative_to(HERE)))
    return paths


NODES = node_names()
data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
    ('share/' + PACKAGE, ['package.xml']),
    ('share/' + PACKAGE + '/config', sorted(str(p.relative_to(HERE))
                                           for p in (HERE / 'config').glob('*.yaml'))),
    # the named graphs of `graspil launch` and the same graphs for `ros2 launch`
    ('share/' + PACKAGE + '/config/launch', sorted(
        str(p.relative_to(HERE)) for p in (HERE / 'config' / 'launch').glob('*.yaml'))),
    ('share/' + PACKAGE + '/launch', sorted(
        str(p.relative_to(HERE)) for p in (HERE / 'launch').glob('*.launch.py'))),
]
if 'COLCON' not in os.environ:
    data_files.append(('lib/' + PACKAGE, ros2_run_wrappers(NODES)))

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={PACKAGE: ['py.typed', 'data/*', 'data/**/*']},   # py.typed: PEP 561
    data_files=data_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='graspil_ros maintainers',
    maintainer_email='maintainers@graspil.invalid',
    description='Imitation learning of grasping skills from motion and force data (ROS 2).',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [f'{n} = {PACKAGE}.nodes.{n}:main' for n in NODES]
        + [f'graspil = {PACKAGE}.cli:main'],
    },
)
