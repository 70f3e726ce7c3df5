"""Sphinx glue for the somabot book (a local extension, loaded from ``_config.yml``).

The API page renders the library's docstrings, which are written for readers of the
code: they name objects as the module itself sees them (``:class:`InputError``` in a
module that imports it from ``somabot.errors``), and use ``|G|`` for the size of a
group. Two small hooks make Sphinx read them the same way, without hiding real faults:

* a reference Sphinx cannot find is looked up as Python would look it up, in the
  namespace of the module whose docstring holds it. If that gives an object the book
  documents, the reference links to it; if it gives a real object the book does not
  document (module data without a doc comment, a matplotlib class), it is shown as
  code. Failing that, a bare name that matches exactly one documented object of the
  same package (``KinematicsError`` -> ``somabot.errors.KinematicsError``) links to
  it. A name that matches nothing stays unresolved, and the strict build (``-n -W``)
  fails on it, as it should.
* ``|word|`` in a docstring is text, not a reST substitution (none are defined).
* the pages' kernels are started with transport encryption (``_encrypted_kernels``).

* the numeric functions' numpydoc sections (``Parameters`` / ``Returns`` underlined
  with dashes) are turned into field lists by napoleon's parser -- for functions only,
  and with the types as text (``ndarray, shape (3, 3)`` is a description, not a class
  to link to); everything else is left as written.
"""

from __future__ import annotations

import importlib
import re

from docutils import nodes

_BARS = re.compile(r"(?<![\\|])\|(\w+)\|(?!_)")


def _lookup(module_name: str | None, target: str):
    """The object ``target`` names in module ``module_name`` (``None`` if there is none)."""
    target = target.lstrip("~.")
    candidates = []
    if module_name:
        candidates.append((module_name, target))
    candidates.append((None, target))
    for mod_name, dotted in candidates:
        parts = dotted.split(".")
        try:
            if mod_name:
                obj = importlib.import_module(mod_name)
            else:
                obj = importlib.import_module(parts[0])
                parts = parts[1:]
        except ImportError:
            # A dotted name such as matplotlib.figure.Figure: import its longest module.
            obj = None
            for k in range(len(parts) - 1, 0, -1):
                try:
                    obj = importlib.import_module(".".join(parts[:k]))
                    parts = parts[k:]
                    break
                except ImportError:
                    continue
            if obj is None:
                continue
        try:
            for p in parts:
                obj = getattr(obj, p)
        except AttributeError:
            continue
        return obj
    return None


def _resolve(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    module_name = node.get("py:module")
    class_name = node.get("py:class")
    obj = _lookup(module_name, f"{class_name}.{target}" if class_name else target)
    if obj is None and class_name:
        obj = _lookup(module_name, target)
    domain = env.get_domain("py")
    if obj is None:
        return _unique_in_package(app, env, domain, node, contnode, module_name, target)
    full = None
    if hasattr(obj, "__module__") and hasattr(obj, "__qualname__"):
        full = f"{obj.__module__}.{obj.__qualname__}"
    if full and full in domain.objects:
        new = node.deepcopy()
        new["reftarget"] = full
        new["refspecific"] = False
        for objtype in ("class", "exc", "func", "meth", "attr", "data", "obj"):
            ref = domain.resolve_xref(env, node["refdoc"], app.builder, objtype, full,
                                      new, contnode)
            if ref is not None:
                return ref
    # A real object the book does not document: show its name as code, unlinked.
    return nodes.literal(contnode.astext(), contnode.astext())


def _unique_in_package(app, env, domain, node, contnode, module_name, target):
    """Link a bare name to the one documented object of the package that has it."""
    if not module_name or "." in target.lstrip("~."):
        return None
    package = module_name.split(".")[0] + "."
    name = "." + target.lstrip("~.")
    matches = [full for full in domain.objects if full.startswith(package) and full.endswith(name)]
    if len(matches) != 1:
        return None  # unknown or ambiguous: leave it to Sphinx (a warning)
    new = node.deepcopy()
    new["reftarget"] = matches[0]
    new["refspecific"] = False
    for objtype in ("class", "exc", "func", "meth", "attr", "data", "obj"):
        ref = domain.resolve_xref(env, node["refdoc"], app.builder, objtype, matches[0],
                                  new, contnode)
        if ref is not None:
            return ref
    return None


def _plain_bars(app, what, name, obj, options, lines):
    for k, line in enumerate(lines):
        lines[k] = _BARS.sub(r"\\|\1\\|", line)


_SECTION = re.compile(r"\s*(Parameters|Returns)\s*$")


def _numpydoc_sections(app, what, name, obj, options, lines) -> None:
    if what not in ("function", "method"):
        return
    if not any(_SECTION.match(a) and set(b.strip()) == {"-"} for a, b in zip(lines, lines[1:])):
        return
    from sphinx.ext.napoleon import Config
    from sphinx.ext.napoleon.docstring import NumpyDocstring

    config = Config(napoleon_use_param=False, napoleon_use_rtype=False,
                    napoleon_preprocess_types=False)
    lines[:] = NumpyDocstring(lines, config, what=what, name=name, obj=obj).lines()


def _encrypted_kernels() -> None:
    """The kernels that run the pages talk to the build over CurveZMQ, not plain TCP.

    myst-nb starts each page's kernel through nbclient without any traitlets config, so
    jupyter_client's ``KernelManager.transport_encryption`` keeps its default,
    ``"disabled"``, and every kernel logs "Kernel is running over TCP without
    encryption". ``"auto"`` provisions keys whenever the kernelspec declares ``curve``
    (ipykernel's does); without CurveZMQ in pyzmq nothing changes."""
    import zmq
    from jupyter_client.manager import KernelManager

    if zmq.has("curve"):
        KernelManager.transport_encryption.default_value = "auto"


def setup(app):
    _encrypted_kernels()
    app.connect("missing-reference", _resolve)
    app.connect("autodoc-process-docstring", _plain_bars)
    app.connect("autodoc-process-docstring", _numpydoc_sections)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
