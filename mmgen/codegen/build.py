"""Compiled C backend: build generated code into a cached shared library.

The cache is content-addressed, in the platform's user cache folder
(``MMGEN_CACHE_DIR`` overrides):

``objects/<sha>.o``
    One object per generated source file, keyed by the source text, the
    compiler and its flags; a changed function recompiles alone.
``libs/<key>/lib.so`` and ``libs/<key>/meta.json``
    The linked library, keyed by the robot's *structure* (in ``inputs``
    mode parameter values are not part of the key, so editing a mass reuses
    the artifact), the functions it holds, options, tool versions, the
    sources of every mmgen module, compiler and flags. ``meta.json``
    records the SHA-256 of the library; a truncated or corrupted file is
    rebuilt, not loaded.

Every file is written to a temporary name and renamed into place, under a
per-key file lock, so several processes building the same thing at once
neither clash nor see half-written files. Compiling never changes the
process (no chdir, no sys.path edits). A compiler error is raised with the
compiler's whole output.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import os
import shlex
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca
import platformdirs
from filelock import FileLock

from ..errors import CompileError, CompilerNotFound
from ..fsutil import atomic_write
from ..functions import casadi_name
from ..model.info import ModelInfo
from .emit import emit, tool_versions

__all__ = ["CompilerNotFound", "CompileError", "find_compiler", "cache_dir", "compiled_functions",
           "default_backend_is_c", "build_shared_library", "compiled_source", "CFLAGS", "code_fingerprint"]

log = logging.getLogger(__name__)

#: Flags of the shared library behind ``backend="c"``. The generated files
#: default ``casadi_int`` to C's ``int`` (for embedded users); CasADi's loader
#: (``casadi.external``) reads sparsity patterns as its own 64-bit integer,
#: so the library loaded into Python is built with that type.
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Dcasadi_int=long long")


def find_compiler() -> str:
    """The C compiler to use: ``$CC`` if set, else ``cc``, as an absolute path.

    Raises
    ------
    CompilerNotFound
    """
    cc = os.environ.get("CC", "cc")
    argv = shlex.split(cc) or ["cc"]
    path = shutil.which(argv[0])
    if path is None:
        src = "$CC" if "CC" in os.environ else "the default 'cc'"
        raise CompilerNotFound(
            f"no C compiler: {src} ({argv[0]!r}) is not on PATH. Install one (for example "
            "'apt-get install gcc') or set CC; backend='casadi' works without a compiler.")
    return path


@functools.cache
def _compiler_id(cc: str) -> str:
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30)
    except OSError as exc:
        raise CompilerNotFound(f"C compiler {cc!r} cannot be run: {exc}") from None
    first = (out.stdout or out.stderr).splitlines()[:1]
    return f"{cc}|{first[0] if first else ''}"


_warned = False


def default_backend_is_c() -> bool:
    """Whether ``backend=None`` means compiled C; warns once when it cannot."""
    global _warned
    try:
        _compiler_id(find_compiler())
        return True
    except CompilerNotFound as exc:
        if not _warned:
            warnings.warn(f"{exc} Falling back to backend='casadi'.", RuntimeWarning, stacklevel=3)
            _warned = True
        return False


def cache_dir() -> Path:
    """Root of the compiled-artifact cache."""
    env = os.environ.get("MMGEN_CACHE_DIR")
    return Path(env) if env else Path(platformdirs.user_cache_dir("mmgen"))


def _sha(data: bytes | str) -> str:
    return hashlib.sha256(data.encode() if isinstance(data, str) else data).hexdigest()


def _run(argv: list[str], what: str) -> None:
    out = subprocess.run(argv, capture_output=True, text=True)
    if out.returncode != 0:
        raise CompileError(f"{what} failed (exit {out.returncode}):\n$ {shlex.join(argv)}\n"
                           f"{out.stdout}{out.stderr}")


def _object(cc: str, flags: tuple[str, ...], name: str, text: str, root: Path,
            include: str | None, header_key: str) -> tuple[Path, bool]:
    """Compile one source into the object cache; returns (path, compiled_now)."""
    key = _sha("\0".join([_compiler_id(cc), *flags, header_key, text]))
    obj = root / "objects" / f"{key}.o"
    if obj.exists():
        return obj, False
    obj.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=obj.parent) as tmp:
        src = Path(tmp) / name
        src.write_text(text, encoding="utf-8")
        tmp_obj = Path(tmp) / "out.o"
        inc = ["-I", include] if include else []
        _run([cc, *flags, *inc, "-c", str(src), "-o", str(tmp_obj)], f"compiling {name}")
        os.replace(tmp_obj, obj)
    return obj, True


def build_shared_library(sources: dict[str, str], dest: Path, flags: tuple[str, ...] = CFLAGS,
                         headers: dict[str, str] | None = None) -> list[str]:
    """Compile ``sources`` (file name -> text) and link them into ``dest``.

    Objects are reused from the cache when their source (and the headers,
    given in ``headers`` as name -> text) did not change.

    Returns
    -------
    list of str
        The sources that were compiled now (the rest came from the cache).
    """
    cc = find_compiler()
    root = cache_dir()
    headers = headers or {}
    header_key = "\0".join(f"{k}\0{headers[k]}" for k in sorted(headers))
    built, objs = [], []
    with tempfile.TemporaryDirectory() as inc:
        for hname, htext in headers.items():
            Path(inc, hname).write_text(htext, encoding="utf-8")
        for name, text in sorted(sources.items()):
            obj, new = _object(cc, flags, name, text, root, inc if headers else None, header_key)
            objs.append(obj)
            if new:
                built.append(name)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=dest.parent, suffix=".so.tmp")
    os.close(fd)
    try:
        _run([cc, "-shared", *flags, *map(str, objs), "-o", tmp, "-lm"], f"linking {dest.name}")
        os.replace(tmp, dest)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return built


@functools.cache
def code_fingerprint() -> str:
    """Hash of mmgen's own sources, every subpackage included, and of its C templates.

    A changed derivation or generator never serves a library built
    by an older one (the key cannot hold the generated text itself, or a warm
    hit would need a derivation).
    """
    from .templates import template_dir
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    files = [(f.relative_to(root).as_posix(), f) for f in root.rglob("*.py")]
    tdir = template_dir()
    files += [("templates/" + f.relative_to(tdir).as_posix(), f) for f in tdir.rglob("*") if f.is_file()]
    for rel, f in sorted(files):
        h.update(rel.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _library_key(model: ModelInfo, mode: str, functions: tuple[str, ...]) -> str:
    cc = find_compiler()
    return _sha(json.dumps({"structure": model.structure_hash(mode), "params": mode, "functions": functions,
                            "precision": "double", "versions": tool_versions(), "code": code_fingerprint(),
                            "compiler": _compiler_id(cc), "flags": CFLAGS}, sort_keys=True))


def _load(lib: Path, meta: dict) -> dict[str, ca.Function] | None:
    """Load a cached library, or None if it is missing, truncated or corrupted."""
    try:
        data = lib.read_bytes()
    except OSError:
        return None
    if _sha(data) != meta.get("sha256"):
        log.warning("cached library %s is corrupted (checksum mismatch); rebuilding", lib)
        return None
    try:
        return {name: ca.external(cname, str(lib)) for name, cname in meta["functions"].items()}
    except (RuntimeError, KeyError) as exc:
        log.warning("cached library %s cannot be loaded (%s); rebuilding", lib, exc)
        return None


def _read_meta(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def compiled_functions(model: ModelInfo, mode: str, functions: tuple[str, ...],
                       registry_factory) -> dict[str, ca.Function]:
    """A robot's functions as compiled C, building them on a cache miss.

    Parameters
    ----------
    model : ModelInfo
    mode : {"inputs", "baked"}
    functions : tuple of str
        Names of the registry entries the library holds (part of the key).
    registry_factory : callable () -> Registry
        Called only on a cache miss, so that a warm hit needs no derivation;
        must return a registry with exactly ``functions``.

    Returns
    -------
    dict of str -> casadi.Function
        Backed by the shared library (``casadi.external``).

    Raises
    ------
    CompilerNotFound, CompileError
    """
    key = _library_key(model, mode, tuple(functions))
    folder = cache_dir() / "libs" / key
    lib, meta_path = folder / "lib.so", folder / "meta.json"
    meta = _read_meta(meta_path)
    if meta:
        funcs = _load(lib, meta)
        if funcs is not None:
            return funcs
    (cache_dir() / "locks").mkdir(parents=True, exist_ok=True)
    with FileLock(str(cache_dir() / "locks" / f"{key}.lock")):
        meta = _read_meta(meta_path)  # another process may have built it meanwhile
        if meta:
            funcs = _load(lib, meta)
            if funcs is not None:
                return funcs
        reg = registry_factory()
        if tuple(reg) != tuple(functions):
            raise ValueError(f"registry holds {tuple(reg)}, the cache key names {tuple(functions)}")
        tree = emit(model, reg, mode, "double")
        sources = {f"{model.name}_{name}.c": tree.files[f"{model.name}_{name}.c"] for name in reg}
        log.info("compiling %d functions of %s (%s mode) into %s", len(sources), model.name, mode, folder)
        built = build_shared_library(sources, lib)
        log.info("compiled %s; reused %d cached objects", ", ".join(built) or "nothing", len(sources) - len(built))
        meta = {"functions": {name: casadi_name(model.name, name) for name in reg},
                "sha256": _sha(lib.read_bytes()), "robot": model.name, "params": mode}
        atomic_write(meta_path, json.dumps(meta, indent=2, sort_keys=True))
        funcs = _load(lib, meta)
        if funcs is None:
            raise CompileError(f"the freshly built library {lib} cannot be loaded")
        return funcs


def compiled_source(cname: str, code: str) -> ca.Function:
    """Compile one generated C file into the cache, keyed by its text, and load ``cname``.

    For functions whose source is cheap to produce on every run (closed-loop
    rollouts); the library of a robot's registry uses :func:`compiled_functions`,
    whose key needs no generation.
    """
    key = _sha("\0".join([code, _compiler_id(find_compiler()), *CFLAGS]))
    folder = cache_dir() / "sources" / key
    lib, meta_path = folder / "lib.so", folder / "meta.json"

    def ready():
        meta = _read_meta(meta_path)
        return meta is not None and _load(lib, meta) is not None

    if not ready():
        (cache_dir() / "locks").mkdir(parents=True, exist_ok=True)
        with FileLock(str(cache_dir() / "locks" / f"{key}.lock")):
            if not ready():
                build_shared_library({f"{cname}.c": code}, lib)
                atomic_write(meta_path, json.dumps({"functions": {cname: cname}, "sha256": _sha(lib.read_bytes())},
                                                   indent=2, sort_keys=True))
    return ca.external(cname, str(lib))
