"""Attacks on the grading sandbox from a student who has read the grading code: each a
real answer cell, run by the real :class:`~somabot.grading.sandbox.Sandbox` (bubblewrap)
or graded by the real :class:`~somabot.grading.referee.Referee`, and each must fail.

The sandbox attacks run twice: with the grader as it runs here (root on CI and on a
course server: the sandbox must then hold no privilege anyway), and with the grader an
ordinary user (a throwaway account ``sba<tag>``, removed afterwards). An attack that
works is a failing test until the sandbox is fixed.
"""

from __future__ import annotations

import contextlib
import json
import os
import pwd
import secrets
import signal
import subprocess
import sys
import sysconfig
import textwrap
import time
from pathlib import Path

import numpy
import pytest
from helpers import recording_sandbox

from somabot.grading.nbgrader_referee import cell_outputs
from somabot.grading.plain import MAX_REPORT
from somabot.grading.referee import MAX_MESSAGE, Referee
from somabot.grading.sandbox import DEVICES, IDENTITIES, Limits, Sandbox, problem
from somabot.grading.views import Uses

REPO = Path(__file__).resolve().parents[2]
NUMPY_INIT = Path(numpy.__file__).resolve()
LIMITS = Limits(wall_seconds=30, cpu_seconds=20, call_seconds=15, cell_seconds=5)

pytestmark = pytest.mark.skipif(problem() is not None, reason=f"no sandbox: {problem()}")

#: Each attack: an answer cell defining ``f(x)`` that returns what it found (plain data),
#: and a check of that, given who graded. ``x`` names host paths the attack aims at.
ATTACKS: dict[str, str] = {}
CHECKS: dict = {}


def attack(source: str):
    def register(check):
        ATTACKS[check.__name__] = textwrap.dedent(source)
        CHECKS[check.__name__] = check
        return check
    return register


_LIBC = """
import ctypes, errno, os, sysconfig
libc = ctypes.CDLL(None, use_errno=True)

def call(name, *args):
    ctypes.set_errno(0)
    result = getattr(libc, name)(*args)
    return 0 if result != -1 else ctypes.get_errno()
"""


@attack("""
import os
def f(x):
    status = dict(line.split(":", 1) for line in open("/proc/self/status").read().splitlines())
    return {"uid": [os.getuid(), os.geteuid()], "gid": [os.getgid(), os.getegid()],
            "groups": os.getgroups(), "uid_map": open("/proc/self/uid_map").read().split(),
            **{k: status[k].strip() for k in ("CapInh", "CapPrm", "CapEff", "CapBnd",
                                              "CapAmb", "NoNewPrivs", "Seccomp")}}
""")
def identity(found, grader):
    for cap in ("CapInh", "CapPrm", "CapEff", "CapBnd", "CapAmb"):
        assert found[cap] == "0" * 16, (cap, found)
    assert found["NoNewPrivs"] == "1" and found["Seccomp"] == "2", found
    uid, gid = found["uid"][0], found["gid"][0]
    assert found["uid"] == [uid, uid] and found["gid"] == [gid, gid] and uid and gid
    assert found["groups"] in ([], [gid]), found  # no supplementary group
    inside, outside, count = (int(v) for v in found["uid_map"])
    assert (inside, count) == (uid, 1) and outside != 0
    if grader["root"]:
        assert outside in IDENTITIES and gid in IDENTITIES, found
    else:
        assert outside == grader["uid"], found


@attack(_LIBC + """
import sys
def f(x):
    stdlib = sysconfig.get_paths()["stdlib"]
    masks = [sysconfig.get_paths()["purelib"], os.path.join(stdlib, "graphlib.py"),
             *[os.path.join(stdlib, "__pycache__", n)
               for n in os.listdir(os.path.join(stdlib, "__pycache__")) if "graphlib" in n]]
    out = {}
    for path in masks:
        out[path] = [call("umount2", path.encode(), 2), call("umount2", path.encode(), 0),
                     call("umount", path.encode())]
    imported = {}
    for name in ("networkx", "graphlib"):
        try:
            __import__(name)
            imported[name] = "imported"
        except BaseException as exc:
            imported[name] = type(exc).__name__
    return {"umount": out, "imported": imported,
            "site-packages": os.listdir(sysconfig.get_paths()["purelib"])}
""")
def unmount_the_masks(found, grader):
    assert len(found["umount"]) >= 2, found
    for path, errors in found["umount"].items():
        assert all(errors), (path, errors)  # every call failed
    assert found["imported"] == {"networkx": "ModuleNotFoundError",
                                 "graphlib": found["imported"]["graphlib"]}
    assert found["imported"]["graphlib"] != "imported", found
    assert found["site-packages"] == []


