"""The class-grading cluster admits only its own processes.

A local cluster as ``somabot course autograde`` starts it: its scheduler and workers
live in the grading process and speak in-process, so Dask listens on no TCP port.
Another process -- as a student with a terminal on the grading machine would be -- finds
every port the cluster's process listens on (``/proc/net/tcp``, as the student would:
only distributed's HTTP servers) and tries each: Dask's protocol in plain TCP, Dask over
TLS with credentials of its own, and HTTP. None of it gets in, and no port serves a
dashboard or any page (distributed's ``/sitemap.json``, always there, lists no route
but itself).
"""

from __future__ import annotations

import contextlib
import ipaddress
import json
import os
import subprocess
import sys
import textwrap
import urllib.error
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from somabot.grading.cluster import cluster_client  # noqa: E402


def _descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            parent = int(stat.rsplit(")", 1)[1].split()[1])
            children.setdefault(parent, []).append(int(entry))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def _listening_ports(pids: set[int]) -> set[int]:
    """TCP ports in LISTEN state whose socket belongs to one of ``pids``."""
    inodes = set()
    for pid in pids:
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
        except OSError:
            continue
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # 0A: LISTEN
                ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


#: A client without the run's credentials, on each port: plain TCP, and TLS with
#: credentials of its own; one line per attempt ("refused" unless it got in).
ATTACK = textwrap.dedent("""
    import sys, threading
    from distributed import Client
    from distributed.security import Security

    def attempt(port, how, said):
        security = Security.temporary() if how == "tls" else None
        try:
            c = Client(f"{how}://127.0.0.1:{port}", timeout=5, security=security)
        except Exception as exc:
            said.append("refused: " + type(exc).__name__)
        else:
            said.append("connected: " + c.run_on_scheduler(lambda: "owned"))

    for port in sys.argv[1:]:
        for how in ("tcp", "tls"):
            said = []
            t = threading.Thread(target=attempt, args=(port, how, said), daemon=True)
            t.start()
            t.join(30)
            print(port, how, said[0] if said else "refused: no answer within 30 s",
                  flush=True)
""")


def _attack(ports: list[int]) -> list[str]:
    proc = subprocess.run([sys.executable, "-c", ATTACK, *map(str, ports)],
                          capture_output=True, text=True, timeout=600)
    lines = [ln for ln in proc.stdout.splitlines() if ln.split()[:1] and
             ln.split()[0].isdigit()]
    assert len(lines) == 2 * len(ports), (proc.stdout, proc.stderr[-2000:])
    return lines


def _http(port: int, path: str) -> object:
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=10) as r:
            if path == "/sitemap.json":  # distributed's list of the routes: none
                listed = set(json.loads(r.read())["paths"]) - {"/sitemap.json"}
                return "no routes" if not listed else r.status
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code
    except Exception as exc:  # noqa: BLE001 - anything but a page is fine
        return type(exc).__name__


def test_a_process_without_the_runs_credentials_cannot_connect():
    # ports this test process listened on before (a session's other servers, such as
    # the book tests' HTTP server) are not the cluster's
    before = _listening_ports(_descendants(os.getpid()) | {os.getpid()})
    with cluster_client(2, None) as client:
        assert client.scheduler.address.startswith("inproc://")
        info = client.scheduler_info()
        assert len(info["workers"]) == 2
        assert all(w.startswith("inproc://") for w in info["workers"])
        # the run itself works, in-process
        assert client.submit(sum, [1, 2], pure=False).result() == 3
        ports = _listening_ports(_descendants(os.getpid()) | {os.getpid()}) - before
        # the scheduler's and the workers' (empty) HTTP servers, nothing else
        assert 1 <= len(ports) <= 3, ports
        assert 8787 not in ports
        for line in _attack(sorted(ports)):
            assert line.split()[2] == "refused:", line
        for port in sorted(ports):
            for path in ("/", "/status", "/health", "/json/identity.json",
                         "/info/main/workers.html", "/metrics", "/sitemap.json"):
                assert _http(port, path) != 200, (port, path)


def test_the_cluster_listens_on_loopback_only():
    """Even the empty HTTP servers are out of reach of other machines."""
    before = _listening_addresses(os.getpid())
    with cluster_client(1, None):
        mine = _listening_addresses(os.getpid()) - before
    assert mine and all(host in ("127.0.0.1", "::1") for host, _ in mine), mine


def _listening_addresses(pid: int) -> set[tuple[str, int]]:
    """(host, port) of the TCP sockets ``pid`` listens on, IPv4 and IPv6."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        with contextlib.suppress(OSError):
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:
                host, port = fields[1].split(":")
                found.add((_host(host), int(port, 16)))
    return found


def _host(hexed: str) -> str:
    """/proc/net/tcp's address: 32-bit words in host (little-endian) order."""
    raw = b"".join(bytes.fromhex(hexed[k:k + 8])[::-1] for k in range(0, len(hexed), 8))
    return str(ipaddress.ip_address(raw))
