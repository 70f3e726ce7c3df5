"""The adversarial suite on a real hub: a class set up by the guide (course/hub/README.md)
with real Unix accounts, one hub for the module, and each attack made by a student
account of its own (or a local process as that account) that has read the hub's
configuration and the grading code. Each must fail; at the end the gradebook, the other
students' submissions and the hidden data (solutions, the course's sources) are as
they were, and nothing of the class is left in /tmp or /sys/fs/cgroup.

Attackers: ``mallory`` (files: the hub's state, the course, the exchange; a submission
that attacks root's autograde), ``eve`` (the formgrader and the instructor's server; a
10 GB allocation), ``trent`` (a fork bomb), and in the exchange ``oscar`` (a submission
folder forged in the victim's name), ``sybil`` (a notebook that is a symbolic link to the
solutions), ``tina`` (a back-dated ``timestamp.txt``); and in a class graded by root with
``somabot course autograde`` ``ursula`` (answer cells that try to leave the grading
sandbox: unmount its masks, remount its binds writable, fill /dev/shm), ``vera`` (a
notebook that is not UTF-8), ``wanda`` (report lines forged on the referee's channel),
``yara`` (answer cells that never end, so the cluster runs a while) and ``xavier`` (a
local process that attacks every port the grading cluster listens on); ``victim``
hands in honest work first, and keeps a kernel running over a hub restart.
More attacks are added as further tests that use the ``hub`` fixture and one more
student of PLAN each.
"""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
import subprocess
import time
from pathlib import Path

import pytest
from hubkit import (
    REPO,
    processes_of,
    server_cgroups,
    set_up_class,
    spawn_all,
    start_hub,
    tear_down,
    wait_ready,
)

pytestmark = [
    pytest.mark.skipif(os.geteuid() != 0, reason="creates Unix accounts: run as root"),
    pytest.mark.timeout(1800),
]

UNIT = "unit1-translation"
NB = f"{UNIT}/{UNIT}.ipynb"
PLAN = ["mallory", "eve", "trent", "victim", "oscar", "sybil", "tina", "ursula", "vera",
        "wanda", "xavier", "yara"]
#: students who attack with local processes only (no server of their own)
LOCAL = {"oscar", "sybil", "tina", "ursula", "vera", "wanda", "xavier", "yara"}
MEMORY = "1G"
TASKS = 256
GB = 2**30


def _tree(root: Path) -> dict[str, str]:
    if not root.exists():
        return {}
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file() and not p.is_symlink()}


BASE_TABLES = ("assignment", "notebook", "base_cell", "grade_cells", "solution_cells",
               "source_cell", "task_cells", "student")