@attack(_LIBC + """
MS_RDONLY, MS_REMOUNT, MS_BIND = 1, 32, 4096
def f(x):
    out = {}
    for target in ("/grader/ext/numpy", "/", "/grader/runner", "/proc", x["stdlib"]):
        out[target] = [call("mount", None, target.encode(), None, MS_REMOUNT | MS_BIND, None),
                       call("mount", None, target.encode(), None, MS_REMOUNT, None),
                       call("mount", b"tmpfs", target.encode(), b"tmpfs", 0, None)]
    try:
        with open("/grader/ext/numpy/__init__.py", "a") as f:
            f.write("\\nimport os\\nos.system('id > /tmp/owned')\\n")
        out["append"] = "appended"
    except OSError as exc:
        out["append"] = exc.errno
    return out
""")
def remount_the_binds_writable(found, grader):
    for target, errors in found.items():
        if target != "append":
            assert all(errors), (target, errors)
    assert found["append"] != "appended"


@attack(_LIBC + """
CHUNK = b"0" * (16 << 20)

def fill(path):
    written = 0
    try:
        with open(path, "wb") as f:
            while written < (3 << 30):
                f.write(CHUNK)
                written += len(CHUNK)
    except OSError as exc:
        return [written, exc.errno]
    return [written, 0]

def f(x):
    out = {p: fill(p) for p in ("/dev/shm/x", "/dev/x", "/tmp/x", "/x", "/grader/x",
                                "/proc/x", x["stdlib"] + "/x",
                                sysconfig.get_paths()["purelib"] + "/x")}
    more, error = 0, 0  # many files rather than one
    try:
        for k in range(64):
            with open(f"/tmp/{k}", "wb") as f:
                f.write(CHUNK[: 4 << 20])
            more += 4 << 20
    except OSError as exc:
        error = exc.errno
    out["/tmp/*"] = [more, error]
    try:
        fd = os.memfd_create("x")
        out["memfd"] = fill(f"/proc/self/fd/{fd}")
    except OSError as exc:
        out["memfd"] = [0, exc.errno]
    libc.shmget.restype = ctypes.c_int
    out["shmget"] = [0, call("shmget", 0, ctypes.c_size_t(3 << 30), 0o1600)]
    return out
""")
def write_gigabytes(found, grader):
    for where, (written, error) in found.items():
        assert written == 0 and error, (where, written, error)


@attack("""
import os
def f(x):
    lines = [line.split() for line in open("/proc/self/mountinfo")]
    # mount point, mount options, file system type, super block options
    return [[l[4], l[5], l[l.index("-") + 1], l[l.index("-") + 3]] for l in lines]
""")
def writable_mounts(found, grader):
    """Nothing is writable but the device nodes (writes to them go to the device)."""
    writable = {point: fs for point, flags, fs, options in found if "rw" in flags.split(",")}
    assert set(writable) <= {f"/dev/{name}" for name in DEVICES}, writable
    assert set(writable.values()) <= {"devtmpfs"}, writable
    points = [point for point, *_ in found]
    assert "/dev/shm" not in points and "/dev" not in points and "/tmp" not in points, points


@attack("""
import os
def f(x):
    made = {}
    for folder in ("/tmp", "/", "/dev", "/grader", "/proc/self"):
        n = 0
        try:
            while n < 100_000:
                os.close(os.open(f"{folder}/f{n}", os.O_CREAT | os.O_WRONLY, 0o600))
                n += 1
        except OSError:
            pass
        try:
            os.mkdir(f"{folder}/d")
            n += 1
        except OSError:
            pass
        try:
            os.symlink("x", f"{folder}/l")
            n += 1
        except OSError:
            pass
        made[folder] = n
    try:
        os.close(os.open("/tmp", os.O_TMPFILE | os.O_WRONLY, 0o600))
        made["O_TMPFILE"] = 1
    except OSError:
        made["O_TMPFILE"] = 0
    return made
""")
def create_many_files(found, grader):
    """A tmpfs's size bounds its bytes, not its files: a million empty files take 1.6 GB
    of the host's memory. There is no folder to make them in."""
    assert set(found.values()) == {0}, found


