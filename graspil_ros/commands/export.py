"""``graspil export BAGS... --format csv|lerobot --out DIR``: demonstrations for other tools.

``csv``: per bag, one CSV per topic, the aligned learned vector and the metadata.
``lerobot``: a LeRobot v2.1 dataset (meta/info.json, episodes, tasks, stats, Parquet
episodes), one episode per bag. See docs/recording.md.
"""

from graspil_ros.bags.dataset import DEFAULT_TASK, export_csv, export_lerobot, ExportError
from graspil_ros.demos.vector import MODES

NAME = 'export'
HELP = 'export demonstration bags as CSV or as a LeRobot v2.1 dataset'


def add_arguments(parser):
    """Register the options of ``graspil export``."""
    parser.add_argument('bags', nargs='+', metavar='BAG',
                        help='bag directories, or directories that hold bags')
    parser.add_argument('--format', required=True, choices=('csv', 'lerobot'),
                        help='csv: per-topic tables; lerobot: LeRobot v2.1 dataset')
    parser.add_argument('--out', required=True, metavar='DIR',
                        help='new (or empty) output directory')
    parser.add_argument('--mode', default='tension', choices=MODES,
                        help='learned vector to export (default tension, 13-D)')
    parser.add_argument('--fps', type=float, default=None,
                        help='frames per second of the aligned vector (default: lerobot 50, '
                        'csv 100)')
    parser.add_argument('--task', default=DEFAULT_TASK, help='LeRobot task description')


def run(args):
    """Export; print what was written."""
    try:
        if args.format == 'csv':
            paths = export_csv(args.bags, args.out, mode=args.mode, fps=args.fps or 100.0)
            print(f'wrote {len(paths)} files under {args.out}')
        else:
            out = export_lerobot(args.bags, args.out, mode=args.mode, fps=args.fps or 50.0,
                                 task=args.task)
            print(f'wrote the LeRobot dataset {out}')
    except (ExportError, ValueError) as err:
        print(f'graspil export: {err}')
        return 2
    return 0
