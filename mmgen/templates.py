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

__all__ = ["template_dir", "render"]


@functools.cache
def template_dir() -> Path:
    """The folder holding the templates (raises FileNotFoundError if none)."""
    packaged = importlib.resources.files("mmgen") / "codegen_templates"
    candidates = [Path(str(packaged)), Path(__file__).resolve().parent.parent / "codegen_templates"]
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
    """Render template ``name`` (a path relative to the template folder)."""
    return _env().get_template(name).render(**context)