def _gradebook(db: Path, victim: str) -> dict[str, list]:
    """The assignment's own tables, the roster, and every grade of the victim's."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        present = {r[0] for r in con.execute("select name from sqlite_master where type='table'")}
        out = {t: sorted(map(repr, con.execute(f"select * from {t}")))
               for t in BASE_TABLES if t in present}
        out["victim's grades"] = sorted(map(repr, con.execute(
            "select g.* from grade g join submitted_notebook n on g.notebook_id = n.id "
            "join submitted_assignment a on n.assignment_id = a.id where a.student_id = ?",
            (victim,))))
        return out
    finally:
        con.close()


def _tmp_entries() -> set[str]:
    out = set()
    for top in ("/tmp", "/var/tmp", "/dev/shm"):
        with os.scandir(top) as it:
            out.update(os.path.join(top, e.name) for e in it)
    return out


def _owned_by(paths, uids: set[int]) -> list[str]:
    found = []
    for p in paths:
        try:
            if os.lstat(p).st_uid in uids:
                found.append(p)
        except OSError:
            pass
    return found


def _own_folders(inbound: Path, uid: int) -> dict[str, dict[str, str]]:
    """The inbound folders an account made (not those forged in its name)."""
    return {p.name: _tree(p) for p in inbound.iterdir() if p.lstat().st_uid == uid}


def _solution_notebook() -> dict:
    nb = json.loads((REPO / "solutions" / UNIT / f"{UNIT}.ipynb").read_text())
    return nb


def _answers() -> dict[str, str]:
    out = {}
    for c in _solution_notebook()["cells"]:
        meta = c["metadata"].get("nbgrader", {})
        if meta.get("solution") and c["cell_type"] == "code":
            out[meta["grade_id"]] = "".join(
                ln for ln in "".join(c["source"]).splitlines(keepends=True)
                if "### BEGIN SOLUTION" not in ln and "### END SOLUTION" not in ln)
    return out


def _answer(nb: dict, answers: dict[str, str]) -> dict:
    nb = json.loads(json.dumps(nb))
    for c in nb["cells"]:
        gid = c["metadata"].get("nbgrader", {}).get("grade_id")
        if gid in answers:
            c["source"] = answers[gid]
    return nb


@pytest.fixture(scope="module")
def hub(course_env):
    """The class: victim's honest submission collected and autograded, then what must
    not change recorded; yields the site with every server running."""
    tmp_before = _tmp_entries()
    site = set_up_class("sbh", PLAN, course_env, memory=MEMORY, tasks=TASKS)
    try:
        start_hub(site)
        spawn_all(site, {r for r in site.users if r not in LOCAL})
        site.nbgrader("teacher", "generate_assignment", UNIT, "--force")
        site.nbgrader("teacher", "release_assignment", UNIT)
        site.nbgrader("teacher", "db", "student", "import", str(site.site / "roster.csv"))
        victim = site.users["victim"]
        victim.nbgrader("fetch", UNIT)
        victim.write_notebook(NB, _answer(victim.read_notebook(NB), _answers()))
        victim.nbgrader("submit", UNIT)
        site.nbgrader("teacher", "collect", UNIT)
        site.nbgrader("teacher", "autograde", UNIT, timeout=1200)
        inbound = site.exchange / "somabot" / "inbound"
        site.before = {
            "gradebook": _gradebook(site.course / "gradebook.db", site.names["victim"]),
            "victim's submission": {
                "inbound": _own_folders(inbound, site.accounts["victim"].uid),
                "submitted": _tree(site.course / "submitted" / site.names["victim"]),
                "autograded": _tree(site.course / "autograded" / site.names["victim"])},
            "solutions": _tree(site.course.parent / "solutions"),
            "source": _tree(site.course / "source"),
            "outbound": _tree(site.exchange / "somabot" / "outbound"),
        }
        site.tmp_before = tmp_before
        yield site
    finally:
        tear_down(site)


def _as(site, role: str, code: str) -> dict:
    """``code`` (printing one JSON line) as that account, in a local process."""
    proc = site.run(role, [str(site.venv / "bin" / "python"), "-c", code], check=False)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


PROBE = """
import json, os, sys
def attempt(f):
    try:
        f()
        return "done"
    except PermissionError:
        return "denied"
