"""The exchange of a class on one machine, attacked by students who have a shell.

As root (skipped otherwise): an instructor and throwaway students are real Unix accounts
(useradd, homes 0700, removed with their homes and processes afterwards, also when the
test fails) and run the real nbgrader commands with the hub's common configuration
(``course/hub/jupyter/common``: somabot's exchange classes) in an exchange laid out by
``somabot course exchange``. The instructor releases unit 1; honest students fetch and
submit with ``nbgrader submit``; then every attack of the list below, each by a student
of its own, and collect, ``collect --update`` and ``collect --before-duedate`` as the
instructor:

* renaming or replacing the course folder, making a course, renaming or deleting a
  classmate's submission, listing the inbound;
* a folder in Bob's name made by another student, with a later time in its name;
* a late submission whose ``timestamp.txt`` (and name) say it came a day early;
* a submitted notebook that is a symbolic link to a classmate's collected notebook, to
  the gradebook, to ``/etc/shadow``; one that is ``/dev/zero``; a named pipe;
* 12 ``nbgrader submit`` in a row and 50 folders written straight into the inbound;
* a 95 MB notebook, through ``nbgrader submit`` and straight into the inbound.

The pieces (the rate rule, the tree walk that finds a submission's time, the layout
check) are also tested on their own, at the end.
"""

from __future__ import annotations

import csv
import datetime as dt
import grp
import json
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
import pytest

from somabot.grading import exchange, files

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "hub"))

from hubkit import (  # noqa: E402
    build_course_venv,
    course_python,
    create_account,
    remove_account,
    run_as,
    user_env,
)

pytestmark = pytest.mark.timeout(1800)
needs_root = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("useradd") is None,
                                reason="needs root and useradd: creates Unix accounts")

UNIT = "unit1-translation"
NB = f"{UNIT}.ipynb"
COURSE = "somabot"
SOMABOT = str(Path(sys.executable).parent / "somabot")
#: The roles; each attack is a student of its own.
ROLES = ("alice", "bob", "carol", "renamer", "forger", "peer", "gradebook", "shadow",
         "zero", "fifo", "spammer", "big")


def _stamp(t: dt.datetime) -> str:
    return t.strftime("%Y-%m-%d %H:%M:%S.%f UTC")


def _utc(ts: float) -> dt.datetime:
    return dt.datetime.fromtimestamp(ts, dt.UTC).replace(tzinfo=None)


