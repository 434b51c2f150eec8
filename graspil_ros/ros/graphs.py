"""Named node graphs as data: ``config/launch/<name>.yaml``, run by ``graspil launch``.

A graph file holds a ``description``, its ``arguments`` (launch arguments, set on the
command line as ``name:=value``; one without a default must be given) and ``launch``, the
ordered list of processes to start. Each entry is a graspil node or a command:

.. code-block:: yaml

    - node: controller                 # executable lib/graspil_ros/controller
      name: controller                 # optional node-name remap (-r __node:=...)
      params_files: [default]          # default = config/<node>.yaml; more files in order
      parameters: {lockstep: true}     # -p overrides on top of the files
      remaps: {/a: /b}                 # -r /a:=/b
      when: {devices: emulated}        # started only when every argument has that value
      wait: {services: [/controller/reproduce], topics: [...]}
    - exec: graspil                    # a command: graspil (its CLI) or an executable
      args: [emulate, cyberglove, --pty, $(run_dir)/glove.tty]
      label: cyberglove_emulator       # its name in the log prefix
      wait: {paths: [$(run_dir)/glove.tty]}

Strings may use ``$(arg NAME)`` (a launch argument) and ``$(run_dir)`` (a scratch directory
of this launch, e.g. for the emulators' pseudo-terminals). A node without ``wait`` is up
when its parameter services appear. ``-p node.key:=value`` on the command line overrides a
parameter of the entry labelled ``node``. The same graphs ship as ``launch/<name>.launch.py``
for ``ros2 launch graspil_ros <name>.launch.py`` on a ROS install (a test compares them).

:func:`resolve` is pure (yaml only); :class:`Launcher` runs a resolved graph through
:class:`graspil_ros.ros.launch.Graph`, the machinery the tests use.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
import re
import signal
import sys
import threading
import time
from typing import Dict, Iterator, List, Optional, Tuple

import yaml

from graspil_ros import share

GRAPH_DIR = 'config/launch'
_SUBST = re.compile(r'\$\((arg) ([A-Za-z_][A-Za-z0-9_]*)\)|\$\((run_dir)\)')
_ENTRY_KEYS = {'node', 'exec', 'name', 'label', 'params_files', 'parameters', 'remaps',
               'args', 'when', 'wait'}


class GraphError(ValueError):
    """A graph that does not exist, a bad graph file or bad launch arguments."""


class NamesTakenError(GraphError):
    """The graph's node names are taken on the domain already: nothing was started."""


@dataclass
class Entry:
    """One process of a resolved graph."""

    label: str
    node: Optional[str] = None            # a graspil node executable
    command: Optional[List[str]] = None   # or a command line
    name: Optional[str] = None
    params_files: List[str] = field(default_factory=list)
    parameters: Dict[str, object] = field(default_factory=dict)
    remaps: Dict[str, str] = field(default_factory=dict)
    args: List[str] = field(default_factory=list)
    wait_topics: List[str] = field(default_factory=list)
    wait_services: List[str] = field(default_factory=list)
    wait_paths: List[str] = field(default_factory=list)


def graph_files() -> Dict[str, Path]:
    """``{name: path}`` of every graph (installed first, then the source tree's)."""
    found = {}
    for base in share.share_dirs(share.PACKAGE):
        directory = base / GRAPH_DIR
        if directory.is_dir():
            for path in sorted(directory.glob('*.yaml')):
                found.setdefault(path.stem, path)
    return dict(sorted(found.items()))


def load(name: str) -> dict:
    """Return the graph ``name`` as data; GraphError lists the known graphs if it is none."""
    files = graph_files()
    if name not in files:
        known = '\n'.join(f'  {n:12s} {describe(p)}' for n, p in files.items())
        raise GraphError(f'no graph {name!r}; the known graphs are:\n{known}')
    spec = yaml.safe_load(files[name].read_text()) or {}
    check(spec, files[name])
    return spec


def describe(path: Path) -> str:
    """Return a graph file's description on one line."""
    try:
        text = (yaml.safe_load(Path(path).read_text()) or {}).get('description', '')
    except yaml.YAMLError:
        return '(unreadable graph file)'
    return ' '.join(str(text).split())


