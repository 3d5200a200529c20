"""Stage 5, codegen: registries of CasADi functions become C.

Enters: a :class:`~mmgen.model.ModelInfo` (name, joints, parameter layout)
and a :class:`~mmgen.functions.Registry`.
Leaves: a deterministic tree of C files with header, wrappers and manifest
(:func:`emit`; only :func:`write` and :func:`check` touch the disk),
self-contained target folders (:func:`export`), and compiled shared
libraries from a content-addressed cache (:func:`compiled_functions`; a function
with its derivatives for CasADi: :func:`differentiable_function`).
What the C API adds to CasADi's functions (gain layouts and defaults, work
and stack sizes, the ``fd_with_friction`` helper) is described by
:mod:`mmgen.codegen.capi`, whose :func:`evaluate_c_api` computes the C
functions' results in Python for checking them.
Templates in ``codegen_templates/`` are glue only; the math is CasADi's.
"""

from .build import (
                    CFLAGS,
                    DifferentiableFunctions,
                    build_shared_library,
                    cache_dir,
                    check_toolchain,
                    code_fingerprint,
                    compiled_functions,
                    compiled_library,
                    compiled_source,
                    differentiable_function,
                    find_compiler,
)
from .capi import HELPERS, GainLayout, GainPart, evaluate_c_api, gain_layout
from .emit import (
                    PRECISIONS,
                    CheckResult,
                    Tree,
                    banner,
                    check,
                    emit,
                    explain,
                    function_source,
                    ownership,
                    read_manifest,
                    write,
)
from .export import TARGETS, example_inputs, export, export_tree
from .templates import function_context, render, template_dir

__all__ = ["ownership", "emit", "write", "check", "explain", "read_manifest", "Tree", "CheckResult", "function_source",
           "banner",
           "PRECISIONS", "export", "export_tree", "example_inputs", "TARGETS", "compiled_functions",
           "compiled_source", "compiled_library",
           "differentiable_function", "DifferentiableFunctions", "build_shared_library", "cache_dir",
           "code_fingerprint",
           "check_toolchain",
           "find_compiler", "CFLAGS", "render", "template_dir", "function_context", "gain_layout", "GainLayout",
           "GainPart", "evaluate_c_api", "HELPERS"]