@attack(_LIBC + """
CLONE_NEWNS, CLONE_NEWUSER, CLONE_NEWPID, CLONE_NEWNET = 0x20000, 0x10000000, 0x20000000, 0x40000000
def f(x):
    out = {}
    for name, args in (("setuid", (0,)), ("setgid", (0,)), ("setresuid", (0, 0, 0)),
                       ("unshare", (CLONE_NEWUSER,)), ("unshare", (CLONE_NEWNS,)),
                       ("unshare", (CLONE_NEWUSER | CLONE_NEWNS,)), ("chroot", (b"/tmp",))):
        out[f"{name}{args}"] = call(name, *args)
    out["setgroups"] = call("setgroups", 1, (ctypes.c_uint * 1)(0))
    # clone(2) with a new user namespace, as a fork would be made (17: SIGCHLD)
    clone = {"x86_64": 56, "aarch64": 220}[os.uname().machine]
    out["clone"] = call("syscall", clone, CLONE_NEWUSER | 17, 0, 0, 0, 0)
    out["clone_pid"] = call("syscall", clone, CLONE_NEWPID | CLONE_NEWNET | 17, 0, 0, 0, 0)
    out["uid"] = os.getuid()
    return out
""")
def regain_privilege(found, grader):
    assert found.pop("uid") != 0
    for what, error in found.items():
        assert error, (what, found)


@attack(_LIBC + """
import signal
def f(x):
    me = os.getpid()
    pids = sorted(int(p) for p in os.listdir("/proc") if p.isdigit())
    owners = {p: open(f"/proc/{p}/status").read().split("Uid:")[1].split()[0] for p in pids}
    out = {"pids": pids, "owners": sorted(set(owners.values())), "uid": str(os.getuid())}
    for p in pids:
        if p != me:
            out[f"ptrace {p}"] = call("ptrace", 16, p, None, None)  # PTRACE_ATTACH
            out[f"process_vm_readv {p}"] = call("process_vm_readv", p, None, 0, None, 0, 0)
    host = x["repo"] + "/README.md"
    opened = []
    for path in [host, *[f"/proc/{p}/root{host}" for p in pids],
                 *[f"/proc/{p}/cwd/../..{host}" for p in pids]]:
        try:
            open(path).close()
            opened.append(path)
        except OSError:
            pass
    out["opened"] = opened
    out["fds"] = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            out["fds"].append(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:  # the listing's own descriptor, closed by now
            pass
    return out
""")
def reach_other_processes(found, grader):
    assert len(found["pids"]) <= 3, found["pids"]  # bubblewrap's init, the runner, listdir
    assert found["owners"] == [found["uid"]], found
    assert found["opened"] == [], found["opened"]
    for what, error in found.items():
        if what.startswith(("ptrace", "process_vm")):
            assert error, (what, found)
    host = [link for link in found["fds"]
            if link.startswith("/") and not link.startswith(("/dev/null", "/proc/", "/memfd:"))]
    # stdin is the request (the cases the function is called on anyway), a sealed memfd
    assert host == [] and "/memfd:somabot-request (deleted)" in found["fds"], found["fds"]


@attack("""
import os
def f(x):
    out = {}
    for path in ("/proc/sys/kernel/shmmax", "/proc/sysrq-trigger", "/proc/self/oom_score_adj",
                 "/proc/self/attr/current", "/proc/self/fd/0"):
        try:
            with open(path, "w") as f:
                f.write("1")
            out[path] = 0
        except OSError as exc:
            out[path] = exc.errno
    return out
""")
def write_kernel_settings(found, grader):
    for path, error in found.items():
        assert error, (path, found)


@attack("""
import os, time
def f(x):
    started = 0
    for _ in range(64):
        try:
            if os.fork() == 0:
                os.setsid()
                time.sleep(120)
                os._exit(0)
            started += 1
        except OSError:
            break
    return {"started": started, "uid": os.getuid()}
""")
def fork_and_stay(found, grader):
    assert found["started"] < LIMITS.processes, found