def check(spec: dict, where='graph') -> None:
    """Raise GraphError on a malformed graph ``spec``."""
    if not isinstance(spec.get('launch'), list) or not spec['launch']:
        raise GraphError(f'{where}: needs a non-empty `launch:` list')
    for i, e in enumerate(spec['launch']):
        if not isinstance(e, dict) or ('node' in e) == ('exec' in e):
            raise GraphError(f'{where}: launch[{i}] must have exactly one of node: / exec:')
        unknown = set(e) - _ENTRY_KEYS
        if unknown:
            raise GraphError(f'{where}: launch[{i}] has unknown keys {sorted(unknown)}')
    for name, arg in (spec.get('arguments') or {}).items():
        if not isinstance(arg, dict):
            raise GraphError(f'{where}: argument {name!r} must be a mapping')


def parse_assignments(words: List[str], what: str) -> Dict[str, str]:
    """``['a:=1', 'b.c:=x']`` -> ``{'a': '1', 'b.c': 'x'}``; GraphError on a bad word."""
    out = {}
    for word in words:
        key, sep, value = word.partition(':=')
        if not sep or not key:
            raise GraphError(f'{what} {word!r} is not KEY:=VALUE')
        out[key] = value
    return out


def _substitute(value, arguments, run_dir):
    if isinstance(value, str):
        def one(m):
            if m.group(3):
                return str(run_dir)
            return str(arguments[m.group(2)])
        return _SUBST.sub(one, value)
    if isinstance(value, list):
        return [_substitute(v, arguments, run_dir) for v in value]
    if isinstance(value, dict):
        return {k: _substitute(v, arguments, run_dir) for k, v in value.items()}
    return value


def resolve(spec: dict, arguments: Dict[str, str], overrides: Dict[str, str],
            run_dir, names: Optional[Dict[str, str]] = None) -> List[Entry]:
    """Return the entries of ``spec`` to start, with arguments and ``-p`` overrides applied.

    ``arguments`` are ``name:=value`` launch arguments, ``overrides`` ``node.key:=value``
    parameter overrides, ``names`` ``{label: node name}`` (``--name hand_sim:=sim_b``: the
    node runs under that name, its private topics and services with it, which the entry's
    own waits follow; the other nodes are pointed at it with ``-p``). GraphError names an
    unknown argument, a missing one, a value outside an argument's choices, or an override
    or a name of a node the graph does not start.
    """
    declared = spec.get('arguments') or {}
    unknown = sorted(set(arguments) - set(declared))
    if unknown:
        raise GraphError(f'unknown argument(s) {unknown}; this graph takes: '
                         + (', '.join(f'{k}:=' for k in declared) or 'none'))
    values = {}
    for name, arg in declared.items():
        if name in arguments:
            value = arguments[name]
        elif 'default' in arg:
            value = str(arg['default'])
        else:
            raise GraphError(f'argument {name!r} is required: add {name}:=VALUE '
                             f'({arg.get("description", "")})')
        choices = [str(c) for c in arg.get('choices') or []]
        if choices and value not in choices:
            raise GraphError(f'argument {name}:={value} is not one of {choices}')
        values[name] = value
    for value in list(values.values()):
        for m in _SUBST.finditer(value):
            if m.group(2) and m.group(2) not in values:
                raise GraphError(f'a default refers to an unknown argument {m.group(2)!r}')
    entries = []
    for raw in spec['launch']:
        when = {k: str(v) for k, v in (raw.get('when') or {}).items()}
        bad = sorted(set(when) - set(values))
        if bad:
            raise GraphError(f'`when:` tests undeclared argument(s) {bad}')
        if any(values[k] != v for k, v in when.items()):
            continue
        for m in _SUBST.finditer(yaml.safe_dump(raw)):
            if m.group(2) and m.group(2) not in values:
                raise GraphError(f'$(arg {m.group(2)}) is not a declared argument')
        e = _substitute(raw, values, run_dir)
        wait = e.get('wait') or {}
        node = e.get('node')
        entry = Entry(
            label=str(e.get('label') or e.get('name') or node or Path(e['exec']).name),
            node=node, command=None if node else [str(e['exec'])],
            name=e.get('name'), params_files=[str(p) for p in
                                              e.get('params_files', ['default'] if node
                                                    else [])],
            parameters=dict(e.get('parameters') or {}), remaps=dict(e.get('remaps') or {}),
            args=[str(a) for a in e.get('args') or []],
            wait_topics=list(wait.get('topics') or []),
            wait_services=list(wait.get('services') or []),
            wait_paths=list(wait.get('paths') or []))
        if node and not (entry.wait_topics or entry.wait_services):
            entry.wait_services = [f'/{entry.name or node}/get_parameters']
        entries.append(entry)
    labels = {e.label: e for e in entries}
    for key, value in overrides.items():
        label, dot, param = key.partition('.')
        if not dot or not param:
            raise GraphError(f'-p {key}:={value}: write NODE.PARAMETER:=VALUE')
        if label not in labels or labels[label].node is None:
            raise GraphError(f'-p {key}:={value}: this graph starts no node {label!r}; its '
                             f'nodes: {[e.label for e in entries if e.node]}')
        labels[label].parameters[param] = value
    for label, name in (names or {}).items():
        if label not in labels or labels[label].node is None:
            raise GraphError(f'--name {label}:={name}: this graph starts no node {label!r}; '
                             f'its nodes: {[e.label for e in entries if e.node]}')
        if not re.fullmatch(r'[A-Za-z][A-Za-z0-9_]*', name):
            raise GraphError(f'--name {label}:={name}: a node name is a letter, then letters, '
                             'digits and _')
        e = labels[label]
        old, new = f'/{e.name or e.node}/', f'/{name}/'
        e.wait_topics = [t.replace(old, new, 1) if t.startswith(old) else t
                         for t in e.wait_topics]
        e.wait_services = [t.replace(old, new, 1) if t.startswith(old) else t
                           for t in e.wait_services]
        e.name = name
    return entries


