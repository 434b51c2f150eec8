"""Decode throughput of the device codecs against each device's real maximum record rate.

Run by hand: ``.venv/bin/python bench/decode_bench.py [--records N] [--plot PATH]``.

For each device a stream of N records is encoded (clean, and with 1 % of the records
preceded by garbage bytes), then decoded in 64-byte chunks as a serial reader would get
them. The peer is the device's real maximum rate (CyberGlove 150 records/s, Flock of Birds
144 Hz, CyberGrasp status at the 1 kHz haptic rate); the target is >= 100x. A PNG bar chart
of the ratios is written to --plot.
"""

import argparse
import json
import random
import time

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from graspil_ros.devices import cyberglove, cybergrasp, fob  # noqa: E402

#: Records/s the real devices produce at most: CyberGlove ~150 records/s, Flock of Birds
#: 144 Hz measurement rate; the CyberGrasp has no public rate, so its peer is the 1 kHz
#: haptic rate (above what our 19-byte STATUS frame can carry at 115200 baud: 606/s).
MAX_RATE = {'cyberglove (8-bit)': 150.0, 'cyberglove (16-bit)': 150.0,
            'fob (position/angles)': 144.0, 'cybergrasp (status)': 1000.0}


def streams(n, rng):
    """Return the encoded record streams per device."""
    glove = [cyberglove.encode_frame([rng.randint(1, 254) for _ in range(22)])
             for _ in range(256)]
    glove16 = [cyberglove.encode_frame16([rng.randint(1, 4094) for _ in range(22)], time_s=k)
               for k in range(256)]
    layout = fob.RecordLayout('position_angles')
    birds = [fob.encode_record(layout, [4 * rng.randint(-8000, 8000) for _ in range(6)])
             for _ in range(256)]
    grasp = [cybergrasp.encode_status(k, [rng.uniform(0, 12) for _ in range(5)], True)
             for k in range(256)]
    return {
        'cyberglove (8-bit)': (glove, lambda: cyberglove.StreamDecoder()),
        'cyberglove (16-bit)': (glove16, lambda: cyberglove.StreamDecoder(bits=16)),
        'fob (position/angles)': (birds, lambda: fob.StreamDecoder(layout)),
        'cybergrasp (status)': (grasp, lambda: cybergrasp.StreamDecoder()),
    }


def build(frames, n, garbage, rng):
    """Concatenate n frames, garbage before a fraction of them."""
    out = bytearray()
    for k in range(n):
        if garbage and rng.random() < garbage:
            out += bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        out += frames[k % len(frames)]
    return bytes(out)


def measure(data, make, chunk=64, repeats=3):
    """Best-of-``repeats`` records/s decoding ``data`` in ``chunk``-byte pieces."""
    best, stats = 0.0, None
    for _ in range(repeats):
        dec = make()
        t0 = time.perf_counter()
        for k in range(0, len(data), chunk):
            dec.feed(data[k:k + chunk])
        dt = time.perf_counter() - t0
        best = max(best, dec.stats.records / dt)
        stats = dec.stats
    return best, stats


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--records', type=int, default=50000)
    parser.add_argument('--plot', default='bench/decode_bench.png')
    parser.add_argument('--json', default='')
    args = parser.parse_args()
    rng = random.Random(0)
    results = {}
    for name, (frames, make) in streams(args.records, rng).items():
        for label, garbage in (('clean', 0.0), ('1% garbage', 0.01)):
            print(f'{name:24s} {label:11s} ...', end='', flush=True)
            rate, stats = measure(build(frames, args.records, garbage, rng), make)
            ratio = rate / MAX_RATE[name]
            results[f'{name} {label}'] = {
                'records_per_s': round(rate), 'device_max_per_s': MAX_RATE[name],
                'ratio': round(ratio, 1), 'records': stats.records, 'resyncs': stats.resyncs}
            print(f' {rate:10.0f} records/s = {ratio:7.1f}x the device maximum '
                  f'({stats.records} records, {stats.resyncs} resyncs)'
                  + ('' if ratio >= 100 else '  BELOW TARGET'))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(results, f, indent=2)
    fig, ax = plt.subplots(figsize=(9, 4))
    names = list(results)
    ax.barh(names, [r['ratio'] for r in results.values()], color='tab:blue')
    ax.axvline(100, color='tab:red', linestyle='--', label='target 100x')
    ax.set_xscale('log')
    ax.set_xlabel('decode throughput / device maximum record rate')
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f'plot: {args.plot}')


if __name__ == '__main__':
    main()
