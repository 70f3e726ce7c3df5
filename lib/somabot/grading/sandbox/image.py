"""What the sandbox sees of the machine: the device nodes, the interpreter, its
standard library and shared libraries, numpy (bound read-only, file by file), whether
the sandbox's unprivileged user can read them, and the private mount namespace that
makes a source under a closed folder reachable (:class:`Aliases`)."""

from __future__ import annotations

import contextlib
import functools
import glob
import os
import shutil
import stat
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import numpy

from somabot.grading.sandbox.limits import SandboxUnavailable
from somabot.grading.views import MASKED_STDLIB

#: The device nodes the interpreter and numpy open; nothing else of /dev is there.
DEVICES = ("null", "zero", "full", "random", "urandom")



def bound_trees() -> list[tuple[str, bool, int]]:
    """(path, whether to walk it, the permission bits "others" need) of what the sandbox
    binds that its user must read: the interpreter, its standard library and shared
    libpython, numpy, the shared libraries. The folders above them may be closed (see
    :class:`Aliases`)."""
    paths = sysconfig.get_paths(vars={"base": sys.base_prefix, "platbase": sys.base_prefix})
    numpy_dir = Path(numpy.__file__).resolve().parent
    python = os.path.realpath(sys.executable)
    trees = [(python, False, 0o005), (paths["stdlib"], True, 0), (paths["platstdlib"], True, 0),
             (str(numpy_dir), True, 0)]
    if numpy_dir.with_name("numpy.libs").is_dir():
        trees.append((str(numpy_dir.with_name("numpy.libs")), True, 0))
    shared = libpython()
    if shared:
        trees.append((shared, False, 0o004))
    trees += [(source, False, 0o004) for source, _ in shared_libraries(
        python, str(Path(numpy.__file__).parent))]
    return trees



def libpython() -> str | None:
    """The shared libpython inside the interpreter's prefix, if it is built that way."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    path = os.path.join(sysconfig.get_config_var("LIBDIR") or "",
                        sysconfig.get_config_var("INSTSONAME") or "")
    return os.path.realpath(path) if os.path.isfile(path) else None



@functools.cache
def unreadable_by_others() -> str | None:
    """One sentence naming a file or folder the sandbox binds that its user cannot
    read, or ``None``."""
    return unreadable(list(dict.fromkeys(bound_trees())))



def unreadable(trees: list[tuple[str, bool, int]]) -> str | None:
    """One sentence naming a file or folder of ``trees`` (see :func:`bound_trees`) that
    a user who is only "others" to every file cannot read, or ``None``."""
    paths = sysconfig.get_paths(vars={"base": sys.base_prefix, "platbase": sys.base_prefix})
    skip = {os.path.realpath(p) for p in (paths["purelib"], paths["platlib"],
                                          os.path.join(paths["stdlib"], "test"))}
    for root, walk, need in trees:
        for path, bits in _walked(root, skip) if walk else [(root, need)]:
            mode = os.stat(path).st_mode
            if mode & bits != bits:
                return (f"the sandbox's unprivileged user cannot read {path} (mode "
                        f"{stat.filemode(mode)}): make it readable by others, for example chmod "
                        "-R o+rX on it (the folders above it may stay closed)")
    return None



def _walked(root: str, skip: set[str]):
    """(path, permission bits "others" need) of every folder and file under ``root``
    (the folders in ``skip`` -- site-packages, the standard library's own tests -- and
    ``__pycache__`` left out: never read when grading)."""
    for folder, dirs, files in os.walk(root):
        yield folder, 0o005
        dirs[:] = [d for d in dirs if d != "__pycache__"
                   and os.path.realpath(os.path.join(folder, d)) not in skip]
        for name in files:
            path = os.path.join(folder, name)
            if stat.S_ISREG(os.lstat(path).st_mode):
                yield path, 0o004



def temporary_parent() -> str | None:
    """Where the sandbox's images and scratch folders go: when grading runs as root, a
    temporary folder its throwaway user can pass through (``TMPDIR`` if it can, else
    ``/tmp`` or ``/var/tmp``: bubblewrap resolves every source as that user, and a
    ``TMPDIR`` inside a closed home would hide them); else ``None``, tempfile's own."""
    if os.geteuid() != 0:
        return None
    for folder in (tempfile.gettempdir(), "/tmp", "/var/tmp"):
        if os.path.isdir(folder) and reachable(os.path.join(folder, "x")):
            return folder
    raise SandboxUnavailable("no temporary folder the sandbox's unprivileged user can pass "
                             "through (TMPDIR, /tmp, /var/tmp): make /tmp world-searchable")


def reachable(path: str) -> bool:
    """Whether "others" may pass through every folder above ``path``."""
    parent = os.path.dirname(os.path.realpath(path))
    while True:
        if os.stat(parent).st_mode & 0o001 == 0:
            return False
        if parent == "/":
            return True
        parent = os.path.dirname(parent)



