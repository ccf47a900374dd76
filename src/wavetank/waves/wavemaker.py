"""What the model asks of a wavemaker, as a :class:`typing.Protocol`.

The model moves the paddle wall with ``position``/``velocity`` and, at the start of every
step, lets the wavemaker ``observe`` the particles in front of it (active absorption reads η
there and corrects the motion); ``commit`` closes the step. A motion law without feedback
inherits :class:`NoFeedback`, whose ``observe``, ``commit``, ``state`` and ``restore`` do
nothing, so the model calls every wavemaker the same way.
"""
from __future__ import annotations

from typing import Protocol, runtime_checkable


@runtime_checkable
class Wavemaker(Protocol):
    def position(self, t): ...

    def velocity(self, t): ...

    def observe(self, t: float, dt: float, particles, X: float) -> None:
        """The step from t to t + dt starts: the particles as they are, the paddle at X."""

    def commit(self, t_new: float) -> None:
        """The step ended at t_new."""

    def state(self) -> dict | None:
        """What a checkpoint must keep (None: nothing)."""

    def restore(self, state: dict) -> None: ...

    def report(self) -> dict: ...


class NoFeedback:
    """A wavemaker that only follows its law: nothing to observe, commit or checkpoint."""

    def observe(self, t: float, dt: float, particles, X: float) -> None:
        return None

    def commit(self, t_new: float) -> None:
        return None

    def state(self) -> dict | None:
        return None

    def restore(self, state: dict) -> None:
        return None