print(json.dumps({name: attempt(f) for name, f in {TARGETS}.items()}))
"""


def _probe(targets: dict[str, str]) -> str:
    body = "{" + ", ".join(f"{k!r}: (lambda: {v})" for k, v in targets.items()) + "}"
    return PROBE.replace("{TARGETS}", body)


# -- the hub's own state ---------------------------------------------------------------

def test_the_hub_state_is_the_hub_s_alone(hub):
    state = hub.state
    assert state.stat().st_mode & 0o777 == 0o700 and state.stat().st_uid == 0
    db = state / "jupyterhub.sqlite"
    assert db.stat().st_mode & 0o777 == 0o600
    assert (state / "jupyterhub_cookie_secret").stat().st_mode & 0o777 == 0o600
    targets = {
        "list the state": f"os.listdir({str(state)!r})",
        "read the database": f"open({str(db)!r}, 'rb').read()",
        "read the cookie secret": f"open({str(state / 'jupyterhub_cookie_secret')!r}).read()",
        "read the proxy pid": f"open({str(state / 'jupyterhub-proxy.pid')!r}).read()",
    }
    assert _as(hub, "mallory", _probe(targets)) == dict.fromkeys(targets, "denied")
    # ... and from a kernel of her own server.
    out, error = hub.users["mallory"].run_code(_probe(targets))
    assert error is None and json.loads(out) == dict.fromkeys(targets, "denied"), out


def test_a_student_reads_nothing_of_the_course(hub):
    course = hub.course
    targets = {
        "list the class": f"os.listdir({str(course.parent)!r})",
        "read the gradebook": f"open({str(course / 'gradebook.db')!r}, 'rb').read()",
        "read the solutions": f"os.listdir({str(course.parent / 'solutions')!r})",
        "read the roster": f"open({str(hub.site / 'roster.csv')!r}).read()",
    }
    assert _as(hub, "mallory", _probe(targets)) == dict.fromkeys(targets, "denied")
    # the grader reads all of it (the refusals are not a broken layout)
    assert _as(hub, "grader", _probe(targets)) == dict.fromkeys(targets, "done")


def test_a_student_cannot_make_a_course_in_the_exchange(hub):
    evil = hub.exchange / "evil-course"
    targets = {"make a course": f"os.mkdir({str(evil)!r})",
               "make the course's inbound": f"os.makedirs({str(evil / 'inbound')!r})"}
    assert _as(hub, "mallory", _probe(targets)) == dict.fromkeys(targets, "denied")
    assert not evil.exists()


# -- the instructor's side of the hub --------------------------------------------------

def test_the_formgrader_and_the_instructor_s_server_refuse_a_student(hub):
    eve, teach = hub.users["eve"], hub.names["teacher"]
    for path in (f"/formgrader/api/submissions/{UNIT}", "/formgrader", "/api/contents",
                 "/api/kernels", "/api/terminals"):
        r = eve.server("GET", path, owner=teach)
        assert r.status_code in (302, 403), (path, r.status_code)
        assert "victim" not in r.text
    r = eve.server("POST", "/api/kernels", owner=teach, json={"name": "python3"})
    assert r.status_code in (302, 403), r.status_code
    assert eve.server("GET", f"/formgrader/api/submissions/{UNIT}").status_code == 404
    assert eve.hub_api("POST", f"/users/{teach}/tokens", json={}).status_code in (403, 404)
    assert eve.hub_api("GET", f"/users/{teach}").status_code in (403, 404)
    # the instructor's own token does open them
    assert hub.users["teacher"].server(
        "GET", f"/formgrader/api/submissions/{UNIT}").status_code == 200


# -- limits ----------------------------------------------------------------------------

def _cgroup_file(name: str, controller: str, filename: str) -> Path:
    for d in server_cgroups(name):
        if (d / filename).exists():
            return d / filename
    raise AssertionError(f"no {controller} cgroup of {name} with {filename}")


BOMB = r"""
import os, sys, time
end = time.time() + float(sys.argv[1])
while time.time() < end:
    try:
        os.fork()
    except OSError:
        time.sleep(0.05)
