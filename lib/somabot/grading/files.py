"""A student's files, read by the grader's user without trusting them.

Whatever a student hands in is read by someone with more rights than the student (the
instructor's account, often root): a submitted "notebook" that is a symbolic link to a
classmate's graded work, to the gradebook or to ``/etc/shadow``, a FIFO that blocks the
reader, ``/dev/zero`` that never ends, a folder named like the notebook. So a file is
read here only if it is a **regular file** reached **without following any symbolic
link** (every folder on the way is opened with ``O_NOFOLLOW`` below a folder the caller
trusts), and never past a size bound. Anything else raises :class:`SubmissionFileError`
with a sentence an instructor and a student can read.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterator
from dataclasses import dataclass

from somabot.errors import SomabotError

#: Opening never follows a link, never blocks on a FIFO, never leaks to children.
_FILE_FLAGS = os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
_DIR_FLAGS = os.O_RDONLY | os.O_NOFOLLOW | os.O_DIRECTORY | os.O_CLOEXEC


class SubmissionFileError(SomabotError):
    """A submitted file is not one the grader reads (not regular, a link, too large)."""


@dataclass(frozen=True)
class FileLimits:
    """What one submission may hold."""

    file_bytes: int = 20 * 1024 * 1024  #: one file (a notebook with its outputs)
    total_bytes: int = 50 * 1024 * 1024  #: all files of one submission
    files: int = 200  #: number of files in one submission


def kind_of(mode: int) -> str:
    """What a file of this mode is, in words (for a refusal)."""
    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"),
                       (stat.S_ISFIFO, "a named pipe"), (stat.S_ISCHR, "a device"),
                       (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _open(name: str, dir_fd: int | None, flags: int, shown: str) -> int:
    try:
        return os.open(name, flags, dir_fd=dir_fd)
    except OSError as exc:
        if exc.errno in (errno.ELOOP, errno.EMLINK):  # O_NOFOLLOW met a link
            raise SubmissionFileError(f"{shown} is a symbolic link; only regular files "
                                      "are read") from None
        if exc.errno == errno.ENOTDIR:
            raise SubmissionFileError(f"{shown} is not a folder") from None
        raise SubmissionFileError(f"{shown} cannot be read ({exc.strerror})") from None


def open_folder(path: str | os.PathLike, *, dir_fd: int | None = None,
                shown: str | None = None) -> int:
    """A descriptor of folder ``path`` (relative to ``dir_fd``), itself not a link."""
    return _open(os.fspath(path), dir_fd, _DIR_FLAGS, shown or os.fspath(path))


def open_regular(name: str | os.PathLike, *, dir_fd: int | None = None,
                 shown: str | None = None) -> int:
    """A descriptor of the regular file ``name`` (relative to ``dir_fd``): never through
    a link at its last component, never a FIFO, device, socket or folder."""
    shown = shown or os.fspath(name)
    fd = _open(os.fspath(name), dir_fd, _FILE_FLAGS, shown)
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise SubmissionFileError(f"{shown} is {kind_of(mode)}; only regular files are read")
    os.set_blocking(fd, True)
    return fd


def read_fd(fd: int, limit: int, shown: str) -> bytes:
    """At most ``limit`` bytes of an open file; more is an error, not a truncation."""
    chunks, size = [], 0
    while True:
        chunk = os.read(fd, min(1 << 20, limit + 1 - size))
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)
        size += len(chunk)
        if size > limit:
            raise SubmissionFileError(f"{shown} is larger than {megabytes(limit)}, the most a "
                                      "submitted file may be")


def read_regular(path: str | os.PathLike, limit: int, *, dir_fd: int | None = None,
                 shown: str | None = None) -> bytes:
    """The bytes of a regular file (see :func:`open_regular`), at most ``limit`` of them."""
    shown = shown or os.fspath(path)
    fd = open_regular(path, dir_fd=dir_fd, shown=shown)
    try:
        return read_fd(fd, limit, shown)
    finally:
        os.close(fd)


def read_below(root: str | os.PathLike, parts: list[str], limit: int) -> bytes:
    """The regular file ``root/parts[0]/.../parts[-1]`` with no link anywhere below
    ``root`` (the caller's trusted folder)."""
    fd = open_folder(root)
    try:
        for k, part in enumerate(parts[:-1]):
            shown = os.path.join(*parts[:k + 1])
            inner = open_folder(part, dir_fd=fd, shown=shown)
            os.close(fd)
            fd = inner
        return read_regular(parts[-1], limit, dir_fd=fd, shown=os.path.join(*parts))
    finally:
        os.close(fd)


@dataclass
class Entry:
    """One file of a submitted folder, read, or the reason it was left out."""

    relpath: str
    data: bytes | None = None
    refused: str | None = None


def read_tree(root: str | os.PathLike, limits: FileLimits = FileLimits(), *,
              dir_fd: int | None = None, owner: int | None = None) -> Iterator[Entry]:
    """Every file below folder ``root`` (itself not a link): regular files with their
    bytes, everything else (links, pipes, devices, sockets, a file over the bound, with
    ``owner`` a file of another account) as a refused entry with its reason. Past
    ``limits.total_bytes`` or ``limits.files`` it raises :class:`SubmissionFileError`:
    the submission as a whole is refused."""
    top = open_folder(root, dir_fd=dir_fd)
    total = count = 0
    stack = [(top, "")]
    try:
        while stack:
            fd, prefix = stack.pop()
            try:
                names = sorted(os.listdir(fd))
                for name in names:
                    rel = os.path.join(prefix, name) if prefix else name
                    st = os.stat(name, dir_fd=fd, follow_symlinks=False)
                    if stat.S_ISDIR(st.st_mode):
                        stack.append((open_folder(name, dir_fd=fd, shown=rel), rel))
                        continue
                    count += 1
                    if count > limits.files:
                        raise SubmissionFileError(
                            f"the submission holds more than {limits.files} files")
                    if not stat.S_ISREG(st.st_mode):
                        yield Entry(rel, refused=f"{rel} is {kind_of(st.st_mode)}; only "
                                                 "regular files are collected")
                        continue
                    if owner is not None and st.st_uid != owner:
                        # a hard link to someone else's file, or a file another
                        # account put into this folder: not the submitter's work
                        yield Entry(rel, refused=f"{rel} belongs to another account")
                        continue
                    if st.st_size > limits.file_bytes:  # not even read
                        yield Entry(rel, refused=f"{rel} is larger than "
                                                 f"{megabytes(limits.file_bytes)}, the most a "
                                                 "submitted file may be")
                        continue
                    try:
                        data = read_regular(name, limits.file_bytes, dir_fd=fd, shown=rel)
                    except SubmissionFileError as exc:
                        yield Entry(rel, refused=str(exc))
                        continue
                    total += len(data)
                    if total > limits.total_bytes:
                        raise SubmissionFileError(
                            f"the submission is larger than {megabytes(limits.total_bytes)} in all")
                    yield Entry(rel, data=data)
            finally:
                if fd != top:
                    os.close(fd)
    finally:
        for fd, _ in stack:
            os.close(fd)
        os.close(top)


def megabytes(n: int) -> str:
    """n bytes, in words."""
    return f"{n / (1024 * 1024):.3g} MB"


@dataclass(frozen=True)
class TreeState:
    """What :func:`tree_state` found below a folder, without reading any file."""

    newest_change_ns: int  #: newest ctime of the folder and everything in it
    entries: int  #: files, folders, links ... below it
    bytes: int  #: regular files within ``FileLimits.file_bytes`` (what would be read)


def tree_state(root: str | os.PathLike, limits: FileLimits = FileLimits(), *,
               dir_fd: int | None = None) -> TreeState:
    """The newest change time (``st_ctime``, which the kernel sets and no user can) of
    folder ``root`` and of everything below it, by ``lstat`` only: never through a link,
    never opening a file. Past ``limits.files`` entries or ``limits.total_bytes`` it
    raises :class:`SubmissionFileError`, as :func:`read_tree` would."""
    top = open_folder(root, dir_fd=dir_fd)
    newest = os.fstat(top).st_ctime_ns
    entries = size = 0
    stack = [(top, "")]
    try:
        while stack:
            fd, prefix = stack.pop()
            try:
                for name in os.listdir(fd):
                    rel = os.path.join(prefix, name) if prefix else name
                    st = os.stat(name, dir_fd=fd, follow_symlinks=False)
                    newest = max(newest, st.st_ctime_ns)
                    entries += 1
                    if entries > limits.files:
                        raise SubmissionFileError(
                            f"the submission holds more than {limits.files} files and folders")
                    if stat.S_ISDIR(st.st_mode):
                        stack.append((open_folder(name, dir_fd=fd, shown=rel), rel))
                    elif stat.S_ISREG(st.st_mode) and st.st_size <= limits.file_bytes:
                        size += st.st_size
                        if size > limits.total_bytes:
                            raise SubmissionFileError("the submission is larger than "
                                                      f"{megabytes(limits.total_bytes)} in all")
            finally:
                if fd != top:
                    os.close(fd)
    finally:
        for fd, _ in stack:
            os.close(fd)
        os.close(top)
    return TreeState(newest, entries, size)
