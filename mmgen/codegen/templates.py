"""Locating and rendering the templates in ``codegen_templates/``.

Templates are glue (headers, wrappers, harnesses, build files); the math is
always in CasADi-generated code. A wheel carries the folder inside the
package (``mmgen/codegen_templates``, see pyproject.toml); a source checkout
or editable install finds it at the top of the repository.
"""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

import jinja2

from ..functions import c_name, casadi_name

__all__ = ["template_dir", "render", "function_context"]


@functools.cache
def template_dir() -> Path:
    """The folder holding the templates (raises FileNotFoundError if none)."""
    packaged = importlib.resources.files("mmgen") / "codegen_templates"
    candidates = [Path(str(packaged)), Path(__file__).resolve().parents[2] / "codegen_templates"]
    for c in candidates:
        if (c / "c").is_dir():
            return c
    raise FileNotFoundError(
        "mmgen's code-generation templates are missing; looked in "
        + ", ".join(str(c) for c in candidates) + ". Reinstall mmgen (pip install .).")


@functools.cache
def _env() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_dir())),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )


def render(name: str, context: dict) -> str:
    """Render template ``name`` (a path relative to the template folder).

    Parameters
    ----------
    name : str
        For example ``"c/robot.in.h"``.
    context : dict
        The template's variables (missing ones are an error).
    """
    return _env().get_template(name).render(**context)


def function_context(prefix: str, entry, function=None, **extra) -> dict:
    """What every template needs to know of one registered function.

    Parameters
    ----------
    prefix : str
        The robot name.
    entry : mmgen.functions.Entry
    function : casadi.Function or None
        The function as emitted (for its work sizes); default ``entry.function``.
    **extra
        Added to the context (``file``, ``example`` values, ...).

    Returns
    -------
    dict
        ``name``, ``wrapper`` (the C function users call), ``cname``
        (CasADi's entry point), ``aliases`` (deprecated C names), ``doc``,
        ``inputs``, ``outputs`` and the work sizes ``sz_arg``, ``sz_res``,
        ``sz_iw``, ``sz_w``.
    """
    g = entry.function if function is None else function
    return {"name": entry.name, "wrapper": c_name(prefix, entry.name), "cname": casadi_name(prefix, entry.name),
            "aliases": [c_name(prefix, a) for a in entry.deprecated_aliases], "doc": entry.doc,
            "inputs": entry.inputs, "outputs": entry.outputs, "sz_arg": g.sz_arg(), "sz_res": g.sz_res(),
            "sz_iw": g.sz_iw(), "sz_w": g.sz_w(), **extra}
