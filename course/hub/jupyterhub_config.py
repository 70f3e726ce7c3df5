"""JupyterHub for a somabot class: PAM accounts, one JupyterLab per Unix user, nbgrader.

Start it as root (course/hub/README.md, step 6):

    jupyterhub -f /path/to/course/hub/jupyterhub_config.py

Everything specific to a site comes from environment variables, with the defaults of
the layout in README.md; ports and addresses are JupyterHub's own options
(``--JupyterHub.bind_url=...`` on the command line overrides this file).

SOMABOT_ROSTER       the class roster, CSV with a header ``id,first_name,last_name,email``
                     (the same file ``nbgrader db student import`` reads); only these
                     accounts, the instructors and the graders may log in
SOMABOT_INSTRUCTORS  comma-separated Unix names of the instructors (formgrader users)
SOMABOT_GRADERS      comma-separated Unix names of teaching assistants: the instructors'
                     configuration and course, their own accounts (optional)
SOMABOT_VENV         the environment every single-user server runs from; it must be
                     readable and executable by every account (never under /root)
SOMABOT_JUPYTER_ETC  this directory's ``jupyter/`` (or its copy, e.g. /etc/somabot/jupyter):
                     ``common/`` (nbgrader's exchange, terminals), ``student/``, ``instructor/``
SOMABOT_COURSE_ROOT  the nbgrader course root as the instructors and graders reach it
                     inside their homes (``~`` is each one's home): the formgrader's course
SOMABOT_HUB_STATE    the hub's own files: database, cookie secret, proxy pid (made 0700,
                     the database 0600: the hub's tokens and sessions are in it)
SOMABOT_STUDENT_MEMORY  memory of one student's server with all its kernels (default 2G)
SOMABOT_STUDENT_TASKS   processes and threads of one student's server (default 512)
SOMABOT_HUB_ADMINS   optional comma-separated hub administrators (not the instructors)
SOMABOT_VARIANT_SECRET  the class's variant secret file (default /srv/somabot/variants.secret,
                     root and the graders' group only): each student's server gets her
                     variant key (SOMABOT_VARIANT_KEY), the staff's the file's path for
                     grading; set it empty for a class without variants
"""

import csv
import os
import sys
from pathlib import Path

c = get_config()  # noqa: F821 - provided by traitlets when JupyterHub loads this file


def _names(var: str) -> set[str]:
    return {n.strip() for n in os.environ.get(var, "").split(",") if n.strip()}


def _roster(path: str) -> set[str]:
    try:
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
    except OSError as e:
        raise SystemExit(f"SOMABOT_ROSTER={path}: {e.strerror}") from None
    if "id" not in (reader.fieldnames or []):
        raise SystemExit(f"{path}: the roster needs a header line with an 'id' column")
    return {(r["id"] or "").strip() for r in rows} - {""}


HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # somabot_hub/: the cgroup spawner
from somabot_hub.cgroups import parse_size  # noqa: E402
from somabot_hub.spawner import CgroupSpawner  # noqa: E402

from somabot.errors import SomabotError  # noqa: E402
from somabot.grading.variants import read_secret, variant_key  # noqa: E402

ROSTER = os.environ.get("SOMABOT_ROSTER", "/srv/somabot/roster.csv")
INSTRUCTORS = _names("SOMABOT_INSTRUCTORS") or {"instructor"}
GRADERS = _names("SOMABOT_GRADERS") - INSTRUCTORS
VENV = Path(os.environ.get("SOMABOT_VENV", "/opt/somabot/venv"))
ETC = Path(os.environ.get("SOMABOT_JUPYTER_ETC", str(HERE / "jupyter")))
COURSE_ROOT = os.environ.get("SOMABOT_COURSE_ROOT", "~/somabot/course")
STATE = Path(os.environ.get("SOMABOT_HUB_STATE", "/srv/somabot/hub"))
VARIANT_SECRET = os.environ.get("SOMABOT_VARIANT_SECRET", "/srv/somabot/variants.secret")
try:
    STUDENT_MEMORY = parse_size(os.environ.get("SOMABOT_STUDENT_MEMORY", "2G"))
    STUDENT_TASKS = int(os.environ.get("SOMABOT_STUDENT_TASKS", "512"))
except ValueError as e:
    raise SystemExit(f"SOMABOT_STUDENT_MEMORY / SOMABOT_STUDENT_TASKS: {e}") from None

if not (VENV / "bin" / "jupyterhub-singleuser").exists():
    raise SystemExit(f"SOMABOT_VENV={VENV}: no bin/jupyterhub-singleuser there "
                     "(install the course environment first, see course/hub/README.md)")
STUDENTS = _roster(ROSTER) - INSTRUCTORS - GRADERS
STAFF = INSTRUCTORS | GRADERS
# Read once, as root: a student's server learns only its own key, never the secret.
try:
    _SECRET = read_secret(VARIANT_SECRET) if VARIANT_SECRET else None
