"""The sandbox the referee runs a student's code in: bubblewrap, unprivileged, with limits.

Each graded question runs in a fresh process inside `bubblewrap
<https://github.com/containers/bubblewrap>`_ (Debian's ``bubblewrap``), in new user,
PID, network, IPC and UTS namespaces, and holds no privilege whoever runs the grader:

* **identity**: when grading runs as root, bubblewrap itself is started as a throwaway
  uid and gid of its own for that one run (:func:`throwaway_id`: a random number no
  account, group, subordinate-id range or process uses), with no supplementary groups;
  otherwise as the grader's own user. Inside, that same unprivileged uid, no
  capabilities (``--cap-drop ALL``), ``no_new_privs``, and no further user namespaces
  (``--disable-userns``): nothing in the sandbox can mount, unmount or remount, and
  ``RLIMIT_NPROC`` binds (the kernel exempts only uid 0 and ``CAP_SYS_RESOURCE``).
* **files**: an empty, read-only root; read-only the shared libraries the interpreter
  and numpy load (file by file), the Python interpreter and its standard library (its
  ``site-packages`` covered by an empty read-only folder, the modules of
  :data:`~somabot.grading.views.MASKED_STDLIB` by ``/dev/null``), numpy, the runner,
  and the ``somabot`` package as the question shows it (:mod:`somabot.grading.views`).
  The folders above them may be closed to the sandbox's user (a ``/root`` only root
  may enter, above a pyenv interpreter): such a source is bound through a private
  mount namespace of the grader's (:class:`.image.Aliases`). ``/dev`` holds only ``null``,
  ``zero``, ``full``, ``random`` and ``urandom``; ``/proc`` is read-only. Nothing is
  writable (``/tmp`` is an empty read-only folder: a tmpfs of any size holds millions
  of empty files, each taking host memory no limit counts). The course folder, the
  gradebook, the exchange, other students' work, the hidden cases' generators and the
  real library are not there.
* **network**: none (a new network namespace has only a loopback that is down).
* **system calls**: a seccomp filter (:mod:`.syscalls`) refuses the
  ones that take memory no limit counts (System V shared memory, ``memfd_create``),
  change mounts or namespaces, or reach other processes and kernel interfaces.
* **limits**: processes (``RLIMIT_NPROC``), memory (``RLIMIT_AS``), open files, CPU
  time, file size, wall time (the process group is killed).
* **the request and the report**: the request comes in on stdin as a sealed memory
  file (readable, unchangeable); the runner's JSON lines go back through a pipe that
  the grader reads with bounds on line length, line count and total size; each line
  is checked against the runner's schema (:data:`SCHEMA`) and anything else is
  counted as rejected, never interpreted.

:func:`problem` says why the sandbox cannot start on this machine (no bubblewrap, no
user namespaces, files its user cannot read); the referee then refuses to grade unless
the instructor asked for ``unsafe`` grading, which runs the same runner in a plain
Python process with the same limits -- as a throwaway uid too when grading runs as
root -- but without the namespaces and the system-call filter.
"""

from somabot.grading.sandbox.box import Sandbox, problem
from somabot.grading.sandbox.identity import IDENTITIES, throwaway_id
from somabot.grading.sandbox.image import DEVICES
from somabot.grading.sandbox.limits import Limits, RunOutcome, SandboxUnavailable

__all__ = ["DEVICES", "IDENTITIES", "Limits", "RunOutcome", "Sandbox", "SandboxUnavailable",
           "problem", "throwaway_id"]