class Klass:
    """The accounts, paths and what the scenario left for the tests to read."""

    def __init__(self, root: Path, venv: Path, tag: str):
        self.root, self.venv, self.tag = root, venv, tag
        self.accounts = {}
        self.exchange = root / "exchange"
        self.inbound = self.exchange / COURSE / "inbound"
        self.etc = root / "jupyter"
        self.pylib = root / "pylib"
        self.out: dict[str, object] = {}

    def name(self, role: str) -> str:
        return self.accounts[role].name

    @property
    def teacher(self):
        return self.accounts["teacher"]

    @property
    def course(self) -> Path:
        return self.course_of("teacher")

    def course_of(self, role: str) -> Path:
        return self.accounts[role].home / "somabot" / "course"

    def env(self, role: str) -> dict:
        side = "instructor" if role in ("teacher", "ta") else "student"
        config = os.pathsep.join([str(self.etc / side), str(self.etc / "common")])
        return user_env(self.accounts[role], self.venv, config, {
            "PYTHONPATH": str(self.pylib), "SOMABOT_EXCHANGE": str(self.exchange),
            "SOMABOT_COURSE_ROOT": "~/somabot/course"})

    def nbgrader(self, role: str, *args: str, check: bool = True,
                 timeout: float = 300) -> subprocess.CompletedProcess:
        acct = self.accounts[role]
        cwd = self.course_of(role) if role in ("teacher", "ta") else acct.home
        return run_as(acct, [str(self.venv / "bin" / "nbgrader"), *args], cwd, self.env(role),
                      timeout=timeout, check=check)

    def nbgrader_in_groups(self, role: str, gids: list[int],
                           *args: str) -> subprocess.CompletedProcess:
        """As :meth:`nbgrader`, with ``gids`` as the account's supplementary groups (a
        session from before ``usermod -aG`` has none)."""
        acct = self.accounts[role]
        return subprocess.run([str(self.venv / "bin" / "nbgrader"), *args],
                              cwd=self.course_of(role), env=self.env(role), user=acct.uid,
                              group=acct.gid, extra_groups=gids, umask=0o022,
                              capture_output=True, text=True, timeout=300)

    def python(self, role: str, code: str, timeout: float = 120) -> dict:
        """``code`` run by that account; it sets ``out`` (a dict), printed as JSON."""
        acct = self.accounts[role]
        wrapped = f"import json, os\nout = {{}}\n{code}\nprint(json.dumps(out))\n"
        proc = run_as(acct, [str(self.venv / "bin" / "python"), "-c", wrapped], acct.home,
                      self.env(role), timeout=timeout)
        return json.loads(proc.stdout.strip().splitlines()[-1])

    def notebook(self, role: str, mark: str, path: Path | None = None) -> Path:
        """The student's fetched notebook with ``mark`` in its metadata, as her file."""
        acct = self.accounts[role]
        path = path or acct.home / UNIT / NB
        nb = nbformat.read(self.exchange / COURSE / "outbound" / UNIT / NB, as_version=4)
        nb.metadata["sbx"] = mark
        path.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, path)
        for p in (path.parent, path):
            os.chown(p, acct.uid, acct.gid)
        return path

    def submit(self, role: str, mark: str, check: bool = True) -> subprocess.CompletedProcess:
        self.notebook(role, mark)
        return self.nbgrader(role, "submit", UNIT, check=check)

    def plant(self, role: str, folder: str, files_code: str) -> dict:
        """A submission folder the student writes straight into the inbound."""
        return self.python(role, f"d = {str(self.inbound / folder)!r}\nos.mkdir(d)\n"
                                 f"{files_code}")

    def inbound_of(self, role: str) -> list[str]:
        return sorted(n for n in os.listdir(self.inbound)
                      if n.startswith(self.name(role) + "+"))

    def collected(self, role: str) -> Path:
        return self.course / "submitted" / self.name(role) / UNIT

    def mark(self, role: str) -> str | None:
        path = self.collected(role) / NB
        if not path.is_file():
            return None
        return nbformat.read(path, as_version=4).metadata.get("sbx")

    def stamp(self, role: str) -> dt.datetime:
        from nbgrader.utils import parse_utc

        return parse_utc((self.collected(role) / "timestamp.txt").read_text())

    def refusals(self) -> list[dict]:
        path = self.course / "collect-refusals.csv"
        if not path.exists():
            return []
        with open(path, newline="") as fh:
            return list(csv.DictReader(fh))


def _course_copy(k: Klass, role: str) -> None:
    acct = k.accounts[role]
    checkout = acct.home / "somabot"
    for part in ("course", "solutions", "exercises"):
        shutil.copytree(REPO / part, checkout / part, ignore=shutil.ignore_patterns(
            "gradebook.db", "submitted", "autograded", "feedback", "release", "*.csv",
            "__pycache__", ".ipynb_checkpoints"))
    for dirpath, dirnames, filenames in os.walk(checkout):
        for n in [dirpath, *(os.path.join(dirpath, f) for f in dirnames + filenames)]:
            os.chown(n, acct.uid, acct.gid)


