"""A cgroup per single-user server: a memory and a process limit the kernel enforces on
the server and everything it starts (kernels, terminals, their children).

Why a cgroup and not rlimits (setrlimit(2)): RLIMIT_AS bounds one process's address
space, so a student with five kernels has five times the limit, and it also refuses
virtual reservations that never become memory; RLIMIT_NPROC counts every process of the
uid on the whole machine (a student's ssh session and server share it). A cgroup counts
the sum over exactly the server's processes -- resident memory and page cache in
``memory.limit_in_bytes`` / ``memory.max``, tasks (threads included) in ``pids.max`` --
and when the memory limit is reached the kernel's OOM killer picks a victim inside the
cgroup only (cgroups(7); the kernel's Documentation/admin-guide/cgroup-v1/memory.rst and
cgroup-v2.rst). A process cannot leave its cgroup without write access to another
cgroup's ``cgroup.procs``, which only root has. And when the server stops, whatever it
left running is found in ``cgroup.procs`` and killed before the cgroup is removed.

cgroup v1 (a hierarchy per controller, ``/sys/fs/cgroup/memory``, ``/sys/fs/cgroup/pids``)
and v2 (one hierarchy, ``/sys/fs/cgroup``) are both handled; the mount points are read from
/proc/self/mountinfo. A server's cgroup is made under the cgroup the hub itself runs in
(/proc/self/cgroup), so a hub that is itself limited (a systemd unit, a container) keeps
its students inside its own limits. Needs root (the hub runs as root).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import signal
import time
from dataclasses import dataclass
from pathlib import Path

CONTROLLERS = ("memory", "pids")
#: the name of the leaf a v2 hub moves itself into (no process may sit in a cgroup
#: whose children have controllers enabled, cgroup-v2.rst "no internal process")
HUB_LEAF = "somabot-hub"
#: prefix of every server's cgroup: ``somabot-server-<user>``
PREFIX = "somabot-server-"
_NAME = re.compile(r"^[A-Za-z0-9_.@-]{1,200}$")


class CgroupError(RuntimeError):
    """A cgroup could not be made, limited, joined or removed; the message says which."""


_SIZE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*([KMGT]?)i?B?\s*$", re.I)


def parse_size(text: str) -> int:
    """``"2G"``, ``"512M"``, ``"1.5G"``, ``"1073741824"`` -> bytes (powers of 1024)."""
    m = _SIZE.match(str(text))
    if not m:
        raise ValueError(f"not a size: {text!r} (e.g. 2G, 512M)")
    scale = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}[m.group(2).upper()]
    return int(float(m.group(1)) * scale)


@dataclass(frozen=True)
class Limits:
    """What one server may use: bytes of memory (swap included where the kernel accounts
    it) and tasks (processes and threads); None is no limit."""

    memory: int | None = None
    tasks: int | None = None


def _mounts() -> list[tuple[str, str, str, set[str]]]:
    """(mount root, mount point, fs type, super options) of every cgroup mount."""
    out = []
    for line in Path("/proc/self/mountinfo").read_text().splitlines():
        left, _, right = line.partition(" - ")
        fields, rfields = left.split(), right.split()
        if len(rfields) >= 3 and rfields[0] in ("cgroup", "cgroup2"):
            out.append((fields[3], fields[4], rfields[0], set(rfields[2].split(","))))
    return out


def _own(hierarchy: str) -> str:
    """This process's cgroup path in a hierarchy: a v1 controller name, or "" for v2."""
    for line in Path("/proc/self/cgroup").read_text().splitlines():
        _, names, path = line.split(":", 2)
        if (hierarchy == "" and names == "") or hierarchy in names.split(","):
            return path
    raise CgroupError(f"this process is in no {hierarchy or 'cgroup2'} hierarchy")


def _under(mount_root: str, mount_point: str, path: str) -> Path:
    rel = os.path.relpath(path, mount_root) if path.startswith(mount_root) else path
    return Path(mount_point) if rel in (".", "/") else Path(mount_point) / rel.lstrip("/")


def layout() -> tuple[str, dict[str, Path]]:
    """("v1", {controller: the hub's cgroup directory}) or ("v2", {"": directory}).

    v1 wins where a controller is bound to a v1 hierarchy (a hybrid system mounts an
    empty cgroup2 beside them, as Debian with systemd.unified_cgroup_hierarchy=0 does).
    """
    mounts = _mounts()
    v1 = {}
    for ctl in CONTROLLERS:
        for root, point, fstype, opts in mounts:
            if fstype == "cgroup" and ctl in opts:
                v1[ctl] = _under(root, point, _own(ctl))
    if len(v1) == len(CONTROLLERS):
        return "v1", v1
    for root, point, fstype, _ in mounts:
        if fstype != "cgroup2":
            continue
        available = (Path(point) / "cgroup.controllers").read_text().split()
        if all(c in available for c in CONTROLLERS):
            return "v2", {"": _under(root, point, _own(""))}
    raise CgroupError("no cgroup hierarchy with the memory and pids controllers is "
                      "mounted (see /proc/self/mountinfo)")


