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

from ..functions import Port, c_name, casadi_name
from .capi import gain_layout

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


def _dims(port: Port, n: int | None, gains_macro: str, nq: int | None = None) -> str:
    """A port's shape in the header's size macros (``NQ x NQ``, ``NV``, ``NP``, ``NTSMC_NGAIN``), or ``""``.

    ``n`` is the velocity size; ``nq``, where it differs, the configuration size (``NQ``, and ``n`` is ``NV``).
    """
    if port.name == "p":
        return "NP"
    if port.name == "gains" and gains_macro:
        return gains_macro
    rows, cols = port.shape
    if nq is None or nq == n:
        sym = ["NQ" if (d == n and n is not None) else str(d) for d in (rows, cols)]
    else:
        sym = ["NV" if d == n else "NQ" if (d == nq and port.name == "q") else str(d) for d in (rows, cols)]
    if "NQ" not in sym and "NV" not in sym:
        return ""
    return sym[0] if cols == 1 else f"{sym[0]} x {sym[1]}"


def function_context(prefix: str, entry, function=None, *, nv: int | None = None, **extra) -> dict:
    """What every template needs to know of one registered function.

    Parameters
    ----------
    prefix : str
        The robot name.
    entry : mmgen.functions.Entry
    function : casadi.Function or None
        The function as emitted (for its work sizes); default ``entry.function``.
    nv : int or None
        The robot's velocity size, where it differs from the size of q (for the shapes of
        functions of q alone, such as M); default: taken from the entry's ports.
    **extra
        Added to the context (``file``, ``example`` values, ...); a key
        given here replaces the computed one.

    Returns
    -------
    dict
        ``name``, ``wrapper`` (the C function users call), ``cname``
        (CasADi's entry point), ``aliases`` (deprecated C names), ``doc``,
        ``inputs`` (the C function's: for a controller whose law derives a
        gain, ``gains`` is shorter than the registry's),
        ``casadi_inputs`` (the registry's, which the entry point takes),
        ``outputs``, ``gains`` (the :class:`~mmgen.codegen.capi.GainLayout`
        of a controller, else None), ``dims`` (port name -> its shape in
        the header's size macros, or ``""``), the work sizes ``sz_arg``,
        ``sz_res``, ``sz_iw``, ``sz_w`` (the function's own; :func:`mmgen.codegen.emit`
        replaces them with the generated code's) and ``locals`` (its
        intermediates, one real each).
    """
    g = entry.function if function is None else function
    n = next((p.shape[0] for p in entry.inputs if p.name in ("qd", "tau")),
             next((p.shape[0] for p in entry.inputs if p.name == "q"), None))
    nq = next((p.shape[0] for p in entry.inputs if p.name == "q"), None)
    if nv is not None and nq is not None:
        n = nv
    gports = [p for p in entry.inputs if p.name == "gains"]
    layout = gain_layout(entry.name, n, gports[0].size) if (n is not None and gports) else None
    inputs = entry.inputs
    gains_macro = ""
    if layout is not None:
        gains_macro = f"{entry.name.upper()}_NGAIN"
        doc = ", ".join(f"{'p/q' if p.name == 'ratio' else p.name} ({'NQ' if p.per_joint else 1})"
                        for p in layout.parts)
        inputs = tuple(Port("gains", (layout.size, 1), f"layout {gains_macro.replace('_NGAIN', '_GAIN_*')} below",
                            doc, tuple(float(x) for x in layout.defaults)) if p.name == "gains" else p
                       for p in entry.inputs)
    dims = {p.name: _dims(p, n, gains_macro, nq) for p in (*inputs, *entry.outputs)}
    return {"name": entry.name, "wrapper": c_name(prefix, entry.name), "cname": casadi_name(prefix, entry.name),
            "aliases": [c_name(prefix, a) for a in entry.deprecated_aliases], "doc": entry.doc,
            "inputs": inputs, "casadi_inputs": entry.inputs, "outputs": entry.outputs, "gains": layout,
            "dims": dims, "sz_arg": g.sz_arg(), "sz_res": g.sz_res(), "sz_iw": g.sz_iw(), "sz_w": g.sz_w(),
            "locals": g.sz_w(), **extra}