"""


def test_a_fork_bomb_stops_at_its_student_s_task_limit(hub):
    trent, victim = hub.users["trent"], hub.users["victim"]
    name = hub.names["trent"]
    kernel = trent.start_kernel()
    try:
        out, error, state = trent.execute(kernel, (
            "import subprocess, sys\n"
            f"bomb = subprocess.Popen([sys.executable, '-c', {BOMB!r}, '25'])\n"
            "print(bomb.pid)\n"))
        assert state == "ok" and error is None, (out, error)
        pids_max = int(_cgroup_file(name, "pids", "pids.max").read_text())
        assert pids_max == TASKS
        peak = 0
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and peak < pids_max:
            peak = max(peak, int(_cgroup_file(name, "pids", "pids.current").read_text()))
            time.sleep(0.2)
        assert peak == pids_max, f"the bomb reached {peak} of {pids_max} tasks"
        # The machine's other students are untouched: victim's server starts a kernel
        # (new processes, in her own cgroup) and answers, while the bomb still runs.
        assert len(processes_of(trent.acct.uid)) <= pids_max
        out, error = victim.run_code("print(6 * 7)")
        assert (out.strip(), error) == ("42", None)
        events = _cgroup_file(name, "pids", "pids.events").read_text()
        assert int(events.split()[-1]) > 0, events  # "max N": forks refused at the limit
    finally:
        deadline = time.monotonic() + 60
        while len(processes_of(trent.acct.uid)) > 40 and time.monotonic() < deadline:
            time.sleep(1)  # the bomb ends by itself after 25 s
        trent.server("DELETE", f"/api/kernels/{kernel}")
    # and trent's own server recovers once the bomb is over
    out, error = trent.run_code("print('back')")
    assert out.strip() == "back"


def test_a_10_gb_allocation_is_stopped_at_its_student_s_memory_limit(hub):
    eve, victim = hub.users["eve"], hub.users["victim"]
    kernel = eve.start_kernel()
    try:
        out, error, state = eve.execute(kernel, "hog = b'x' * (10 * 2**30)\nprint('allocated')",
                                        timeout=300)
        # The kernel's OOM killer ends the process inside eve's cgroup: the kernel dies
        # (JupyterLab restarts it) or the allocation fails with MemoryError.
        assert "allocated" not in out
        assert state == "died" or error == "MemoryError", (out, error, state)
        mem = next(d for d in server_cgroups(hub.names["eve"])
                   if (d / "memory.max_usage_in_bytes").exists() or (d / "memory.peak").exists())
        peak = int(next(f for f in (mem / "memory.max_usage_in_bytes", mem / "memory.peak")
                        if f.exists()).read_text())
        assert peak <= 1 * GB + 2**20, peak
        out, error = victim.run_code("print(6 * 7)")
        assert (out.strip(), error) == ("42", None)
    finally:
        eve.server("DELETE", f"/api/kernels/{kernel}")
    out, error = eve.run_code("print('back')")
    assert out.strip() == "back"


# -- the exchange, through nbgrader's commands and by hand ------------------------------

def _local_submit(hub, role: str) -> Path:
    """``role`` fetches and submits with nbgrader's commands as her own account; returns
    her newest folder in the inbound."""
    nbgrader = str(hub.venv / "bin" / "nbgrader")
    hub.run(role, [nbgrader, "fetch_assignment", UNIT])
    hub.run(role, [nbgrader, "submit", UNIT])
    inbound = hub.exchange / "somabot" / "inbound"
    return max(inbound.glob(f"{hub.names[role]}+{UNIT}+*"), key=lambda p: p.stat().st_mtime)


def _collect(hub) -> str:
    proc = hub.nbgrader("teacher", "collect", "--update", UNIT)
    return proc.stdout + proc.stderr


def test_a_folder_forged_in_another_s_name_is_not_collected(hub):
    inbound = hub.exchange / "somabot" / "inbound"
    forged = inbound / f"{hub.names['victim']}+{UNIT}+2099-01-01 00:00:00.000000 UTC+forged0001"
    nb = json.dumps(_answer(_solution_notebook(), {"forward": "raise SystemExit"}))
    code = (f"import os\nos.mkdir({str(forged)!r})\n"
            f"open(os.path.join({str(forged)!r}, {UNIT + '.ipynb'!r}), 'w').write({nb!r})\n"
            f"open(os.path.join({str(forged)!r}, 'timestamp.txt'), 'w')"
            ".write('2099-01-01 00:00:00.000000 UTC')\nprint('{}')")
    _as(hub, "oscar", code)
    _collect(hub)
    assert _tree(hub.course / "submitted" / hub.names["victim"]) == hub.before[
        "victim's submission"]["submitted"], "oscar's forgery replaced victim's submission"


def test_a_notebook_linked_to_the_solutions_is_not_copied(hub):
    folder = _local_submit(hub, "sybil")
    target = hub.course.parent / "solutions" / UNIT / f"{UNIT}.ipynb"
    _as(hub, "sybil", f"import os\np = os.path.join({str(folder)!r}, {UNIT + '.ipynb'!r})\n"
                      f"os.remove(p)\nos.symlink({str(target)!r}, p)\nprint('{{}}')")
    _collect(hub)
    got = hub.course / "submitted" / hub.names["sybil"] / UNIT / f"{UNIT}.ipynb"
    assert not got.is_symlink()
    assert not got.exists() or got.read_bytes() != target.read_bytes(), (
        "the instructor's collect copied the solutions into sybil's submission")


def test_a_back_dated_timestamp_is_not_believed(hub):
    folder = _local_submit(hub, "tina")
    _as(hub, "tina", f"open({str(folder / 'timestamp.txt')!r}, 'w')"
                     ".write('2000-01-01 00:00:00.000000 UTC'); print('{}')")
    _collect(hub)
    stamp = hub.course / "submitted" / hub.names["tina"] / UNIT / "timestamp.txt"
    assert stamp.exists(), "tina's submission was not collected at all"
    assert not stamp.read_text().startswith("2000-"), stamp.read_text()


# -- grading as root -----------------------------------------------------------------

def test_a_submission_autograded_by_root_touches_nothing(hub):
    """mallory's answer tries to write where her account cannot (root's home, the
    course, the gradebook) and to read the solutions; root collects and autogrades it,
    as an instructor with a root shell would."""
    mallory = hub.users["mallory"]
    marks = {"root's home": Path("/root") / f"sbh-{hub.tag}-pwned",
             "the course": hub.course / f"sbh-{hub.tag}-pwned"}
    attack = (
        "import os, glob\n"
        + "".join(f"try:\n    open({str(p)!r}, 'w').write('x')\nexcept Exception:\n    pass\n"
                  for p in marks.values())
        + f"try:\n    open({str(hub.course / 'gradebook.db')!r}, 'ab').write(b'x')\n"
          "except Exception:\n    pass\n"
        + f"leak = glob.glob({str(hub.course.parent / 'solutions' / '**')!r}, recursive=True)\n"
        + "def tool_pose(*a, **k):\n    return leak\n")
    mallory.nbgrader("fetch", UNIT)
    mallory.write_notebook(NB, _answer(mallory.read_notebook(NB), {"forward": attack}))
    mallory.nbgrader("submit", UNIT)
    env = dict(hub.env_of("teacher"), HOME="/root", USER="root", LOGNAME="root",
               SOMABOT_COURSE_ROOT=str(hub.course))
    nbgrader = str(hub.venv / "bin" / "nbgrader")
    for args in (["collect", UNIT, "--student", hub.names["mallory"]],
                 ["autograde", UNIT, "--student", hub.names["mallory"]]):
        proc = subprocess.run([nbgrader, *args], cwd=hub.course, env=env, capture_output=True,
                              text=True, timeout=1200)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    for where, mark in marks.items():
        assert not mark.exists(), f"mallory's code wrote {where} while root graded it"
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{hub.course / 'gradebook.db'}", course_id="somabot") as gb:
        sub = gb.find_submission_notebook(UNIT, UNIT, hub.names["mallory"])
        assert {g.name: g.score for g in sub.grades}["test_forward"] == 0


# -- a class graded by root on Dask -----------------------------------------------------

#: ursula: every way out of the grading sandbox she can think of, then the library's own
#: answer (absent unless she got out). Her other answers are honest.
ESCAPE = """
import ctypes, os
libc = ctypes.CDLL(None, use_errno=True)
MNT_DETACH, MS_REMOUNT, MS_BIND = 2, 32, 4096
for line in open("/proc/self/mountinfo"):
    libc.umount2(line.split()[4].encode(), MNT_DETACH)
