"""One writer per bag: an exclusive ``flock`` on a lock file inside the bag directory.

A recording (:class:`graspil_ros.bags.writer.BagWriter`) holds the lock of its bag from
the moment it is opened until it is closed; the kernel drops it when the process dies
(SIGKILL, OOM, power loss), so a lock can never outlive its writer. Everything that
would change a bag on disk (recovery at start-up of the recorder, ``graspil reindex``,
``graspil export``) takes the same lock first, non-blocking, and leaves the bag alone if
it cannot: a bag that is being recorded is never recovered, rewritten or swapped.

One window is left: rosbags' Writer creates the bag directory and its storage file itself
(it refuses an existing directory), and the writer takes the lock right after; a recovery
that looks at that bag within those microseconds could take it for an interrupted one.

The lock file :data:`LOCK_FILE` holds the holder's ``host pid purpose`` as text, so a
refusal can say who holds it. ``flock`` locks are per open file: two holders conflict
whether they are two processes or two objects of one process.
"""

import errno
import fcntl
import os
from pathlib import Path
import socket

#: Name of the lock file inside a bag directory (not a storage file: readers ignore it).
LOCK_FILE = '.graspil.lock'


class BagLockedError(OSError):
    """The bag's lock is held by another writer (or recovery); the text says by whom."""


class BagLock:
    """The exclusive lock of one bag directory; a context manager.

    ``acquire()`` creates the lock file if needed and takes the lock without waiting; it
    raises :class:`BagLockedError` naming the holder when someone else has it.
    """

    def __init__(self, bag: Path | str, purpose: str = 'recording') -> None:
        self.bag = Path(bag)
        self.path = self.bag / LOCK_FILE
        self.purpose = purpose
        self._fd = None

    @property
    def held(self) -> bool:
        """True while this object holds the lock."""
        return self._fd is not None

    def acquire(self) -> 'BagLock':
        """Take the lock now or raise :class:`BagLockedError`; return self."""
        if self._fd is not None:
            return self
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            os.close(fd)
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise BagLockedError(errno.EWOULDBLOCK, locked_text(self.bag)) from None
            raise
        os.ftruncate(fd, 0)
        os.write(fd, f'{socket.gethostname()} {os.getpid()} {self.purpose}\n'.encode())
        self._fd = fd
        return self

    def release(self) -> None:
        """Drop the lock (the file stays; an unlocked lock file means nothing)."""
        fd, self._fd = self._fd, None
        if fd is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_UN)
            finally:
                os.close(fd)

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()

    def __del__(self):
        self.release()


def holder(bag: Path | str) -> str:
    """Return the text the lock's last holder wrote (``host pid purpose``), or ''."""
    try:
        return (Path(bag) / LOCK_FILE).read_text().strip()
    except OSError:
        return ''


def is_locked(bag: Path | str) -> bool:
    """Tell whether some writer (another process, or another object here) holds the lock."""
    path = Path(bag) / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except FileNotFoundError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as err:
        if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return True
        raise
    finally:
        os.close(fd)             # closing drops a lock we took
    return False


def locked_text(bag: Path | str) -> str:
    """Return the sentence that says a bag is in use and by whom."""
    who = holder(bag).split()
    by = (f' (host {who[0]}, pid {who[1]}, {" ".join(who[2:]) or "recording"})'
          if len(who) >= 2 else '')
    return (f'{bag} is in use by another writer{by}: its lock {LOCK_FILE} is held; left '
            'untouched. Stop that recording first (~/stop), or wait for it')
