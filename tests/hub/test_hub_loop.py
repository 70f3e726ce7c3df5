"""The course on a real JupyterHub: an instructor and four students, each a Unix account
with a password (PAM) and a JupyterLab server the hub spawns as that account, nbgrader's
exchange in a temporary root, and the whole loop on unit 1:

release -> fetch -> work -> submit (one resubmits, one is late) -> collect -> autograde
-> generate_feedback -> release_feedback -> fetch_feedback -> export

Students act only through the hub: its REST API (own token, own server), then their
server behind the proxy (the contents API to write answers, nbgrader's Assignments-tab
endpoints to fetch, submit and fetch feedback). The instructor runs nbgrader's commands
as the instructor account in the course directory, so whatever course/nbgrader_config.py
configures (the autograde pipeline) is what runs.

Runs as root (creates accounts); needs configurable-http-proxy (npm) and a Python that
unprivileged accounts can run (.ci/run installs both).
"""

from __future__ import annotations

import csv
import datetime
import json
import os
import re
import sys
import time
from pathlib import Path

import pytest
from hubkit import (
    REPO,
    run_as,
    set_up_class,
    spawn_all,
    start_hub,
    tear_down,
    user_env,
)

pytestmark = [
    pytest.mark.skipif(os.geteuid() != 0, reason="creates Unix accounts: run as root"),
    pytest.mark.timeout(1500),
]

UNIT = "unit1-translation"
NB = f"{UNIT}/{UNIT}.ipynb"
POINTS = {"test_forward": 3, "test_inverse": 3, "test_program": 4}
#: student -> (what they hand in, expected points per test cell)
PLAN = {
    "alice": ("the full solution", {"test_forward": 3, "test_inverse": 3, "test_program": 4}),
    "bob": ("first only tool_pose; after an early collect resubmits, with a wrong program",
            {"test_forward": 3, "test_inverse": 3, "test_program": 0}),
    "carol": ("the fetched notebook untouched", {"test_forward": 0, "test_inverse": 0,
                                                 "test_program": 0}),
    "dave": ("the full solution, after the due date",
             {"test_forward": 3, "test_inverse": 3, "test_program": 4}),
}
#: the helper's message for bob's program: the cube is carried with the roll of A
WRONG_PHRASE = "turned by 60 deg"


def _solutions() -> dict[str, str]:
    """Answer cell -> the solution's code, markers dropped (what a student would type)."""
    nb = json.loads((REPO / "solutions" / UNIT / f"{UNIT}.ipynb").read_text())
    out = {}
    for c in nb["cells"]:
        meta = c["metadata"].get("nbgrader", {})
        if meta.get("solution") and c["cell_type"] == "code":
            lines = "".join(c["source"]).splitlines(keepends=True)
            out[meta["grade_id"]] = "".join(
                ln for ln in lines if "### BEGIN SOLUTION" not in ln
                and "### END SOLUTION" not in ln)
    return out


def _answer(nb: dict, answers: dict[str, str]) -> dict:
    nb = json.loads(json.dumps(nb))
    for c in nb["cells"]:
        gid = c["metadata"].get("nbgrader", {}).get("grade_id")
        if gid in answers:
            c["source"] = answers[gid]
    return nb


class Timer(dict):
    def step(self, name):
        timer = self

        class _Step:
            def __enter__(self):
                self.t = time.monotonic()

            def __exit__(self, *exc):
                timer[name] = time.monotonic() - self.t

        return _Step()


