"""Self-contained source folders for a host or an embedded target.

:func:`export` writes the generated library (header, wrappers, one file per
function), an example ``main.c`` that evaluates every function once on
fixed inputs and prints the results, a plain Makefile and a CMakeLists.txt,
plus what a bare-metal target needs (start-up code, linker script) and a
CMake toolchain file for the cross targets. The folder builds with neither
Python nor CasADi installed. Before building anything, the Makefile (and the
CMake toolchain) check that the target's compiler is on PATH, that a
bare-metal compiler finds newlib, and for ``make run`` that the emulator is
installed, and otherwise stop with one line naming the Debian/Ubuntu
packages to install (:attr:`Target.cc_packages`).
"""

from __future__ import annotations

import hashlib
import logging
import shutil
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..functions import Entry, Registry
from ..model.info import ModelInfo
from .emit import Tree, emit, write
from .templates import render

__all__ = ["TARGETS", "Target", "export", "example_inputs", "export_tree"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Target:
    """A build target of :func:`export`.

    Attributes
    ----------
    name : str
    cc, ar, size : str
        The compiler, archiver and size tool the Makefile uses.
    cflags, ldflags : str
        Target flags added to the build.
    extra : tuple of (template, output file)
        Start-up code, linker script, CMake toolchain.
    run : str
        How to run the example program (an emulator for cross targets).
    cc_packages : str
        The Debian/Ubuntu packages that provide ``cc`` (and its C library);
        the Makefile and the CMake toolchain name them when ``cc`` is missing.
    runner, runner_packages : str
        The emulator that ``run`` starts (empty: none) and its packages.
    specs : str
        A GCC specs file the link needs (newlib's ``rdimon.specs``); the
        Makefile checks that ``cc`` finds it.
    """

    name: str
    cc: str
    ar: str
    size: str
    cflags: str
    ldflags: str
    extra: tuple[tuple[str, str], ...]   # (template, output file)
    run: str
    cc_packages: str = "gcc"
    runner: str = ""
    runner_packages: str = ""
    specs: str = ""

    def missing_tools(self) -> list[str]:
        """One line per tool of this target that is not on PATH, naming the packages to install."""
        out = []
        if shutil.which(self.cc) is None:
            out.append(f"{self.cc} not found: install it (Debian/Ubuntu: sudo apt-get install {self.cc_packages})")
        if self.runner and shutil.which(self.runner) is None:
            out.append(f"{self.runner} not found, needed by `make run`: install it "
                       f"(Debian/Ubuntu: sudo apt-get install {self.runner_packages})")
        return out


_QEMU_M4 = ("qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none "
            "-semihosting-config enable=on,target=native -kernel example.elf")

TARGETS = {
    "host": Target("host", "cc", "ar", "size", "", "", (), "./example.elf", cc_packages="gcc"),
    "cortex-m4": Target(
        "cortex-m4", "arm-none-eabi-gcc", "arm-none-eabi-ar", "arm-none-eabi-size",
        "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffunction-sections -fdata-sections",
        "-T mps2_an386.ld -nostartfiles --specs=rdimon.specs -Wl,--gc-sections",
        (("targets/startup_cortex_m4.in.c", "startup_cortex_m4.c"),
         ("targets/mps2_an386.ld.in", "mps2_an386.ld"),
         ("targets/toolchain.cmake.in", "toolchain-cortex-m4.cmake")),
        _QEMU_M4, cc_packages="gcc-arm-none-eabi libnewlib-arm-none-eabi", runner="qemu-system-arm",
        runner_packages="qemu-system-arm", specs="rdimon.specs"),
    "arm-linux": Target("arm-linux", "arm-linux-gnueabihf-gcc", "arm-linux-gnueabihf-ar",
                        "arm-linux-gnueabihf-size", "", "-static",
                        (("targets/toolchain.cmake.in", "toolchain-arm-linux.cmake"),),
                        "qemu-arm ./example.elf", cc_packages="gcc-arm-linux-gnueabihf", runner="qemu-arm",
                        runner_packages="qemu-user"),
}


def example_inputs(entry: Entry, defaults: np.ndarray, normalize=None) -> dict[str, np.ndarray]:
    """Fixed, deterministic inputs of one function for the example program.

    ``p`` is the default parameter vector; every other input is a smooth
    pseudo-random pattern in [-1, 1] seeded by the port name, so the same
    inputs are reproduced in Python to check a target's output.

    Parameters
    ----------
    entry : Entry
    defaults : (np,) array
        The parameter vector (empty in baked mode).
    normalize : callable (q) -> q, or None
        Projects ``q`` onto the configuration space (unit quaternions), so that the example
        evaluates at a valid configuration (:meth:`mmgen.model.ModelInfo.normalize_q`).

    Returns
    -------
    dict of str -> array
    """
    out = {}
    for port in entry.inputs:
        if port.name == "p":
            out["p"] = np.asarray(defaults, dtype=float)
        elif port.example is not None:
            out[port.name] = np.asarray(port.example, dtype=float)
        else:
            k = np.arange(port.size)
            phase = zlib.crc32(f"{entry.name}.{port.name}".encode()) % 1000 / 100.0
            out[port.name] = np.round(np.sin(1.3 * k + phase), 6)
            if port.name in ("q", "q_d") and normalize is not None:  # configurations: unit quaternions
                out[port.name] = np.round(np.asarray(normalize(out[port.name]), dtype=float), 15)
            elif port.name == "x" and normalize is not None:  # a state (q, qd): its q part likewise
                nq = port.size - next(p.size for p in entry.inputs if p.name == "tau")
                out["x"][:nq] = np.round(np.asarray(normalize(out["x"][:nq]), dtype=float), 15)
    return out


def _c_values(v: np.ndarray, precision: str) -> str:
    suffix = "f" if precision == "float" else ""
    return ", ".join(f"{float(x)!r}{suffix}" for x in v)


def export_tree(model: ModelInfo, registry: Registry, target: str, precision: str, mode: str) -> Tree:
    """All files of an export folder, as text (see :func:`export`).

    Parameters
    ----------
    model : ModelInfo
    registry : Registry
        Built in ``mode``.
    target : {"host", "cortex-m4", "arm-linux"}
    precision : {"double", "float"}
    mode : {"baked", "inputs"}

    Returns
    -------
    Tree
    """
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r}; choose one of {', '.join(TARGETS)}")
    t = TARGETS[target]
    tree = emit(model, registry, mode, precision)
    defaults = model.layout.values if mode == "inputs" else np.zeros(0)
    funcs, examples = [], {}
    for fc in tree.context["functions"]:
        ex = example_inputs(registry[fc["name"]], defaults, model.normalize_q)
        if fc["gains"] is not None:  # the C function's layout: what it derives itself left out
            ex["gains"] = fc["gains"].to_c(ex["gains"])
        examples[fc["name"]] = ex = {k: _c_values(v, precision) for k, v in ex.items()}
        funcs.append(dict(fc, example=ex))
    helpers = [dict(h, example=examples["fd"]) for h in tree.context["helpers"]]  # fd_with_friction: fd's inputs
    lib_sources = sorted(k for k in tree.files if k.endswith(".c"))
    run_make = t.run
    if t.runner and t.run.startswith(t.runner + " "):
        run_make = "$(RUNNER)" + t.run[len(t.runner):]
    ctx = dict(tree.context, target=target, functions=funcs, helpers=helpers, cc=t.cc, ar=t.ar, size=t.size,
               target_cflags=t.cflags, target_ldflags=t.ldflags, lib_sources=lib_sources,
               extra_sources=[o for _, o in t.extra if o.endswith(".c")], run=t.run, run_make=run_make,
               runner=t.runner, runner_packages=t.runner_packages, cc_packages=t.cc_packages, specs=t.specs,
               toolchain_file=next((o for _, o in t.extra if o.endswith(".cmake")), ""))
    files = dict(tree.files)
    files["main.c"] = render("c/main.in.c", ctx)
    files["Makefile"] = render("build/Makefile.in", ctx)
    files["CMakeLists.txt"] = render("build/CMakeLists.txt.in", ctx)
    for tpl, outname in t.extra:
        files[outname] = render(tpl, ctx)
    manifest = dict(tree.manifest, target=target,
                    files={k: hashlib.sha256(v.encode()).hexdigest() for k, v in sorted(files.items())})
    return Tree(robot=model.name, files=files, manifest=manifest, context=ctx)


def export(model: ModelInfo, registry: Registry, target: str, out: str | Path, precision: str = "double",
           mode: str = "baked", *, force: bool = False) -> dict:
    """Write a self-contained folder that builds for ``target``.

    Parameters
    ----------
    model : ModelInfo
    registry : Registry
        Built in ``mode``.
    target : {"host", "cortex-m4", "arm-linux"}
    out : path
    precision : {"double", "float"}
    mode : {"baked", "inputs"}
    force : bool
        Write into a non-empty folder that mmgen did not create (see
        :func:`mmgen.codegen.write`; nothing there is deleted).

    Returns
    -------
    dict
        File -> "new" | "changed" | "unchanged" (see :func:`mmgen.codegen.write`).

    Notes
    -----
    The folder is written whether or not the target's tools are installed;
    a missing compiler or emulator is logged as a warning naming the
    packages, and the Makefile (and CMake toolchain) stop with the same
    one-line message before building anything.
    """
    status = write(export_tree(model, registry, target, precision, mode), out, force=force)
    for line in TARGETS[target].missing_tools():
        log.warning("%s: %s", out, line)
    return status