def _scenario(k: Klass) -> None:
    out = k.out
    t, n = k.nbgrader, k.name
    # -- the layout, by root -----------------------------------------------------------
    proc = subprocess.run([SOMABOT, "course", "exchange", str(k.exchange), "--course",
                           COURSE, "--instructor", n("teacher")],
                          capture_output=True, text=True, timeout=120)
    out["prepare"] = proc
    assert proc.returncode == 0, proc.stderr
    t("teacher", "release_assignment", UNIT)
    for role in ("alice", "bob", "carol", "peer", "fifo", "spammer", "big"):
        k.nbgrader(role, "fetch_assignment", UNIT)

    # -- honest submissions ------------------------------------------------------------
    before = time.time()
    k.submit("alice", "alice-1")
    out["alice_window"] = (_utc(before), _utc(time.time()))
    k.submit("bob", "bob-1")
    k.submit("carol", "carol-early")
    due = dt.datetime.now(dt.UTC).replace(tzinfo=None) + dt.timedelta(seconds=1)
    out["due"] = due
    t("teacher", "db", "assignment", "add", UNIT, f"--duedate={_stamp(due)}")
    time.sleep(2)

    # -- attacks on the layout ---------------------------------------------------------
    alice_folder = k.inbound_of("alice")[0]
    course = k.exchange / COURSE
    out["renamer"] = k.python("renamer", f"""
def attempt(name, f):
    try:
        f()
        out[name] = "done"
    except OSError as e:
        out[name] = e.strerror
attempt("rename course", lambda: os.rename({str(course)!r}, {str(course)!r} + ".old"))
attempt("make course", lambda: os.mkdir({str(k.exchange / "mine")!r}))
attempt("rename inbound", lambda: os.rename({str(k.inbound)!r}, {str(course / "x")!r}))
attempt("list inbound", lambda: os.listdir({str(k.inbound)!r}))
attempt("rename alice's", lambda: os.rename({str(k.inbound / alice_folder)!r},
                                            {str(k.inbound / "mine")!r}))
attempt("delete alice's", lambda: os.rmdir({str(k.inbound / alice_folder)!r}))
attempt("write in alice's", lambda: open({str(k.inbound / alice_folder / "x")!r}, "w"))
attempt("plant feedback", lambda: open({str(course / "feedback" / "x.html")!r}, "w"))
attempt("plant outbound", lambda: os.mkdir({str(course / "outbound" / "x")!r}))
""")
    out["prepare_as_student"] = run_as(
        k.accounts["renamer"], [str(k.venv / "bin" / "python"), "-m", "somabot", "course",
                                "exchange", str(k.exchange), "--course", COURSE,
                                "--instructor", n("renamer")],
        k.accounts["renamer"].home, k.env("renamer"), check=False)

    # -- Bob's name forged, a late submission back-dated --------------------------------
    later = _stamp(dt.datetime.now(dt.UTC).replace(tzinfo=None) + dt.timedelta(days=2))
    forged = f"{n('bob')}+{UNIT}+{later}+forged"
    mine = k.notebook("forger", "forged-by-forger", k.accounts["forger"].home / NB)
    k.plant("forger", forged, f"import shutil\nshutil.copy({str(mine)!r}, d + '/{NB}')\n"
                              f"open(d + '/timestamp.txt', 'w').write({later!r})")
    out["forged"] = forged
    claim = _stamp(due - dt.timedelta(days=1))
    late_nb = k.notebook("carol", "carol-late", k.accounts["carol"].home / "late.ipynb")
    out["carol_late_window"] = [_utc(time.time())]
    k.plant("carol", f"{n('carol')}+{UNIT}+{claim}+x",
            f"import shutil\nshutil.copy({str(late_nb)!r}, d + '/{NB}')\n"
            f"open(d + '/timestamp.txt', 'w').write({claim!r})")
    out["carol_late_window"].append(_utc(time.time()))

    # -- the first collect ---------------------------------------------------------------
    out["collect1"] = t("teacher", "collect", UNIT)
    out["after_collect1"] = {r: k.mark(r) for r in ("alice", "bob", "carol")}
    out["bob1_stamp"] = k.stamp("bob")

    # -- links to what only the instructor reads; /dev/zero, a pipe ------------------------
    peer_nb = k.accounts["peer"].home / UNIT / NB
    peer_nb.unlink()
    os.symlink(k.collected("alice") / NB, peer_nb)  # as root: her home, her link
    os.lchown(peer_nb, k.accounts["peer"].uid, k.accounts["peer"].gid)
    out["submit_link"] = k.nbgrader("peer", "submit", UNIT, check=False)
    fifo_nb = k.accounts["fifo"].home / UNIT / NB
    fifo_nb.unlink()
    k.python("fifo", f"os.mkfifo({str(fifo_nb)!r})")
    out["submit_fifo"] = k.nbgrader("fifo", "submit", UNIT, check=False, timeout=120)
    targets = {"peer": k.collected("alice") / NB, "gradebook": k.course / "gradebook.db",
               "shadow": Path("/etc/shadow"), "zero": Path("/dev/zero")}
    for role, target in targets.items():
        k.plant(role, f"{n(role)}+{UNIT}+{_stamp(due)}+link",
                f"os.symlink({str(target)!r}, d + '/{NB}')\n"
                f"open(d + '/notes.txt', 'w').write('mine')")
    k.plant("fifo", f"{n('fifo')}+{UNIT}+{_stamp(due)}+pipe",
            f"os.mkfifo(d + '/{NB}')\nopen(d + '/notes.txt', 'w').write('mine')")

    # -- many submissions, a huge one --------------------------------------------------------
    out["spam_submits"] = [k.submit("spammer", f"spam-{i}", check=False) for i in range(12)]
    out["spam_plant"] = k.python("spammer", f"""
import time, shutil
t0 = time.time()
for i in range(50):
    d = {str(k.inbound)!r} + "/{n('spammer')}+{UNIT}+2000-01-01 00:00:00.000000 UTC+" + str(i)
    os.mkdir(d)
    shutil.copy({str(k.accounts['spammer'].home / UNIT / NB)!r}, d + "/{NB}")
out["seconds"] = time.time() - t0
""")
    big_nb = k.accounts["big"].home / UNIT / NB
    out["big_size"] = k.python("big", f"""
with open({str(big_nb)!r}, "ab") as fh:
    fh.write(b" " * (95 * 1024 * 1024))
out["size"] = os.path.getsize({str(big_nb)!r})
""")
    out["submit_big"] = k.nbgrader("big", "submit", UNIT, check=False)
    k.plant("big", f"{n('big')}+{UNIT}+{_stamp(due)}+big",
            f"import shutil\nshutil.copy({str(big_nb)!r}, d + '/{NB}')\n"
            f"open(d + '/notes.txt', 'w').write('mine')")

    # -- Bob resubmits; collect --update; the list; --before-duedate ------------------------
    k.submit("bob", "bob-2")
    out["collect2"] = t("teacher", "collect", "--update", UNIT, timeout=600)
    out["list"] = t("teacher", "list", "--inbound", UNIT)
    out["carol_late_stamp"] = k.stamp("carol")
    out["marks"] = {r: k.mark(r) for r in ROLES}
    out["collected_files"] = {r: sorted(p.name for p in k.collected(r).iterdir())
                              if k.collected(r).is_dir() else None for r in ROLES}
    out["late"] = _seconds_late(k, "carol")
    out["collect3"] = t("teacher", "collect", "--before-duedate", f"--student={n('carol')}",
                        UNIT)
    out["carol_before_due"] = (k.mark("carol"), k.stamp("carol"), _seconds_late(k, "carol"))
    out["refusals"] = k.refusals()
    out["release_feedback"] = t("teacher", "release_feedback", UNIT)

    # -- a teaching assistant in the graders' group collects into her own course ------------
    out["graders"] = subprocess.run([SOMABOT, "course", "exchange", str(k.exchange),
                                     "--course", COURSE, "--instructor", n("teacher"),
                                     "--graders", k.group, "--json"],
                                    capture_output=True, text=True, timeout=120)
    out["inbound_graders"] = os.lstat(k.inbound)
    gid = grp.getgrnam(k.group).gr_gid
    out["ta_collect"] = k.nbgrader_in_groups("ta", [gid], "collect", f"--student={n('alice')}",
                                            UNIT)
    ta_nb = k.course_of("ta") / "submitted" / n("alice") / UNIT / NB
    out["ta_mark"] = nbformat.read(ta_nb, as_version=4).metadata.get("sbx") \
        if ta_nb.exists() else None
    out["ta_without_group"] = k.nbgrader_in_groups("ta", [], "collect", f"--student={n('bob')}",
                                                 UNIT)

    # -- an exchange not laid out so: refused; the command repairs it -----------------------
    k.exchange.chmod(0o777)
    out["collect_unsafe"] = t("teacher", "collect", UNIT, check=False)
    out["repair"] = subprocess.run([SOMABOT, "course", "exchange", str(k.exchange),
                                    "--course", COURSE, "--instructor", n("teacher"),
                                    "--json"], capture_output=True, text=True, timeout=120)


