"""Real pieces for the hub tests: the guide (course/hub/README.md) run as written, Unix
accounts, a JupyterHub with configurable-http-proxy on loopback, and HTTP, kernels and
terminals as each user.

The guide's blocks marked ``hub-setup`` run in one bash, in order, with the site values
of its step 1 given as environment variables (the test's paths, names and ports); the
``hub-start`` block starts the hub. Everything started here is stopped by process id,
every account made here is removed with its home, also when the test fails.
"""

from __future__ import annotations

import contextlib
import grp
import json
import os
import pwd
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import requests

REPO = Path(__file__).resolve().parents[2]
HUB_DIR = REPO / "course" / "hub"
GUIDE = HUB_DIR / "README.md"


def guide_blocks(kind: str) -> list[str]:
    """The guide's bash blocks marked ``kind`` (```` ```bash hub-setup ````), in order."""
    blocks = re.findall(r"^```bash " + re.escape(kind) + r"\n(.*?)^```$", GUIDE.read_text(),
                        re.S | re.M)
    if not blocks:
        raise AssertionError(f"{GUIDE} has no bash block marked {kind}")
    return blocks


def source_copy(dest: Path) -> Path:
    """What the guide calls SRC, a checkout of the repository: a copy (pip builds in the
    source tree, the repository itself is never written), readable by root."""
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", ".ipynb_checkpoints",
                                    "gradebook.db", "submitted", "autograded", "feedback",
                                    "release", "*.csv", "build")
    for part in ("lib", "course", "solutions", "exercises"):
        shutil.copytree(REPO / part, dest / part, ignore=ignore)
    shutil.copy2(HUB_DIR / "roster.example.csv", dest / "course" / "hub")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / name, dest / name)
    return dest


def run_guide_setup(site_env: dict, log: Path, timeout: float = 1200) -> None:
    """Every ``hub-setup`` block of the guide, as root, in one ``bash -e``."""
    script = "set -euo pipefail\n" + "\n".join(guide_blocks("hub-setup"))
    env = {k: v for k, v in os.environ.items() if k not in site_env}
    env.update(site_env)
    with open(log, "w") as fh:
        proc = subprocess.run(["bash", "-c", script], env=env, stdout=fh,
                              stderr=subprocess.STDOUT, timeout=timeout, cwd="/")
    if proc.returncode != 0:
        raise AssertionError(f"the guide's setup failed ({proc.returncode}):\n"
                             + log.read_text()[-4000:])


def remove_group(name: str) -> None:
    with contextlib.suppress(KeyError):
        grp.getgrnam(name)
        subprocess.run(["groupdel", name], capture_output=True)


@dataclass
class Account:
    name: str
    password: str
    uid: int
    gid: int
    home: Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def create_account(name: str, password: str) -> Account:
    # HOME_MODE 0700: another student must not read this home (work, nbgrader's cache
    # with the submission secret); Debian's useradd would make it 0755.
    subprocess.run(["useradd", "--create-home", "--shell", "/bin/bash",
                    "-K", "HOME_MODE=0700", name], check=True, capture_output=True)
    subprocess.run(["chpasswd"], input=f"{name}:{password}\n", text=True, check=True,
                   capture_output=True)
    pw = pwd.getpwnam(name)
    return Account(name, password, pw.pw_uid, pw.pw_gid, Path(pw.pw_dir))


def processes_of(uid: int) -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            status = (entry / "status").read_text()
        except OSError:
            continue
        for line in status.splitlines():
            if line.startswith("Uid:") and int(line.split()[1]) == uid:
                pids.append(int(entry.name))
    return pids


def remove_account(acct: Account) -> None:
    # Only processes of an account this test made (its servers, kernels) are left here.
    for pid in processes_of(acct.uid):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    subprocess.run(["userdel", "--remove", acct.name], capture_output=True)
    if acct.home.exists():
        shutil.rmtree(acct.home, ignore_errors=True)