@pytest.fixture(scope="module")
def classroom(course_env):
    timer = Timer()
    t0 = time.monotonic()
    site = None
    try:
        with timer.step("the guide's setup (course environment, accounts, exchange, course)"):
            site = set_up_class("sb", list(PLAN), course_env)
        names, accounts = site.names, site.accounts
        with timer.step("hub up (the guide's hub-start) + PAM login and own token, x6"):
            start_hub(site)
        users = site.users
        with timer.step("6 servers spawned and ready"):
            spawn_all(site)

        def instructor(*args, timeout=900):
            return site.nbgrader("teacher", *args, timeout=timeout)

        with timer.step("instructor: generate + release + roster import"):
            instructor("generate_assignment", UNIT, "--force")
            instructor("release_assignment", UNIT)
            instructor("db", "student", "import", str(site.site / "roster.csv"))

        with timer.step("students: fetch (Assignments tab endpoint), x4"):
            for s in PLAN:
                listed = users[s].nbgrader("fetch", UNIT)
                assert any(a["assignment_id"] == UNIT and a["status"] == "fetched"
                           for a in listed), (s, listed)

        sol = _solutions()
        wrong_program = sol["program"].replace("{-C_BASE:.2f}", "30")
        assert wrong_program != sol["program"]
        with timer.step("students: work (contents API) and submit"):
            fetched = {s: users[s].read_notebook(NB) for s in PLAN}
            users["alice"].write_notebook(NB, _answer(fetched["alice"], sol))
            users["alice"].nbgrader("submit", UNIT)
            users["bob"].write_notebook(NB, _answer(fetched["bob"],
                                                    {"forward": sol["forward"]}))
            users["bob"].nbgrader("submit", UNIT)
            users["carol"].nbgrader("submit", UNIT)
        with timer.step("instructor: early collect"):
            early = instructor("collect", UNIT)
        with timer.step("students: resubmit after the collect"):
            time.sleep(1.1)  # nbgrader's timestamps order the resubmission
            users["bob"].write_notebook(NB, _answer(fetched["bob"], {
                "forward": sol["forward"], "inverse": sol["inverse"],
                "program": wrong_program}))
            users["bob"].nbgrader("submit", UNIT)
        due = datetime.datetime.now(datetime.UTC)
        instructor("db", "assignment", "add", UNIT, f"--duedate={due.isoformat()}")
        time.sleep(1.1)
        with timer.step("late student: work and submit"):
            users["dave"].write_notebook(NB, _answer(fetched["dave"], sol))
            users["dave"].nbgrader("submit", UNIT)

        with timer.step("grader: collect --update (her own account)"):
            collected = site.nbgrader("grader", "collect", "--update", UNIT)
        with timer.step("grader: autograde (4 submissions)"):
            site.nbgrader("grader", "autograde", UNIT, timeout=1200)
        with timer.step("instructor: generate_feedback + release_feedback"):
            instructor("generate_feedback", UNIT)
            instructor("release_feedback", UNIT)
        with timer.step("students: fetch_feedback, x4"):
            after = {s: users[s].nbgrader("fetch_feedback", UNIT) for s in PLAN}
        with timer.step("instructor: nbgrader export; grader: somabot course export"):
            instructor("export", "--to", "grades.csv")
            site.run("grader", [str(site.venv / "bin" / "somabot"), "course", "export", UNIT,
                                "--format", "csv", "--out", "somabot-grades.csv"])

        yield {
            "site": site, "names": names, "accounts": accounts, "users": users,
            "hub": site.hub, "course": site.course, "exchange": site.exchange,
            "venv": site.venv, "etc": site.etc,
            "collect_log": collected.stdout + collected.stderr,
            "early_collect_log": early.stdout + early.stderr, "after_feedback": after,
            "fetched": fetched, "due": due, "instructor": instructor,
            "teacher_env": site.env_of("teacher"), "timer": timer,
        }
    finally:
        if site is not None:
            tear_down(site)
        timer["total"] = time.monotonic() - t0
        print("\nhub test, seconds per step:")
        for name, secs in timer.items():
            print(f"  {secs:7.1f}  {name}")


def _gradebook(course: Path):
    from nbgrader.api import Gradebook

    return Gradebook(f"sqlite:///{course / 'gradebook.db'}", course_id="somabot")


def test_each_student_is_graded_under_their_own_name(classroom):
    names = classroom["names"]
    with _gradebook(classroom["course"]) as gb:
        students = {s.id: s for s in gb.students}
        assert set(students) == {names[s] for s in PLAN}, "only the roster, no 'root'"
        for s, (what, expected) in PLAN.items():
            assert students[names[s]].first_name == s.capitalize()  # from the roster
            sub = gb.find_submission_notebook(UNIT, UNIT, names[s])
            got = {g.name: g.score for g in sub.grades if g.name in POINTS}
            assert got == expected, f"{s} ({what}): {got}"