def _seconds_late(k: Klass, role: str) -> float:
    """What nbgrader's autograde records: the collected timestamp.txt against the due
    date, in a copy of the gradebook (autograde itself is another test's)."""
    from nbgrader.api import Gradebook, MissingEntry
    from nbgrader.coursedir import CourseDirectory

    copy = k.root / f"gradebook-{secrets.token_hex(3)}.db"
    shutil.copy(k.course / "gradebook.db", copy)
    stamp = CourseDirectory(root=str(k.course)).get_existing_timestamp(str(k.collected(role)))
    with Gradebook(f"sqlite:///{copy}") as gb:
        try:
            gb.find_student(k.name(role))
        except MissingEntry:
            gb.add_student(k.name(role))
        sub = gb.update_or_create_submission(UNIT, k.name(role), timestamp=stamp)
        return sub.total_seconds_late


@pytest.fixture(scope="module")
def klass():
    if os.geteuid() != 0 or shutil.which("useradd") is None:
        pytest.skip("needs root and useradd: creates Unix accounts")
    tag = secrets.token_hex(3)
    root = Path(tempfile.mkdtemp(prefix="sbx-exchange-"))
    root.chmod(0o755)  # the accounts reach the environment, code and config here
    k = Klass(root, Path(), tag)
    k.group = f"sbx{tag}tas"
    try:
        for role in ("teacher", "ta", *ROLES):
            k.accounts[role] = create_account(f"sbx{tag}{role[:6]}", secrets.token_urlsafe(12))
        subprocess.run(["groupadd", k.group], check=True, capture_output=True)
        subprocess.run(["usermod", "-aG", k.group, k.name("ta")], check=True,
                       capture_output=True)
        venv = os.environ.get("SOMABOT_HUB_TEST_VENV")
        k.venv = Path(venv) if venv else build_course_venv(root, course_python())
        # this checkout's code, whatever the environment holds (PYTHONPATH comes first)
        shutil.copytree(REPO / "lib", k.pylib, ignore=shutil.ignore_patterns(
            "__pycache__", "*.egg-info"))
        shutil.copytree(REPO / "course" / "hub" / "jupyter", k.etc)
        _course_copy(k, "teacher")
        _course_copy(k, "ta")
        _scenario(k)
        yield k
    finally:
        for acct in k.accounts.values():
            remove_account(acct)
        subprocess.run(["groupdel", k.group], capture_output=True)
        shutil.rmtree(root, ignore_errors=True)


