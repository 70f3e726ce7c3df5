"""The exchange's layout, made by root once (:func:`prepare`), and the check every
exchange command makes of it first (:func:`layout_problem`)."""



from __future__ import annotations

import grp
import os
import pwd
import re
import stat
from dataclasses import asdict, dataclass, field

from somabot.errors import InputError

# The layout. Others get wx on inbound: a student can drop her folder there, not list
# it; the sticky bit: nobody but a folder's owner (and the inbound's) can rename or
# delete it. Feedback 0711: a student reaches only the file her submission secret names.
ROOT_MODE = 0o755
COURSE_MODE = 0o755
OUTBOUND_MODE = 0o755
INBOUND_MODE = 0o1733
INBOUND_GRADERS_MODE = 0o1753  # the graders' group also lists and reads the inbound
FEEDBACK_MODE = 0o711

_COURSE_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
_DIR = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC
def user_name(uid: int) -> str:
    try:
        return pwd.getpwuid(uid).pw_name
    except KeyError:
        return f"uid {uid}"


def group_name(gid: int) -> str:
    try:
        return grp.getgrgid(gid).gr_name
    except KeyError:
        return f"gid {gid}"


# -- the layout, made by root -----------------------------------------------------------


@dataclass
class Folder:
    """One folder of the layout and what :func:`prepare` did to it."""

    path: str
    owner: str
    group: str
    mode: str
    done: str  #: "created", "kept", or "repaired (was ...)"


@dataclass
class Layout:
    """What :func:`prepare` made."""

    root: str
    course: str
    instructor: str
    graders: str | None
    folders: list[Folder] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)

    def summary(self) -> str:
        lines = [f"{f.done:<9} {f.mode} {f.owner}:{f.group}  {f.path}" for f in self.folders]
        lines += [f"warning: {w}" for w in self.warnings]
        who = f"{self.instructor}" + (f" and group {self.graders}" if self.graders else "")
        lines.append(f"The exchange of course {self.course} at {self.root} is set up for "
                     f"{who}.")
        return "\n".join(lines)


def _enter(parent: int, name: str, path: str, trusted: set[int], mode: int) -> tuple[int, bool]:
    """A descriptor of folder ``name`` in ``parent`` (made if missing), refused if it is a
    link, not a folder, or belongs to an account not in ``trusted``."""
    created = False
    try:
        os.mkdir(name, 0o700, dir_fd=parent)  # opened up once owner and mode are set
        created = True
    except FileExistsError:
        pass
    st = os.stat(name, dir_fd=parent, follow_symlinks=False)
    if stat.S_ISLNK(st.st_mode):
        raise InputError(f"{path} is a symbolic link; give the real path (a link can be "
                         "made to point elsewhere)")
    if not stat.S_ISDIR(st.st_mode):
        raise InputError(f"{path} exists and is not a folder")
    if st.st_uid not in trusted:
        raise InputError(f"{path} belongs to {user_name(st.st_uid)}, neither root nor the "
                         "instructor; move it away and run this again")
    fd = os.open(name, _DIR, dir_fd=parent)
    if os.fstat(fd).st_ino != st.st_ino:
        os.close(fd)
        raise InputError(f"{path} changed while it was being set up; run this again")
    if created:
        os.fchmod(fd, mode)
    return fd, created


def _settle(fd: int, path: str, uid: int, gid: int, mode: int, created: bool) -> Folder:
    st = os.fstat(fd)
    was = f"{user_name(st.st_uid)}:{group_name(st.st_gid)} {stat.S_IMODE(st.st_mode):04o}"
    if (st.st_uid, st.st_gid) != (uid, gid):
        os.fchown(fd, uid, gid)
    if stat.S_IMODE(os.fstat(fd).st_mode) != mode:  # fchown may clear set-id bits
        os.fchmod(fd, mode)
    now = f"{user_name(uid)}:{group_name(gid)} {mode:04o}"
    done = "created" if created else ("kept" if was == now else f"repaired (was {was})")
    return Folder(path, user_name(uid), group_name(gid), f"{mode:04o}", done)


def prepare(root: str, course: str, instructor: str, graders: str | None = None) -> Layout:
    """Create or repair, as root, the exchange of ``course`` under ``root``:

    ``root`` root:root 0755 (only root makes a course), ``root/course`` the
    instructor's 0755 with ``outbound`` 0755, ``inbound`` 1733 (with ``graders``: group
    ``graders``, 1753) and ``feedback`` 0711. Refuses (:class:`InputError`) when not
    run as root, or when ``root`` or a folder above or in it is a symbolic link, not a
    folder, or belongs to someone else than root or the instructor. Idempotent."""
    parts, pw, inbound = _asked(root, course, instructor, graders)
    trusted = {0, pw.pw_uid}
    layout = Layout("/" + "/".join(parts), course, instructor, graders or None)
    fd = os.open("/", _DIR)
    try:
        path = ""
        for part in parts[:-1]:  # the folders above ROOT: nobody else may rename in them
            path += "/" + part
            fd, created = _descend(fd, part, path, trusted, 0o755)
            st = os.fstat(fd)
            if created:
                layout.folders.append(_settle(fd, path, 0, 0, 0o755, True))
            elif st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
                raise InputError(f"{path} is writable by other accounts without the sticky "
                                 "bit: they could rename what is in it; choose another place")
        steps = [(parts[-1], 0, 0, ROOT_MODE),
                 (course, pw.pw_uid, pw.pw_gid, COURSE_MODE)]
        for k, (name, uid, gid, mode) in enumerate(steps):
            path += "/" + name
            fd, created = _descend(fd, name, path, trusted, mode)
            layout.folders.append(_settle(fd, path, uid, gid, mode, created))
            if k == 0:
                layout.warnings += _strangers(fd, path, trusted, course)
        _course_folders(fd, path, pw, inbound, trusted, layout)
    finally:
        os.close(fd)
    return layout


