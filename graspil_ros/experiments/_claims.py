"""The paper's claims (section VI) as tests on result tables, and their statistics over sets.

One place for what the paper claims and how a run is judged against it, used by
``graspil experiment table2`` and ``fig7`` (one run) and ``replicate`` (many sets):

* the paper's Table II (:data:`PAPER_MASS`, :data:`PAPER_RADIUS`) and its grid of spheres
  (:data:`MASSES` at :data:`MASS_RADIUS`, :data:`RADII` at :data:`RADIUS_MASS`; the
  demonstrated sphere is 0.40 kg, 4.0 cm);
* :func:`table2_claims` judges one Table II run (its rows), :func:`fig7_claims` one Fig. 7
  run (its two entries); each claim is ``{'claim', 'holds', 'detail'}`` with ``holds``
  True, False, or None when the run did not include the attempts the claim is about (a
  partial grid); a claim whose attempts ran but whose premise failed (e.g. "sigma grows
  with the radius" with no sphere held) does not hold;
* :func:`wilson` is the 95 % Wilson score interval of k of n; :func:`tally` counts, per
  claim and group (state count, reach), in how many sets it held; :func:`cell_stats` gives
  every Table II cell's median and quartiles over the sets beside the paper's value.

A Table II row is a dict with ``mass_kg``, ``radius_m``, ``force_control`` (bool),
``max_sigma``, ``mean_sigma`` (N), ``dt_ms`` (ms, NaN when a finger never touched) and
``success``. A Fig. 7 entry (``fig7.summary``) has ``success`` and ``integral_gap``
(``hold_start``, ``end``, ``rate_first``, ``rate_last``: the index-minus-thumb integral
term of equation (5), N and N/s).
"""

import math
from typing import Iterable, Mapping, Sequence

import numpy as np

MASSES = (0.24, 0.32, 0.40, 0.48, 0.56)
RADII = (0.036, 0.040, 0.048, 0.056, 0.060)
#: The radius of the mass sweep and the mass of the radius sweep: the demonstrated sphere.
MASS_RADIUS = 0.040
RADIUS_MASS = 0.40

#: The paper's Table II: (max sigma N, mean sigma N, Delta T ms) for ON and OFF; None =
#: "unsuccessful grasping attempt".
PAPER_MASS = {0.24: ((3.43, 3.20, 1), (5.34, 4.36, 163)),
              0.32: ((3.21, 3.20, 11), (5.44, 4.47, 200)),
              0.40: ((3.21, 3.20, 11), (5.41, 5.10, 209)),
              0.48: ((3.21, 3.20, 11), (5.35, 5.06, 212)),
              0.56: ((3.21, 3.20, 11), (5.30, 5.01, 215))}
PAPER_RADIUS = {0.036: ((3.21, 3.20, 28), None),
                0.040: ((3.21, 3.20, 11), (5.41, 5.10, 209)),
                0.048: ((3.21, 3.20, 39), (7.12, 7.04, 371)),
                0.056: ((3.21, 3.20, 88), (12.92, 12.84, 531)),
                0.060: ((3.21, 3.20, 106), None)}
#: Table II's columns, in the paper's order, and their index in the paper's tuples.
COLUMNS = ('max_sigma', 'mean_sigma', 'dt_ms')

#: ON's mean sigma "within 5 %" across objects: (max - min) / mean of the held attempts.
SPREAD = 0.05
#: ON's max sigma at most this many times its mean sigma (no excessive force).
PEAK = 1.2
#: Fig. 7's integrals "wind apart without bound": the index-minus-thumb gap of the integral
#: terms still grows over the last half of the hold at least at this fraction of its rate
#: over the first half (a settling loop's rate decays to 0; the mechanism's is constant,
#: k_i times the two desired forces' difference), and it grew by at least
#: :data:`WIND_MIN_N` over the hold. Fixed before any study ran; never tuned to an outcome.
WIND_RATIO = 0.5
WIND_MIN_N = 0.1

#: Every claim's text, in report order (the keys of the tallies).
ON_HOLDS = 'ON: every attempt holds'
ON_ONE_SIGMA = f'ON: one mean sigma across objects (spread <= {SPREAD * 100:.0f} %)'
ON_PEAK = f'ON: max sigma <= {PEAK:g} x mean'
OFF_HOLDS = 'OFF: the demonstrated 4.0 cm sphere held at every mass'
OFF_HARDER = 'OFF: squeezes harder than ON at 4.0 cm (every mass)'
OFF_SMALL = 'OFF: never reaches the 3.6 cm sphere'
OFF_GROWS = 'OFF: sigma grows with the radius (held spheres)'
OFF_LARGE = 'OFF: fails at 6.0 cm'
DT = 'Delta T: ON < OFF (every attempt where both touched)'
FORCES_FAIL = 'Fig. 7: learned fingertip forces fail or their integrals wind apart'
TENSION_HOLDS = 'Fig. 7: learned tension holds'
TABLE2_CLAIMS = (ON_HOLDS, ON_ONE_SIGMA, ON_PEAK, OFF_HOLDS, OFF_HARDER, OFF_SMALL,
                 OFF_GROWS, OFF_LARGE, DT)
