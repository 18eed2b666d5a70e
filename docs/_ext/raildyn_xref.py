"""Resolve raildyn's cross-references the way its docstrings write them.

The docstrings name objects as a user imports them: re-exported from a package
(``raildyn.results.Results`` for ``raildyn.results.dataset.Results``,
``raildyn.simulate``) or by their short name within the package
(``:class:`ContactError```). The API pages document each object once, in the
module that defines it. This extension, on Sphinx's ``missing-reference``
event, resolves such a reference

1. by importing it and following it to its defining module, or else
2. by the one documented raildyn object whose dotted name ends with it.

A reference that matches no object, or several, is left unresolved and, with
``nitpicky = True`` and ``-W``, fails the build: a renamed function or a typo in a
docstring is caught.
"""

from __future__ import annotations

import importlib

from sphinx.util.nodes import make_refnode


def real_name(target: str) -> str | None:
    """The defining module's dotted name of ``target`` (importable), or None."""
    parts = target.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for name in parts[cut:]:
                obj = getattr(obj, name)
        except AttributeError:
            return None
        module = getattr(obj, "__module__", None)
        qualname = getattr(obj, "__qualname__", None)
        if module and qualname:
            return f"{module}.{qualname}"
        return getattr(obj, "__name__", None) if cut == len(parts) else None
    return None


def _shared(a: str, b: str) -> int:
    """Number of leading dotted components ``a`` and ``b`` have in common."""
    count = 0
    for x, y in zip(a.split("."), b.split("."), strict=False):
        if x != y:
            break
        count += 1
    return count


def nearest(target: str, objects, module: str) -> str | None:
    """The documented raildyn object ending with ``.target`` nearest ``module``, if one is.

    Among several, the one sharing the most leading components with the module the
    reference is written in wins; a tie leaves the reference unresolved.
    """
    suffix = "." + target.lstrip(".~")
    matches = [n for n in objects if n.startswith("raildyn.") and n.endswith(suffix)]
    if not matches:
        return None
    ranked = sorted(matches, key=lambda n: _shared(n, module), reverse=True)
    if len(ranked) > 1 and _shared(ranked[0], module) == _shared(ranked[1], module):
        return None
    return ranked[0]


def resolve(app, env, node, contnode):
    """``missing-reference`` handler for the Python domain (see the module docstring)."""
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    objects = env.get_domain("py").objects
    name = None
    if target.startswith("raildyn"):
        found = real_name(target)
        if found in objects:
            name = found
    if name is None:
        name = nearest(target, objects, node.get("py:module") or "")
        if name is None:
            return None
    entry = objects[name]
    return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, name)


def setup(app):
    app.connect("missing-reference", resolve)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
