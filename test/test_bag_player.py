"""Bag playback: the timing core on a virtual clock, the node and ``graspil play`` over DDS."""

from pathlib import Path
import sys
import threading

from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool
import yaml

from graspil_ros.bags.player import BagPlayer, parse_remaps, PlayerError
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import BagWriter

T0 = 1_700_000_000_000_000_000
N = 20
DT = 10_000_000    # 10 ms between messages in the bag


def make_bag(path, n=N):
    """A bag with /a (JointState, reliable) every 10 ms and /p (PoseStamped) every 20 ms."""
    store = typestore()
    JS = store.types['sensor_msgs/msg/JointState']
    PS = store.types['geometry_msgs/msg/PoseStamped']
    Header = store.types['std_msgs/msg/Header']
    Time = store.types['builtin_interfaces/msg/Time']
    Pose = store.types['geometry_msgs/msg/Pose']
    Point = store.types['geometry_msgs/msg/Point']
    Quat = store.types['geometry_msgs/msg/Quaternion']
    w = BagWriter(path, metadata={'operator': 'test'}).open()
    w.add_topic('/a', 'sensor_msgs/msg/JointState', [{'reliability': 'reliable', 'depth': 50}])
    w.add_topic('/p', 'geometry_msgs/msg/PoseStamped', [{'reliability': 'reliable'}])
    for i in range(n):
        js = JS(header=Header(stamp=Time(sec=i, nanosec=0), frame_id=''), name=['j'],
                position=np.array([float(i)]), velocity=np.zeros(0), effort=np.zeros(0))
        w.write('/a', T0 + i * DT, bytes(store.serialize_cdr(js, JS.__msgtype__)))
        if i % 2 == 0:
            ps = PS(header=Header(stamp=Time(sec=i, nanosec=0), frame_id='world'),
                    pose=Pose(position=Point(x=float(i), y=0.0, z=0.0),
                              orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0)))
            w.write('/p', T0 + i * DT + 1, bytes(store.serialize_cdr(ps, PS.__msgtype__)))
    w.close()
    return Path(path)


class VirtualClock:
    def __init__(self):
        self.t = 100.0

    def now(self):
        return self.t

    def sleep(self, dt):
        self.t += max(dt, 1e-6)


# -- core (no ROS) --------------------------------------------------------------------
def test_core_timing_rate_and_clock(tmp_path):
    bag = make_bag(tmp_path / 'b')
    player = BagPlayer(bag, rate=2.0, remap=['/a:=/renamed'])
    assert {t.out for t in player.topics.values()} == {'/renamed', '/p'}
    assert player.topics['/a'].offered_qos[0]['reliability'] == 'reliable'
    vc = VirtualClock()
    start = vc.t
    sent, clocks = [], []
    stats = player.play(lambda topic, raw: sent.append((vc.t - start, topic, raw)),
                        clock=clocks.append, clock_period=0.005, now=vc.now, sleep=vc.sleep)
    assert stats.published == N + N // 2 and stats.loops == 1
    a = [(t, raw) for t, topic, raw in sent if topic == '/renamed']
    assert len(a) == N
    # message i of /a is due at i * 10 ms / rate 2 = i * 5 ms; never early, at most 1 ms late
    for i, (t, raw) in enumerate(a):
        assert int.from_bytes(raw[4:8], 'little') == i
        assert i * 0.005 - 1e-9 <= t <= i * 0.005 + 1e-3
    # /clock: monotonic, within the bag, at the requested period, ends at the bag end
    assert clocks == sorted(clocks)
    assert clocks[0] >= T0 and clocks[-1] == player.end_ns
    assert len(clocks) >= int(player.duration / 2.0 / 0.005)


def test_core_loop_pause_stop_and_bad_options(tmp_path):
    bag = make_bag(tmp_path / 'b')
    player = BagPlayer(bag, loop=True, topics=['/a'])
    vc = VirtualClock()
    start = vc.t
    stop, paused = threading.Event(), threading.Event()
    got, times, pause = [], [], {}

    def publish(topic, raw):
        got.append(int.from_bytes(raw[4:8], 'little'))
        times.append(vc.t - start)
        if len(got) == 5:
            paused.set()
            pause['at'] = vc.t
        if len(got) == 2 * N + 3:
            stop.set()

    def sleep(dt):
        vc.sleep(dt)
        if paused.is_set() and vc.t - pause['at'] >= 10.0:
            paused.clear()        # resumed after ten paused seconds

    stats = player.play(publish, stop=stop, paused=paused, now=vc.now, sleep=sleep)
    assert stats.stopped and stats.loops == 2
    assert got == list(range(N)) * 2 + [0, 1, 2]
    # bag time froze while paused: message 5 comes 10 s later than without the pause
    assert times[4] == pytest.approx(0.04, abs=1e-3)
    assert times[5] == pytest.approx(10.05, abs=0.06)
    assert times[6] - times[5] == pytest.approx(0.01, abs=1e-3)
    with pytest.raises(PlayerError, match='rate'):
        BagPlayer(bag, rate=0)
    with pytest.raises(PlayerError, match='not in'):
        BagPlayer(bag, topics=['/nope'])
    with pytest.raises(PlayerError, match='does not exist'):
        BagPlayer(tmp_path / 'missing')
    with pytest.raises(PlayerError, match='FROM:=TO'):
        parse_remaps(['/a=/b'])