def user_env(acct: Account, venv: Path, config_path: str, extra: dict | None = None) -> dict:
    env = {
        "HOME": str(acct.home), "USER": acct.name, "LOGNAME": acct.name,
        "PATH": f"{venv / 'bin'}:/usr/local/bin:/usr/bin:/bin", "LANG": "C.UTF-8",
        "JUPYTER_CONFIG_PATH": config_path, "MUJOCO_GL": "egl", "MPLBACKEND": "Agg",
    }
    env.update(extra or {})
    return env


def run_as(acct: Account, argv: list[str], cwd: Path, env: dict, timeout: float = 900,
           check: bool = True, umask: int = 0o022) -> subprocess.CompletedProcess:
    """``argv`` run as that Unix user, with that user's groups (none of root's), as
    ``runuser -u USER`` does."""
    groups = os.getgrouplist(acct.name, acct.gid)
    proc = subprocess.run(argv, cwd=cwd, env=env, user=acct.uid, group=acct.gid,
                          extra_groups=groups, umask=umask, capture_output=True, text=True,
                          timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(argv)} as {acct.name} failed "
                             f"({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def runnable_by_others(python: str) -> bool:
    """Whether an unprivileged account (``nobody``) can run ``python`` (>= 3.11)."""
    nobody = pwd.getpwnam("nobody")
    try:
        proc = subprocess.run([python, "-c", "import sys; assert sys.version_info >= (3, 11)"],
                              user=nobody.pw_uid, group=nobody.pw_gid, extra_groups=[],
                              capture_output=True, timeout=60, cwd="/")
    except (OSError, subprocess.SubprocessError):
        return False
    return proc.returncode == 0


def course_python() -> str:
    """The guide's PYTHON: a Python >= 3.11 that unprivileged accounts can run: this
    interpreter's own installation if its files are open to all, else the system's
    (pyenv under /root, as on CI, is not)."""
    base = os.path.realpath(getattr(sys, "_base_executable", sys.executable))
    for candidate in (base, "/usr/bin/python3", "/usr/local/bin/python3"):
        if os.path.exists(candidate) and runnable_by_others(candidate):
            return candidate
    raise AssertionError("no Python >= 3.11 that an unprivileged account can run: "
                         "install Debian's python3 and python3-venv (.ci/run does)")


