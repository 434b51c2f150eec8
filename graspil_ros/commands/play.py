"""``graspil play BAG [--rate R] [--loop] [--remap a:=b] [--clock]``: replay a bag.

Runs the ``bag_player`` node in this process (the same node ``ros2 run graspil_ros
bag_player`` starts) with the options turned into its parameters; Ctrl-C stops it.
"""

from pathlib import Path
import tempfile

import yaml

from graspil_ros.bags.player import BagPlayer, parse_remaps, PlayerError

NAME = 'play'
HELP = 'replay a rosbag2 bag (original timing or --rate, --loop, --remap, --clock)'


def add_arguments(parser):
    """Register the options of ``graspil play``."""
    parser.add_argument('bag', metavar='BAG', help='bag directory (as written by the recorder)')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    parser.add_argument('--loop', action='store_true', help='start over at the end')
    parser.add_argument('--remap', action='append', default=[], metavar='FROM:=TO',
                        help='publish bag topic FROM on TO (repeatable)')
    parser.add_argument('--clock', action='store_true', help='publish /clock (bag time)')
    parser.add_argument('--clock-frequency', type=float, default=100.0, metavar='HZ',
                        help='/clock messages per second (default 100)')
    parser.add_argument('--topics', nargs='+', default=[], metavar='TOPIC',
                        help='play only these bag topics')
    parser.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                        help='skip the first S seconds of the bag')
    parser.add_argument('--start-paused', action='store_true',
                        help='start paused (resume: call /bag_player/pause with false)')
    parser.add_argument('--info', action='store_true',
                        help='print the bag topics and exit without playing')


def run(args):
    """Check the options, then run the node until playback ends or Ctrl-C."""
    try:
        remap = parse_remaps(args.remap)
        player = BagPlayer(args.bag, rate=args.rate, loop=args.loop, remap=remap,
                           topics=args.topics or None, start_offset=args.start_offset)
    except PlayerError as err:
        print(f'graspil play: {err}')
        return 2
    if args.info:
        print(f'{player.bag}: {player.message_count} messages, {player.duration:.3f} s')
        for t in player.topics.values():
            target = f' -> {t.out}' if t.out != t.topic else ''
            print(f'  {t.topic}{target}  {t.msgtype}  {t.count} msgs')
        return 0
    params = {'bag_player': {'ros__parameters': {
        'bag': str(Path(args.bag).resolve()), 'rate': float(args.rate),
        'loop': bool(args.loop), 'remap': [f'{k}:={v}' for k, v in remap.items()] or [''],
        'topics': list(args.topics) or [''], 'clock': bool(args.clock),
        'clock_frequency': float(args.clock_frequency),
        'start_offset': float(args.start_offset), 'start_paused': bool(args.start_paused),
        'exit_on_end': True}}}
    from graspil_ros.nodes import bag_player  # the ROS layer only when playing
    with tempfile.TemporaryDirectory(prefix='graspil_play_') as tmp:
        path = Path(tmp) / 'bag_player.yaml'
        path.write_text(yaml.safe_dump(params))
        return bag_player.main(['graspil-play', '--ros-args', '--params-file', str(path)])
