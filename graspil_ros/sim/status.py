"""The health of a running simulation as the ``hand_sim`` node reports it (no ROS in here)."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.sim.session import SimSession


class SimStatus:
    """Build hand_sim's diagnostics: level, message and key/values, with the real-time factor.

    The real-time factor is simulated seconds per wall second since the previous report.
    """

    def __init__(self, session: 'SimSession', wall: float) -> None:
        self.session = session
        self._last = (wall, session.clock)

    def report(self, wall: float, realtime: bool) -> tuple:
        """Return ``(warn, message, values)`` at wall time ``wall`` (monotonic s)."""
        s, w = self.session, self.session.world
        t0, c0 = self._last
        rtf = (s.clock - c0) / max(wall - t0, 1e-9)
        self._last = (wall, s.clock)
        warn, message = False, 'paused' if s.paused else 'running'
        if s.rejected:
            warn, message = True, f'{message}; rejected commands: {s.rejected_reason}'
        if s.blowups:
            warn, message = True, f'{message}; last blow-up: {s.last_blowup}'
        values = {
            'sim_time': f'{s.clock:.3f}', 'real_time_factor': f'{rtf:.2f}',
            'steps': str(w.steps), 'mode': s.mode, 'paused': str(s.paused),
            'realtime': str(realtime), 'rejected_commands': str(s.rejected),
            'last_rejection': s.rejected_reason, 'clamped_values': str(s.clamped),
            'saturated_steps': str(w.saturated),
            'blowups': str(s.blowups), 'last_blowup': s.last_blowup,
            'overruns': str(s.overruns), 'command_timeouts': str(s.timeouts),
            'command_age': f'{s.command_age(wall):.3f}',
            'object_radius': f'{w.obj.radius:g}', 'object_mass': f'{w.obj.mass:g}',
            'object_stiffness': f'{w.obj.stiffness:g}', 'object_friction': f'{w.obj.friction:g}',
            'sigma': f'{w.sigma():.4f}',
        }
        return warn, message, values