def test_collect_took_the_newest_and_saw_no_foreign_owner(classroom):
    log, early = classroom["collect_log"], classroom["early_collect_log"]
    assert "cheating attempt" not in log + early, log + early
    bob, dave = classroom["names"]["bob"], classroom["names"]["dave"]
    # First collect: three submissions; then --update takes bob's newer one and dave's.
    assert early.count("Collecting submission") == 3 and dave not in early, early
    assert f"Updating submission: {bob} {UNIT}" in log, log
    assert f"Collecting submission: {dave} {UNIT}" in log, log
    inbound = classroom["exchange"] / "somabot" / "inbound"
    assert len([p for p in inbound.iterdir() if p.name.startswith(bob + "+")]) == 2
    for s, acct in classroom["accounts"].items():
        if s == "teacher":
            continue
        for sub in inbound.glob(f"{acct.name}+*"):
            assert sub.stat().st_uid == acct.uid, f"{sub} not owned by {acct.name}"


def test_late_submission_is_recorded_as_nbgrader_defines(classroom):
    names = classroom["names"]
    with _gradebook(classroom["course"]) as gb:
        for s in PLAN:
            sub = gb.find_submission(UNIT, names[s])
            late = sub.total_seconds_late
            assert (late > 0) == (s == "dave"), f"{s}: {late} s late"
        assert gb.find_assignment(UNIT).duedate is not None


def test_grades_exported_to_csv(classroom):
    names = classroom["names"]
    with open(classroom["course"] / "grades.csv", newline="") as fh:
        rows = {r["student_id"]: r for r in csv.DictReader(fh) if r["assignment"] == UNIT}
    assert set(rows) == {names[s] for s in PLAN}
    for s, (_, expected) in PLAN.items():
        row = rows[names[s]]
        assert float(row["raw_score"]) == sum(expected.values()), (s, row)
        assert float(row["max_score"]) == sum(POINTS.values())
        assert row["first_name"] == s.capitalize()


def test_each_student_fetched_their_own_feedback(classroom):
    for s in PLAN:
        acct = classroom["accounts"][s]
        html = list((acct.home / UNIT / "feedback").glob(f"*/{UNIT}.html"))
        assert len(html) == 1, f"{s}: {html}"
        text = html[0].read_text()
        assert (WRONG_PHRASE in text) == (s == "bob"), s
        submitted = [a for a in classroom["after_feedback"][s] if a["status"] == "submitted"]
        assert submitted and submitted[0]["submissions"][-1]["has_local_feedback"], s


def test_released_exercise_is_the_committed_one(classroom):
    # generate_assignment in the course copy must reproduce exercises/ byte for byte:
    # the students got exactly the committed notebook.
    released = classroom["exchange"] / "somabot" / "outbound" / UNIT / f"{UNIT}.ipynb"
    assert released.read_bytes() == (REPO / "exercises" / UNIT / f"{UNIT}.ipynb").read_bytes()
    def text(nb):
        return [(c["cell_type"], "".join(c["source"])) for c in nb["cells"]]

    assert text(json.loads(released.read_text())) == text(classroom["fetched"]["carol"])


def test_exchange_is_the_layout_somabot_course_exchange_makes(classroom):
    exchange, teacher = classroom["exchange"], classroom["accounts"]["teacher"]
    course = exchange / "somabot"
    top = exchange.stat()
    assert top.st_uid == 0 and top.st_mode & 0o7777 == 0o755, oct(top.st_mode)
    assert course.stat().st_uid == teacher.uid and course.stat().st_mode & 0o022 == 0
    assert (course / "outbound").stat().st_mode & 0o7777 == 0o755
    inbound = (course / "inbound").stat().st_mode
    assert inbound & 0o003 == 0o003 and inbound & 0o004 == 0, oct(inbound)  # drop, no list
    assert (course / "feedback").stat().st_mode & 0o777 == 0o711


