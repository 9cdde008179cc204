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
        self.reason = message
        text = f"{key}: {message}" if value is ... else f"{key} = {describe(value)}: {message}"
        super().__init__(text)


def describe(value, limit=60):
    """A one-line, bounded ``repr`` of an offending value, for error messages.

    Parameters
    ----------
    value : object
        Anything a user passed: a 400-digit integer, a 2-D array, a long string.
    limit : int
        Longest text returned, in characters.
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        # repr of a huge int is long, and past 4300 digits Python refuses to make it
        digits = int(value.bit_length() * 0.30103) + 1
        return f"<{'-' if value < 0 else ''}integer of about {digits} digits>"
    try:
        text = repr(value)
    except Exception:  # a broken __repr__ must not hide the real error
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def check_choice(key, value, allowed):
    """``value`` if it is one of the strings ``allowed``, else a ScenarioError naming ``key``.

    Parameters
    ----------
    key : str
        The argument, e.g. ``"engine"``.
    value : object
    allowed : tuple of str
    """
    if not (isinstance(value, str) and value in allowed):
        raise ScenarioError(key, "expected one of " + ", ".join(repr(a) for a in allowed),
                            value)
    return value


def check_count(key, value, lo=1, hi=None, what="a whole number"):
    """``int(value)`` for an integer in ``[lo, hi]``; bools and floats are refused.

    Parameters
    ----------
    key : str
        The argument, e.g. ``"threads"``.
    value : object
        A Python or NumPy integer.
    lo, hi : int
        Inclusive range (``hi=None``: no upper bound).
    what : str
        What the number counts, for the message.
    """
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ScenarioError(key, f"expected {what} (an int), got {type(value).__name__}",
                            value)
    if value < lo or (hi is not None and value > hi):
        span = f"at least {lo}" if hi is None else f"between {lo} and {hi}"
        raise ScenarioError(key, f"must be {span}", value)
    return int(value)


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
