"""Who the sandbox runs as: when grading runs as root, a throwaway uid and gid of its
own for each run (:func:`throwaway_id`), started in C with no Python between fork and
exec (:func:`as_user`)."""

from __future__ import annotations

import contextlib
import grp
import os
import pwd
import secrets
import subprocess
from pathlib import Path

from somabot.grading.sandbox.limits import SandboxUnavailable

#: Where throwaway uids and gids are drawn from: 0x70000000-0x7FFDFFFF. systemd's
#: "Users, Groups, UIDs and GIDs on systemd Systems" leaves 1879048192-2147483647 to
#: nobody (below it: regular, dynamic and container users; at 2147352576 its "foreign"
#: range; from 2^31 up, ids that tools treating uid_t as signed get wrong). A fresh id
#: per run, rather than one configured account, means no two sandboxes -- and no
#: account on the machine -- share a uid: a process limit is per uid, and a student who
#: owned the sandbox's uid could ptrace its processes from outside.
IDENTITIES = range(0x70000000, 0x7FFE0000)



def throwaway_id() -> int:
    """A uid (and gid of the same number) for one sandbox run: drawn at random from
    :data:`IDENTITIES`, and not the id of any account or group (as the system's name
    service knows them), of any subordinate-id range (``/etc/subuid``, ``/etc/subgid``:
    their owners can become those ids in a user namespace), nor of a running process."""
    taken = _subordinate_ranges()
    for _ in range(64):
        n = IDENTITIES[secrets.randbelow(len(IDENTITIES))]
        if any(lo <= n < hi for lo, hi in taken) or _known_id(n) or _running_as(n):
            continue
        return n
    raise SandboxUnavailable("no unused uid could be found for the sandbox in "
                             f"{IDENTITIES.start}-{IDENTITIES.stop - 1}")



def _known_id(n: int) -> bool:
    for lookup in (pwd.getpwuid, grp.getgrgid):
        try:
            lookup(n)
            return True
        except KeyError:
            pass
    return False



def _subordinate_ranges() -> list[tuple[int, int]]:
    ranges = []
    for path in ("/etc/subuid", "/etc/subgid"):
        with contextlib.suppress(OSError):
            for line in Path(path).read_text().splitlines():
                parts = line.strip().split(":")
                if len(parts) == 3 and parts[1].isdigit() and parts[2].isdigit():
                    ranges.append((int(parts[1]), int(parts[1]) + int(parts[2])))
    return ranges



def _running_as(n: int) -> bool:
    with os.scandir("/proc") as entries:
        for entry in entries:
            if entry.name.isdigit():
                with contextlib.suppress(OSError):
                    if entry.stat(follow_symlinks=False).st_uid == n:
                        return True
    return False



def as_user(uid: int | None) -> dict:
    """``Popen`` arguments that start the child as ``uid`` (done in C by
    ``_posixsubprocess``: no Python runs in the child between fork and exec)."""
    return {} if uid is None else {"user": uid, "group": uid, "extra_groups": []}



def kill_all_of(uid: int) -> None:
    """Kill every process of the throwaway ``uid`` (``kill -1`` run as that uid reaches
    exactly its own processes): a process of an unsafe run that left its session."""
    with contextlib.suppress(OSError, subprocess.SubprocessError):
        subprocess.run(["/bin/sh", "-c", "kill -KILL -1"], stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=10,
                       cwd="/", env={}, **as_user(uid))