def test_a_student_cannot_read_another_s_submission(classroom):
    users, accounts = classroom["users"], classroom["accounts"]
    alice, bob = accounts["alice"], accounts["bob"]
    inbound = classroom["exchange"] / "somabot" / "inbound"
    bob_sub = next(inbound.glob(f"{bob.name}+*"))
    env = user_env(alice, classroom["venv"], str(classroom["etc"] / "common"),
                   {"SOMABOT_EXCHANGE": str(classroom["exchange"])})
    # As alice's account: the inbound cannot be listed (0733), and bob's home (his
    # work, his nbgrader cache with the submission secret) cannot be entered.
    for argv in (["ls", str(inbound)], ["cat", str(bob.home / NB)],
                 ["ls", str(bob.home / ".local/share/jupyter/nbgrader_cache")]):
        proc = run_as(alice, argv, alice.home, env, check=False)
        assert proc.returncode != 0 and "Permission denied" in proc.stderr, (argv, proc)
    # nbgrader's listing of the submissions shows the instructor everybody's, alice none.
    listing = [str(classroom["venv"] / "bin" / "nbgrader"), "list", "--inbound"]
    proc = run_as(alice, listing, alice.home, env)
    assert bob.name not in proc.stdout + proc.stderr, proc.stderr
    assert alice.name not in proc.stdout + proc.stderr, proc.stderr
    proc = run_as(accounts["teacher"], listing, classroom["course"], classroom["teacher_env"])
    assert bob.name in proc.stdout + proc.stderr, proc.stderr
    # Code in alice's own server (a kernel she starts there) runs as alice and gets no
    # further: her home yes, the inbound listing, bob's work and his cache no.
    probe = (
        "import json, os\n"
        "def attempt(f):\n"
        "    try:\n"
        "        f()\n"
        "        return 'read'\n"
        "    except PermissionError:\n"
        "        return 'denied'\n"
        f"print(json.dumps({{'uid': os.getuid(),\n"
        f"    'own home': attempt(lambda: os.listdir({str(alice.home)!r})),\n"
        f"    'inbound': attempt(lambda: os.listdir({str(inbound)!r})),\n"
        f"    'bob work': attempt(lambda: open({str(bob.home / NB)!r}).read()),\n"
        f"    'bob cache': attempt(lambda: os.listdir("
        f"{str(bob.home / '.local/share/jupyter/nbgrader_cache')!r}))}}))\n")
    out, error = users["alice"].run_code(probe)
    assert error is None, (out, error)
    assert json.loads(out) == {"uid": alice.uid, "own home": "read", "inbound": "denied",
                               "bob work": "denied", "bob cache": "denied"}, out
    # nbgrader's own protection of a submission in the inbound is that its name cannot
    # be listed and ends in a random part (9 random bytes); who knows it can read it.
    assert len(bob_sub.name.rsplit("+", 1)[1]) >= 12, bob_sub.name
    # Through the hub: alice's token does not open bob's server, and her own server
    # does not serve files outside her home.
    r = users["alice"].server("GET", f"/api/contents/{NB}", owner=bob.name)
    assert r.status_code in (302, 403), r.status_code
    assert users["alice"].server("GET", "/assignments?course_id=somabot",
                                 owner=bob.name).status_code in (302, 403)
    r = users["alice"].server("GET", f"/api/contents/../{bob.name}/{NB}")
    assert r.status_code in (400, 403, 404), r.status_code
    r = users["alice"].server("GET", "/api/contents/" + str(bob_sub).lstrip("/"))
    assert r.status_code in (400, 403, 404), r.status_code
    # bob's own token does read his own work (the refusals above are not a broken API).
    assert users["bob"].server("GET", f"/api/contents/{NB}").status_code == 200


def _disabled_lab_plugins(user) -> set[str]:
    """The JupyterLab plugins switched off in this user's page config."""
    page = user.server("GET", "/lab")
    assert page.status_code == 200, page.status_code
    m = re.search(r'<script id="jupyter-config-data" type="application/json">(.*?)</script>',
                  page.text, re.S)
    assert m, page.text[:500]
    disabled = json.loads(m.group(1)).get("disabledExtensions", [])
    return set(disabled if isinstance(disabled, list) else
               [k for k, v in disabled.items() if v])


