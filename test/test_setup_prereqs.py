"""`make setup` stops with one clear line when python3.11 or cmake is missing."""

import os
from pathlib import Path
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / 'tools' / 'check_prereqs.sh'


def _path_with(tmp_path, tools):
    bindir = tmp_path / 'bin'
    bindir.mkdir()
    for name, target in tools.items():
        (bindir / name).symlink_to(target)
    return str(bindir)


def _run(path, *args):
    bash = shutil.which('bash')
    env = {'PATH': path, 'HOME': os.environ.get('HOME', '/')}
    return subprocess.run([bash, str(CHECK), *args], env=env, capture_output=True, text=True)


def test_missing_python_is_one_line(tmp_path):
    path = _path_with(tmp_path, {'cmake': shutil.which('cmake'), 'make': shutil.which('make'),
                                 'c++': shutil.which('c++')})
    res = _run(path, 'python3.11')
    assert res.returncode != 0
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and 'python3.11 not found' in lines[0] and 'install' in lines[0]


def test_missing_cmake_is_one_line(tmp_path):
    real_python = Path(sys.base_prefix) / 'bin' / 'python3.11'
    path = _path_with(tmp_path, {'python3.11': real_python, 'make': shutil.which('make'),
                                 'c++': shutil.which('c++')})
    res = _run(path, 'python3.11')
    assert res.returncode != 0
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('make setup: cmake not found')


def test_all_present_passes():
    res = subprocess.run(['bash', str(CHECK), str(Path(sys.base_prefix) / 'bin' / 'python3.11')],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
