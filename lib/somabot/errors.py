"""The exceptions of somabot: one base class, a few specific ones.

Every problem the library detects in what a user gave it raises a subclass of
:class:`SomabotError` whose message names the offending input; the CLI turns it into
one line on stderr and a non-zero exit.
"""


class SomabotError(Exception):
    """Base class of every error somabot raises on purpose."""


class InputError(SomabotError, ValueError):
    """A value given by the user is malformed or out of range (an orientation, a code, ...)."""


class FigureError(InputError):
    """A figure or plan file (or a built-in figure name) is invalid."""


class PlanError(InputError):
    """An assembly plan is inconsistent (overlaps, gaps, a label reused in separate places)."""


class NoBuildablePlan(PlanError):
    """A figure none of whose solutions the robot can build; ``counts`` says how many
    solutions there are of each kind (the answer a "no" still prints)."""

    def __init__(self, message: str, figure: str = "", counts: dict | None = None) -> None:
        super().__init__(message)
        self.figure = figure
        self.counts = dict(counts or {})


class ProgramError(InputError):
    """A robot-language program has a syntax error or uses an undefined position."""


class KinematicsError(SomabotError):
    """A target pose is out of the arm's reach or violates a joint limit."""


class SimulationError(SomabotError):
    """The physical simulation could not be set up or run."""
