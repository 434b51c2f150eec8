"""Real-time scheduling (SCHED_FIFO) of a process's threads, asked for and read back (no rclpy).

A 1 kHz loop on a busy host is preempted by every other runnable process for whole CFS time
slices (several ms on 2 cores); the ROS convention for a loop that must survive that is
real-time scheduling: ros2_control's controller_manager takes a ``thread_priority``
(default 50), switches its update thread to SCHED_FIFO and warns and goes on without it
when the OS refuses. :func:`realtime_process` does that for every thread of this process
(the DDS receive threads too: a state that has arrived must be handed on at once), and
:func:`thread_scheduling` reads back what each thread of any process really runs with,
from ``/proc/<pid>/task/<tid>/stat`` (the report says what the kernel holds, never what was
asked). ``sched_setscheduler`` sets one thread; a thread started later inherits its
creator's policy, so threads made after the call run SCHED_FIFO as well.

A SCHED_FIFO thread runs until it blocks: a loop that never sleeps would hold its core
(the kernel's real-time throttling, ``kernel.sched_rt_runtime_us``, leaves the others 5 %
by default). Ask for it only for loops paced by a clock or by messages. The throttling is
counted per CPU: two real-time processes that together need more than one CPU can meet on
one and be stopped for the rest of the second (50 ms); pinning each to its own CPU
(``cpus``, ros2_control's ``cpu_affinity``) keeps them apart.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path

#: the policies of ``/proc/<pid>/task/<tid>/stat`` (sched(7))
POLICIES = {0: 'SCHED_OTHER', 1: 'SCHED_FIFO', 2: 'SCHED_RR', 3: 'SCHED_BATCH',
            5: 'SCHED_IDLE', 6: 'SCHED_DEADLINE'}

#: what the OS needs to grant SCHED_FIFO (said in every refusal)
NEEDS = 'CAP_SYS_NICE, or an rtprio limit (ulimit -r, limits.conf rtprio) at least the priority'


@dataclass(frozen=True)
class ThreadScheduling:
    """One thread: its id, name (``comm``), policy name and real-time priority (0-99)."""

    tid: int
    name: str
    policy: str
    priority: int


def thread_scheduling(pid: int | None = None) -> list[ThreadScheduling]:
    """Return the scheduling of every thread of process ``pid`` (default: this one).

    Read from ``/proc/<pid>/task/<tid>/stat`` (fields 40 ``rt_priority`` and 41
    ``policy``); a thread that ends while it is read is left out. Raises
    FileNotFoundError if the process does not exist.
    """
    base = Path('/proc') / str(os.getpid() if pid is None else pid) / 'task'
    out = []
    for entry in sorted(base.iterdir(), key=lambda p: int(p.name)):
        try:
            text = (entry / 'stat').read_text()
        except (FileNotFoundError, ProcessLookupError):
            continue
        head, tail = text.rsplit(')', 1)        # the name may hold spaces and parentheses
        fields = tail.split()                   # fields[0] is field 3 (state)
        policy = int(fields[38])
        out.append(ThreadScheduling(int(entry.name), head.split('(', 1)[1],
                                    POLICIES.get(policy, f'policy {policy}'),
                                    int(fields[37])))
    return out


@dataclass
class Scheduling:
    """What a process asked for and what its threads got (:func:`realtime_process`)."""

    requested: int                  # the SCHED_FIFO priority asked for (0: default scheduling)
    threads: list = field(default_factory=list)     # ThreadScheduling, read back
    refused: str = ''               # the OS's refusal, '' if none
    cpus: tuple = ()                # the CPUs asked for (): every CPU)
    allowed: tuple = ()             # the CPUs the calling thread may run on, read back

    @property
    def realtime(self) -> int:
        """How many threads run SCHED_FIFO at the requested priority."""
        return sum(t.policy == 'SCHED_FIFO' and t.priority == self.requested
                   for t in self.threads)

    @property
    def granted(self) -> bool:
        """True when real-time was asked for and every thread got it."""
        return bool(self.requested) and self.realtime == len(self.threads) > 0

    def policy(self) -> str:
        """One word for diagnostics: ``SCHED_FIFO 50``, ``SCHED_OTHER``, or a mix."""
        kinds = sorted({(t.policy, t.priority) for t in self.threads})
        return ', '.join(f'{p} {r}' if p in ('SCHED_FIFO', 'SCHED_RR') else p
                         for p, r in kinds) or 'unknown'

    def describe(self) -> str:
        """Return the log line: what was asked and what the threads run with."""
        n = len(self.threads)
        where = (f', on CPU {",".join(map(str, self.allowed))} (cpu_affinity '
                 f'{",".join(map(str, self.cpus))})' if self.cpus else '')
        if not self.requested:
            return (f'scheduling: default ({self.policy()} on {n} threads; thread_priority '
                    f'0){where}')
        if self.granted:
            return f'scheduling: SCHED_FIFO priority {self.requested} on all {n} threads{where}'
        why = f'refused by the OS ({self.refused}); ' if self.refused else ''
        return (f'scheduling: SCHED_FIFO priority {self.requested} {why}the threads run '
                f'{self.policy()} ({self.realtime} of {n} real-time); needs {NEEDS}{where}')


def set_fifo(priority: int, tid: int = 0) -> None:
    """Give thread ``tid`` (0: the calling thread) SCHED_FIFO at ``priority`` (1-99).

    Raises OSError (PermissionError when the OS refuses, see :data:`NEEDS`).
    """
    os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))


def realtime_process(priority: int, cpus: tuple = ()) -> Scheduling:
    """Give every thread of this process SCHED_FIFO at ``priority``; return what they got.

    ``priority`` 0 changes nothing (default scheduling). ``cpus``: the CPU numbers every
    thread is pinned to (empty: no pinning); a CPU this machine does not have raises
    ValueError. The threads are walked until no
    new one appears (one started meanwhile inherits from a thread already set, or is set on
    the next walk). A refusal stops the walk and is returned, not raised: the process runs
    on with whatever its threads have, and :meth:`Scheduling.describe` says so.

    Raises ValueError for a priority outside 0-99.
    """
    if not 0 <= priority <= 99:
        raise ValueError(f'thread priority {priority} outside 0-99 (0: default scheduling)')
    cpus = tuple(int(c) for c in cpus)
    have = os.sched_getaffinity(0)
    if set(cpus) - have:
        raise ValueError(f'cpu_affinity {list(cpus)}: this process may run on CPUs '
                         f'{sorted(have)} only')
    if cpus:
        for t in thread_scheduling():
            try:
                os.sched_setaffinity(t.tid, cpus)
            except ProcessLookupError:
                pass
    refused = ''
    if priority:
        done = set()
        for _ in range(5):
            todo = [t.tid for t in thread_scheduling() if t.tid not in done]
            if not todo:
                break
            try:
                for tid in todo:
                    try:
                        set_fifo(priority, tid)
                    except ProcessLookupError:      # the thread ended meanwhile
                        pass
                    done.add(tid)
            except OSError as error:
                refused = f'{type(error).__name__}: {error.strerror or error}'
                break
    return Scheduling(priority, thread_scheduling(), refused, cpus,
                      tuple(sorted(os.sched_getaffinity(0))))
