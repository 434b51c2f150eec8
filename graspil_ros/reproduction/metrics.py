"""What a reproduction achieved (paper section VI, Table II), from its time series.

Definitions (all configurable in :class:`MetricParams`):

* **success** (the sphere was lifted and held): the run did not diverge, at the end of the
  run the sphere's centre is at least ``lift_height`` (default 2 cm) above its resting
  height, and during the whole final ``hold_window`` (default 0.5 s) both thumb and index
  touch it and its centre lies between the fingertips (its distance to the thumb-index
  segment is below the sphere radius, and it projects inside the segment);
* **max sigma**: the largest thumb-index internal tension over the whole run, N;
* **mean sigma** (steady state): the mean tension over the final ``steady_window``
  (default 1.0 s, the hold phase after the learned trajectory ended), counted only over
  samples where both fingers touch; NaN if they never do in that window;
* **Delta T**: the time between the first contacts of thumb and index, s (NaN if one of
  them never touches);
* **saturation**: control periods in which at least one motor torque was clipped, and
  their fraction.

Sampling: the tension, the contact flags and the saturation are in the log once per
control period, so max sigma, mean sigma, Delta T, "both touch during the hold window" and
the saturation count use every period; the sphere's final height and "its centre lies
between the fingertips" use the log's recorded rows (``RunLog.ts``: every period over DDS,
every 5th in-process by default, and always the last one).
"""

from dataclasses import asdict, dataclass
import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.reproduction.runner import RunLog


@dataclass
class MetricParams:
    """Thresholds of the success test and the steady-state window (SI)."""

    lift_height: float = 0.02
    hold_window: float = 0.5
    steady_window: float = 1.0


@dataclass
class Metrics:
    """Outcome of one reproduction; NaN where a quantity is undefined."""

    success: bool
    lifted: float              # m, final height of the sphere above its rest
    held: bool                 # both fingers on the sphere, sphere between them
    max_sigma: float           # N
    mean_sigma: float          # N, steady state
    contact_dt: float          # s, |t_first_contact(thumb) - t_first_contact(index)|
    first_contact: tuple       # s, thumb and index (NaN = never)
    saturated_steps: int
    saturated_fraction: float
    diverged: str = ''         # reason, if the simulation blew up
    reason: str = ''           # why success is false

    def as_dict(self) -> dict:
        """Plain JSON-ready dict (NaN kept as float NaN)."""
        d = asdict(self)
        d['first_contact'] = list(self.first_contact)
        return d


def _first(t, mask):
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else math.nan


def between(centre: np.ndarray, tip_a: np.ndarray, tip_b: np.ndarray, radius: float) -> bool:
    """Return True if ``centre`` lies between two fingertips (see the module docstring)."""
    d = tip_b - tip_a
    L2 = float(d @ d)
    if L2 < 1e-12:
        return False
    s = float((centre - tip_a) @ d) / L2
    closest = tip_a + min(max(s, 0.0), 1.0) * d
    return 0.0 < s < 1.0 and float(np.linalg.norm(centre - closest)) < radius


def evaluate(log: 'RunLog', radius: float, params: 'MetricParams | None' = None,
             diverged: str = '') -> 'Metrics':
    """Compute :class:`Metrics` from a :class:`~graspil_ros.reproduction.runner.RunLog`."""
    p = params or MetricParams()
    t = np.asarray(log.t)
    if t.size == 0:
        return Metrics(False, math.nan, False, math.nan, math.nan, math.nan,
                       (math.nan, math.nan), 0, 0.0, diverged, 'no samples')
    touching = np.asarray(log.touching, bool)
    sigma = np.asarray(log.sigma, float)
    ts = np.asarray(log.ts) if len(log.ts) else t
    objects = np.asarray(log.object_position)
    tips = np.asarray(log.tips)
    z = objects[:, 2]
    lifted = float(z[-1] - log.object_rest[2])
    t_end = float(t[-1])
    hold = t >= t_end - p.hold_window
    hold_rows = ts >= t_end - p.hold_window
    both = touching[:, 0] & touching[:, 1]
    held = bool(np.all(both[hold]) and all(
        between(c, a, b, radius) for c, a, b in zip(
            objects[hold_rows], tips[hold_rows, 0], tips[hold_rows, 1])))
    steady = (t >= t_end - p.steady_window) & both
    mean_sigma = float(np.mean(sigma[steady])) if steady.any() else math.nan
    max_sigma = float(np.max(sigma)) if sigma.size else math.nan
    first = (_first(t, touching[:, 0]), _first(t, touching[:, 1]))
    contact_dt = abs(first[0] - first[1])
    sat = int(np.count_nonzero(np.asarray(log.saturated) > 0))
    reasons = []
    if diverged:
        reasons.append(f'the simulation diverged ({diverged})')
    if math.isnan(first[0]) or math.isnan(first[1]):
        missing = [f for f, v in zip(('thumb', 'index'), first) if math.isnan(v)]
        reasons.append(f'{" and ".join(missing)} never touched the sphere')
    if not lifted >= p.lift_height:
        reasons.append(f'the sphere ended {lifted * 100:.1f} cm above its rest '
                       f'(needs >= {p.lift_height * 100:.1f} cm)')
    if not held:
        reasons.append(f'the sphere was not held between thumb and index over the last '
                       f'{p.hold_window:.2f} s')
    ok = not reasons
    return Metrics(ok, lifted, held, max_sigma, mean_sigma, contact_dt, first, sat,
                   sat / t.size, diverged, '; '.join(reasons))