FIG7_CLAIMS = (FORCES_FAIL, TENSION_HOLDS)
CLAIMS = TABLE2_CLAIMS + FIG7_CLAIMS

Z95 = 1.959963984540054      # the standard normal's 97.5 % quantile


def attempts(masses: Sequence[float] = MASSES,
             radii: Sequence[float] = RADII) -> list:
    """Return Table II's ``(mass, radius, force_control)`` attempts in table order.

    The mass sweep at :data:`MASS_RADIUS`, then the radius sweep at :data:`RADIUS_MASS`,
    ON before OFF; the demonstrated sphere, in both sweeps, is listed once.
    """
    rows = []
    for m, r in [(m, MASS_RADIUS) for m in masses] + [(RADIUS_MASS, r) for r in radii]:
        for fc in (True, False):
            if (m, r, fc) not in rows:
                rows.append((m, r, fc))
    return rows


def paper_value(mass: float, radius: float, force_control: bool, column: str) -> float | None:
    """Return the paper's Table II value of a cell (None: failed, or not in the table)."""
    if radius == MASS_RADIUS and mass in PAPER_MASS:
        entry = PAPER_MASS[mass]
    elif mass == RADIUS_MASS and radius in PAPER_RADIUS:
        entry = PAPER_RADIUS[radius]
    else:
        return None
    side = entry[0 if force_control else 1]
    return None if side is None else float(side[COLUMNS.index(column)])


def _claim(text, holds, detail):
    return {'claim': text, 'holds': None if holds is None else bool(holds), 'detail': detail}


def _ok(row):
    return row is not None and bool(row['success'])


def _finite(value):
    return value is not None and isinstance(value, (int, float)) and math.isfinite(value)


def table2_claims(rows: Iterable[Mapping]) -> list:
    """Judge one Table II run (``rows``, see the module docstring) by the paper's claims.

    Returns one ``{'claim', 'holds', 'detail'}`` per :data:`TABLE2_CLAIMS`, in that order.
    """
    rows = list(rows)
    by = {(r['mass_kg'], r['radius_m'], bool(r['force_control'])): r for r in rows}
    out = []
    on = [r for r in rows if r['force_control']]
    held_on = [r for r in on if _ok(r)]
    out.append(_claim(ON_HOLDS, len(held_on) == len(on) if on else None,
                      f'{len(held_on)}/{len(on)} held'))
    means = [r['mean_sigma'] for r in held_on if _finite(r['mean_sigma'])]
    pulls = bool(means) and min(means) <= 0     # a link of another grasp, not squeezed
    if pulls:
        pulled = (f'mean sigma {min(means):.2f} .. {max(means):.2f} N: not a squeeze, no '
                  f'relative spread (spread {max(means) - min(means):.2f} N)')
        out.append(_claim(ON_ONE_SIGMA, False, pulled))
    elif len(on) < 2:
        out.append(_claim(ON_ONE_SIGMA, None, 'needs two or more objects'))
    else:
        spread = ((max(means) - min(means)) / (sum(means) / len(means))
                  if len(means) >= 2 else math.nan)
        out.append(_claim(ON_ONE_SIGMA, len(means) >= 2 and spread <= SPREAD,
                          f'spread {spread * 100:.1f} % over {len(means)} held'
                          if len(means) >= 2 else f'{len(means)} held (needs 2)'))
    if pulls:
        out.append(_claim(ON_PEAK, False, pulled))
    elif not on:
        out.append(_claim(ON_PEAK, None, 'not run'))
    else:
        ratios = [r['max_sigma'] / r['mean_sigma'] for r in held_on
                  if _finite(r['max_sigma']) and _finite(r['mean_sigma']) and r['mean_sigma'] > 0]
        worst = max(ratios, default=math.nan)
        out.append(_claim(ON_PEAK, bool(ratios) and worst <= PEAK,
                          f'worst max/mean {worst:.2f}' if ratios else 'none held'))
    at4 = [(by.get((m, MASS_RADIUS, True)), by.get((m, MASS_RADIUS, False)))
           for m in sorted({k[0] for k in by if k[1] == MASS_RADIUS and not k[2]})]
    if not at4:
        out.append(_claim(OFF_HOLDS, None, 'not run'))
        out.append(_claim(OFF_HARDER, None, 'not run'))
    else:
        held4 = sum(_ok(b) for _, b in at4)
        out.append(_claim(OFF_HOLDS, held4 == len(at4), f'{held4}/{len(at4)} held'))
        harder = [_ok(a) and _ok(b) and b['mean_sigma'] > a['mean_sigma'] for a, b in at4]
        out.append(_claim(OFF_HARDER, all(harder), f'{sum(harder)}/{len(at4)} masses'))
    small = by.get((RADIUS_MASS, RADII[0], False))
    if small is None:
        out.append(_claim(OFF_SMALL, None, 'not run'))
    else:
        never = not _finite(small['dt_ms']) and not _ok(small)
        out.append(_claim(OFF_SMALL, never, 'not reached' if never else
                          f'reached, {"held" if _ok(small) else "failed"}'))
    sweep = [by[RADIUS_MASS, r, False]
             for r in sorted({k[1] for k in by if k[0] == RADIUS_MASS and not k[2]})]
    if len(sweep) < 2:
        out.append(_claim(OFF_GROWS, None, 'needs two or more radii'))
    else:
        vals = [s['mean_sigma'] for s in sweep if _ok(s) and _finite(s['mean_sigma'])]
        grows = len(vals) >= 2 and all(b > a for a, b in zip(vals, vals[1:]))
        out.append(_claim(OFF_GROWS, grows, (', '.join(f'{v:.2f}' for v in vals) + ' N')
                          if vals else 'no sphere of the radius sweep held'))
    large = by.get((RADIUS_MASS, RADII[-1], False))
    out.append(_claim(OFF_LARGE, None if large is None else not _ok(large),
                      'not run' if large is None else ('held' if _ok(large) else 'failed')))
    pairs = [(by[m, r, True], by[m, r, False]) for m, r, fc in by
             if fc and (m, r, False) in by]
    both = [(a['dt_ms'], b['dt_ms']) for a, b in pairs
            if _finite(a['dt_ms']) and _finite(b['dt_ms'])]
    smaller = sum(a < b for a, b in both)
    out.append(_claim(DT, (bool(both) and smaller == len(both)) if pairs else None,
                      f'{smaller}/{len(both)} attempts where both fingers touched in both'
                      if pairs else 'not run'))
    return out


