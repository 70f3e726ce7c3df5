"""The Dask cluster a class is graded on, open only to its own processes.

**A local cluster** (the default): a scheduler and one worker per core *in this
process*, speaking to each other in-process (``inproc://``): Dask listens on no TCP port
at all, so another local user (a student with a terminal on the same machine) has
nothing to connect to, let alone run code as the instructor. The workers are threads
that wait; each submission is graded in a process of its own
(:mod:`somabot.grading.task`), forked from one fork server that imports what grading
needs once. Worker processes would each import distributed, start a fork server of
their own and talk TLS to the scheduler: seconds of start-up and core-seconds of work
that compete with the grading on the same cores, for no isolation the grading process
does not already give. distributed still opens an HTTP server for the scheduler and
each worker; they listen on 127.0.0.1 and, with no routes configured
(``distributed.scheduler.http.routes`` and ``distributed.worker.http.routes`` empty),
serve nothing, so there is no dashboard unless it is asked for.

**An existing cluster**, by its scheduler's address: ``tls://`` with the instructor's
credentials (``tls_ca_file``, ``tls_cert``, ``tls_key``: the files the cluster's
scheduler and workers were started with, as ``dask scheduler --tls-ca-file ...`` takes
them), or dask's own ``distributed.comm.tls`` configuration. A plain ``tcp://``
scheduler is refused unless ``insecure`` is asked for: anyone who can reach it can run
code on its workers. Its workers must not be daemonic processes
(``distributed.worker.daemon: false``): each submission is graded in a process of its
own, which a daemonic process cannot start.

The local scheduler gives a worker a submission only when it has a free thread
(``distributed.scheduler.worker-saturation`` 1.0): a submission queued behind one that
runs to its time limit would otherwise wait there while another worker is idle. An
existing cluster's scheduler follows its own configuration; start it with
``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0`` for the same.
"""

from __future__ import annotations

import contextlib
import logging
import os
import threading
from collections.abc import Iterator
from dataclasses import dataclass

from somabot.errors import InputError, SomabotError


class ClassGradingError(SomabotError):
    """The class could not be graded at all (not one submission's failure)."""


#: dask settings of the local cluster (and of the driver's side of any cluster).
LOCAL_SETTINGS = {
    "distributed.scheduler.allowed-failures": 1,  # a task whose worker died: once more
    "distributed.scheduler.worker-saturation": 1.0,  # no task queued behind a long one
    "distributed.scheduler.http.routes": (),  # no dashboard, no /info, no /json
    "distributed.worker.http.routes": (),
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.worker.profile.enabled": False,
}


@dataclass(frozen=True)
class ExternalCluster:
    """How to reach a cluster somabot did not start."""

    address: str
    tls_ca_file: str | None = None
    tls_cert: str | None = None
    tls_key: str | None = None
    insecure: bool = False

    def security(self):
        """The distributed ``Security`` to connect with, or :class:`InputError` when the
        address and the credentials do not go together."""
        from distributed.security import Security

        scheme = self.address.split("://", 1)[0] if "://" in self.address else "tcp"
        files = (self.tls_ca_file, self.tls_cert, self.tls_key)
        if scheme == "tls":
            for path in files:
                if path is not None and not os.path.isfile(path):
                    raise InputError(f"no TLS credential file {path}")
            if any(files) and not all(files):
                raise InputError("a TLS scheduler needs all three of --tls-ca-file, "
                                 "--tls-cert and --tls-key")
            if all(files):
                return Security(tls_ca_file=self.tls_ca_file, tls_client_cert=self.tls_cert,
                                tls_client_key=self.tls_key, require_encryption=True)
            security = Security()  # dask's own distributed.comm.tls configuration
            if not (security.tls_ca_file and security.tls_client_cert):
                raise InputError("a tls:// scheduler needs --tls-ca-file, --tls-cert and "
                                 "--tls-key (the files the cluster was started with), or "
                                 "dask's distributed.comm.tls configuration")
            return security
        if any(files):
            raise InputError(f"TLS credentials were given, but the scheduler address "
                             f"{self.address} is not tls://")
        if not self.insecure:
            raise InputError(
                f"the scheduler at {self.address} would be reached without TLS, and anyone "
                "who can reach it can run code on its workers: give its tls:// address "
                "and --tls-ca-file, --tls-cert, --tls-key (the files the cluster was "
                "started with), or pass --insecure to use it anyway")
        return Security()


@contextlib.contextmanager
def cluster_client(workers: int | None, external: ExternalCluster | None) -> Iterator:
    """A Dask client of a new local cluster (see the module doc) or of ``external``."""
    import dask
    from distributed import Client

    with dask.config.set(LOCAL_SETTINGS):
        if external is not None:
            security = external.security()
            try:
                client = Client(external.address, timeout="10s", security=security)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                raise InputError(f"cannot reach the Dask scheduler at {external.address} "
                                 f"({type(exc).__name__}: {exc})") from None
            try:
                yield client
            finally:
                client.close()
            return
        yield from _local_client(workers)


def _local_client(workers: int | None) -> Iterator:
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=False, dashboard_address="127.0.0.1:0",
                           worker_dashboard_address="127.0.0.1:0",
                           scheduler_kwargs={"dashboard": False},
                           silence_logs=logging.ERROR)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def ready_workers(client, external: ExternalCluster | None, *, unsafe: bool) -> int:
    """The number of workers, once there is one and every worker can grade: each is
    asked through a grading process of its own (a cluster without bubblewrap fails here
    once, not per submission), which also starts its fork server before the first
    submission."""
    from somabot.grading.task import can_fork_grading_processes, grading_process_problem

    if external is not None:
        try:
            client.wait_for_workers(1, timeout=60)
        except TimeoutError:
            raise InputError(f"the Dask scheduler at {external.address} has no workers "
                             "(none joined within 60 s)") from None
    for check, args in ((can_fork_grading_processes, ()),
                        (_without_blocking, (grading_process_problem, not unsafe))):
        problems = {why for why in client.run(check, *args).values() if why}
        if problems:
            hint = "" if unsafe or check is can_fork_grading_processes else \
                ". Fix that, or pass --unsafe to run student code without it"
            raise ClassGradingError(f"the Dask workers cannot grade: "
                                    f"{'; '.join(sorted(problems))}{hint}")
    return len(client.scheduler_info().get("workers", {}))


async def _without_blocking(check, *args):
    """``check(*args)`` in a thread: run on a worker's event loop (``Client.run`` awaits a
    coroutine function there), a check that waits seconds for a fork server to start
    would stop the worker's heartbeats -- and a local cluster's scheduler -- meanwhile."""
    import asyncio

    return await asyncio.to_thread(check, *args)


class InBackground:
    """Enter a context manager in a thread of its own (a cluster starts while the
    driver opens the course); :meth:`get` waits for it, :meth:`close` exits it."""

    def __init__(self, manager: contextlib.AbstractContextManager) -> None:
        self._stack = contextlib.ExitStack()
        self._value = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._enter, args=(manager,),
                                        name="somabot-cluster-start", daemon=True)
        self._thread.start()

    def _enter(self, manager) -> None:
        try:
            self._value = self._stack.enter_context(manager)
        except BaseException as exc:  # noqa: BLE001 - handed to get()
            self._error = exc

    def get(self):
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._value

    def close(self) -> None:
        self._thread.join()
        self._stack.close()