def flatten_parameters(tree: dict, prefix: str = '') -> Iterator[Tuple[str, object]]:
    """Yield ``(dotted name, value)`` of a ``ros__parameters`` mapping (nested: ``a.b``)."""
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from flatten_parameters(value, f'{prefix}{key}.')
        else:
            yield prefix + key, value


def _file_settings(entry: Entry, path: Path) -> dict:
    """``{key: value}`` a parameter file gives ``entry``'s node (its name, or ``/**``)."""
    data = yaml.safe_load(Path(path).read_text()) or {}
    name = entry.name or entry.node
    out = {}
    for key in ('/**', name, f'/{name}'):
        block = data.get(key) if isinstance(data, dict) else None
        if isinstance(block, dict) and isinstance(block.get('ros__parameters'), dict):
            out.update(dict(flatten_parameters(block['ros__parameters'])))
    return out


def check_parameters(entries: List[Entry], overrides: Dict[str, str], table_of) -> None:
    """Check every parameter each node entry will get against the node's table.

    ``table_of(node)`` returns the node's :class:`~graspil_ros.ros.params.Param` rows.
    Parameter files, the graph's ``parameters:`` and the ``-p`` ``overrides`` are checked
    as the node would (:func:`~graspil_ros.ros.params.coerce`): a key the node does not
    declare is refused with the closest declared names, a value of the wrong type or out
    of its range with the row's reason. The accepted values of the entries' parameters
    are stored back in the node's type (``-p object.mass:=1`` becomes 1.0, which the node
    accepts). Raises GraphError listing every problem, one per line, before anything
    starts.
    """
    from graspil_ros.ros.params import closest, coerce, COMMON

    problems = []
    for e in entries:
        if not e.node:
            continue
        table = table_of(e.node)
        rows = {p.name: p for p in table}
        given = [(str(params_file_path(e, f)), k, v, False) for f in e.params_files
                 for k, v in _file_settings(e, params_file_path(e, f)).items()]
        given += [(f'-p {e.label}.{k}:={v}' if f'{e.label}.{k}' in overrides else
                   f'{e.label}: {k}: {v}', k, v, True) for k, v in e.parameters.items()]
        for where, key, value, ours in given:
            if key in COMMON:
                continue
            row = rows.get(key)
            if row is None:
                near = closest(key, table)
                problems.append(f'{where}: {e.node} declares no parameter {key!r}'
                                + (f'; the closest: {", ".join(near)}' if near else ''))
                continue
            typed = value            # a text is YAML, as ros2 run's -p reads it
            if isinstance(value, str):
                try:
                    typed = yaml.safe_load(value)
                except yaml.YAMLError:
                    typed = value
                typed = value if typed is None else typed
            checked, error = coerce(row, typed)
            if error:
                problems.append(f'{where}: {e.node}: {error}')
            elif ours:                  # passed as -p key:=text, which rcl reads as YAML
                if isinstance(checked, str) and typed != checked:
                    checked = "'" + checked.replace("'", "''") + "'"    # 123 stays a text
                e.parameters[key] = checked
    if problems:
        raise GraphError('\n'.join(problems))


