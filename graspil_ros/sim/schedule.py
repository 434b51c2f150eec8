"""Which of the simulator's state topics are due after a step, and what lock-step holds back.

No ROS in here: ``hand_sim`` asks :class:`StateSchedule` after each physics step and keeps
the messages of a pipelined lock-step (``lockstep_delay: 1``), and the newest out of every
topic (what an idle republish repeats), in :class:`Held`.
"""

from typing import Any


def steps_between(physics_rate: float, rate: float) -> int:
    """Return the steps between two publications at ``rate`` Hz of sim time (0 = never).

    hand_sim publishes its full state at the steps ``steps % steps_between(physics_rate,
    state_rate) == 0`` of an episode; a lock-step controller waits for the newest one before
    the state it answers.
    """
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
        self._state = steps_between(physics_rate, state_rate)
        self._joints = steps_between(physics_rate, joint_rate) or self._state
        self._markers = steps_between(physics_rate, marker_rate)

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
    """Lock-step's messages: the newest step's held back (pipelined), and the newest out.

    Items are whatever the node publishes, ``(topic, message)`` pairs (a topic: anything
    hashable, e.g. its publisher) in order. :meth:`again` is what an idle republish sends:
    the newest message out of every topic, the state as its subscribers have it. It never
    builds the world's state anew: in strict lock-step that put the full state of a step
    that sends only joints and tension into the loop (contacts 3 steps early, at a moment
    set by the wall clock, so reproductions differed, Dec 24).
    """

    def __init__(self) -> None:
        self.held: list[Any] | None = None
        self._out: dict[Any, Any] = {}

    def take(self) -> list[Any] | None:
        """Return the held messages and hold nothing (None if nothing was held)."""
        held, self.held = self.held, None
        return held

    def sent(self, topic: Any, message: Any) -> None:
        """Note ``message`` as the newest out on ``topic``."""
        self._out[topic] = message

    def hold(self, items: list[Any]) -> None:
        """Hold ``items`` (the newest step's messages) for the next command."""
        self.held = items

    def again(self) -> list[Any] | None:
        """Return the newest message out of every topic as items (None before any)."""
        return list(self._out.items()) or None

    def clear(self) -> None:
        """Drop the held messages (the world's state goes out directly, or it was reset)."""
        self.held = None
