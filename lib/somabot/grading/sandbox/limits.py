"""What one sandbox run may use (:class:`Limits`), what came back from it
(:class:`RunOutcome`), and the error when no sandbox can start."""

from __future__ import annotations

from dataclasses import dataclass

from somabot.errors import SomabotError


class SandboxUnavailable(SomabotError):
    """The sandbox cannot start here and unsafe grading was not asked for."""



@dataclass(frozen=True)
class Limits:
    """What one question's sandbox may use."""

    wall_seconds: float = 60.0  #: the whole sandbox, start to end
    cpu_seconds: int = 40  #: CPU time of the sandboxed process
    memory_mb: int = 1536  #: address space of each process (numpy needs ~400 MB)
    processes: int = 8  #: processes and threads of the sandbox's user
    scratch_mb: int = 16  #: largest file it may write (unsafe mode: its scratch folder)
    open_files: int = 64  #: open file descriptors of each process
    cell_seconds: float = 20.0  #: one answer cell's top level
    call_seconds: float = 10.0  #: one call of the graded function
    #: characters of one answer cell, and of a notebook's answer cells together: room for
    #: ten times the longest solution cell (909), not for a library carried in as text
    cell_chars: int = 10_000
    notebook_chars: int = 40_000



@dataclass
class RunOutcome:
    """What came back from one sandbox run: the runner's events, and how it ended.

    ``rejected``: lines on the report channel that are not the runner's events (bad
    JSON, unknown keys, wrong types, data beyond the bounds of plain data);
    ``overflow``: the channel carried more than the report's bounds and the run was
    stopped; ``started``: bubblewrap started the runner (``False``: the sandbox itself
    failed)."""

    events: list[dict]
    returncode: int | None
    timed_out: bool
    seconds: float
    stderr: str
    rejected: int = 0
    overflow: bool = False
    started: bool = True

    @property
    def finished(self) -> bool:
        return any(e.get("done") is True for e in self.events)


#: The limits a sandbox has unless it is given others.
DEFAULT_LIMITS = Limits()