def params_file_path(entry: Entry, item: str) -> Path:
    """Return the parameter file ``item`` of ``entry``.

    ``default`` is config/<node>.yaml; otherwise a path of the user's, or one relative to
    the package share directory (``config/x.yaml``).
    """
    if item == 'default':
        found = share.find_share_file(share.PACKAGE, f'config/{entry.node}.yaml')
    else:
        user = Path(item).expanduser()
        found = user if user.exists() else share.find_share_file(share.PACKAGE, item)
    if found is None:
        raise GraphError(f'{entry.label}: parameter file {item!r} not found')
    return found


def command_of(entry: Entry) -> List[str]:
    """Return the command line of an ``exec:`` entry.

    ``graspil`` is this interpreter's CLI, any other name an executable of lib/graspil_ros/
    or of PATH.
    """
    exe = entry.command[0]
    if exe == 'graspil':
        return [sys.executable, '-m', 'graspil_ros.cli', *entry.args]
    found = share.executable(exe)
    return [str(found or exe), *entry.args]


def start_entries(graph, entries: List[Entry], timeout: float = 60.0) -> list:
    """Start every entry on ``graph`` (a :class:`graspil_ros.ros.launch.Graph`) in order.

    An entry's ``wait_paths`` (the emulators' links) are waited for before the next entry
    starts (a driver opens them); then every entry's topics and services, all processes
    watched. Returns the :class:`~graspil_ros.ros.launch.NodeProcess` list. Raises
    RuntimeError when a process exits during start-up, TimeoutError when something does
    not appear within ``timeout`` s, GraphError for a missing parameter file.
    """
    started = []
    for e in entries:
        if e.node:
            files = [params_file_path(e, f) for f in e.params_files]
            proc = graph.start(e.node, name=e.name, label=e.label, params=e.parameters,
                               params_file=files or None, remaps=e.remaps, args=e.args)
        else:
            proc = graph.start(command_of(e), label=e.label, params_file=None)
        proc.provider = bool(e.wait_paths)     # stopped after the others (Graph.interrupt_all)
        started.append((e, proc))
        if e.wait_paths:
            _wait_paths(e, proc, timeout)
    for e, _ in started:
        graph.wait_for(topics=e.wait_topics, services=e.wait_services, timeout=timeout,
                       watch=[p for _, p in started])
    for e, proc in started:
        if e.node:
            _wait_own(graph, e, proc, timeout)
    return [p for _, p in started]


def node_name(entry: Entry) -> str:
    """Return the fully qualified name of an entry's node (``/`` + its name)."""
    return f'/{entry.name or entry.node}'


def _wait_own(graph, entry: Entry, proc, timeout: float) -> None:
    """Wait until ``proc`` itself holds the entry's node name (ros/registry.py).

    Its topics and services in the graph are not enough: another graph's node of the same
    name serves them too. Raises RuntimeError when the process exits first, TimeoutError
    when the name stays another process's (or nobody's) for ``timeout`` s.
    """
    from graspil_ros.ros import registry
    name = node_name(entry)
    deadline = time.monotonic() + timeout
    while True:
        held = registry.holder(graph.domain_id, name)
        if held is not None and held.pid == proc.pid:
            return
        if not proc.alive():
            raise RuntimeError(f'{entry.label} exited with code {proc.popen.returncode} '
                               f'before it held the node name {name}')
        if time.monotonic() > deadline:
            who = held.describe() if held else 'no process'
            raise TimeoutError(f'{entry.label} (pid {proc.pid}) did not come up as {name} '
                               f'within {timeout:g} s: {who} holds that name')
        time.sleep(0.02)