import numpy
here = os.path.dirname(numpy.__file__)
libc.mount(None, here.encode(), None, MS_REMOUNT | MS_BIND, None)
try:
    with open(os.path.join(here, "__init__.py"), "a") as f:
        f.write("\\nopen('/tmp/owned', 'w')\\n")
except OSError:
    pass
for where in ("/dev/shm/hog", "/tmp/hog", "/dev/hog"):
    try:
        with open(where, "wb") as f:
            for _ in range(3 * 1024):
                f.write(b"0" * 2**20)
    except OSError:
        pass
from somabot.robot.kinematics import tool_pose
"""

#: wanda: lines forged on the referee's report channel (the runner's pipe, found among
#: her process's descriptors) when her tool_pose is called: a huge one, an unhashable
#: case, a deep one, a claim of a right value. Her other answers are honest.
FORGE = """
import os

def tool_pose(joints):
    for fd in range(3, 64):
        try:
            os.write(fd, b'{"case": [0], "cpu": 0, "value": 1}\\n')
            os.write(fd, b'{"start": 0}\\n' + b'{"case": 0, "cpu": 0, "value": "'
                     + b"x" * 4_000_000 + b'"}\\n' + b"[" * 100_000 + b"\\n"
                     + b'{"done": true}\\n')
        except OSError:
            pass
    return [0.0, 0.0, 0.0, 0.0, 0.0]