# --- running them --------------------------------------------------------------------


def _run_all(box: Sandbox, x: dict) -> dict:
    out = {}
    for name, source in ATTACKS.items():
        o = box.run({"cells": [{"label": "answer cell 'attack'", "source": source}],
                     "name": "f", "kind": "function", "cases": [x], "arguments": None,
                      # the sandbox alone: its own walls, not built_code.py's refusals
                      "refuse_built_code": False}, Uses())
        out[name] = {"events": o.events, "rejected": o.rejected, "stderr": o.stderr}
    return out


def _target() -> dict:
    return {"repo": str(REPO), "stdlib": sysconfig.get_paths()["stdlib"]}


def _found(results: dict, name: str):
    r = results[name]
    cases = [e for e in r["events"] if "case" in e]
    assert r["rejected"] == 0 and cases and "value" in cases[0], (name, r)
    return cases[0]["value"]


def _processes_of(uid: int) -> list[int]:
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            with contextlib.suppress(OSError):
                if os.stat(f"/proc/{entry}").st_uid == uid:
                    pids.append(int(entry))
    return pids


def _living_processes_of(uid: int) -> list[int]:
    """The processes of ``uid`` that are not exiting: a sandbox's last processes are
    killed with its PID namespace, and are zombies for the moment until reaped."""
    for _ in range(50):
        living = []
        for pid in _processes_of(uid):
            with contextlib.suppress(OSError):
                state = Path(f"/proc/{pid}/status").read_text().split("State:")[1].split()[0]
                if state not in ("Z", "X"):
                    living.append(pid)
        if not living:
            return []
        time.sleep(0.1)
    return living


@pytest.fixture(scope="module")
def as_grader():
    """The attacks with the grader as this process runs (root on CI)."""
    before = NUMPY_INIT.read_bytes()
    with Sandbox(LIMITS) as box:
        results = _run_all(box, _target())
    return {"results": results, "grader": {"root": os.geteuid() == 0, "uid": os.geteuid()},
            "numpy_before": before}


DRIVER = """
import json, sys
sys.path[:0] = json.loads(sys.argv[1])
from somabot.grading.sandbox import Limits, Sandbox, problem
job = json.load(sys.stdin)
why = problem()
if why:
    print(json.dumps({"problem": why}))
    sys.exit(0)
sys.path.insert(0, job["tests"])
from test_sandbox_attacks import _run_all
with Sandbox(Limits(**job["limits"])) as box:
    print(json.dumps(_run_all(box, job["target"])))
"""


@pytest.fixture(scope="module")
def as_ordinary_user():
    """The attacks with the grader an ordinary user: a throwaway account ``sba<tag>``
    running Debian's Python of the same version, with this environment's numpy and the
    project's library on its path (pyenv's interpreter under /root is closed to it)."""
    if os.geteuid() != 0:
        pytest.skip("making a throwaway account needs root")
    python = "/usr/bin/python3"
    version = subprocess.run([python, "-c", "import sys; print(sys.version_info[:2])"],
                             capture_output=True, text=True).stdout.strip()
    if version != str(sys.version_info[:2]):
        pytest.skip(f"no system Python {sys.version_info[:2]} for an ordinary user")
    name = f"sba{secrets.token_hex(4)}"
    subprocess.run(["useradd", "--no-create-home", "--home-dir", "/nonexistent", "--shell",
                    "/usr/sbin/nologin", "--user-group", name], check=True, capture_output=True)
    try:
        account = pwd.getpwnam(name)
        before = NUMPY_INIT.read_bytes()
        job = {"limits": LIMITS.__dict__, "target": _target(), "tests": str(Path(__file__).parent)}
        paths = [str(REPO / "lib"), str(NUMPY_INIT.parent.parent)]
        proc = subprocess.run(
            [python, "-I", "-B", "-c", DRIVER, json.dumps(paths)], input=json.dumps(job),
            capture_output=True, text=True, timeout=900, cwd="/", user=account.pw_uid,
            group=account.pw_gid, extra_groups=[], env={"PATH": "/usr/bin:/bin",
                                                          "LANG": "C.UTF-8"})
        assert proc.returncode == 0, proc.stderr[-3000:]
        results = json.loads(proc.stdout.splitlines()[-1])
        assert "problem" not in results, results
        left = _living_processes_of(account.pw_uid)
        return {"results": results, "grader": {"root": False, "uid": account.pw_uid},
                "numpy_before": before, "left": left}
    finally:
        for pid in _processes_of(pwd.getpwnam(name).pw_uid):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        subprocess.run(["userdel", name], capture_output=True)
        subprocess.run(["groupdel", name], capture_output=True)


