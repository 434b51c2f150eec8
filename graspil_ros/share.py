"""Where installed package data is: the ament index, on every prefix of AMENT_PREFIX_PATH.

Both routes install the same layout under a prefix: the venv that ``make setup`` builds
(the PyPI Jazzy wheels use it as their ROS prefix) and a colcon install space
(``install/<pkg>`` after ``source install/setup.bash``). A package's data is at
``<prefix>/share/<package>/`` and its executables at ``<prefix>/lib/<package>/`` of the first
prefix that registers the package in the ament resource index (the overlay order
``setup.bash`` gives AMENT_PREFIX_PATH). The source tree next to this package is the last
resort (tests and a checkout used in place). Pure Python: ament_index_python, no rclpy.
"""

import os
from pathlib import Path
import sys
from typing import List, Optional

from ament_index_python.search_paths import get_search_paths

PACKAGE = 'graspil_ros'
INTERFACES = 'graspil_interfaces'
#: The source tree's root (this checkout), used when nothing is installed.
SOURCE_ROOT = Path(__file__).resolve().parents[1]
#: Where each package's installed share data lives in the source tree.
_SOURCE_SHARE = {PACKAGE: SOURCE_ROOT, INTERFACES: SOURCE_ROOT / 'msg_defs'}


def prefixes() -> List[Path]:
    """Return every ament prefix, in overlay order (sys.prefix if AMENT_PREFIX_PATH is unset)."""
    try:
        paths = [Path(p) for p in get_search_paths()]
    except OSError:             # AMENT_PREFIX_PATH unset or empty
        paths = []
    if not paths:
        paths = [Path(sys.prefix)]
    return paths


def package_prefixes(package: str) -> List[Path]:
    """Return the prefixes whose ament index registers ``package``, in overlay order."""
    marker = Path('share') / 'ament_index' / 'resource_index' / 'packages' / package
    return [p for p in prefixes() if (p / marker).is_file()]


def share_dirs(package: str) -> List[Path]:
    """``<prefix>/share/<package>`` of every prefix that has it, then the source tree's."""
    dirs = [p / 'share' / package for p in package_prefixes(package)]
    source = _SOURCE_SHARE.get(package)
    if source is not None and source.is_dir():
        dirs.append(source)
    return dirs


def find_share_file(package: str, relative: str) -> Optional[Path]:
    """Return the first ``<share>/<relative>`` that exists (see :func:`share_dirs`)."""
    for base in share_dirs(package):
        path = base / relative
        if path.exists():
            return path
    return None


def searched(package: str, relative: str) -> List[str]:
    """Return the paths :func:`find_share_file` looks at, for error messages."""
    return [str(base / relative) for base in share_dirs(package)] or [
        f'<no prefix on AMENT_PREFIX_PATH={os.environ.get("AMENT_PREFIX_PATH", "")!r} '
        f'registers {package}>/share/{package}/{relative}']


def config_path(name: str) -> Path:
    """Installed ``config/<name>`` of graspil_ros (or the source tree's); raise if none."""
    path = find_share_file(PACKAGE, f'config/{name}')
    if path is None:
        where = searched(PACKAGE, f'config/{name}')
        raise FileNotFoundError(f'config/{name} not found in {where}; '
                                'run `make setup` (venv) or `colcon build` and source '
                                'install/setup.bash (ROS install)')
    return path


def executable(name: str, package: str = PACKAGE) -> Optional[Path]:
    """``<prefix>/lib/<package>/<name>`` of the first prefix that has it, else None."""
    candidates = [p / 'lib' / package / name for p in package_prefixes(package)]
    candidates.append(Path(sys.prefix) / 'lib' / package / name)
    for path in candidates:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    return None
