"""Real-time scheduling of the 1 kHz nodes (``thread_priority``): what the threads really run.

The nodes are real processes; their threads' policies are read from ``/proc`` by this test
(``sched_getscheduler`` of each thread id, not the node's own report), and the node's log
line and /diagnostics must say the same. A refusal is made real by starting the node
without CAP_SYS_NICE and with an rtprio limit of 0 (``setpriv``, ``prlimit``).
"""

import os
import shutil

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from support.diagnostics import diag_values

from graspil_ros import scheduling
from graspil_ros.ros import qos
from graspil_ros.ros.launch import config_file, node_executable


def _policies(pid):
    """{(policy, priority)} of every thread of ``pid``, asked of the kernel thread by thread."""
    out = set()
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            out.add((os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority))
        except ProcessLookupError:
            continue
    return out


def _cpus(pid):
    """{CPUs allowed} of every thread of ``pid``, asked of the kernel thread by thread."""
    out = set()
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            out.add(tuple(sorted(os.sched_getaffinity(int(tid)))))
        except ProcessLookupError:
            continue
    return out


def test_thread_scheduling_reads_what_the_kernel_holds_and_priority_0_changes_nothing():
    before = scheduling.thread_scheduling()
    assert before and all(t.policy == 'SCHED_OTHER' and t.priority == 0 for t in before)
    assert {t.tid for t in before} == {int(t) for t in os.listdir('/proc/self/task')}
    result = scheduling.realtime_process(0)            # default scheduling: nothing set
    assert not result.granted and not result.refused
    assert result.describe().startswith('scheduling: default (SCHED_OTHER')
    assert _policies(os.getpid()) == {(os.SCHED_OTHER, 0)}
    with pytest.raises(ValueError, match='outside 0-99'):
        scheduling.realtime_process(100)


def _diagnostics(ros_graph, name):
    box = []
    ros_graph.node.create_subscription(DiagnosticArray, '/diagnostics', box.append,
                                       qos.RELIABLE)
    assert ros_graph.spin_until(lambda: diag_values(box, name) is not None, 15)
    return diag_values(box, name)


def _logged(ros_graph, proc, text):
    assert ros_graph.spin_until(lambda: text in proc.log(), 15), proc.log()


@pytest.mark.ros
def test_hand_sim_and_controller_run_sched_fifo_on_every_thread_when_asked(ros_graph):
    last = max(os.sched_getaffinity(0))
    sim = ros_graph.start('hand_sim', params={'thread_priority': 30, 'diagnostics_period': 0.2,
                                              'cpu_affinity': [last]},
                          wait_services=['/hand_sim/reset'])
    ctl = ros_graph.start('controller', params={'thread_priority': 31},
                          wait_services=['/controller/reproduce'])
    for proc, prio in ((sim, 30), (ctl, 31)):
        _logged(ros_graph, proc, f'scheduling: SCHED_FIFO priority {prio} on all')
        # every thread: the node's, the executor's, the DDS transport's (> 10 of them)
        assert len(os.listdir(f'/proc/{proc.pid}/task')) > 10
        assert _policies(proc.pid) == {(os.SCHED_FIFO, prio)}
    # cpu_affinity pins every thread of hand_sim; the controller (not asked) stays free
    assert _cpus(sim.pid) == {(last,)}, _cpus(sim.pid)
    assert _cpus(ctl.pid) == {tuple(sorted(os.sched_getaffinity(0)))}
    assert f'on CPU {last} (cpu_affinity {last})' in sim.log()
    level, _, values = _diagnostics(ros_graph, 'hand_sim')
    assert level == DiagnosticStatus.OK, level
    assert values['scheduling'] == 'SCHED_FIFO 30' and values['thread_priority'] == '30'
    # a real-time thread stepping as fast as possible would hold its core: refused
    req = SetParameters.Request(parameters=[Parameter(name='realtime', value=ParameterValue(
        type=ParameterType.PARAMETER_BOOL, bool_value=False))])
    res = ros_graph.call(SetParameters, '/hand_sim/set_parameters', req, resend=5.0).results
    assert not res[0].successful and 'needs realtime or lockstep' in res[0].reason


@pytest.mark.ros
@pytest.mark.skipif(not (shutil.which('setpriv') and shutil.which('prlimit')),
                    reason='needs setpriv and prlimit (util-linux) to make the OS refuse')
def test_refused_real_time_is_a_warning_and_the_node_runs_on_default_scheduling(ros_graph):
    # no CAP_SYS_NICE (out of the bounding set, so an exec'd root process lacks it) and an
    # rtprio limit of 0: sched_setscheduler(SCHED_FIFO) is refused with EPERM
    wrap = ['prlimit', '--rtprio=0:0', 'setpriv', '--bounding-set', '-sys_nice',
            '--inh-caps', '-sys_nice']
    ctl = ros_graph.start([*wrap, str(node_executable('controller'))],
                          params_file=config_file('controller'),
                          params={'thread_priority': 50, 'diagnostics_period': 0.2},
                          wait_services=['/controller/reproduce'])
    _logged(ros_graph, ctl, 'scheduling: SCHED_FIFO priority 50 refused by the OS '
                            '(PermissionError')
    assert '[WARN]' in next(line for line in ctl.log().splitlines() if 'scheduling:' in line)
    assert 'the threads run SCHED_OTHER (0 of' in ctl.log()
    assert _policies(ctl.pid) == {(os.SCHED_OTHER, 0)}
    level, message, values = _diagnostics(ros_graph, 'controller')
    assert level == DiagnosticStatus.WARN, level
    assert values['scheduling'] == 'SCHED_OTHER' and values['thread_priority'] == '50'
    assert 'real-time scheduling not granted' in message
