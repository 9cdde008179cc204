"""Exceptions: bad input (``ScenarioError``) and physical events during a run.

Input errors subclass ``ValueError`` and name the key, the value and the reason.
Physical events subclass ``PhysicalEvent`` (a ``RuntimeError``) and carry the time,
in seconds, at which they happened.
"""


class ScenarioError(ValueError):
    """A scenario (TOML file, dotted override or API argument) is invalid.

    Parameters
    ----------
    key : str
        Dotted key of the offending field, e.g. ``"craft.mass[1]"``.
    message : str
        What was expected.
    value : object, optional
        The offending value (omitted from the message when not given).
    """

    def __init__(self, key, message, value=...):
        self.key = key
        self.value = value
        text = f"{key}: {message}" if value is ... else f"{key} = {value!r}: {message}"
        super().__init__(text)


class PhysicalEvent(RuntimeError):
    """A physical failure during a simulation, at time ``time`` (s)."""

    kind = "event"

    def __init__(self, time, message):
        self.time = float(time)
        super().__init__(f"{self.kind} at t = {self.time:.6g} s: {message}")


class CollisionError(PhysicalEvent):
    """The craft came closer than the sum of their radii."""

    kind = "collision"


class NonFiniteStateError(PhysicalEvent):
    """The state became NaN or infinite."""

    kind = "non-finite state"


class IntegrationError(PhysicalEvent):
    """The integrator failed; the message is the integrator's own."""

    kind = "integration failure"
