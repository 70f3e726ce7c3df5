"""The hub's own pieces for a somabot class: per-server cgroups (:mod:`.cgroups`) and
the spawner that puts every single-user server in one (:mod:`.spawner`).

They live beside ``jupyterhub_config.py``, not in the somabot library: the spawner
subclasses JupyterHub's, and the library never imports JupyterHub.
"""