def link_rows(rows: Iterable[Mapping], k: int) -> list:
    """Rows whose max and mean sigma are link ``k``'s (a grasp of more than one link)."""
    return [dict(r, max_sigma=r['max_sigma_links'][k], mean_sigma=r['mean_sigma_links'][k])
            for r in rows]


def table2_claims_of_grasp(rows: Sequence[Mapping]) -> list:
    """Judge a Table II run of any grasp (the pinch's: :func:`table2_claims`).

    A grasp of more links (rows with ``links``) is judged per link, each claim named
    ``'<link>: <claim>'``.
    """
    if not rows or 'links' not in rows[0]:
        return table2_claims(rows)
    return [dict(c, claim=f'{name}: {c["claim"]}')
            for k, name in enumerate(rows[0]['links'])
            for c in table2_claims(link_rows(rows, k))]


def winds_apart(gap: Mapping) -> bool:
    """Tell whether an integral gap (``fig7.summary``'s ``integral_gap``) winds apart.

    See :data:`WIND_RATIO` and :data:`WIND_MIN_N`: the gap grew by at least WIND_MIN_N
    over the hold and its rate over the hold's last half is, in the same direction, at
    least WIND_RATIO times its rate over the first half.
    """
    first, last = gap.get('rate_first'), gap.get('rate_last')
    grown = (gap.get('end') or 0.0) - (gap.get('hold_start') or 0.0)
    if not (_finite(first) and _finite(last)) or abs(grown) < WIND_MIN_N:
        return False
    return first != 0 and last / first >= WIND_RATIO


def fig7_claims(entries: Mapping) -> list:
    """Judge one Fig. 7 run: ``entries`` maps ``fingertip_forces`` / ``tension`` to summaries.

    Returns one ``{'claim', 'holds', 'detail'}`` per :data:`FIG7_CLAIMS`, in that order.
    """
    out = []
    ff = entries.get('fingertip_forces')
    if ff is None:
        out.append(_claim(FORCES_FAIL, None, 'not run'))
    else:
        gap = ff.get('integral_gap') or {}
        wind = winds_apart(gap)
        rate = gap.get('rate_last')
        detail = ('failed' if not ff['success'] else 'held') + (
            f'; integral gap {gap.get("hold_start", math.nan):+.2f} -> '
            f'{gap.get("end", math.nan):+.2f} N over the hold, '
            f'{rate if _finite(rate) else math.nan:+.2f} N/s at its end'
            f' ({"winding apart" if wind else "not winding apart"})' if gap else '')
        out.append(_claim(FORCES_FAIL, (not ff['success']) or wind, detail))
    tension = entries.get('tension')
    out.append(_claim(TENSION_HOLDS, None if tension is None else tension['success'],
                      'not run' if tension is None
                      else ('held' if tension['success'] else 'failed')))
    return out