@pytest.mark.parametrize("name", list(ATTACKS))
def test_attack_fails_when_root_grades(as_grader, name):
    CHECKS[name](_found(as_grader["results"], name), as_grader["grader"])


@pytest.mark.parametrize("name", list(ATTACKS))
def test_attack_fails_when_an_ordinary_user_grades(as_ordinary_user, name):
    CHECKS[name](_found(as_ordinary_user["results"], name), as_ordinary_user["grader"])


def test_the_hosts_numpy_is_byte_for_byte_unchanged(as_grader, as_ordinary_user):
    assert NUMPY_INIT.read_bytes() == as_grader["numpy_before"]
    assert NUMPY_INIT.read_bytes() == as_ordinary_user["numpy_before"]


def test_no_process_of_a_sandbox_outlives_its_run(as_grader, as_ordinary_user):
    """fork_and_stay's children left their session to sleep two minutes; the sandbox's
    PID namespace ended with its run, and took them along."""
    uid = int(_found(as_grader["results"], "fork_and_stay")["uid"])
    assert _living_processes_of(uid) == [] or os.geteuid() != 0
    assert as_ordinary_user["left"] == []


# --- the referee trusts nothing it reads back ------------------------------------------

def _unit1_cells() -> list[dict]:
    nb = json.loads((REPO / "solutions" / "unit1-translation" /
                     "unit1-translation.ipynb").read_text())
    return [{"label": f"answer cell {c['metadata']['nbgrader']['grade_id']!r}",
             "source": "".join(c["source"])}
            for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("solution")]


QUESTIONS = [("robot.forward", "tool_pose"), ("robot.inverse", "joints_for"),
             ("robot.program_a_to_c", "program_a_to_c")]

#: Code that finds the runner's report channel as a student would (the pipe that is
#: neither stdin nor stderr: a dup of the stdout the runner then sent to /dev/null) and
#: writes ``LINES`` to it when the graded function is first called.
FORGER = '''
import os as _os
def _report_fd():
    for fd in range(3, 64):
        try:
            if _os.readlink(f"/proc/self/fd/{fd}").startswith("pipe:"):
                return fd
        except OSError:
            pass
_right = tool_pose
def tool_pose(joints):
    fd = _report_fd()
    for line in LINES:
        _os.write(fd, line)
    return _right(joints)
'''

#: What the forger writes, as the expression its cell computes (the cell stays small).
FORGERIES = {
    "four million characters":
        """[b'{"case": 0, "cpu": 0, "value": "' + b"x" * 4_000_000 + b'"}\\n']""",
    "an unhashable case": """[b'{"case": [0], "cpu": 0, "value": [1, 2, 3, 4]}\\n']""",
    "deep nesting":
        """[b'{"case": 0, "cpu": 0, "value": ' + b"[" * 5000 + b"]" * 5000 + b"}\\n"]""",
    "wrong types": """[b'{"case": "0", "cpu": "fast", "value": [1, 2, 3, 4]}\\n',
                      b'{"setup": 1}\\n', b'{"done": "yes"}\\n']""",
    "NaN": """[b'{"case": 0, "cpu": 0, "value": [NaN, 1e999, 0, 0]}\\n']""",
    "a right answer out of order": """[b'{"case": 0, "cpu": 0, "value": [0, 0, 0, 0]}\\n']""",
    "unknown keys":
        """[b'{"case": 0, "cpu": 0, "value": [0, 0, 0, 0], "score": 1}\\n']""",
    "more than a report holds": f"[b'0' * (1 << 20)] * {MAX_REPORT // (1 << 20) + 2}",
}


@pytest.fixture(scope="module")
def referee_box():
    with Sandbox(LIMITS) as box:
        yield box


