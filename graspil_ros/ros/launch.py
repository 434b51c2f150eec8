"""Run graspil nodes as separate OS processes and wait for them by graph discovery.

This is what launch / launch_testing do on a full ROS install (neither is on PyPI): the
tests, the benchmarks and ``graspil demo`` all start the node graph through it.

* :func:`isolated_domain` picks a ROS_DOMAIN_ID no other graspil run on this machine
  holds (a file lock per id), so parallel test runs never hear each other.
* :class:`NodeProcess` is one node: its executable at ``lib/graspil_ros/<node>`` (the
  ``ros2 run`` layout), its ``config/<node>.yaml``, its log file.
* :class:`Graph` owns an rclpy context on that domain with a probe node, starts nodes and
  waits until their topics and services appear in the graph (no fixed sleeps).
"""

import fcntl
import importlib
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

from graspil_ros import share
from graspil_ros.ros.client import Requests
from graspil_ros.ros.run import STACKS_SIGNAL

PACKAGE = 'graspil_ros'
#: s a node has to end after SIGINT before it is asked for its stacks and escalated on
INTERRUPT_WAIT = 5.0
_LOCK_DIR = Path(tempfile.gettempdir()) / 'graspil_ros_domains'


def prefix():
    """Return the install prefix of graspil_ros.

    The venv with the PyPI wheels, or a colcon install space: the first prefix on
    AMENT_PREFIX_PATH that registers the package.
    """
    found = share.package_prefixes(PACKAGE)
    return found[0] if found else Path(sys.prefix)


def node_executable(name):
    """Path of the ``ros2 run graspil_ros <name>`` executable (through the ament index)."""
    path = share.executable(name)
    if path is None:
        raise FileNotFoundError(f'no executable {prefix() / "lib" / PACKAGE / name}; run '
                                f'`make setup` (unknown node {name!r}?)')
    return path


def config_file(name):
    """Installed ``config/<name>.yaml``, falling back to the source tree's (or None)."""
    return share.find_share_file(PACKAGE, f'config/{name}.yaml')


class DomainLease:
    """A ROS_DOMAIN_ID held through an exclusive lock file until :meth:`release`."""

    def __init__(self, domain_id, handle):
        self.domain_id = domain_id
        self._handle = handle

    def release(self):
        """Give the domain back."""
        if self._handle is not None:
            fcntl.flock(self._handle, fcntl.LOCK_UN)
            self._handle.close()
            self._handle = None