def test_core_rate_set_while_playing_goes_on_without_a_jump(tmp_path):
    bag = make_bag(tmp_path / 'b')
    player = BagPlayer(bag, topics=['/a'])
    vc = VirtualClock()
    start = vc.t
    times, clocks = [], []

    def publish(topic, raw):
        times.append(vc.t - start)
        if len(times) == 10:
            player.set_rate(4.0)        # from the publish callback: as a live parameter
    player.play(publish, clock=clocks.append, clock_period=0.001, now=vc.now, sleep=vc.sleep)
    assert len(times) == N
    # 10 ms apart up to message 9 (at 90 ms), then 2.5 ms apart from there on
    assert times[9] == pytest.approx(0.09, abs=1e-3)
    for i in range(10, N):
        assert times[i] == pytest.approx(0.09 + (i - 9) * 0.0025, abs=1e-3)
    assert clocks == sorted(clocks)          # bag time never jumps back
    with pytest.raises(PlayerError, match='rate'):
        player.set_rate(0.0)
    assert player.rate == 4.0


# -- node and CLI over DDS ----------------------------------------------------------------
class Listener:
    def __init__(self, graph, topics):
        self.got = {t: [] for t in topics}
        self.clock = []
        self.subs = []
        qos = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
        for topic in topics:
            cls = JointState if topic != '/p' else PoseStamped
            self.subs.append(graph.node.create_subscription(
                cls, topic, lambda m, t=topic: self.got[t].append(m.header.stamp.sec), qos))

        graph.node.create_subscription(
            Clock, '/clock', lambda m: self.clock.append(m.clock.sec * 10**9 + m.clock.nanosec),
            QoSProfile(depth=200, reliability=ReliabilityPolicy.BEST_EFFORT))

    def matched(self):
        """True when every subscription has matched a publisher (no message can be lost)."""
        return all(s.get_publisher_count() > 0 for s in self.subs)


@pytest.mark.ros
def test_node_plays_remapped_with_clock_and_exits(ros_graph, tmp_path):
    bag = make_bag(tmp_path / 'b')
    listener = Listener(ros_graph, ['/b', '/p'])
    # start paused so the subscriptions match before the first message is due
    params = tmp_path / 'params.yaml'     # a ':=' in a -p value does not parse: use a file
    params.write_text(yaml.safe_dump({'bag_player': {'ros__parameters': {
        'bag': str(bag), 'rate': 2.0, 'remap': ['/a:=/b'], 'clock': True,
        'start_paused': True}}}))
    proc = ros_graph.start('bag_player', params_file=params, wait_topics=['/b', '/p', '/clock'],
                           wait_services=['/bag_player/pause'])
    assert ros_graph.spin_until(listener.matched, 20)
    res = ros_graph.call(SetBool, '/bag_player/pause', SetBool.Request(data=False),
                         resend=5.0)    # idempotent: a lost answer is asked again
    assert res.success
    assert ros_graph.spin_until(lambda: len(listener.got['/b']) == N
                                and len(listener.got['/p']) == N // 2, 20)
    assert listener.got['/b'] == list(range(N))
    assert listener.got['/p'] == list(range(0, N, 2))
    assert ros_graph.spin_until(lambda: not proc.alive(), 20), 'exit_on_end did not exit'
    assert proc.popen.returncode == 0
    assert listener.clock and listener.clock == sorted(listener.clock)
    assert T0 <= listener.clock[0] and listener.clock[-1] <= T0 + N * DT


@pytest.mark.ros
def test_cli_play_loops(ros_graph, tmp_path):
    bag = make_bag(tmp_path / 'b')
    listener = Listener(ros_graph, ['/x'])
    graspil = str(Path(sys.executable).with_name('graspil'))
    ros_graph.start([graspil, 'play', str(bag), '--rate', '4', '--loop', '--remap', '/a:=/x',
                     '--topics', '/a', '--start-paused'],
                    wait_topics=['/x'], wait_services=['/bag_player/pause'])
    ros_graph.call(SetBool, '/bag_player/pause', SetBool.Request(data=False), resend=5.0)
    assert ros_graph.spin_until(lambda: len(listener.got['/x']) >= 2 * N + 1, 30)
    assert listener.got['/x'][:2 * N + 1] == list(range(N)) * 2 + [0]


def test_cli_info_and_bad_bag(tmp_path, capsys):
    from graspil_ros.cli import main
    bag = make_bag(tmp_path / 'b')
    assert main(['play', str(bag), '--info', '--remap', '/a:=/z']) == 0
    out = capsys.readouterr().out
    assert '/a -> /z' in out and 'sensor_msgs/msg/JointState' in out
    assert main(['play', str(tmp_path / 'nothing')]) == 2
    assert 'does not exist' in capsys.readouterr().out
