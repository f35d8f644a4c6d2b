"""Exceptions of the entry_dynamics package."""


class EntryDynamicsError(Exception):
    """Base class of every entry_dynamics error."""


class GeometryError(EntryDynamicsError):
    """A vehicle geometry that cannot be meshed (e.g. rigid diameter larger than the diameter)."""


class NumericalError(EntryDynamicsError):
    """A NaN or infinity appeared in the state, loads or deflections; names step and quantity."""


class ControllerError(EntryDynamicsError):
    """A controller that cannot be used before the run starts (missing file or class, an
    exception in its import or constructor); one line, the CLI exits 2."""


class CommandError(EntryDynamicsError):
    """A command a controller (or a schedule) gave during the run that cannot be used (wrong
    shape, NaN, unknown key); one line naming the step, the CLI exits 1."""


class ScheduleError(EntryDynamicsError):
    """A command schedule file that cannot be used; one line naming the file and line."""


class KernelBuildError(EntryDynamicsError):
    """The kernels could not be compiled ahead of time (no numba.pycc, no C compiler, or the
    module did not load); the loop then uses numba's JIT cache."""