except SomabotError as e:
    raise SystemExit(f"SOMABOT_VARIANT_SECRET: {e} (course/hub/README.md, step 5)") from None

# -- The hub's state: its database holds every user's API tokens and sessions, the
# cookie secret signs the login cookies. Readable by the hub (root) only.
STATE.mkdir(parents=True, exist_ok=True)
os.chown(STATE, 0, 0)
STATE.chmod(0o700)
_db = STATE / "jupyterhub.sqlite"
# Made before SQLAlchemy opens it, with mode 0600 (sqlite would create it 0644 under
# root's umask 022); sqlite gives its journal the database file's mode.
os.close(os.open(_db, os.O_CREAT | os.O_WRONLY, 0o600))
for _f in STATE.iterdir():
    if _f.is_file() and not _f.is_symlink():
        _f.chmod(0o600)
c.JupyterHub.db_url = f"sqlite:///{_db}"
c.JupyterHub.cookie_secret_file = str(STATE / "jupyterhub_cookie_secret")
c.ConfigurableHTTPProxy.pid_file = str(STATE / "jupyterhub-proxy.pid")

# -- A hub restart (an upgrade, a config change, a crash) leaves the servers and their
# kernels running: the restarted hub finds them from the database (each server's pid
# and cgroup) and puts their routes back into the proxy it starts.
c.JupyterHub.cleanup_servers = False

# Unix accounts and their passwords (PAM); each user's server runs as that user.
c.JupyterHub.authenticator_class = "pam"
c.Authenticator.allowed_users = STUDENTS | STAFF
c.Authenticator.admin_users = _names("SOMABOT_HUB_ADMINS")
# A PAM session (pam_systemd, pam_limits ...) is not needed to run a notebook server.
c.PAMAuthenticator.open_sessions = False

# Every server in a cgroup of its own (somabot_hub/cgroups.py says why not rlimits);
# students' with enforced memory and task limits, staff's unlimited (they grade).
c.JupyterHub.spawner_class = CgroupSpawner
c.Spawner.cmd = [str(VENV / "bin" / "jupyterhub-singleuser")]
c.Spawner.notebook_dir = "~"
c.Spawner.default_url = "/lab"
# JupyterLab and its extensions take a while to start on a small shared machine.
c.Spawner.start_timeout = 120
c.Spawner.http_timeout = 90


def _role(spawner) -> str:
    return "instructor" if spawner.user.name in STAFF else "student"


def _config_path(spawner) -> str:
    # Role first: students get the formgrader and "create assignment" switched off;
    # common holds nbgrader's exchange (root, course id) and the terminal for everybody.
    return os.pathsep.join([str(ETC / _role(spawner)), str(ETC / "common")])


def _pre_spawn(spawner) -> None:
    if _role(spawner) == "student":
        spawner.mem_limit, spawner.tasks_limit = STUDENT_MEMORY, STUDENT_TASKS
        spawner.popen_kwargs = {"umask": 0o022}
    else:
        spawner.mem_limit, spawner.tasks_limit = None, None
        # The shared course directory (setgid, group somabot-graders): what one grader
        # writes, the others can change.
        spawner.popen_kwargs = {"umask": 0o007}


c.Spawner.pre_spawn_hook = _pre_spawn


def _variant_key(spawner) -> str:
    """A student's variant key (somabot.grading.variants): HMAC of her user name -- her
    nbgrader student id -- under the class secret. Staff get none (the default variant,
    what the solutions answer)."""
    if _SECRET is None or spawner.user.name not in STUDENTS:
        return ""
    return variant_key(spawner.user.name, _SECRET)


def _variant_secret(spawner) -> str:
    """The secret file's path for the staff's grading (course/nbgrader_config.py reads
    it); students get nothing (the file is not theirs to read anyway)."""
    return VARIANT_SECRET if _SECRET is not None and _role(spawner) == "instructor" else ""


c.Spawner.environment = {
    # nbgrader runs alembic and the kernels from PATH: the course environment first.
    "PATH": f"{VENV / 'bin'}:/usr/local/bin:/usr/bin:/bin",
    "JUPYTER_CONFIG_PATH": _config_path,
    "SOMABOT_COURSE_ROOT": COURSE_ROOT,
    "MUJOCO_GL": "egl",
    "MPLBACKEND": "Agg",
    "SOMABOT_VARIANT_KEY": _variant_key,
    "SOMABOT_VARIANT_SECRET": _variant_secret,
}
# A non-default exchange (course/hub/jupyter/common/nbgrader_config.py reads it).
if os.environ.get("SOMABOT_EXCHANGE"):
    c.Spawner.environment["SOMABOT_EXCHANGE"] = os.environ["SOMABOT_EXCHANGE"]
