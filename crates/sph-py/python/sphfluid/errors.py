"""The exceptions sphfluid raises: every one is a :class:`SphError`, and also the built-in
exception a Python user would expect (``ValueError`` for bad configuration or arguments,
``TypeError`` for arrays of the wrong type, ``RuntimeError`` for a missing graphics adapter or a
step that went non-finite, ``OSError`` for files)."""


class SphError(Exception):
    """Base of every sphfluid error."""


class ConfigError(SphError, ValueError):
    """A scene that cannot be parsed or has fields outside their allowed ranges; the message
    names every bad field and what is allowed."""


class ArgumentError(SphError, ValueError):
    """An argument with the wrong shape or a value outside its allowed range."""


class ArrayTypeError(SphError, TypeError):
    """An argument of the wrong type: an array of the wrong element type, something that is not
    an array, a vector or a scene at all."""


class TimeStepError(SphError, ValueError):
    """A fixed time step refused because it exceeds a stability limit; the message names the
    limit and the largest stable step."""


class SimulationError(SphError, RuntimeError):
    """A step that produced non-finite values (it was undone), an ``advance`` that needed steps
    below ``time.min_dt`` or more than ``time.max_substeps`` (the simulation stays at its last
    substep), a call made while another thread steps the simulation, or a window asked for
    from a thread other than the one that opened the process's first (one event loop per
    process)."""


class NoAdapterError(SphError, RuntimeError):
    """No graphics adapter could be opened; the message says what to install."""


class RenderError(SphError, RuntimeError):
    """The graphics device failed, or an image could not be encoded."""


class FileError(SphError, OSError):
    """A file could not be read or written."""