def build_course_venv(root: Path, python: str) -> Path:
    """A course environment for tests that need one without the whole guide: this
    project (from a copy, pip builds in the source tree) with its course extra, made by
    ``python`` in ``root/venv``."""
    src = root / "somabot-src"
    shutil.copytree(REPO / "lib", src / "lib",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(REPO / name, src / name)
    venv = root / "venv"
    subprocess.run([python, "-m", "venv", str(venv)], check=True, capture_output=True)
    proc = subprocess.run([str(venv / "bin" / "pip"), "install", "-q", f"{src}[course]"],
                          capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        raise AssertionError(f"installing the course environment failed:\n{proc.stderr}")
    return venv


def account(name: str, password: str) -> Account:
    pw = pwd.getpwnam(name)
    return Account(name, password, pw.pw_uid, pw.pw_gid, Path(pw.pw_dir))


class Hub:
    """The guide's ``hub-start`` block (``jupyterhub -f course/hub/jupyterhub_config.py``
    from the course environment) on 127.0.0.1, run as root in a session of its own."""

    def __init__(self, site_env: dict, state: Path, log: Path):
        self.site_env, self.state, self.log = site_env, state, log
        self.url = f"http://127.0.0.1:{site_env['PORT']}"
        self.proc: subprocess.Popen | None = None
        self.start()

    def start(self) -> None:
        script = "set -euo pipefail\n" + "\n".join(guide_blocks("hub-setup")[:1]) + "\n" + (
            "\n".join(guide_blocks("hub-start")))
        env = {k: v for k, v in os.environ.items() if k not in self.site_env}
        env.update(self.site_env)
        with open(self.log, "a") as log:
            self.proc = subprocess.Popen(["bash", "-c", script], env=env, stdout=log,
                                         stderr=subprocess.STDOUT, start_new_session=True)
        self._wait_up()

    def _wait_up(self, timeout: float = 120) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"jupyterhub exited {self.proc.returncode}:\n"
                                     + self.log.read_text()[-4000:])
            try:
                if requests.get(f"{self.url}/hub/api/", timeout=5).ok:
                    return
            except requests.ConnectionError:
                pass
            time.sleep(0.5)
        raise AssertionError("jupyterhub did not answer:\n" + self.log.read_text()[-4000:])

    def proxy_pid(self) -> int | None:
        try:
            return int((self.state / "jupyterhub-proxy.pid").read_text())
        except (OSError, ValueError):
            return None

    def hub_pids(self) -> list[int]:
        """The bash of the hub-start block and the jupyterhub it runs (its session)."""
        if self.proc is None:
            return []
        return [p for p in processes_of(0) if _sid(p) == self.proc.pid]

    def stop(self) -> None:
        """SIGTERM to the hub (it stops the proxy; the servers it leaves running, as
        configured); SIGKILL after 60 s."""
        if self.proc is None:
            return
        proxy = self.proxy_pid()
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        deadline = time.monotonic() + 30
        while self.hub_pids() and time.monotonic() < deadline:
            time.sleep(0.2)
        if proxy is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(proxy, signal.SIGTERM)
        self.proc = None


def _sid(pid: int) -> int | None:
    try:
        return os.getsid(pid)
    except OSError:
        return None


class User:
    """One account on the hub: logs in with its password (PAM), asks the hub's REST API
    for its own token and server, and talks to that server through the proxy."""

    def __init__(self, hub: Hub, acct: Account):
        self.hub, self.acct, self.name = hub, acct, acct.name
        self.session = requests.Session()
        self.token: str | None = None

    # -- the hub --
    def login(self) -> None:
        s = self.session
        s.get(f"{self.hub.url}/hub/login", timeout=30).raise_for_status()
        r = s.post(f"{self.hub.url}/hub/login",
                   data={"username": self.name, "password": self.acct.password,
                         "_xsrf": s.cookies.get("_xsrf", "")},
                   allow_redirects=False, timeout=60)
        if r.status_code != 302:
            raise AssertionError(f"login of {self.name} refused: {r.status_code} {r.text[:300]}")
        r = s.post(f"{self.hub.url}/hub/api/users/{self.name}/tokens",
                   json={"note": "somabot hub test", "expires_in": 3600},
                   headers={"X-XSRFToken": s.cookies.get("_xsrf", "")}, timeout=30)
        if r.status_code != 201:
            raise AssertionError(f"token for {self.name}: {r.status_code} {r.text[:300]}")
        self.token = r.json()["token"]

    @property
    def auth(self) -> dict:
        return {"Authorization": f"token {self.token}"}

    def hub_api(self, method: str, path: str, **kw) -> requests.Response:
        return requests.request(method, f"{self.hub.url}/hub/api{path}", headers=self.auth,
                                timeout=60, **kw)

    def start_server(self) -> None:
        r = self.hub_api("POST", f"/users/{self.name}/server")
        if r.status_code not in (201, 202):
            raise AssertionError(f"starting {self.name}'s server: {r.status_code} {r.text}")

    def server_ready(self) -> bool:
        r = self.hub_api("GET", f"/users/{self.name}")
        r.raise_for_status()
        server = r.json().get("servers", {}).get("")
        return bool(server and server.get("ready"))

    def stop_server(self) -> None:
        self.hub_api("DELETE", f"/users/{self.name}/server")

    def server_exists(self) -> bool:
        r = self.hub_api("GET", f"/users/{self.name}")
        r.raise_for_status()
        return bool(r.json().get("servers", {}).get(""))

    # -- the user's own server, behind the proxy --
    def server(self, method: str, path: str, owner: str | None = None,
               **kw) -> requests.Response:
        return requests.request(method, f"{self.hub.url}/user/{owner or self.name}{path}",
                                headers=self.auth, timeout=300, allow_redirects=False, **kw)

    def nbgrader(self, action: str, assignment: str, course: str = "somabot") -> list[dict]:
        """An action of the Assignments tab (fetch, submit, fetch_feedback) through the
        nbgrader server extension; returns the assignment list it answers."""
        r = self.server("POST", f"/assignments/{action}",
                        json={"course_id": course, "assignment_id": assignment})
        r.raise_for_status()
        out = r.json()
        if not out.get("success"):
            raise AssertionError(f"{action} as {self.name} failed: {out.get('value')}")
        return out["value"]

    def assignments(self, course: str = "somabot") -> list[dict]:
        r = self.server("GET", "/assignments", params={"course_id": course})
        r.raise_for_status()
        out = r.json()
        assert out["success"], out
        return out["value"]

    def read_notebook(self, path: str) -> dict:
        r = self.server("GET", f"/api/contents/{path}", params={"content": "1"})
        r.raise_for_status()
        return r.json()["content"]

    def write_notebook(self, path: str, nb: dict) -> None:
        r = self.server("PUT", f"/api/contents/{path}",
                        data=json.dumps({"type": "notebook", "format": "json", "content": nb}))
        r.raise_for_status()

    def run_code(self, code: str, timeout: float = 120) -> tuple[str, str | None]:
        """Run ``code`` in a new kernel of this user's own server (REST + websocket
        through the proxy); returns (stdout, the error's name or None)."""
        kernel = self.start_kernel()
        try:
            out, error, state = self.execute(kernel, code, timeout)
            assert state == "ok", f"{self.name}'s kernel {state} running {code[:80]!r}"
            return out, error
        finally:
            self.server("DELETE", f"/api/kernels/{kernel}")

    def start_kernel(self) -> str:
        r = self.server("POST", "/api/kernels", json={"name": "python3"})
        assert r.status_code == 201, (r.status_code, r.text[:300])
        return r.json()["id"]

    def kernel(self, kernel: str) -> dict:
        r = self.server("GET", f"/api/kernels/{kernel}")
        r.raise_for_status()
        return r.json()

    def execute(self, kernel: str, code: str, timeout: float = 120
                ) -> tuple[str, str | None, str]:
        """Run ``code`` in a running kernel of this user's server; returns (stdout, the
        error's name or None, "ok" or "died" if the kernel died meanwhile)."""
        import uuid

        import websocket

        ws_url = self.hub.url.replace("http://", "ws://") + (
            f"/user/{self.name}/api/kernels/{kernel}/channels")
        ws = websocket.create_connection(ws_url, header=[f"Authorization: token {self.token}"],
                                         timeout=timeout)
        try:
            msg_id = uuid.uuid4().hex
            ws.send(json.dumps({
                "header": {"msg_id": msg_id, "username": self.name, "session": uuid.uuid4().hex,
                           "msg_type": "execute_request", "version": "5.3"},
                "parent_header": {}, "metadata": {}, "channel": "shell",
                "content": {"code": code, "silent": False, "store_history": False,
                            "user_expressions": {}, "allow_stdin": False,
                            "stop_on_error": True}}))
            out, error, replied, idle = [], None, False, False
            deadline = time.monotonic() + timeout
            # Done when the shell's reply and iopub's "idle" are both in: the channels
            # are not ordered with each other, the output may come after the reply.
            while not (replied and idle):
                if time.monotonic() > deadline:
                    raise AssertionError(f"no reply from {self.name}'s kernel in {timeout} s")
                msg = json.loads(ws.recv())
                kind = msg["header"]["msg_type"]
                if kind == "status" and msg["content"]["execution_state"] in ("restarting",
                                                                               "dead"):
                    return "".join(out), error, "died"  # the server says so, no parent
                if msg.get("parent_header", {}).get("msg_id") != msg_id:
                    continue
                if kind == "stream":
                    out.append(msg["content"]["text"])
                elif kind == "error":
                    error = msg["content"]["ename"]
                elif kind == "execute_reply":
                    replied = True
                elif kind == "status" and msg["content"]["execution_state"] == "idle":
                    idle = True
            return "".join(out), error, "ok"
        finally:
            ws.close()

    def terminal(self, command: str, timeout: float = 60) -> str:
        """Open a JupyterLab terminal (REST + websocket), type ``command``, return what
        the terminal showed until the marker after it; the terminal is closed after."""
        import websocket

        r = self.server("POST", "/api/terminals")
        assert r.status_code == 200, (r.status_code, r.text[:300])
        name = r.json()["name"]
        ws_url = self.hub.url.replace("http://", "ws://") + (
            f"/user/{self.name}/terminals/websocket/{name}")
        ws = websocket.create_connection(ws_url, header=[f"Authorization: token {self.token}"],
                                         timeout=timeout)
        try:
            marker = "SOMABOT-" + uuid_hex()
            ws.send(json.dumps(["stdin", f"{command}; echo {marker[:8]}''{marker[8:]}\r"]))
            seen, deadline = "", time.monotonic() + timeout
            while marker not in seen:
                if time.monotonic() > deadline:
                    raise AssertionError(f"terminal of {self.name} showed:\n{seen[-2000:]}")
                msg = json.loads(ws.recv())
                if msg[0] == "stdout":
                    seen += msg[1]
            return seen
        finally:
            ws.close()
            self.server("DELETE", f"/api/terminals/{name}")


def uuid_hex() -> str:
    import uuid

    return uuid.uuid4().hex


@dataclass
class Site:
    """One class set up by the guide: its site values, accounts, users, hub."""

    tag: str
    root: Path
    values: dict
    accounts: dict[str, Account]
    names: dict[str, str]
    hub: Hub | None = None
    users: dict[str, User] | None = None

    @property
    def venv(self) -> Path:
        return Path(self.values["COURSE_ENV"])

    @property
    def etc(self) -> Path:
        return Path(self.values["ETC"])

    @property
    def exchange(self) -> Path:
        return Path(self.values["EXCHANGE"])

    @property
    def site(self) -> Path:
        return Path(self.values["SITE"])

    @property
    def state(self) -> Path:
        return self.site / "hub"

    @property
    def course(self) -> Path:
        return self.site / "class" / "course"

    def home_course(self, role: str) -> Path:
        """The course as an instructor or grader reaches it: ~/somabot/course."""
        return self.accounts[role].home / "somabot" / "course"

    def env_of(self, role: str) -> dict:
        kind = "instructor" if role in ("teacher", "grader") else "student"
        return user_env(self.accounts[role], self.venv,
                        f"{self.etc / kind}:{self.etc / 'common'}",
                        {"SOMABOT_EXCHANGE": str(self.exchange)})

    def run(self, role: str, argv: list[str], cwd: Path | None = None, **kw):
        """``argv`` as that account, staff with umask 007 in their course, as the guide's
        ``runuser -u NAME`` (or their JupyterLab terminal) does."""
        staff = role in ("teacher", "grader")
        cwd = cwd or (self.home_course(role) if staff else self.accounts[role].home)
        return run_as(self.accounts[role], argv, cwd, self.env_of(role),
                      umask=0o007 if staff else 0o022, **kw)

    def nbgrader(self, role: str, *args: str, timeout: float = 900):
        return self.run(role, [str(self.venv / "bin" / "nbgrader"), *args], timeout=timeout)


def set_up_class(prefix: str, students: list[str], course_env: Path, *, memory: str = "2G",
                 tasks: int = 512) -> Site:
    """The guide's steps 1-5 for an instructor ``<prefix><tag>-teach``, a grader
    ``...-ta`` and ``...-<student>`` for each student, in a fresh temporary site. On
    failure everything made so far is removed (then the error is raised)."""
    tag = secrets.token_hex(2)
    root = Path(tempfile.mkdtemp(prefix="somabot-hub-"))
    root.chmod(0o755)  # the accounts reach the course environment and config here
    names = {"teacher": f"{prefix}{tag}-teach", "grader": f"{prefix}{tag}-ta",
             **{s: f"{prefix}{tag}-{s}" for s in students}}
    values = {
        "SRC": str(source_copy(root / "src")), "SITE": str(root / "site"),
        "COURSE_ENV": str(course_env), "PYTHON": course_python(), "ETC": str(root / "etc"),
        "EXCHANGE": str(root / "exchange"), "INSTRUCTOR": names["teacher"],
        "GRADERS": names["grader"], "GRADERS_GROUP": f"{prefix}{tag}-graders",
        "MEMORY": memory, "TASKS": str(tasks), "PORT": str(free_port()),
        "HUB_API_PORT": str(free_port()), "PROXY_API_PORT": str(free_port()),
    }
    site = Site(tag, root, values, {}, names)
    try:
        site.site.mkdir()
        passwords = {role: secrets.token_urlsafe(12) for role in names}
        with open(site.site / "roster.csv", "w") as fh:
            fh.write("id,first_name,last_name,email\n")
            for s in students:
                fh.write(f"{names[s]},{s.capitalize()},Tester,{s}@example.edu\n")
        (site.site / "passwords.txt").write_text(
            "".join(f"{names[r]}:{p}\n" for r, p in passwords.items()))
        try:
            run_guide_setup(values, root / "setup.log")
        finally:
            for role, name in names.items():
                with contextlib.suppress(KeyError):
                    site.accounts[role] = account(name, passwords[role])
        return site
    except BaseException:
        tear_down(site)
        raise


def start_hub(site: Site) -> None:
    site.hub = Hub(site.values, site.state, site.root / "jupyterhub.log")
    site.users = {}
    for role, acct in site.accounts.items():
        site.users[role] = User(site.hub, acct)
        site.users[role].login()


def spawn_all(site: Site, roles: set[str] | None = None, timeout: float = 300) -> None:
    roles = set(site.users) if roles is None else roles
    for role in roles:
        site.users[role].start_server()
    wait_ready(site, roles, timeout)


def wait_ready(site: Site, roles: set[str], timeout: float = 300) -> None:
    deadline = time.monotonic() + timeout
    waiting = set(roles)
    while waiting and time.monotonic() < deadline:
        waiting = {r for r in waiting if not site.users[r].server_ready()}
        time.sleep(1)
    assert not waiting, f"servers not ready: {waiting}\n" + site.hub.log.read_text()[-3000:]


def tear_down(site: Site) -> None:
    """Servers, hub, accounts, group, files: everything the site made."""
    try:
        users = [u for u in (site.users or {}).values() if u.token and _has_server(u)]
        for u in users:
            with contextlib.suppress(Exception):
                u.stop_server()
        # The hub leaves running servers running when it stops: wait for them to go.
        deadline = time.monotonic() + 90
        while users and time.monotonic() < deadline:
            with contextlib.suppress(Exception):
                users = [u for u in users if u.server_exists()]
            time.sleep(0.5)
        if site.hub is not None:
            site.hub.stop()
    finally:
        for acct in site.accounts.values():
            remove_account(acct)
            for d in server_cgroups(acct.name):  # only if a test failed half-way
                with contextlib.suppress(OSError):
                    d.rmdir()
        remove_group(site.values["GRADERS_GROUP"])
        shutil.rmtree(site.root, ignore_errors=True)


def _has_server(user: User) -> bool:
    try:
        return user.server_exists()
    except Exception:
        return False


def server_cgroups(name: str | None = None) -> list[Path]:
    """The cgroup folders of the hub's servers (of one user, or of all) on this machine."""
    sys.path.insert(0, str(HUB_DIR))
    from somabot_hub import cgroups

    pattern = cgroups.PREFIX + (name or "*")
    return [p for p in Path("/sys/fs/cgroup").rglob(pattern) if p.is_dir()]