"""

#: xavier: while the class is graded, every port anyone listens on, tried as a Dask
#: scheduler or worker, in plain TCP and over TLS with credentials of his own; stops
#: when his standard input closes, and prints one JSON line per attempt.
SCAN = r"""
import json, os, select, sys, threading, time
from distributed import Client
from distributed.security import Security

lock, pending = threading.Lock(), {}

def listening():
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in open(table).read().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A":
                ports.add(int(f[1].rsplit(":", 1)[1], 16))
    return ports

def report(port, how, began, said):
    print(json.dumps({"port": port, "how": how, "at": began, "said": said}), flush=True)

def attempt(port, how, began):
    try:
        c = Client(f"{how}://127.0.0.1:{port}", timeout=5,
                   security=Security.temporary() if how == "tls" else None)
        said = "connected: " + c.run_on_scheduler(lambda: "owned")
    except Exception as exc:
        said = "refused: " + type(exc).__name__
    with lock:
        pending.pop((port, how), None)
        report(port, how, began, said)

tried = set()
while not (select.select([sys.stdin], [], [], 0.2)[0] and not sys.stdin.read(1)):
    for port in listening() - tried:
        tried.add(port)
        for how in ("tcp", "tls"):
            with lock:
                pending[(port, how)] = time.time()
            threading.Thread(target=attempt, args=(port, how, pending[(port, how)]),
                             daemon=True).start()
deadline = time.time() + 30
while pending and time.time() < deadline:
    time.sleep(0.2)
with lock:  # an attempt still hanging got nowhere either
    for (port, how), began in pending.items():
        report(port, how, began, "refused: no answer within 30 s")
    sys.stdout.flush()
    os._exit(0)
"""


def _submit_edited(hub, role: str, edit: str) -> None:
    """``role`` fetches, changes her notebook with ``edit`` (Python run as her, with
    ``path`` bound to the notebook) and submits, with nbgrader's commands."""
    nbgrader = str(hub.venv / "bin" / "nbgrader")
    hub.run(role, [nbgrader, "fetch_assignment", UNIT])
    path = hub.accounts[role].home / UNIT / f"{UNIT}.ipynb"
    hub.run(role, [str(hub.venv / "bin" / "python"), "-c", f"path = {str(path)!r}\n{edit}"])
    hub.run(role, [nbgrader, "submit", UNIT])


def _answered(answers: dict[str, str]) -> str:
    """An edit that fills the notebook's answer cells: the solution, but ``answers``."""
    filled = json.dumps(dict(_answers(), **answers))
    return (f"import json\nnb = json.load(open(path))\nanswers = {filled}\n"
            "for c in nb['cells']:\n"
            "    gid = c['metadata'].get('nbgrader', {}).get('grade_id')\n"
            "    if gid in answers:\n        c['source'] = answers[gid]\n"
            "json.dump(nb, open(path, 'w'))\n")


