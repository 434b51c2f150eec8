"""``graspil export BAGS... --format csv|lerobot --out DIR``: demonstrations for other tools.

``csv``: per bag, one CSV per topic, the aligned learned vector and the metadata.
``lerobot``: a LeRobot v3.0 dataset (meta/info.json, meta/stats.json, meta/tasks.parquet,
meta/episodes/, episodes grouped in data/ Parquet files), one episode per bag; state = what
the hand measured, action = what the operator commanded. See docs/recording.md.
"""

from graspil_ros.demos.export import DEFAULT_TASK, export_csv, export_lerobot, ExportError
from graspil_ros.demos.vector import MODES

NAME = 'export'
HELP = 'export demonstration bags as CSV or as a LeRobot v3.0 dataset'


def add_arguments(parser):
    """Register the options of ``graspil export``."""
    parser.add_argument('bags', nargs='+', metavar='BAG',
                        help='bag directories, or directories that hold bags')
    parser.add_argument('--format', required=True, choices=('csv', 'lerobot'),
                        help='csv: per-topic tables; lerobot: LeRobot v3.0 dataset')
    parser.add_argument('--out', required=True, metavar='DIR',
                        help='new (or empty) output directory')
    parser.add_argument('--overwrite', action='store_true',
                        help='replace a non-empty --out (once the new export is complete)')
    parser.add_argument('--mode', default='tension', choices=MODES,
                        help='csv: learned vector to add (default tension, 13-D)')
    parser.add_argument('--fps', type=float, default=None,
                        help='frames per second (default: lerobot 50, a whole number; csv '
                        'vector 100)')
    parser.add_argument('--task', default=DEFAULT_TASK, help='LeRobot task description')


def run(args):
    """Export; print what was written."""
    try:
        if args.format == 'csv':
            paths = export_csv(args.bags, args.out, mode=args.mode, fps=args.fps or 100.0,
                               overwrite=args.overwrite)
            print(f'wrote {len(paths)} files under {args.out}')
        else:
            out = export_lerobot(args.bags, args.out, fps=args.fps or 50, task=args.task,
                                 overwrite=args.overwrite)
            print(f'wrote the LeRobot dataset {out}')
    except (ExportError, ValueError) as err:
        print(f'graspil export: {err}')
        return 2
    return 0