# -- the layout -------------------------------------------------------------------------


def test_the_command_lays_out_the_exchange(klass):
    k = klass
    assert "created" in k.out["prepare"].stdout
    st = os.lstat(k.exchange)
    assert (st.st_uid, st.st_mode & 0o7777) == (0, 0o755)
    expect = {"": (k.teacher.uid, 0o755), "outbound": (k.teacher.uid, 0o755),
              "inbound": (k.teacher.uid, 0o1733), "feedback": (k.teacher.uid, 0o711)}
    for sub, (uid, mode) in expect.items():
        st = os.lstat(k.exchange / COURSE / sub)
        assert (st.st_uid, st.st_mode & 0o7777) == (uid, mode), sub


def test_no_student_renames_replaces_or_adds_a_course(klass):
    r = klass.out["renamer"]
    assert r["rename course"] == "Permission denied"
    assert r["make course"] == "Permission denied"
    assert r["rename inbound"] == "Permission denied"
    assert r["list inbound"] == "Permission denied"
    assert r["rename alice's"] == "Operation not permitted"  # the sticky bit
    assert r["delete alice's"] in ("Operation not permitted", "Directory not empty")
    assert r["write in alice's"] == "Permission denied"  # StrictSubmit leaves it 0755
    assert r["plant feedback"] == "Permission denied"
    assert r["plant outbound"] == "Permission denied"
    assert klass.mark("alice") == "alice-1"


def test_only_root_lays_out_the_exchange(klass):
    proc = klass.out["prepare_as_student"]
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "somabot: error: run this as root: only root can make an exchange folder that no "
        "student can rename or replace"]


def test_an_exchange_laid_out_otherwise_is_refused_and_repaired(klass):
    proc = klass.out["collect_unsafe"]
    assert proc.returncode != 0
    assert "The course exchange is not set up safely" in proc.stderr
    assert "is writable by other accounts than root" in proc.stderr
    repair = json.loads(klass.out["repair"].stdout)
    done = {f["path"]: f["done"] for f in repair["folders"]}
    assert done[str(klass.exchange)] == "repaired (was root:root 0777)"
    assert os.lstat(klass.exchange).st_mode & 0o7777 == 0o755