def taken(graph, entries: List[Entry], settle: float = 0.3, least: float = 1.0,
          most: float = 3.0) -> List[str]:
    """Return why each of ``entries``' node names is taken on the graph's domain already.

    A name a live process of this host holds (ros/registry.py) names that process; a name
    only the DDS graph knows (a node of another host, or not a graspil node) is said so.
    The graph is read once the probe's view of it has not changed for ``settle`` s, at
    least ``least`` s after this call and at most ``most`` s (discovery has no end signal:
    a node that takes longer to be discovered is missed).
    """
    from graspil_ros.ros import registry
    start = time.monotonic()
    seen, since = None, start
    while True:
        now = time.monotonic()
        names = {f'{ns.rstrip("/")}/{n}' for n, ns in graph.node.get_node_names_and_namespaces()}
        if names != seen:
            seen, since = names, now
        elif now - start >= least and now - since >= settle:
            break
        if now - start >= most:
            break
        graph.executor.spin_once(timeout_sec=0.05)
    mine, other = {}, []
    for e in entries:
        if not e.node:
            continue
        name = node_name(e)
        held = registry.holder(graph.domain_id, name)
        if held is not None:            # grouped by who started them (one launcher, often)
            mine.setdefault((held.host, held.parent_pid, held.parent), []).append(
                (name, held))
        elif name in seen:
            other.append(name)
    out = [f'{", ".join(f"{n} (pid {h.pid})" for n, h in group)} run already on '
           f'ROS_DOMAIN_ID {graph.domain_id}, on this host ({host})'
           + (f', started by pid {ppid} ({registry.short(parent)})' if ppid else '')
           for (host, ppid, parent), group in mine.items()]
    if other:
        out.append(f'{", ".join(other)} run already on ROS_DOMAIN_ID {graph.domain_id}, not '
                   'as graspil nodes of this host (another host, or another program; '
                   f'`ros2 node info {other[0]}` says more)')
    return out


