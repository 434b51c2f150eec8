"""Which of the simulator's state topics are due after a step, and what lock-step holds back.

No ROS in here: ``hand_sim`` asks :class:`StateSchedule` after each physics step and keeps
the messages of a pipelined lock-step (``lockstep_delay: 1``) in :class:`Held`.
"""

from typing import Any


def _every(physics_rate: float, rate: float) -> int:
    """Return the steps between two publications at ``rate`` Hz of sim time (0 = never)."""
    return max(1, round(physics_rate / rate)) if rate > 0 else 0


class StateSchedule:
    """Due flags of the state topics, by rates in Hz of simulated time.

    ``state`` (the full state: poses, joints, contacts, fingertip forces, tension, /clock)
    at ``state_rate``; ``joints`` (joints, tension and /clock alone) at ``joint_rate``
    (0: with the full state only); ``markers`` at ``marker_rate`` (0: never). A flag stays
    set from the step it falls due until :meth:`clear` (after a publication).
    """

    def __init__(self) -> None:
        self.state = self.joints = self.markers = False
        self._state = self._joints = self._markers = 1

    def set_rates(self, physics_rate: float, state_rate: float, joint_rate: float,
                  marker_rate: float) -> None:
        """Take the rates (Hz of sim time); the physics step is ``1 / physics_rate`` s."""
        self._state = _every(physics_rate, state_rate)
        self._joints = _every(physics_rate, joint_rate) or self._state
        self._markers = _every(physics_rate, marker_rate)

    def step(self, steps: int) -> None:
        """Mark what falls due at the world's step count ``steps``."""
        self.state |= steps % self._state == 0
        self.joints |= steps % self._joints == 0
        self.markers |= bool(self._markers) and steps % self._markers == 0

    @property
    def any(self) -> bool:
        """True if anything is due."""
        return self.state or self.joints or self.markers

    def clear(self) -> None:
        """Forget what was due (it was published)."""
        self.state = self.joints = self.markers = False


class Held:
    """Pipelined lock-step: the messages of the newest step, held back, and those released.

    Items are whatever the node publishes, e.g. ``(publisher, message)`` pairs in order.
    """

    def __init__(self) -> None:
        self.held: list[Any] | None = None
        self.released: list[Any] | None = None

    def take(self) -> list[Any] | None:
        """Return the held messages and hold nothing (None if nothing was held)."""
        held, self.held = self.held, None
        return held

    def sent(self, items: list[Any]) -> None:
        """Remember ``items`` as the newest messages out (what :meth:`again` repeats)."""
        self.released = items

    def hold(self, items: list[Any]) -> None:
        """Hold ``items`` (the newest step's messages) for the next command."""
        self.held = items

    def again(self) -> list[Any] | None:
        """Return what an idle republish sends while a step is held (the released messages)."""
        return self.released if self.held is not None else None

    def clear(self) -> None:
        """Drop both (the world's state went out directly, or the world was reset)."""
        self.held = self.released = None
