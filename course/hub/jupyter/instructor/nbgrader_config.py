"""The instructor's (and graders') nbgrader settings: where the course is, for the
formgrader, and whether it is shared.

The formgrader reads its configuration from the Jupyter config path and the server's
start directory (the home), not from the course; so this file points it at the course
root and loads the course's own nbgrader_config.py (the autograde pipeline) from there.
The course root must lie inside the server's root directory (the home; the guide links
``~/somabot`` to the shared class folder).

A setgid course folder is one the instructor shares with teaching assistants (group
``somabot-graders``, course/hub/README.md step 4): nbgrader's ``groupshared`` then makes
what it writes group-writable (files 664, folders 2770), so one grader can regrade what
another graded. The gradebook is made here, empty and 0660, before nbgrader first opens
it: SQLite creates a new database 0644 whatever the umask allows, which would leave
every grader but its creator read-only (an empty file is an empty SQLite database, and
SQLite gives its journal the database's mode).
"""

import os
import stat

c = get_config()  # noqa: F821 - provided by traitlets when nbgrader loads this file

_root = os.path.expanduser(os.environ.get("SOMABOT_COURSE_ROOT", "~/somabot/course"))
c.CourseDirectory.root = _root
try:
    _shared = bool(os.stat(_root).st_mode & stat.S_ISGID)
except OSError:
    _shared = False
c.CourseDirectory.groupshared = _shared
_gradebook = os.path.join(_root, "gradebook.db")
if _shared:
    try:
        _fd = os.open(_gradebook, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o660)
        os.fchmod(_fd, 0o660)  # whatever the umask
        os.close(_fd)
    except FileExistsError:
        if os.stat(_gradebook).st_uid == os.getuid():
            os.chmod(_gradebook, os.stat(_gradebook).st_mode | 0o660)
    except OSError:
        pass
if os.path.isfile(os.path.join(_root, "nbgrader_config.py")):
    load_subconfig(os.path.join(_root, "nbgrader_config.py"))  # noqa: F821 - traitlets