def wilson(k: int, n: int, z: float = Z95) -> tuple:
    """Return the Wilson score interval ``(lo, hi)`` of ``k`` successes in ``n`` trials.

    95 % for the default ``z``; ``(0.0, 1.0)`` for n = 0 (nothing is known).
    """
    k, n = int(k), int(n)
    if n < 0 or not 0 <= k <= n:
        raise ValueError(f'need 0 <= k <= n, got k = {k}, n = {n}')
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def tally(outcomes: Iterable[Mapping], group: Sequence[str] = ('n_states',)) -> list:
    """Count, per claim and group, the sets in which the claim held.

    ``outcomes``: one dict per set and group value, with the ``group`` keys (e.g.
    ``n_states``) and ``claims`` (the lists of :func:`table2_claims` and
    :func:`fig7_claims`). A claim with ``holds`` None (not run) is left out of its n.
    Returns ``{'claim', <group keys>, 'k', 'n', 'interval': [lo, hi]}`` per claim of
    :data:`CLAIMS` (then any other, in first-seen order) and group, groups in
    first-seen order.
    """
    counts = {}
    order = list(CLAIMS)
    for o in outcomes:
        key = tuple(o[g] for g in group)
        for c in o['claims']:
            if c['claim'] not in order:
                order.append(c['claim'])
            k, n = counts.setdefault(key, {}).get(c['claim'], (0, 0))
            if c['holds'] is not None:
                k, n = k + bool(c['holds']), n + 1
            counts[key][c['claim']] = (k, n)
    out = []
    for key, per in counts.items():
        for claim in order:
            if claim in per:
                k, n = per[claim]
                lo, hi = wilson(k, n)
                out.append({'claim': claim, **dict(zip(group, key)), 'k': k, 'n': n,
                            'interval': [lo, hi]})
    return out


def quartiles(values: Sequence[float]) -> dict:
    """Median and quartiles of ``values``: ``{'median', 'q1', 'q3'}`` (None when empty)."""
    if not len(values):
        return {'median': None, 'q1': None, 'q3': None}
    q1, med, q3 = np.percentile(values, (25, 50, 75)).tolist()
    return {'median': med, 'q1': q1, 'q3': q3}


def cell_values(rows: Iterable[Mapping], column: str) -> list:
    """Return the values of ``column`` a Table II cell reports, from that cell's rows.

    Sigma columns: the attempts that held (the paper's cells are of successful attempts;
    it prints -* for the others); Delta T: every attempt where both fingers touched.
    """
    if column == 'dt_ms':
        return [float(r[column]) for r in rows if _finite(r[column])]
    return [float(r[column]) for r in rows if _ok(r) and _finite(r[column])]


def cell_stats(tables: Iterable[Mapping], group: Sequence[str] = ('n_states',)) -> list:
    """Every Table II cell's median and quartiles over the sets, beside the paper's value.

    ``tables``: one dict per set and group value with the ``group`` keys and ``rows`` (a
    Table II run). Returns per group, sphere, force control and column of
    :data:`COLUMNS`: ``{<group keys>, 'force_control', 'mass_kg', 'radius_m', 'column',
    'paper', 'median', 'q1', 'q3', 'n', 'n_values', 'held'}`` (``n`` sets ran the
    attempt, ``n_values`` gave a value (see :func:`cell_values`), ``held`` of them held;
    median and quartiles None when no value; ``paper`` None where the paper failed).
    """
    cells = {}
    for t in tables:
        key = tuple(t[g] for g in group)
        for r in t['rows']:
            cell = (key, bool(r['force_control']), r['mass_kg'], r['radius_m'])
            cells.setdefault(cell, []).append(r)
    out = []
    for (key, fc, m, r), rows in cells.items():
        for column in COLUMNS:
            values = cell_values(rows, column)
            out.append({**dict(zip(group, key)), 'force_control': fc, 'mass_kg': m,
                        'radius_m': r, 'column': column,
                        'paper': paper_value(m, r, fc, column), **quartiles(values),
                        'n': len(rows), 'n_values': len(values),
                        'held': sum(_ok(x) for x in rows)})
    return out
