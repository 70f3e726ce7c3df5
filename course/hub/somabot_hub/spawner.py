"""JupyterHub's local-process spawner, with each server in a cgroup of its own.

``LocalProcessSpawner`` runs each user's server as that Unix user and treats
``mem_limit`` as advisory (it only tells the server). :class:`CgroupSpawner` makes the
limits real: before the server's process drops root it joins a fresh cgroup
``somabot-server-<user>`` with ``mem_limit`` and ``tasks_limit`` set
(:mod:`somabot_hub.cgroups`); its kernels and terminals inherit it. When the server
stops -- asked to, or found dead by the hub's poll -- every process left in the cgroup
is killed and the cgroup removed. The cgroup's directories are part of the spawner's
state, so a hub restarted while servers run (``cleanup_servers = False``) still removes
them when those servers stop.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

from jupyterhub.spawner import LocalProcessSpawner
from traitlets import Integer

from somabot_hub.cgroups import Cgroup, CgroupError, Limits


class CgroupSpawner(LocalProcessSpawner):
    """A LocalProcessSpawner whose servers each run in their own cgroup."""

    tasks_limit = Integer(
        None, allow_none=True,
        help="Most tasks (processes and threads) the server and all it starts may have "
        "at once (pids.max); None: no limit.").tag(config=True)

    _cgroup: Cgroup | None = None

    def limits(self) -> Limits:
        return Limits(memory=self.mem_limit or None, tasks=self.tasks_limit)

    def make_preexec_fn(self, name):
        drop_root = super().make_preexec_fn(name)
        cgroup = self._cgroup

        def preexec():
            # Join first, as root: after the uid change the cgroup files are not writable.
            if cgroup is not None:
                cgroup.join()
            drop_root()

        return preexec

    async def start(self):
        try:
            self._cgroup = Cgroup.create(self.user.name, self.limits())
        except (CgroupError, OSError) as e:
            # Limits that cannot be enforced are not silently dropped: no server.
            raise RuntimeError(f"cannot make the cgroup for {self.user.name}'s server: {e}"
                               ) from None
        self.log.info("%s's server in %s (%s)", self.user.name,
                      ", ".join(map(str, self._cgroup.dirs)), self.limits())
        try:
            return await super().start()
        except BaseException:
            await self._remove_cgroup()
            raise

    async def poll(self):
        status = await super().poll()
        if status is not None:
            await self._remove_cgroup()  # the server died (OOM, crash): its kernels go too
        return status

    async def stop(self, now=False):
        await super().stop(now=now)
        await self._remove_cgroup()

    async def _remove_cgroup(self) -> None:
        if self._cgroup is None:
            return
        try:
            # Killing a fork bomb's last processes can take a moment: off the event loop.
            await asyncio.to_thread(self._cgroup.remove)
        except CgroupError as e:
            self.log.error("%s's cgroup: %s", self.user.name, e)
            return
        self.log.info("removed %s's cgroup", self.user.name)
        self._cgroup = None

    def get_state(self):
        state = super().get_state()
        if self._cgroup is not None:
            state["cgroup"] = [str(d) for d in self._cgroup.dirs]
        return state

    def load_state(self, state):
        super().load_state(state)
        if state.get("cgroup"):
            self._cgroup = Cgroup(tuple(Path(d) for d in state["cgroup"]))

