"""Every public function documents its parameters (numpydoc), as python-control checks.

"Public" is what a stage exports in ``__all__`` and the public methods of
the classes it exports. A parameter counts as documented when the
docstring's Parameters section names it (``name : type`` or
``a, b : type``); dataclass fields are documented in the class's
Parameters or Attributes section.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re

import pytest

import mmgen

MODULES = sorted({m.name for m in pkgutil.walk_packages(mmgen.__path__, "mmgen.")
                  if not m.name.endswith("__main__") and ".pinocchio" not in m.name} | {"mmgen"})


def _documented(doc: str) -> set[str]:
    """Names listed in the Parameters/Attributes sections of a numpydoc docstring."""
    names, section = set(), None
    lines = inspect.cleandoc(doc).splitlines()
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if re.fullmatch(r"-{3,}", nxt.strip()):
            section = line.strip()
            continue
        if section in ("Parameters", "Attributes", "Other Parameters") and line and not line.startswith(" "):
            head = line.split(" : ")[0] if " : " in line else line
            names |= {n.strip().lstrip("*") for n in head.split(",")}
    return names


def _public_callables():
    seen = set()
    for modname in MODULES:
        mod = importlib.import_module(modname)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or id(obj) in seen:
                continue
            if not getattr(obj, "__module__", "").startswith("mmgen"):
                continue
            seen.add(id(obj))
            yield f"{obj.__module__}.{obj.__qualname__}", obj
            if inspect.isclass(obj):
                for mname, meth in vars(obj).items():
                    if isinstance(meth, (staticmethod, classmethod)):
                        meth = meth.__func__
                    if mname.startswith("_") or not inspect.isfunction(meth):
                        continue
                    yield f"{obj.__module__}.{obj.__qualname__}.{mname}", meth


CALLABLES = list(_public_callables())


def _parameters(obj) -> list[str]:
    if inspect.isclass(obj):
        if dataclasses.is_dataclass(obj):
            return [f.name for f in dataclasses.fields(obj) if f.init]
        obj = obj.__init__
        if obj is object.__init__:
            return []
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")
            and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


@pytest.mark.parametrize("qualname,obj", CALLABLES, ids=[c[0] for c in CALLABLES])
def test_public_callable_documents_its_parameters(qualname, obj):
    doc = inspect.getdoc(obj)
    assert doc, f"{qualname} has no docstring"
    params = _parameters(obj)
    if not params:
        return
    missing = [p for p in params if p not in _documented(doc)]
    assert not missing, f"{qualname}: parameters {missing} are not in its docstring's Parameters section"


def test_the_check_finds_public_callables():
    """The walk must see the API, or the test above checks nothing."""
    names = {q.rsplit(".", 1)[-1] for q, _ in CALLABLES}
    assert {"load_robot", "emit", "compare", "Simulator", "build_dynamics"} <= names
