"""Shared fixtures: ROS node graphs in separate processes on an isolated DDS domain."""

from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUPPORT = Path(__file__).resolve().parent / 'support'


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the item, so fixtures can see whether a test failed."""
    outcome = yield
    report = outcome.get_result()
    setattr(item, f'rep_{report.when}', report)


@pytest.fixture
def ros_graph(request, tmp_path):
    """A :class:`graspil_ros.ros.launch.Graph` on a test-unique ROS_DOMAIN_ID.

    Nodes started through it run as separate OS processes (as launch_testing would);
    they are stopped at teardown, and their logs are printed when the test failed.
    """
    from graspil_ros.ros.launch import Graph

    graph = Graph(log_dir=tmp_path / 'logs')
    try:
        yield graph
    finally:
        failed = any(getattr(request.node, f'rep_{w}', None) is not None
                     and getattr(request.node, f'rep_{w}').failed
                     for w in ('setup', 'call'))
        graph.shutdown()
        if failed:
            print(f'\n===== node logs (ROS_DOMAIN_ID={graph.domain_id}) =====')
            print(graph.logs())


@pytest.fixture
def support_script():
    """Command list to run a helper script of test/support with this interpreter."""
    def command(name, *args):
        return [sys.executable, str(SUPPORT / name), *map(str, args)]
    return command