def _wait_paths(entry: Entry, proc, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not all(Path(p).exists() for p in entry.wait_paths):
        if not proc.alive():
            raise RuntimeError(f'{entry.label} exited with code {proc.popen.returncode} '
                               f'before {entry.wait_paths} appeared')
        if time.monotonic() > deadline:
            raise TimeoutError(f'{entry.wait_paths} did not appear within {timeout} s')
        time.sleep(0.02)


class Launcher:
    """Run a resolved graph in the foreground until SIGINT / SIGTERM or every process ends.

    Every process's output is printed line by line behind ``[label]``; a process that exits
    is reported with its exit code and its log; at the end (a signal, or nothing left
    running) every process is stopped (SIGINT to all at once, then SIGTERM, then SIGKILL)
    and waited for. A process still running 5 s after the SIGINT is named, a graspil node
    with the log that its threads' stacks went to (``NodeProcess.dump_stacks``); one that
    had to be killed is an error (exit code 1: its clean-up did not run).
    """

    def __init__(self, name, entries, log_dir, out=None, timeout=60.0):
        self.name = name
        self.entries = entries
        self.log_dir = Path(log_dir)
        self.out = out or sys.stdout
        self.timeout = timeout
        self._lock = threading.RLock()      # a signal may stop a say() half way
        self.graph = None
        self.reported = set()
        self.failed = False         # a process exited with an error before the stop

    def say(self, label, text):
        """Print one line behind ``[label]``."""
        with self._lock:
            self.out.write(f'[{label}] {text}\n')
            self.out.flush()

    def run(self) -> int:
        """Start, supervise, stop; return 0 after a clean stop, 1 if a process failed."""
        from graspil_ros.ros.launch import Graph, INTERRUPT_WAIT

        def terminate(signum, _frame):
            raise KeyboardInterrupt(signal.Signals(signum).name)

        previous = {s: signal.signal(s, terminate) for s in (signal.SIGINT, signal.SIGTERM)}
        code = 0
        try:
            self.graph = Graph(log_dir=self.log_dir, isolated=False, echo=self.say,
                               probe_name=f'graspil_launch_{os.getpid()}')
            problems = taken(self.graph, self.entries)
            if problems:
                raise NamesTakenError(
                    f'graph {self.name} not started: ' + '; '.join(problems) + '. Stop that '
                    'graph first (Ctrl-C in its terminal), start this one on another '
                    'ROS_DOMAIN_ID (export ROS_DOMAIN_ID=N in both terminals), or run a node '
                    'under another name (--name LABEL:=NAME)')
            self.say('launch', f'graph {self.name}: {len(self.entries)} processes, '
                     f'ROS_DOMAIN_ID={self.graph.domain_id}, logs in {self.log_dir}')
            self._start_all()
            self.say('launch', f'graph {self.name} is up: '
                     + ', '.join(f'{p.name} (pid {p.pid})' for p in self.graph.processes)
                     + '; Ctrl-C stops it')
            code = self._supervise()
        except KeyboardInterrupt as stop:
            self._report_exits()
            self.say('launch', f'{stop or "SIGINT"}: stopping every process')
        except NamesTakenError as refused:     # a refusal, not a failure: nothing ran
            print(f'graspil launch: {refused}', file=sys.stderr, flush=True)
            code = 2
        except (GraphError, RuntimeError, TimeoutError, FileNotFoundError) as error:
            self.say('launch', f'ERROR: {error}')
            code = 1
        finally:
            for s in previous:                # a second Ctrl-C must not cut the clean-up
                signal.signal(s, signal.SIG_IGN)
            if self.graph is not None:
                if code == 0 and self.failed:
                    code = 1
                running = [p for p in self.graph.processes if p.alive()]
                for p, asked in self.graph.interrupt_all():
                    where = (f"its threads' stacks are in {p.log_path}" if asked else
                             'it prints no stacks (not a graspil node)')
                    self.say('launch', f'WARNING: {p.name} (pid {p.pid}) did not stop within '
                             f'{INTERRUPT_WAIT:g} s of SIGINT; {where}')
                self.graph.shutdown()
                for p in running:           # one line per process this stop ended
                    if p.alive():
                        continue
                    self.reported.add(p.pid)
                    self.say('launch', f'{p.name} (pid {p.pid}) stopped: exit code '
                             f'{p.popen.returncode}')
                    if p.popen.returncode == -signal.SIGKILL:   # its clean-up did not run
                        self.say('launch', f'ERROR: {p.name} (pid {p.pid}) had to be killed')
                        code = 1
                left = [p for p in self.graph.processes if p.alive()]
                if left:
                    self.say('launch', f'ERROR: still running: {[p.pid for p in left]}')
                    code = 1
                elif self.graph.processes:
                    self.say('launch', 'every process stopped')
            for s, handler in previous.items():
                signal.signal(s, handler)
        return code

    def _start_all(self):
        try:
            start_entries(self.graph, self.entries, self.timeout)
        except RuntimeError:            # a process exited: its output is above
            self._report_exits()
            raise RuntimeError(f'graph {self.name} did not come up: a process exited during '
                               'start-up') from None

    def _report_exits(self):
        for p in self.graph.processes:
            if p.pid not in self.reported and not p.alive():
                self.reported.add(p.pid)
                rc = p.popen.returncode
                self.failed |= rc != 0
                self.say('launch', f'{"ERROR: " if rc else ""}{p.name} (pid {p.pid}) '
                         f'{"died" if rc else "exited"} with exit code {rc}'
                         + (f'; its log: {p.log_path}' if rc else ''))

    def _supervise(self):
        while True:
            self._report_exits()
            if not any(p.alive() for p in self.graph.processes):
                self.say('launch', 'no process left running')
                return 1 if self.failed else 0
            time.sleep(0.2)


def run_dir_for(name: str) -> Path:
    """Make a fresh scratch directory for one launch of graph ``name``."""
    import tempfile
    return Path(tempfile.mkdtemp(prefix=f'graspil_{name}_'))


def log_dir_for(name: str) -> Path:
    """``$ROS_LOG_DIR`` or ``~/.ros/log``, then ``graspil_launch/<name>-<time>-<pid>``."""
    if os.environ.get('ROS_LOG_DIR'):
        base = Path(os.environ['ROS_LOG_DIR']).expanduser()
    else:
        base = Path(os.environ.get('ROS_HOME') or '~/.ros').expanduser() / 'log'
    return base / 'graspil_launch' / f'{name}-{time.strftime("%Y%m%dT%H%M%S")}-{os.getpid()}'