def _asked(root: str, course: str, instructor: str,
           graders: str | None) -> tuple[list[str], pwd.struct_passwd, tuple[int, int]]:
    """What :func:`prepare` is asked, checked: the root's path parts, the instructor's
    account, and the inbound folder's group and mode."""
    if os.geteuid() != 0:
        raise InputError("run this as root: only root can make an exchange folder that "
                         "no student can rename or replace")
    if not os.path.isabs(root):
        raise InputError(f"{root}: give the exchange root as an absolute path")
    if not _COURSE_ID.fullmatch(course or ""):
        raise InputError(f"{course!r} is not a course id (letters, digits, '_', '.', '-')")
    try:
        pw = pwd.getpwnam(instructor)
    except KeyError:
        raise InputError(f"there is no account named {instructor!r}") from None
    if pw.pw_uid == 0:
        raise InputError("the instructor must be an ordinary account, not root")
    inbound = (pw.pw_gid, INBOUND_MODE)
    if graders:
        try:
            inbound = (grp.getgrnam(graders).gr_gid, INBOUND_GRADERS_MODE)
        except KeyError:
            raise InputError(f"there is no group named {graders!r}") from None
    parts = [p for p in os.path.normpath(root).split("/") if p]
    if not parts:
        raise InputError("the exchange root cannot be / itself")
    return parts, pw, inbound


def _descend(fd: int, name: str, path: str, trusted: set[int], mode: int) -> tuple[int, bool]:
    """Enter (or make) folder ``name`` of the open folder ``fd``, closing ``fd``: the
    folder's own descriptor, and whether it was made. On an error ``fd`` stays open
    (its caller closes it)."""
    inner, created = _enter(fd, name, path, trusted, mode)
    os.close(fd)
    return inner, created


def _course_folders(fd: int, path: str, pw: pwd.struct_passwd, inbound: tuple[int, int],
                    trusted: set[int], layout: Layout) -> None:
    """The course's ``outbound``, ``inbound`` and ``feedback``, in the course folder
    ``fd`` (at ``path``), made or repaired and added to ``layout``."""
    inbound_gid, inbound_mode = inbound
    for name, gid, mode in (("outbound", pw.pw_gid, OUTBOUND_MODE),
                            ("inbound", inbound_gid, inbound_mode),
                            ("feedback", pw.pw_gid, FEEDBACK_MODE)):
        sub, created = _enter(fd, name, f"{path}/{name}", trusted, mode)
        try:
            layout.folders.append(_settle(sub, f"{path}/{name}", pw.pw_uid, gid, mode,
                                          created))
        finally:
            os.close(sub)


def _strangers(fd: int, path: str, trusted: set[int], course: str) -> list[str]:
    """Entries of ROOT that an account other than root or the instructor made (while ROOT
    was writable by all): not this command's to remove, but the administrator's to see."""
    out = []
    for name in sorted(os.listdir(fd)):
        st = os.stat(name, dir_fd=fd, follow_symlinks=False)
        if name != course and st.st_uid not in trusted:
            out.append(f"{path}/{name} belongs to {user_name(st.st_uid)}; no student should "
                       "have a folder here: remove it")
    return out


def layout_problem(root: str, course_id: str) -> str | None:
    """Why the exchange at ``root`` is not one a student cannot change (the layout of
    :func:`prepare`), or None. With an empty ``course_id`` only ``root`` is checked."""
    try:
        return _layout_problem(os.path.abspath(root), course_id)
    except OSError as exc:
        return f"{exc.filename or root} cannot be examined ({exc.strerror})"


def _layout_problem(root: str, course_id: str) -> str | None:
    def look(path: str) -> os.stat_result | str:
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            return f"{path} does not exist"
        if stat.S_ISLNK(st.st_mode):
            return f"{path} is a symbolic link"
        if not stat.S_ISDIR(st.st_mode):
            return f"{path} is not a folder"
        return st

    course = os.path.join(root, course_id) if course_id else None
    course_st = look(course) if course else None
    trusted = {0} | ({course_st.st_uid} if isinstance(course_st, os.stat_result) else set())
    above = os.path.dirname(root)
    chain = []
    while above != os.path.dirname(above):
        chain.append(above)
        above = os.path.dirname(above)
    for path in reversed(chain):
        st = look(path)
        if isinstance(st, str):
            return st
        if st.st_uid not in trusted:
            return f"{path} belongs to {user_name(st.st_uid)}"
        if st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
            return f"{path} is writable by other accounts"
    st = look(root)
    if isinstance(st, str):
        return st
    if st.st_uid != 0:
        return f"{root} belongs to {user_name(st.st_uid)}, not root"
    if st.st_mode & 0o022:
        return f"{root} is writable by other accounts than root"
    if course is None:
        return None
    if isinstance(course_st, str):
        return course_st
    if course_st.st_mode & 0o022:
        return f"{course} is writable by other accounts than its owner"
    for name in ("outbound", "inbound", "feedback"):
        path = os.path.join(course, name)
        st = look(path)
        if isinstance(st, str):
            return st
        if st.st_uid != course_st.st_uid:
            return f"{path} belongs to {user_name(st.st_uid)}, not to {user_name(course_st.st_uid)}"
        if name == "inbound":
            if not st.st_mode & stat.S_ISVTX:
                return f"{path} lacks the sticky bit"
            if st.st_mode & 0o004:
                return f"{path} can be listed by every account"
        elif st.st_mode & 0o022:
            return f"{path} is writable by other accounts than its owner"
        elif name == "feedback" and st.st_mode & 0o004:
            return f"{path} can be listed by every account"
    return None


