"""A rosbags typestore that knows Jazzy's standard types and graspil_interfaces.

The graspil_interfaces definitions are read from the installed ``.msg`` files
(``<prefix>/share/graspil_interfaces/msg``), falling back to the source tree's
``msg_defs/msg``, so bags carry exactly the definitions the nodes were built with.
"""

from functools import lru_cache
from pathlib import Path
import sys

from rosbags.typesys import get_types_from_msg, get_typestore, Stores

INTERFACES = 'graspil_interfaces'


def msg_dirs():
    """Directories searched for graspil_interfaces ``.msg`` files, in order."""
    return [Path(sys.prefix) / 'share' / INTERFACES / 'msg',
            Path(__file__).resolve().parents[2] / 'msg_defs' / 'msg']


@lru_cache(maxsize=1)
def typestore():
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
    raise FileNotFoundError(f'no {INTERFACES} .msg files in {[str(d) for d in msg_dirs()]}')