def isolated_domain(first=30, last=120):
    """Lease a domain id in [first, last] that no other process on this machine holds."""
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = first + os.getpid() % (last - first + 1)
    for i in range(last - first + 1):
        domain = first + (start - first + i) % (last - first + 1)
        handle = open(_LOCK_DIR / f'{domain}.lock', 'w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        return DomainLease(domain, handle)
    raise RuntimeError(f'every ROS_DOMAIN_ID in [{first}, {last}] is taken on this machine')


def ros_environment(domain_id, base=None):
    """Environment for a node process on ``domain_id``, discovery kept on loopback."""
    env = dict(os.environ if base is None else base)
    env.update({
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'PYTHONUNBUFFERED': '1',
        'RCUTILS_LOGGING_BUFFERED_STREAM': '0',
        'RCUTILS_COLORIZED_OUTPUT': '0',
    })
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


def inherited_environment(base=None):
    """Return the environment for a node process of a user's graph.

    The caller's ROS_DOMAIN_ID and discovery settings are kept (other terminals must reach
    the nodes); output is unbuffered.
    """
    env = dict(os.environ if base is None else base)
    env.update({'PYTHONUNBUFFERED': '1', 'RCUTILS_LOGGING_BUFFERED_STREAM': '0'})
    return env


class NodeProcess:
    """One node in its own OS process, its stdout and stderr in a log file.

    With ``echo`` (a callable taking the process name and one line of text), every line the
    process prints also goes to ``echo`` as it comes, as ``ros2 launch`` shows each node's
    output prefixed with its name.
    """

    def __init__(self, name, command, env, log_path, echo=None):
        self.name = name
        self.command = [str(c) for c in command]
        self.log_path = Path(log_path)
        self.provider = False       # others use what it provides (an emulator's port)
        self._log = open(self.log_path, 'wb')
        self._reader = None
        self.popen = subprocess.Popen(
            self.command, env=env, stdout=subprocess.PIPE if echo else self._log,
            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
        if echo:
            self._reader = threading.Thread(target=self._pump, args=(echo,), daemon=True,
                                            name=f'echo-{name}')
            self._reader.start()

    def _pump(self, echo):
        for line in iter(self.popen.stdout.readline, b''):
            self._log.write(line)
            self._log.flush()
            echo(self.name, line.decode(errors='replace').rstrip('\n'))
        self.popen.stdout.close()

    @property
    def pid(self):
        """OS process id."""
        return self.popen.pid

    def alive(self):
        """Return True while the process runs."""
        return self.popen.poll() is None

    def log(self):
        """Everything the process printed so far (also after :meth:`stop`)."""
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors='replace')

    def kill(self, sig=signal.SIGKILL):
        """Send ``sig`` to the node's process group (no clean-up by the node)."""
        if self.alive():
            os.killpg(self.popen.pid, sig)
            if sig in (signal.SIGKILL, signal.SIGTERM):
                self.popen.wait(10)

    def catches(self, sig) -> bool:
        """Return True if the process has a handler for ``sig`` (/proc: SigCgt), now."""
        try:
            status = Path(f'/proc/{self.popen.pid}/status').read_text()
        except OSError:
            return False
        caught = re.search(r'^SigCgt:\s*([0-9a-fA-F]+)', status, re.M)
        return bool(caught) and bool(int(caught.group(1), 16) >> (int(sig) - 1) & 1)

    def dump_stacks(self) -> bool:
        """Ask the running node for every thread's Python stack (into its log).

        Sends SIGUSR1 (``ros/run.py`` ``STACKS_SIGNAL``) only to a process that catches it
        (a graspil node); returns True if it was sent.
        """
        if not self.alive() or not self.catches(STACKS_SIGNAL):
            return False
        try:
            os.kill(self.popen.pid, STACKS_SIGNAL)
        except ProcessLookupError:
            return False
        return True

    def stop(self, timeout=INTERRUPT_WAIT):
        """SIGINT (as Ctrl-C), then SIGTERM, then SIGKILL; return the exit code.

        Before the SIGTERM, a node still running prints its threads' stacks into its log
        (:meth:`dump_stacks`).
        """
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 2.0),
                          (signal.SIGKILL, 5.0)):
            if not self.alive():
                break
            if sig == signal.SIGTERM:
                self.dump_stacks()          # a graspil node handles (or ignores) the SIGTERM
            try:
                os.killpg(self.popen.pid, sig)
            except ProcessLookupError:
                break
            try:
                self.popen.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        if self._reader is not None:
            self._reader.join(5.0)
        self._log.close()
        return self.popen.returncode