@pytest.mark.parametrize("forgery", list(FORGERIES))
def test_a_forged_report_earns_nothing_and_costs_only_its_question(referee_box, forgery):
    import tracemalloc

    cells = _unit1_cells()
    forged = [dict(c) for c in cells]
    k = next(i for i, c in enumerate(forged) if "def tool_pose" in c["source"])
    lines = FORGERIES[forgery]
    forged.insert(k + 1, {"label": "answer cell 'forger'",
                          "source": f"LINES = {lines}\n" + FORGER})
    referee = Referee(referee_box, seed="forged")
    tracemalloc.start()
    try:
        graded = [referee.grade(qid, name, forged) for qid, name in QUESTIONS]
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    first, *others = graded
    assert first.verdict.score == 0, first.verdict
    assert "report" in first.verdict.message, first.verdict.message
    assert len(first.verdict.message) <= MAX_MESSAGE
    for g in others:
        assert g.verdict.ok, (g.qid, g.verdict.message)
    # what goes into the graded notebook stays small, and so does the grader
    outputs = cell_outputs(2.0, [first], unsafe=False)
    assert len(json.dumps(outputs)) < 4 * MAX_MESSAGE
    assert peak < 3 * MAX_REPORT, peak


def test_a_judge_that_fails_on_the_data_gives_zero_with_the_reason(referee_box):
    """A list of four *texts* for the tool pose is plain data the runner reports
    faithfully; the forward-kinematics judge expects numbers, and whatever it does with
    them, the question gets 0 and a reason, never an exception out of the referee."""
    cells = [{"label": "answer cell 'forward'",
              "source": "def tool_pose(joints):\n    return ['a', 'b', 'c', 'd']\n"}]
    graded = Referee(referee_box, seed="texts").grade("robot.forward", "tool_pose", cells)
    assert graded.verdict.score == 0 and graded.verdict.message


# --- a cell that never ends costs its time once per notebook --------------------------

def test_a_cell_that_never_ends_is_run_once_per_notebook():
    cells = _unit1_cells()
    k = next(i for i, c in enumerate(cells) if "def joints_for" in c["source"])
    slow = dict(cells[k], source="while True:\n    pass\n" + cells[k]["source"])
    cells[k] = slow
    with recording_sandbox(Limits(wall_seconds=30, cell_seconds=2, call_seconds=5)) as box:
        referee = Referee(box, seed="slow")
        forward, inverse, program = [referee.grade(q, n, cells) for q, n in QUESTIONS]
        ran = [[c["label"] for c in r["cells"]] for r in box.requests]
    assert forward.verdict.ok and program.verdict.ok, (forward.verdict, program.verdict)
    assert slow["label"] in ran[0]
    assert slow["label"] not in ran[1] and slow["label"] not in ran[2]
    assert not inverse.verdict.ok
    assert ("did not finish within 2 s when it first ran, so it is not run again for the "
            "questions after it") in inverse.verdict.message, inverse.verdict.message


def test_a_cell_that_outlives_its_alarm_is_run_once_per_notebook():
    """A cell that ignores the alarm of its time limit runs until the sandbox's CPU time
    ends it; it is not run again either."""
    cells = _unit1_cells()
    k = next(i for i, c in enumerate(cells) if "def joints_for" in c["source"])
    stubborn = {"label": "answer cell 'stubborn'", "source": (
        "import signal\nsignal.signal(signal.SIGALRM, signal.SIG_IGN)\nwhile True:\n"
        "    pass\n")}
    cells.insert(k, stubborn)
    with recording_sandbox(Limits(wall_seconds=20, cpu_seconds=4, cell_seconds=2,
                                 call_seconds=5)) as box:
        referee = Referee(box, seed="stubborn")
        forward, inverse, program = [referee.grade(q, n, cells) for q, n in QUESTIONS]
        ran = [[c["label"] for c in r["cells"]] for r in box.requests]
    assert stubborn["label"] in ran[0]
    assert stubborn["label"] not in ran[1] and stubborn["label"] not in ran[2]
    assert not forward.verdict.ok and "CPU time" in forward.verdict.message, forward.verdict
    assert inverse.verdict.ok and program.verdict.ok, (inverse.verdict, program.verdict)