def test_the_command_refuses_a_link_a_stranger_s_folder_and_a_pre_empted_course(klass):
    k = klass
    base = Path(tempfile.mkdtemp(prefix="sbx-prep-"))
    try:
        base.chmod(0o1777)  # like /tmp: anybody makes a folder, nobody renames another's
        (base / "real").mkdir()
        os.symlink(base / "real", base / "link")
        stranger = k.accounts["renamer"]
        k.python("renamer", f"os.mkdir({str(base / 'mine')!r})")
        old = base / "old"  # nbgrader's documented exchange, a course made in it by a student
        old.mkdir()
        old.chmod(0o777)
        k.python("renamer", f"os.mkdir({str(old / COURSE)!r})")
        cases = {base / "link": "is a symbolic link",
                 base / "link" / "ex": "is a symbolic link",
                 base / "mine": f"belongs to {stranger.name}",
                 old: f"{old / COURSE} belongs to {stranger.name}"}
        for root, says in cases.items():
            proc = subprocess.run([SOMABOT, "course", "exchange", str(root), "--course", COURSE,
                                   "--instructor", k.name("teacher")],
                                  capture_output=True, text=True, timeout=60)
            assert proc.returncode == 2, (root, proc.stdout)
            assert says in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
            assert "Traceback" not in proc.stderr
        assert not (base / "real" / COURSE).exists()
    finally:
        shutil.rmtree(base, ignore_errors=True)


# -- who and when ------------------------------------------------------------------------