class Graph:
    """Node processes on one isolated domain, and a probe node to wait on and talk to."""

    def __init__(self, log_dir=None, domain_id=None, probe_name='graspil_probe',
                 isolated=True, echo=None):
        """Create the probe node; ``isolated`` picks the domain.

        ``isolated`` (tests, the demo): a leased domain, discovery on loopback. Otherwise
        (``graspil launch``) the caller's ROS_DOMAIN_ID and discovery settings, so that
        other terminals reach the nodes. ``echo`` goes to every :class:`NodeProcess`.
        """
        self._lease = None
        self.echo = echo
        if isolated:
            if domain_id is None:
                self._lease = isolated_domain()
                domain_id = self._lease.domain_id
            self.env = ros_environment(domain_id)
            os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        else:
            if domain_id is None:
                domain_id = int(os.environ.get('ROS_DOMAIN_ID') or 0)
            self.env = inherited_environment()
            self.env['ROS_DOMAIN_ID'] = str(domain_id)
        self.domain_id = domain_id
        self.log_dir = Path(log_dir or tempfile.mkdtemp(prefix='graspil_logs_'))
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, domain_id=domain_id)   # not our argv
        self.node = rclpy.create_node(probe_name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.processes = []
        self._clients = {}          # service name -> the probe's one client of it

    # -- processes --------------------------------------------------------------------
    def start(self, node, *, name=None, params=None, params_file='default', ros_args=(),
              args=(), wait_topics=(), wait_services=(), timeout=30.0, remaps=None,
              label=None):
        """Start ``node`` (a graspil node name or a command list) and wait until it is up.

        ``params_file='default'`` passes the node's ``config/<node>.yaml`` (a list passes
        several files, in order); ``params`` are ``-p name:=value`` overrides; ``remaps``
        ``{from: to}`` are ``-r from:=to``; ``name`` remaps the node name. Readiness is the
        appearance of every name in ``wait_topics`` and ``wait_services``. ``label`` names
        the process in logs (default: the node name).
        """
        if isinstance(node, (list, tuple)):
            command, label = list(node), label or name or Path(str(node[-1])).stem
        else:
            command, label = [node_executable(node)], label or name or node
            if params_file == 'default':
                params_file = config_file(node)
        command += list(args)
        rargs = []
        if name:
            rargs += ['-r', f'__node:={name}']
        files = params_file if isinstance(params_file, (list, tuple)) else [params_file]
        for path in files:
            if path and path != 'default':
                rargs += ['--params-file', str(path)]
        for key, value in (params or {}).items():
            rargs += ['-p', f'{key}:={_param_text(value)}']
        for source, target in (remaps or {}).items():
            rargs += ['-r', f'{source}:={target}']
        rargs += list(ros_args)
        if rargs:
            command += ['--ros-args', *rargs]
        log_path = self.log_dir / f'{label}-{len(self.processes)}.log'
        proc = NodeProcess(label, command, self.env, log_path, echo=self.echo)
        self.processes.append(proc)
        self.wait_for(topics=wait_topics, services=wait_services, timeout=timeout,
                      watch=[proc])
        return proc

    def wait_for(self, topics=(), services=(), timeout=30.0, watch=()):
        """Spin until every topic and service name is in the graph; raise with a reason.

        The probe's client of each service is created as soon as the service appears, to
        give the server time to discover its reply reader before the first call (no
        guarantee: see :meth:`call`).
        """
        deadline = time.monotonic() + timeout
        missing = None
        while True:
            have_t = {n for n, _ in self.node.get_topic_names_and_types()}
            have_s = dict(self.node.get_service_names_and_types())
            for s in services:
                if s in have_s and s not in self._clients and len(have_s[s]) == 1:
                    srv_type = _service_type(have_s[s][0])
                    if srv_type is not None:
                        try:
                            self.client(srv_type, s)
                        except Exception:  # noqa: BLE001 - made again, or said, by call()
                            pass
            missing = [t for t in topics if t not in have_t]
            missing += [s for s in services if s not in have_s]
            if not missing:
                return
            for proc in watch:
                if not proc.alive():
                    raise RuntimeError(
                        f'{proc.name} exited with code {proc.popen.returncode} before '
                        f'{missing} appeared; its log:\n{proc.log()}')
            if time.monotonic() > deadline:
                raise TimeoutError(f'{missing} did not appear within {timeout} s')
            self.executor.spin_once(timeout_sec=0.05)

    # -- talking to nodes -------------------------------------------------------------
    def spin_until(self, predicate, timeout=10.0):
        """Spin the probe node until ``predicate()`` is true; return whether it became so."""
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def client(self, srv_type, service):
        """Return the probe's one client of ``service``, created on first use and kept.

        A new client's reply reader must be discovered by the server again, and it is the
        first answer to a new client that rmw_fastrtps can drop (see :meth:`call`).
        """
        client = self._clients.get(service)
        if client is None or client.srv_type is not srv_type:
            if client is not None:
                self.node.destroy_client(client)
            client = self._clients[service] = self.node.create_client(srv_type, service)
        return client

    def call(self, srv_type, service, request, timeout=30.0, resend=None):
        """Call ``service`` and return its response (raise TimeoutError if none comes).

        ``resend`` (s), for a request that is safe to repeat (a query, a pause, a set of
        the same value): send it again when no answer came within that long; an answer to
        any of the requests sent ends the call. A server that answers before it has
        discovered this client's reply reader loses the answer (rmw_fastrtps waits 100 ms
        for that match, then logs "failed to send response (timeout)"); ``service_is_ready``
        only says this side has matched. One client per service (:meth:`client`, made when
        :meth:`wait_for` saw the service) gives the server more time to discover it before
        the first call, and later calls meet no new client; only ``resend`` recovers a lost
        answer.
        """
        client = self.client(srv_type, service)
        if not self.spin_until(client.service_is_ready, timeout):
            raise TimeoutError(f'service {service} is not available')
        deadline = time.monotonic() + timeout
        calls = Requests(client, request)
        try:
            while True:
                calls.send()
                left = deadline - time.monotonic()
                if self.spin_until(calls.answered, min(left, resend or left)):
                    return calls.result()
                if resend is None or time.monotonic() >= deadline:
                    raise TimeoutError(f'service {service} did not answer within {timeout} s')
        finally:
            calls.forget()

    def logs(self):
        """Every process's log, headed by its command line."""
        parts = []
        for proc in self.processes:
            parts.append(f'----- {proc.name} (pid {proc.pid}): {" ".join(proc.command)}\n'
                         f'{proc.log()}')
        return '\n'.join(parts)

    def interrupt_all(self, timeout=INTERRUPT_WAIT):
        """SIGINT every process (as Ctrl-C in each) and wait for them; providers last.

        Two waves: first every process that is not a :attr:`NodeProcess.provider`, all at
        once, then the providers (the device emulators whose ports the drivers read), so
        that a driver closes its own port before its device goes away instead of reporting
        a lost device. At most ``timeout`` s per wave; :meth:`shutdown` then escalates on
        any still running. Returns ``(process, asked)`` for each process that outlived its
        wave: ``asked`` is True if it was asked for its threads' stacks
        (:meth:`NodeProcess.dump_stacks`: a graspil node).
        """
        late = []
        for wave in ([p for p in self.processes if not p.provider],
                     [p for p in self.processes if p.provider]):
            for proc in wave:
                if proc.alive():
                    try:
                        os.killpg(proc.popen.pid, signal.SIGINT)
                    except ProcessLookupError:
                        pass
            deadline = time.monotonic() + timeout
            for proc in wave:
                try:
                    proc.popen.wait(max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    late.append((proc, proc.dump_stacks()))
        return late

    def shutdown(self):
        """Stop every process, then the probe node, then release the domain."""
        for proc in reversed(self.processes):
            proc.stop()
        self.executor.shutdown()
        self.node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)
        if self._lease:
            self._lease.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.shutdown()


def _service_type(name):
    """Return the service class of a type name such as ``std_srvs/srv/Trigger`` (or None)."""
    try:
        package, kind, cls = name.split('/')
        return getattr(importlib.import_module(f'{package}.{kind}'), cls)
    except (ValueError, ImportError, AttributeError):
        return None


def _param_text(value):
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_param_text(v) for v in value) + ']'
    if isinstance(value, str):
        return value if value else "''"
    return repr(value)