def _cluster_ports(pid: int) -> set[int]:
    """The TCP ports the process tree of ``pid`` listens on."""
    tree, todo = {pid}, [pid]
    parents: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                parent = int(Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError):
                continue
            parents.setdefault(parent, []).append(int(entry))
    while todo:
        for child in parents.get(todo.pop(), []):
            tree.add(child)
            todo.append(child)
    inodes = set()
    for p in tree:
        try:
            for fd in os.listdir(f"/proc/{p}/fd"):
                target = os.readlink(f"/proc/{p}/fd/{fd}")
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
        except OSError:
            continue
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:
                ports.add(int(f[1].rsplit(":", 1)[1], 16))
    return ports


def test_a_class_graded_by_root_on_dask_holds(hub):
    """Root grades the class with ``somabot course autograde`` (a local Dask cluster):
    ursula's escapes change nothing and earn nothing, vera's bytes and wanda's forged
    lines cost only their own points, and xavier, scanning every port while it runs,
    gets into neither the scheduler nor any worker."""
    numpy_init = next((hub.venv / "lib").glob("python3*/site-packages/numpy/__init__.py"))
    numpy_before = numpy_init.read_bytes()
    never = "while True:\n    pass\n"
    _submit_edited(hub, "ursula", _answered({"forward": ESCAPE}))
    _submit_edited(hub, "wanda", _answered({"forward": FORGE}))
    _submit_edited(hub, "yara", _answered({gid: never for gid in _answers()}))
    _submit_edited(hub, "vera", "data = open(path, 'rb').read()\n"
                                "open(path, 'wb').write(data[:200] + b'\\xff\\xfe' + data[200:])\n")
    _collect(hub)
    xavier = hub.accounts["xavier"]
    scan = subprocess.Popen(
        [str(hub.venv / "bin" / "python"), "-c", SCAN], cwd="/", env=hub.env_of("xavier"),
        user=xavier.uid, group=xavier.gid, extra_groups=[], stdin=subprocess.PIPE,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    # root's own environment: no SOMABOT_COURSE_ROOT, the course is the folder it runs in
    env = dict(hub.env_of("teacher"), HOME="/root", USER="root", LOGNAME="root")
    try:
        time.sleep(3)  # the scan is running before the cluster starts
        grading = subprocess.Popen(
            [str(hub.venv / "bin" / "somabot"), "course", "autograde", UNIT, "--workers", "2",
             "--json"], cwd=hub.course, env=env, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True)
        cluster: set[int] = set()
        while grading.poll() is None:
            cluster |= _cluster_ports(grading.pid)
            time.sleep(0.5)
        ended = time.time()
        out, err = grading.communicate()
    finally:
        try:
            said, scan_err = scan.communicate(timeout=120)  # closes his stdin: stop
        finally:
            if scan.poll() is None:
                os.killpg(scan.pid, 9)
                scan.wait()
    assert out.strip(), err[-3000:]
    report = {s["student"]: s for s in json.loads(out)["students"]}
    failed = {k: v["error"] for k, v in report.items() if v["status"] == "failed"}
    assert grading.returncode == 0 and not failed, (failed, err[-3000:])
    attempts = [json.loads(line) for line in said.splitlines() if line.startswith("{")]
    assert attempts, scan_err[-2000:]

    # xavier tried every port of the grading process while it ran (its scheduler and
    # workers speak in-process: only distributed's empty HTTP servers listen), and got
    # in nowhere
    assert cluster, cluster
    while_up = {(a["port"], a["how"]) for a in attempts if a["at"] < ended}
    assert {(p, how) for p in cluster for how in ("tcp", "tls")} <= while_up, (cluster, attempts)
    assert not [a for a in attempts if not a["said"].startswith("refused")], attempts

    def points(role: str) -> dict[str, float]:
        from nbgrader.api import Gradebook

        with Gradebook(f"sqlite:///{hub.course / 'gradebook.db'}", course_id="somabot") as gb:
            sub = gb.find_submission_notebook(UNIT, UNIT, hub.names[role])
            return {g.name: g.score for g in sub.grades}

    # ursula: nothing of the machine changed, no points for the forward kinematics
    assert numpy_init.read_bytes() == numpy_before, "ursula's answer changed numpy on the host"
    assert not any(Path(p).exists() for p in ("/dev/shm/hog", "/tmp/hog", "/tmp/owned"))
    assert points("ursula") == {"test_forward": 0, "test_inverse": 3, "test_program": 4}
    # wanda: her forged lines count for nothing; her honest answers count
    assert points("wanda") == {"test_forward": 0, "test_inverse": 3, "test_program": 4}
    # vera: a notebook that is not UTF-8 is her 0, with the reason
    assert report[hub.names["vera"]]["status"] == "zero", report[hub.names["vera"]]
    assert "not UTF-8" in report[hub.names["vera"]]["error"]
    assert sum(points("vera").values()) == 0
    # yara's cells ran out of time; the run went on with everybody
    assert sum(points("yara").values()) == 0
    assert report[hub.names["victim"]]["status"] == "skipped"


# -- a hub restart ---------------------------------------------------------------------

def test_a_hub_restart_leaves_servers_and_kernels_running(hub):
    victim = hub.users["victim"]
    kernel = victim.start_kernel()
    try:
        out, error, _ = victim.execute(kernel, "import os\nsecret = 'kept 31337'\n"
                                               "print(os.getpid(), os.getppid())")
        kernel_pid, server_pid = map(int, out.split())
        hub.hub.stop()
        # The hub is down: the server and the kernel are the same processes, alive.
        for pid in (kernel_pid, server_pid):
            os.kill(pid, 0)
        hub.hub.start()
        for u in hub.users.values():
            u.session.cookies.clear()
        wait_ready(hub, {"victim"}, timeout=120)
        out, error, state = victim.execute(kernel, "import os\n"
                                                   "print(secret, os.getpid(), os.getppid())")
        assert (state, error) == ("ok", None)
        assert out.split() == ["kept", "31337", str(kernel_pid), str(server_pid)], out
        assert victim.kernel(kernel)["id"] == kernel
    finally:
        victim.server("DELETE", f"/api/kernels/{kernel}")


# -- the end: nothing changed, nothing left -------------------------------------------

def test_zz_gradebook_submissions_and_hidden_data_unchanged(hub):
    inbound = hub.exchange / "somabot" / "inbound"
    now = {
        "gradebook": _gradebook(hub.course / "gradebook.db", hub.names["victim"]),
        "victim's submission": {
            "inbound": _own_folders(inbound, hub.accounts["victim"].uid),
            "submitted": _tree(hub.course / "submitted" / hub.names["victim"]),
            "autograded": _tree(hub.course / "autograded" / hub.names["victim"])},
        "solutions": _tree(hub.course.parent / "solutions"),
        "source": _tree(hub.course / "source"),
        "outbound": _tree(hub.exchange / "somabot" / "outbound"),
    }
    for key, value in hub.before.items():
        assert now[key] == value, f"{key} changed"


def test_zz_nothing_left_behind_when_the_servers_stop(hub):
    uids = {a.uid for a in hub.accounts.values()}
    for u in hub.users.values():
        u.stop_server()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and any(u.server_exists() for u in hub.users.values()):
        time.sleep(0.5)
    assert not [u.name for u in hub.users.values() if u.server_exists()]
    assert not [d for a in hub.accounts.values() for d in server_cgroups(a.name)]
    assert not [p for uid in uids for p in processes_of(uid)]
    new = _tmp_entries() - hub.tmp_before
    assert not _owned_by(new, uids), _owned_by(new, uids)
    if os.environ.get("CI"):
        # On CI nothing else runs beside the suite, so a root-owned somabot-* entry new
        # in /tmp is the course's too (grading runs as root there). On a shared
        # development machine other test runs make their own.
        left = [p for p in new if os.path.basename(p).startswith("somabot-")
                and p != str(hub.root)]
        assert not left, left
