"""Finding rosbag2 bags on disk: the one place that says what a bag is.

A rosbag2 bag is a directory holding its storage file (``*.mcap`` or ``*.db3``) and, once
its recorder closed it, ``metadata.yaml``. A bag without ``metadata.yaml`` is *incomplete*:
still being recorded, or its recorder died (:mod:`graspil_ros.bags.recover` makes it
readable again). The learner, the demonstration loader, the exporter, ``graspil reindex``
and the experiments all find their bags with :func:`find_bags`.
"""

from pathlib import Path
from typing import Iterable

#: Suffixes of the rosbag2 storage files this package reads and writes.
STORAGE_SUFFIXES = ('.mcap', '.db3')


class BagPathError(ValueError):
    """A path does not name a bag (or a directory of bags); the text says what to do."""


def storage_files(path: Path | str) -> list[Path]:
    """Return the storage files (``*.mcap``, ``*.db3``) directly inside ``path``, sorted."""
    path = Path(path)
    if not path.is_dir():
        return []
    return sorted(p for p in path.iterdir() if p.is_file() and p.suffix in STORAGE_SUFFIXES)


def is_complete(path: Path | str) -> bool:
    """Tell whether ``path`` is a bag with its ``metadata.yaml`` (closed or recovered)."""
    return (Path(path) / 'metadata.yaml').is_file()


def is_bag(path: Path | str) -> bool:
    """Tell whether ``path`` is a bag directory, complete or not (metadata.yaml or storage)."""
    path = Path(path)
    return path.is_dir() and (is_complete(path) or bool(storage_files(path)))


def bag_root(path: Path | str, complete: bool = True) -> Path:
    """Return the bag directory that ``path`` names (the directory, or its storage file).

    With ``complete`` (the default) an incomplete bag is refused with a message saying how
    to recover it. Raise :class:`BagPathError` if ``path`` is not a bag.
    """
    path = Path(path).expanduser()
    if not path.exists():
        raise BagPathError(f'{path}: no such bag file or directory; check the path')
    if path.is_file():
        if path.suffix in STORAGE_SUFFIXES and is_bag(path.parent):
            path = path.parent
        else:
            raise BagPathError(f'{path}: not a rosbag2 bag (a bag is a directory with a '
                               'metadata.yaml, or its .mcap/.db3 file); give the bag '
                               'directory')
    if not is_bag(path):
        raise BagPathError(f'{path}: a directory without metadata.yaml, so not a bag')
    if complete and not is_complete(path):
        raise BagPathError(f'{path}: an incomplete bag (a storage file but no metadata.yaml): '
                           'it is still being recorded, or its recorder died; wait for '
                           '~/stop or recover it (graspil reindex)')
    return path


def _bags_under(directory: Path, recursive: bool) -> list[Path]:
    """Bag directories below ``directory`` (children, or any depth), in sorted order."""
    found = []
    for child in sorted(p for p in directory.iterdir() if p.is_dir()):
        if is_bag(child):
            found.append(child)
        elif recursive:
            found += _bags_under(child, recursive)
    return found


def find_bags(entries: Iterable[Path | str] | Path | str, complete: bool = True,
              skipped: list | None = None, recursive: bool = False) -> list[Path]:
    """Expand bags and directories of bags into a list of bag directories (resolved, unique).

    Each entry is a bag directory, a bag's storage file, or a directory holding bags (its
    children; with ``recursive``, at any depth). With ``complete`` (the default), incomplete
    bags found inside a directory are left out and appended to ``skipped`` (if a list is
    given), and an incomplete bag named directly is an error; with ``complete=False`` they
    are returned too (for recovery and export). Raise :class:`BagPathError` naming the entry
    that holds no bag.
    """
    if isinstance(entries, (str, Path)):
        entries = [entries]
    found = []
    for entry in entries:
        path = Path(entry).expanduser()
        if not path.exists():
            raise BagPathError(f'{path}: no such bag file or directory; check the path')
        if path.is_file() or is_bag(path):
            found.append(bag_root(path, complete))
            continue
        bags = _bags_under(path, recursive)
        if complete:
            if skipped is not None:
                skipped += [p for p in bags if not is_complete(p)]
            bags = [p for p in bags if is_complete(p)]
        if not bags:
            raise BagPathError(f'{path}: no rosbag2 bags in this directory (no '
                               'subdirectory has a metadata.yaml); record '
                               'demonstrations into it or name the bags')
        found += bags
    unique = list(dict.fromkeys(p.resolve() for p in found))
    if not unique:
        raise BagPathError('no bags given; name demonstration bags or a directory')
    return unique
