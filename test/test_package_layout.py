"""The package is laid out as colcon and ros2 run expect (checked by construction)."""

import ast
import configparser
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

from catkin_pkg.package import parse_package
import pytest

ROOT = Path(__file__).resolve().parents[1]
NODES = sorted(p.stem for p in (ROOT / 'graspil_ros' / 'nodes').glob('*.py')
               if not p.stem.startswith('_'))

# Python import name -> key in package.xml (a ROS package or a rosdep key).
IMPORT_TO_DEPEND = {
    'rclpy': 'rclpy', 'std_msgs': 'std_msgs', 'sensor_msgs': 'sensor_msgs',
    'geometry_msgs': 'geometry_msgs', 'trajectory_msgs': 'trajectory_msgs',
    'diagnostic_msgs': 'diagnostic_msgs', 'visualization_msgs': 'visualization_msgs',
    'std_srvs': 'std_srvs', 'builtin_interfaces': 'builtin_interfaces',
    'rosgraph_msgs': 'rosgraph_msgs', 'rcl_interfaces': 'rcl_interfaces',
    'graspil_interfaces': 'graspil_interfaces', 'numpy': 'python3-numpy',
    'scipy': 'python3-scipy', 'yaml': 'python3-yaml', 'serial': 'python3-serial',
    'can': 'python3-can', 'matplotlib': 'python3-matplotlib',
    'pybullet': 'python3-pybullet-pip', 'rosbags': 'python3-rosbags-pip',
    'numba': 'python3-numba', 'mcap': 'python3-mcap-pip', 'zstandard': 'python3-zstandard',
    'pyarrow': 'python3-pyarrow-pip', 'ament_index_python': 'ament_index_python',
    'foxglove': 'python3-foxglove-sdk-pip',
}


def test_package_xml_is_format_3_ament_python():
    pkg = parse_package(str(ROOT / 'package.xml'))
    assert pkg.package_format == 3
    assert pkg.name == 'graspil_ros'
    assert pkg.get_build_type() == 'ament_python'
    iface = parse_package(str(ROOT / 'msg_defs' / 'package.xml'))
    assert iface.package_format == 3
    assert iface.name == 'graspil_interfaces'
    assert iface.get_build_type() == 'ament_cmake'
    assert 'rosidl_interface_packages' in [g.name for g in iface.member_of_groups]


def _third_party_imports():
    stdlib = set(sys.stdlib_module_names)
    found = {}
    for path in (ROOT / 'graspil_ros').rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            for name in names:
                top = name.split('.')[0]
                if top not in stdlib and top != 'graspil_ros':
                    found.setdefault(top, path.relative_to(ROOT))
    return found


def test_every_runtime_import_is_an_exec_depend():
    pkg = parse_package(str(ROOT / 'package.xml'))
    declared = {d.name for d in pkg.exec_depends}
    for module, where in _third_party_imports().items():
        assert module in IMPORT_TO_DEPEND, f'{where} imports {module}: map it to a depend'
        assert IMPORT_TO_DEPEND[module] in declared, (
            f'{where} imports {module} but package.xml has no '
            f'<exec_depend>{IMPORT_TO_DEPEND[module]}</exec_depend>')


def test_interface_files_are_all_generated():
    cmake = (ROOT / 'msg_defs' / 'CMakeLists.txt').read_text()
    files = sorted((ROOT / 'msg_defs').glob('msg/*.msg')) + sorted(
        (ROOT / 'msg_defs').glob('srv/*.srv'))
    assert files
    for f in files:
        assert f'"{f.parent.name}/{f.name}"' in cmake, f'{f.name} missing in CMakeLists.txt'


def test_setup_cfg_puts_scripts_where_ros2_run_looks():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / 'setup.cfg')
    assert cfg['develop']['script_dir'] == '$base/lib/graspil_ros'
    assert cfg['install']['install_scripts'] == '$base/lib/graspil_ros'
    assert (ROOT / 'resource' / 'graspil_ros').exists()


def test_every_node_has_console_script_and_ros2_run_executable():
    from importlib.metadata import entry_points
    scripts = {e.name: e.value for e in entry_points(group='console_scripts')}
    assert scripts.get('graspil') == 'graspil_ros.cli:main'
    for node in NODES:
        assert scripts.get(node) == f'graspil_ros.nodes.{node}:main', node
        exe = Path(sys.prefix) / 'lib' / 'graspil_ros' / node
        assert exe.exists() and exe.stat().st_mode & 0o111, f'{exe} is not executable'
        assert f'from graspil_ros.nodes.{node} import main' in exe.read_text()


@pytest.mark.parametrize('node', NODES)
def test_every_node_has_a_config_file_for_itself(node):
    import yaml
    path = ROOT / 'config' / f'{node}.yaml'
    assert path.exists(), f'config/{node}.yaml is missing'
    data = yaml.safe_load(path.read_text())
    assert list(data) == [node], f'{path.name} must hold exactly the node {node!r}'
    assert 'ros__parameters' in data[node]


def test_no_algorithm_module_imports_rclpy():
    for path in (ROOT / 'graspil_ros').rglob('*.py'):
        rel = path.relative_to(ROOT / 'graspil_ros')
        if rel.parts[0] in ('nodes', 'ros'):
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            mods = ([a.name for a in node.names] if isinstance(node, ast.Import)
                    else [node.module] if isinstance(node, ast.ImportFrom) else [])
            for m in mods:
                top = (m or '').split('.')[0]
                assert top not in ('rclpy', 'rosidl_runtime_py'), (
                    f'{rel} imports {m}: the core must stay free of rclpy')


def test_makefile_targets_and_ci():
    make = (ROOT / 'Makefile').read_text()
    for target in ('setup:', 'test:', 'demo:'):
        assert target in make
    ci = (ROOT / '.ci' / 'run').read_text()
    assert 'make test' in ci
    readme = (ROOT / 'README.md').read_text()
    assert 'make demo' in readme and 'make test' in readme


def test_msg_definitions_parse():
    """rosbags parses every .msg (the same text the recorder stores in bags)."""
    from rosbags.typesys import get_types_from_msg
    for f in sorted((ROOT / 'msg_defs' / 'msg').glob('*.msg')):
        types = get_types_from_msg(f.read_text(), f'graspil_interfaces/msg/{f.stem}')
        assert f'graspil_interfaces/msg/{f.stem}' in types
    ET.parse(ROOT / 'msg_defs' / 'package.xml')


def test_no_merge_conflict_markers_are_committed():
    """A merge left half-resolved must not land: no tracked text file has conflict markers."""
    import subprocess
    files = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    if not files:
        pytest.skip('not a git checkout')
    bad = []
    for name in files:
        path = ROOT / name
        if path.suffix not in {'.py', '.md', '.yaml', '.cfg', '.toml', '.xml', '.txt', '.msg',
                               '.srv', ''} or not path.is_file():
            continue
        try:
            lines = path.read_text(encoding='utf-8').splitlines()
        except UnicodeDecodeError:
            continue
        bad += [f'{name}:{i + 1}' for i, line in enumerate(lines)
                if line.startswith(('<<<<<<< ', '>>>>>>> ')) or line == '=======']
    assert not bad, f'merge conflict markers left in: {bad}'