def _write(path: Path, value: str) -> None:
    try:
        path.write_text(value)
    except OSError as e:
        raise CgroupError(f"writing {value!r} to {path}: {e.strerror}") from None


def _v2_base(own: Path) -> Path:
    """The v2 cgroup under which servers are made, with memory and pids delegated to
    its children: the hub's own cgroup, after the hub moved into a leaf of it."""
    base = own.parent if own.name == HUB_LEAF else own
    enabled = (base / "cgroup.subtree_control").read_text().split()
    missing = [c for c in CONTROLLERS if c not in enabled]
    if missing:
        leaf = base / HUB_LEAF
        leaf.mkdir(exist_ok=True)
        # Every process of the base (the hub, the proxy) goes into the leaf first.
        for pid in (base / "cgroup.procs").read_text().split():
            try:
                _write(leaf / "cgroup.procs", pid)
            except CgroupError:
                if Path(f"/proc/{pid}").exists():
                    raise
        _write(base / "cgroup.subtree_control", " ".join(f"+{c}" for c in missing))
    return base


@dataclass
class Cgroup:
    """One server's cgroup: its directories (one per v1 controller, or one in v2)."""

    dirs: tuple[Path, ...]

    @classmethod
    def create(cls, name: str, limits: Limits) -> Cgroup:
        """Make (or reuse) the cgroup ``somabot-server-<name>`` and set its limits."""
        if not _NAME.match(name):
            raise CgroupError(f"{name!r} cannot name a cgroup")
        version, own = layout()
        if version == "v1":
            mem, pids = own["memory"] / (PREFIX + name), own["pids"] / (PREFIX + name)
            for d in (mem, pids):
                d.mkdir(exist_ok=True)
            group = cls((mem, pids))
            if limits.memory is not None:
                _write(mem / "memory.limit_in_bytes", str(limits.memory))
                swap = mem / "memory.memsw.limit_in_bytes"
                if swap.exists():  # only with swap accounting (swapaccount=1)
                    _write(swap, str(limits.memory))
            if limits.tasks is not None:
                _write(pids / "pids.max", str(limits.tasks))
            return group
        d = _v2_base(own[""]) / (PREFIX + name)
        d.mkdir(exist_ok=True)
        if limits.memory is not None:
            _write(d / "memory.max", str(limits.memory))
            if (d / "memory.swap.max").exists():
                _write(d / "memory.swap.max", "0")
        if limits.tasks is not None:
            _write(d / "pids.max", str(limits.tasks))
        return cls((d,))

    def join(self) -> None:
        """Move the calling process into this cgroup (run in the child between fork and
        exec, before it drops root: everything it starts later stays in)."""
        pid = str(os.getpid())
        for d in self.dirs:
            fd = os.open(d / "cgroup.procs", os.O_WRONLY)
            try:
                os.write(fd, pid.encode())
            finally:
                os.close(fd)

    def pids(self) -> set[int]:
        out: set[int] = set()
        for d in self.dirs:
            with contextlib.suppress(FileNotFoundError):
                out.update(int(p) for p in (d / "cgroup.procs").read_text().split())
        return out

    def kill(self, timeout: float = 15.0) -> None:
        """SIGKILL every process in the cgroup until none is left (a fork bomb refills
        the slots it is given back, so this repeats)."""
        for d in self.dirs:
            if (d / "cgroup.kill").exists():  # v2, Linux 5.14
                _write(d / "cgroup.kill", "1")
        deadline = time.monotonic() + timeout
        while (pids := self.pids()) and time.monotonic() < deadline:
            for pid in pids:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
            time.sleep(0.02)
        if self.pids():
            raise CgroupError(f"processes left in {self.dirs[0]} after {timeout:.0f} s")

    def remove(self, timeout: float = 15.0) -> None:
        """Kill what is left and remove the directories (rmdir(2) on a cgroup succeeds
        once no task is in it; exiting tasks may keep it busy for a moment)."""
        self.kill(timeout)
        deadline = time.monotonic() + timeout
        for d in self.dirs:
            while True:
                try:
                    d.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError as e:
                    if e.errno != errno.EBUSY or time.monotonic() > deadline:
                        raise CgroupError(f"removing {d}: {e.strerror}") from None
                    time.sleep(0.05)

    def peak_memory(self) -> int | None:
        """The most memory the cgroup used so far, in bytes (v1 max_usage, v2 peak)."""
        for d in self.dirs:
            for name in ("memory.max_usage_in_bytes", "memory.peak"):
                if (d / name).exists():
                    return int((d / name).read_text())
        return None