class Aliases:
    """Bind mounts that make the sources the sandbox's user cannot reach by path (an
    interpreter under a ``/root`` only root may enter) reachable under the grader's
    folder, in a mount namespace of their own: bubblewrap resolves every source
    (``realpath``, descriptors included) as the user it runs as. A root process holds
    that namespace (util-linux's ``unshare``; ``setpriv --pdeathsig``: it dies with the
    grader), and each sandbox is started in it by ``nsenter``, which also drops to the
    sandbox's uid and gid with no supplementary groups. The host's mounts are not
    touched."""

    SCRIPT = ('while [ $# -gt 0 ]; do mount --bind -o ro "$1" "$2" || exit 1; shift 2; '
              'done; echo ready; exec sleep 2147483647')

    def __init__(self, folder: Path, sources: list[str]) -> None:
        tools = [shutil.which(t) for t in ("setpriv", "unshare", "nsenter")]
        if None in tools:
            raise SandboxUnavailable(
                f"{', '.join(sources)} cannot be reached by the sandbox's unprivileged user "
                "and util-linux's setpriv, unshare and nsenter, which would make it "
                "reachable, are not all installed")
        self.nsenter = tools[2]
        folder.mkdir(mode=0o711)
        self.alias: dict[str, str] = {}
        pairs: list[str] = []
        for k, source in enumerate(sources):
            alias = folder / str(k)
            if os.path.isdir(source):
                alias.mkdir(mode=0o755)
            else:
                alias.touch(mode=0o644)
            self.alias[source] = str(alias)
            pairs += [source, str(alias)]
        self.proc = subprocess.Popen(
            [tools[0], "--pdeathsig", "KILL", tools[1], "--mount", "--propagation",
             "private", "--", "/bin/sh", "-c", self.SCRIPT, "sh", *pairs],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            cwd="/", env={"PATH": "/usr/sbin:/usr/bin:/sbin:/bin"}, start_new_session=True)
        if self.proc.stdout.readline() != b"ready\n":
            why = self.proc.stderr.read(2000).decode("utf-8", "replace").strip()
            self.close()
            raise SandboxUnavailable(
                f"{', '.join(sources)} cannot be reached by the sandbox's unprivileged user, "
                f"and a private mount namespace that would make it reachable failed ({why})")

    def source(self, path: str) -> str:
        return self.alias.get(path, path)

    def command(self, uid: int) -> list[str]:
        return [self.nsenter, f"--mount=/proc/{self.proc.pid}/ns/mnt", "-S", str(uid),
                "-G", str(uid), "--"]

    def close(self) -> None:
        with contextlib.suppress(ProcessLookupError):
            self.proc.kill()
        self.proc.wait()
        self.proc.stdout.close()
        self.proc.stderr.close()



@functools.cache
def shared_libraries(python: str, numpy_dir: str) -> tuple[tuple[str, str], ...]:
    """(file, where the loader looks for it) of every shared library that the
    interpreter, its extension modules and numpy's link against, as ``ldd`` resolves
    them; libraries inside the interpreter's prefix or numpy's folders are bound with
    those folders and left out."""
    prefix = os.path.realpath(sys.base_prefix)
    platstdlib = sysconfig.get_paths(vars={"base": sys.base_prefix,
                                           "platbase": sys.base_prefix})["platstdlib"]
    objects = [python, *glob.glob(os.path.join(platstdlib, "lib-dynload", "*.so")),
               *glob.glob(os.path.join(numpy_dir, "**", "*.so"), recursive=True)]
    found: dict[str, str] = {}
    for start in range(0, len(objects), 64):
        proc = subprocess.run(["ldd", *objects[start:start + 64]], capture_output=True,
                              text=True, check=False)
        for line in proc.stdout.splitlines():
            line = line.strip()
            path = line.split(" => ")[-1].split(" (")[0].strip()
            if not path.startswith("/") or not os.path.exists(path):
                continue
            real = os.path.realpath(path)
            if real.startswith((prefix + os.sep, os.path.dirname(numpy_dir) + os.sep)):
                continue
            dest = os.path.join(os.path.realpath(os.path.dirname(path)),
                                os.path.basename(path))
            found[dest] = real
    return tuple(sorted((real, dest) for dest, real in found.items()))



def masked_files(stdlib: Path) -> list[Path]:
    found = []
    for name in MASKED_STDLIB:
        found += [p for p in (stdlib / f"{name}.py",) if p.exists()]
        found += sorted((stdlib / "__pycache__").glob(f"{name}.*.pyc"))
        if (stdlib / name).is_dir():
            found += sorted(p for p in (stdlib / name).rglob("*") if p.is_file())
    return found