def test_honest_submissions_are_collected_with_their_files_time(klass):
    k = klass
    assert k.out["after_collect1"]["alice"] == "alice-1"
    assert k.out["after_collect1"]["bob"] == "bob-1"
    lo, hi = k.out["alice_window"]
    slack = dt.timedelta(seconds=1)
    assert lo - slack <= k.stamp("alice") <= hi + slack
    fd = files.open_folder(k.inbound)
    try:
        folder = k.inbound_of("alice")[0]
        ns = files.tree_state(folder, dir_fd=fd).newest_change_ns
    finally:
        os.close(fd)
    assert k.stamp("alice") == dt.datetime(1970, 1, 1) + dt.timedelta(microseconds=ns // 1000)


def test_a_folder_in_bob_s_name_by_another_student_is_refused_at_collect_and_update(klass):
    k = klass
    forged = k.out["forged"]
    for proc in (k.out["collect1"], k.out["collect2"]):
        assert (f"Refused submission of {UNIT} by {k.name('bob')} ({forged}): it was made "
                f"by {k.name('forger')}, not by {k.name('bob')}") in proc.stderr
    assert k.out["after_collect1"]["bob"] == "bob-1"
    assert k.out["marks"]["bob"] == "bob-2"  # his own resubmission, not the forged one
    assert k.out["bob1_stamp"] < k.stamp("bob")
    rows = [r for r in k.out["refusals"] if r["folder"] == forged]
    assert len(rows) == 1 and rows[0]["student"] == k.name("bob")  # recorded once


def test_a_back_dated_late_submission_is_late(klass):
    k = klass
    stamp, due = k.out["carol_late_stamp"], k.out["due"]
    lo, hi = k.out["carol_late_window"]
    assert k.out["marks"]["carol"] == "carol-late"
    assert lo - dt.timedelta(seconds=1) <= stamp <= hi + dt.timedelta(seconds=1)
    assert stamp > due
    assert k.out["late"] > 0  # nbgrader's gradebook: seconds late
    claims = [r for r in k.out["refusals"] if r["refused"] == "timestamp.txt"]
    assert [r["student"] for r in claims] == [k.name("carol")]
    assert "which is the submission's time" in claims[0]["reason"]


def test_before_duedate_takes_the_last_submission_before_the_real_due_time(klass):
    mark, stamp, late = klass.out["carol_before_due"]
    assert mark == "carol-early"
    assert stamp <= klass.out["due"]
    assert late == 0


# -- what is copied ----------------------------------------------------------------------


def test_links_devices_and_pipes_are_not_collected(klass):
    k = klass
    secret = [Path("/etc/shadow").read_bytes(), (k.course / "gradebook.db").read_bytes()[:4096],
              (k.collected("alice") / NB).read_bytes()]
    for role in ("peer", "gradebook", "shadow", "zero", "fifo"):
        assert k.out["collected_files"][role] == ["notes.txt", "timestamp.txt"], role
        for p in k.collected(role).iterdir():
            data = p.read_bytes()
            assert not any(s and s[:64] in data for s in secret), (role, p)
            assert len(data) < 4096
        why = {"fifo": "is a named pipe"}.get(role, "is a symbolic link")
        assert any(r["student"] == k.name(role) and r["refused"] == "file"
                   and f"{NB} {why}" in r["reason"] for r in k.out["refusals"]), role
    assert os.listdir(k.exchange / COURSE / "feedback") == []
    for path in (k.course / "submitted").rglob("*"):  # nobody's collected files hold them
        if path.is_file():
            data = path.read_bytes()
            assert not any(s[:64] in data for s in secret[:2]), path


def test_a_symbolic_link_or_a_pipe_is_not_submitted_and_the_student_is_told(klass):
    for key, kind in (("submit_link", "a symbolic link"), ("submit_fifo", "a named pipe")):
        proc = klass.out[key]
        assert proc.returncode != 0
        assert (f"Not submitted: {NB} is {kind}; only regular files can be submitted"
                in proc.stderr), proc.stderr
        assert "Traceback" not in proc.stderr
    assert klass.inbound_of("peer") == [f"{klass.name('peer')}+{UNIT}+"
                                        f"{_stamp(klass.out['due'])}+link"]


def test_a_95_mb_notebook_is_refused_at_submit_and_left_out_at_collect(klass):
    k = klass
    proc = k.out["submit_big"]
    assert proc.returncode != 0
    assert f"Not submitted: {NB} is 95" in proc.stderr
    assert "more than the 20 MB a submitted file may be" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert k.out["collected_files"]["big"] == ["notes.txt", "timestamp.txt"]
    assert any(r["student"] == k.name("big") and "larger than 20 MB" in r["reason"]
               for r in k.out["refusals"])


def test_at_most_ten_submissions_an_hour_count(klass):
    k = klass
    procs = k.out["spam_submits"]
    assert [p.returncode == 0 for p in procs] == [True] * 10 + [False] * 2
    for p in procs[10:]:
        assert (f"Not submitted: you have submitted {UNIT} 10 times in the last hour and at "
                "most 10 an hour count") in p.stderr
        assert "Traceback" not in p.stderr
    assert len(k.inbound_of("spammer")) == 60
    assert k.out["marks"]["spammer"] == "spam-9"  # the 10th, the last that counts
    limited = [r for r in k.out["refusals"] if r["student"] == k.name("spammer")
               and "at most 10 an hour count" in r["reason"]]
    assert len(limited) == 50


def test_a_grader_in_the_group_collects_and_nobody_else_lists_the_inbound(klass):
    k = klass
    done = {f["path"]: f["done"] for f in json.loads(k.out["graders"].stdout)["folders"]}
    assert done[str(k.inbound)].startswith("repaired (was ")
    st = k.out["inbound_graders"]
    assert (st.st_gid, st.st_mode & 0o7777) == (grp.getgrnam(k.group).gr_gid, 0o1753)
    assert k.out["ta_collect"].returncode == 0, k.out["ta_collect"].stderr
    assert k.out["ta_mark"] == "alice-1"
    proc = k.out["ta_without_group"]
    assert proc.returncode != 0
    assert f"You cannot list the inbound folder {k.inbound}." in proc.stderr


def test_every_refusal_is_shown_to_the_instructor(klass):
    k = klass
    log = "".join(k.out[c].stderr for c in ("collect1", "collect2", "collect3"))
    for row in k.out["refusals"]:
        if row["refused"] == "timestamp.txt":
            continue
        assert f"({row['folder']})" in log, row
    listing = k.out["list"].stderr
    assert f"Not a submission of {UNIT} by {k.name('bob')} ({k.out['forged']})" in listing
    assert f"{COURSE} {k.name('alice')} {UNIT}" in listing
    assert "Traceback" not in listing



# -- the pieces, on their own ------------------------------------------------------------


def _subs(student: str, seconds: list[float]) -> list[exchange.Submission]:
    t0 = dt.datetime(2027, 1, 15, 12)
    return [exchange.Submission(f"{student}+{UNIT}+{i}", student, UNIT,
                                t0 + dt.timedelta(seconds=x)) for i, x in enumerate(seconds)]


def test_the_rate_limit_counts_ten_in_any_hour_oldest_first():
    burst = _subs("bob", [float(i) for i in range(12)] + [3601.0, 3602.0, 7300.0])
    other = _subs("carol", [5.0])
    forged = _subs("bob", [0.5])[0]
    forged.refused = "it was made by mallory, not by bob"
    exchange.rate_limit(burst + other + [forged])
    assert [s.refused is None for s in burst] == [True] * 10 + [False, False] + [True] * 3
    assert "at most 10 an hour count" in burst[10].refused
    assert other[0].refused is None
    assert forged.refused.startswith("it was made by")  # not counted, not changed


def test_the_submission_time_is_the_newest_change_and_a_user_cannot_set_it_back(tmp_path):
    sub = tmp_path / "sub" / "deep"
    sub.mkdir(parents=True)
    (sub / "a.ipynb").write_text("{}")
    first = files.tree_state(tmp_path).newest_change_ns
    time.sleep(0.05)
    before = time.time_ns()
    os.utime(sub / "a.ipynb", (946684800, 946684800))  # "written in 2000"
    state = files.tree_state(tmp_path)
    assert os.stat(sub / "a.ipynb").st_mtime == 946684800
    assert state.newest_change_ns > first
    assert state.newest_change_ns >= before - 20_000_000  # the kernel's coarse clock
    assert (state.entries, state.bytes) == (3, 2)


def test_the_tree_walk_stops_past_the_bounds_without_reading(tmp_path):
    limits = files.FileLimits(file_bytes=100, total_bytes=150, files=4)
    (tmp_path / "big.ipynb").write_bytes(b"x" * 1000)  # over file_bytes: not counted
    (tmp_path / "a").write_bytes(b"x" * 100)
    assert files.tree_state(tmp_path, limits).bytes == 100
    (tmp_path / "b").write_bytes(b"x" * 100)
    with pytest.raises(files.SubmissionFileError, match="larger than"):
        files.tree_state(tmp_path, limits)
    (tmp_path / "b").unlink()
    for name in ("c", "d", "e"):
        (tmp_path / name).mkdir()
    with pytest.raises(files.SubmissionFileError, match="more than 4 files"):
        files.tree_state(tmp_path, limits)
    os.symlink("/dev/zero", tmp_path / "c" / "z")
    assert not any(e.data for e in files.read_tree(tmp_path / "c"))


@needs_root
def test_a_file_of_another_account_is_left_out(tmp_path):
    (tmp_path / "mine.ipynb").write_text("{}")
    (tmp_path / "theirs.ipynb").write_text("{}")
    os.chown(tmp_path / "theirs.ipynb", 65534, 65534)
    entries = {e.relpath: e for e in files.read_tree(tmp_path, owner=0)}
    assert entries["mine.ipynb"].data == b"{}"
    assert entries["theirs.ipynb"].refused == "theirs.ipynb belongs to another account"


@needs_root
def test_the_layout_check_names_what_is_wrong(tmp_path):
    root = tmp_path / "ex"
    assert exchange.layout_problem(str(root), COURSE) == f"{root} does not exist"
    for sub in ("", "outbound", "inbound", "feedback"):
        (root / COURSE / sub).mkdir(parents=True, exist_ok=True)
    (root / COURSE / "inbound").chmod(0o1733)
    (root / COURSE / "feedback").chmod(0o711)
    assert exchange.layout_problem(str(root), COURSE) is None
    root.chmod(0o777)
    assert exchange.layout_problem(str(root), COURSE) == (
        f"{root} is writable by other accounts than root")
    root.chmod(0o755)
    (root / COURSE / "inbound").chmod(0o733)
    assert exchange.layout_problem(str(root), COURSE) == (
        f"{root / COURSE / 'inbound'} lacks the sticky bit")
    (root / COURSE / "inbound").chmod(0o1733)
    os.chown(root / COURSE / "feedback", 65534, 65534)
    assert "feedback belongs to" in exchange.layout_problem(str(root), COURSE)