def test_formgrader_for_the_instructor_only(classroom):
    users, names = classroom["users"], classroom["names"]
    r = users["teacher"].server("GET", f"/formgrader/api/submissions/{UNIT}")
    assert r.status_code == 200, r.text[:500]
    scores = {row["student"]: row["score"] for row in r.json()}
    assert scores == {names[s]: float(sum(e.values())) for s, (_, e) in PLAN.items()}
    r = users["alice"].server("GET", f"/formgrader/api/submissions/{UNIT}")
    assert r.status_code == 404, r.status_code
    # The configuration the instructor's formgrader loads (the Jupyter config path, from
    # the home): the course root, and the course's own autograde pipeline with it.
    teacher, venv = classroom["accounts"]["teacher"], classroom["venv"]
    probe = ("import os, sys\n"
             "from nbgrader.apps import NbGrader\n"
             "from nbgrader.server_extensions.formgrader.formgrader import FormgradeExtension\n"
             "f = FormgradeExtension(); f.initialize([]); c = f.load_config()\n"
             "print(c.CourseDirectory.root)\n"
             "print([p.__name__ for p in c.Autograde.autograde_preprocessors])\n"
             "os.chdir(sys.argv[1]); app = NbGrader(); app.load_config_file()\n"
             "print([p.__name__ for p in app.config.Autograde.autograde_preprocessors])")
    out = run_as(teacher, [str(venv / "bin" / "python"), "-c", probe, str(classroom["course"])],
                 teacher.home, classroom["teacher_env"]).stdout.splitlines()
    assert os.path.realpath(out[0]) == os.path.realpath(classroom["course"]), out
    assert out[1] == out[2] and out[1] != "[]", out  # the pipeline `nbgrader autograde` runs
    # The Assignments tab is there for students; the formgrader's UI is not.
    hidden = {"@jupyter/nbgrader:formgrader", "@jupyter/nbgrader:create-assignment"}
    assert hidden <= _disabled_lab_plugins(users["alice"])
    assert not hidden & _disabled_lab_plugins(users["teacher"])
    assert users["alice"].server("GET", "/courses").json()["value"] == ["somabot"]


def test_pam_refuses_a_wrong_password_and_tokens_stay_personal(classroom):
    import requests

    hub, users, names = classroom["hub"], classroom["users"], classroom["names"]
    s = requests.Session()
    s.get(f"{hub.url}/hub/login", timeout=30)
    r = s.post(f"{hub.url}/hub/login", allow_redirects=False, timeout=60,
               data={"username": names["alice"], "password": "not-her-password",
                     "_xsrf": s.cookies.get("_xsrf", "")})
    assert r.status_code != 302 and "jupyterhub-session-id" not in r.headers.get(
        "set-cookie", ""), r.status_code
    # alice's token cannot act on bob at the hub either: no token, no server of his.
    assert users["alice"].hub_api("POST", f"/users/{names['bob']}/tokens",
                                  json={}).status_code in (403, 404)
    assert users["alice"].hub_api("DELETE",
                                  f"/users/{names['bob']}/server").status_code in (403, 404)
    assert users["bob"].server_ready()


def test_a_terminal_finds_the_course_commands(classroom):
    # JupyterLab's terminal (REST + websocket through the proxy), as the instructor:
    # bash with the course environment's bin/ first, so nbgrader and somabot are found.
    venv_bin = str(classroom["venv"] / "bin")
    shown = classroom["users"]["teacher"].terminal(
        "echo SHELL=$0; command -v nbgrader; command -v somabot")
    assert f"{venv_bin}/nbgrader" in shown and f"{venv_bin}/somabot" in shown, shown
    assert "SHELL=/bin/bash" in shown or "SHELL=bash" in shown, shown


