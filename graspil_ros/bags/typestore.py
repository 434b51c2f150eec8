"""A rosbags typestore that knows Jazzy's standard types and graspil_interfaces.

The graspil_interfaces definitions are read from the installed ``.msg`` files
(``<prefix>/share/graspil_interfaces/msg`` of the first prefix on AMENT_PREFIX_PATH whose
ament index has the package: the venv, or a colcon install space), falling back to the
source tree's ``msg_defs/msg``, so bags carry exactly the definitions the nodes were built
with.
"""

from functools import lru_cache

from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from rosbags.typesys.store import Typestore

from graspil_ros.share import INTERFACES, share_dirs


def msg_dirs() -> list:
    """Directories searched for graspil_interfaces ``.msg`` files, in order (ament index)."""
    return [d / 'msg' for d in share_dirs(INTERFACES)]


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """Return the shared typestore (Jazzy + graspil_interfaces messages)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for directory in msg_dirs():
        files = sorted(directory.glob('*.msg'))
        if files:
            types = {}
            for f in files:
                types.update(get_types_from_msg(f.read_text(), f'{INTERFACES}/msg/{f.stem}'))
            store.register(types)
            return store
    raise FileNotFoundError(
        f'no {INTERFACES} .msg files in {[str(d) for d in msg_dirs()]} (the prefixes on '
        'AMENT_PREFIX_PATH that register it, then the source tree): run `make setup`, or '
        '`colcon build` and `source install/setup.bash`')