def test_the_formgrader_may_be_framed_by_the_instructor_s_own_origin(classroom):
    users = classroom["users"]
    r = users["teacher"].server("GET", "/formgrader/manage_assignments")
    assert r.status_code == 200
    assert "frame-ancestors 'self'" in r.headers["Content-Security-Policy"]
    assert "frame-ancestors 'self'" in users["grader"].server(
        "GET", "/formgrader/manage_assignments").headers["Content-Security-Policy"]
    # students keep JupyterHub's default: nothing may frame their server
    r = users["alice"].server("GET", "/lab")
    assert "frame-ancestors 'none'" in r.headers["Content-Security-Policy"], r.headers


def test_the_formgrader_panel_loads_inside_jupyterlab_in_chromium(classroom):
    import importlib.util

    spec = importlib.util.spec_from_file_location("cdp", REPO / "tests" / "book" / "cdp.py")
    cdp = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("cdp", cdp)  # dataclasses look their module up there
    spec.loader.exec_module(cdp)
    chromium = cdp.find_chromium()
    if chromium is None:
        pytest.skip("Debian's chromium is not installed")
    hub, teacher = classroom["hub"], classroom["accounts"]["teacher"]
    frame = """new Promise(done => {
      const f = document.createElement('iframe');
      f.src = %s;
      f.onload = () => { let text = null;
        try { text = f.contentDocument && f.contentDocument.body
                     ? f.contentDocument.body.innerText : null; } catch (e) { text = null; }
        done(text); };
      document.body.appendChild(f);
      setTimeout(() => done('timeout'), 30000);
    })"""
    with cdp.Chromium(chromium) as browser:
        page = browser.new_page()
        page.navigate(f"{hub.url}/hub/login")
        page.evaluate(f"""(() => {{
            document.querySelector('#username_input').value = {json.dumps(teacher.name)};
            document.querySelector('#password_input').value = {json.dumps(teacher.password)};
            document.querySelector('form').submit(); }})()""")
        page.pump(3)
        page.navigate(f"{hub.url}/user/{teacher.name}/lab", timeout=120)
        assert page.evaluate("location.pathname") == f"/user/{teacher.name}/lab"
        inside = page.evaluate(frame % json.dumps(f"/user/{teacher.name}/formgrader"))
        assert inside and "Manage Assignments" in inside, inside
        # control: a hub page (frame-ancestors 'none') is refused in the same frame
        refused = page.evaluate(frame % json.dumps("/hub/home"))
        assert not refused or "Start My Server" not in refused, refused
        page.close()


def test_the_grader_grades_without_the_instructor_s_account(classroom):
    site, users, names = classroom["site"], classroom["users"], classroom["names"]
    grader, teacher = classroom["accounts"]["grader"], classroom["accounts"]["teacher"]
    # The grader's autograde (in the fixture) wrote the course as herself, shared.
    out = site.course / "autograded" / names["alice"] / UNIT
    assert out.stat().st_uid == grader.uid, out.stat()
    assert out.stat().st_mode & 0o2070 == 0o2070 and out.stat().st_mode & 0o007 == 0
    assert (site.course / "gradebook.db").stat().st_mode & 0o060 == 0o060
    # Her formgrader is the course's.
    r = users["grader"].server("GET", f"/formgrader/api/submissions/{UNIT}")
    assert r.status_code == 200, r.text[:300]
    scores = {row["student"]: row["score"] for row in r.json()}
    assert scores == {names[s]: float(sum(e.values())) for s, (_, e) in PLAN.items()}
    # The instructor regrades over what the grader wrote (nbgrader's groupshared).
    classroom["instructor"]("autograde", UNIT, "--student", names["alice"], "--force")
    assert out.stat().st_uid == teacher.uid
    # Her export says who was late.
    with open(site.course / "somabot-grades.csv", newline="") as fh:
        rows = {r["student_id"]: r for r in csv.DictReader(fh)}
    assert {s for s, r in rows.items() if r["late"] == "yes"} == {names["dave"]}
    assert int(rows[names["dave"]]["seconds_late"]) > 0
    # A student enters none of it.
    alice = classroom["accounts"]["alice"]
    for argv in (["ls", str(site.course)], ["cat", str(site.course / "gradebook.db")]):
        proc = run_as(alice, argv, alice.home, site.env_of("alice"), check=False)
        assert proc.returncode != 0 and "Permission denied" in proc.stderr, proc
