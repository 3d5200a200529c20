"""Compiled C backend: build generated code into a cached shared library.

The cache is content-addressed, in the platform's user cache folder
(``MMGEN_CACHE_DIR`` overrides):

``objects/<sha>.o`` and ``objects/<sha>.o.sha256``
    One object per generated source file, keyed by the source text, the
    compiler and its flags (a changed function recompiles alone), with the
    SHA-256 of the object beside it; an object that does not match its
    checksum (or has none) is rebuilt before it is linked.
``libs/<key>/lib-<token>.so`` and ``libs/<key>/meta.json``
    The linked library, keyed by the robot's *structure* (in ``inputs``
    mode parameter values are not part of the key, so editing a mass reuses
    the artifact), the functions it holds, options, tool versions, the
    sources of every mmgen module, compiler and flags. ``meta.json`` names
    the library file and records its SHA-256; a truncated or corrupted file
    is rebuilt, not loaded. Every build gets a new file name, so a process
    that rebuilds a library loads the new file, never a stale handle.

Every file is written to a temporary name and renamed into place, under a
per-key file lock, so several processes building the same thing at once
neither clash nor see half-written files; temporaries older than an hour
(left by a killed build) are removed when the lock is taken. Compiling
never changes the process (no chdir, no sys.path edits). A compiler error
is raised with the compiler's whole output; an unusable cache folder raises
:class:`CacheError` naming it and the way out (``MMGEN_CACHE_DIR``).
"""

from __future__ import annotations

import concurrent.futures
import functools
import hashlib
import json
import logging
import os
import secrets
import shlex
import shutil
import subprocess
import tempfile
import threading
import time
from collections.abc import Mapping
from pathlib import Path

import casadi as ca
import platformdirs
from filelock import FileLock

from ..errors import CacheError, CompileError, CompilerNotFound
from ..fsutil import atomic_write
from ..functions import casadi_name
from ..functions.routing import routing_options
from ..model.info import ModelInfo
from .emit import AD_PREFIXES, banner, derivatives_source, emit, function_source, tool_versions

__all__ = ["CompilerNotFound", "CompileError", "CacheError", "find_compiler", "cache_dir", "compiled_functions",
           "check_toolchain", "build_shared_library", "compiled_source", "compiled_library", "CFLAGS",
           "code_fingerprint", "differentiable_function", "DifferentiableFunctions", "SPEED_FLAGS", "SPEED_FLAG_GROUPS",
           "usable_flags"]

log = logging.getLogger(__name__)

#: Flags that change the machine code but not one result, for the libraries mmgen builds and loads
#: itself (not the files of ``mmgen generate``), in groups that a compiler must take whole.
#: ``-fno-semantic-interposition``: in a ``-fPIC`` library GCC may not inline an exported function, since
#: another library could interpose it, and CasADi's helpers (``casadi_sq``, ``casadi_fmin``, ...) are
#: exported; each cost a call through the PLT. Inlined, ``fmin(y, x)`` would meet ``fmin(x, y)``, which GCC
#: takes for the same value (a commutative builtin) although the C library returns its second argument on a
#: tie of -0 and +0: ``-fno-builtin-fmin``/``-fmax`` keep every call the C library's. ``-fno-math-errno``:
#: libm calls need not set ``errno``, so ``sqrt`` becomes one instruction (correctly rounded either way).
#: The built-in robot's 20 s closed-loop rollout ran 1.14x (CTC) and 1.15x (NTSMC) as fast with them (the
#: median of six rounds' ratios on a 2.0 GHz Xeon), every state bitwise the same. A compiler that refuses
#: a flag of a group is used without that group, said once (:func:`usable_flags`).
SPEED_FLAG_GROUPS = (("-fno-semantic-interposition", "-fno-builtin-fmin", "-fno-builtin-fmax"),
                     ("-fno-math-errno",))
SPEED_FLAGS = tuple(f for group in SPEED_FLAG_GROUPS for f in group)
#: Flags of the shared library behind ``backend="c"``. The generated files
#: default ``casadi_int`` to C's ``int`` (for embedded users); CasADi's loader
#: (``casadi.external``) reads sparsity patterns as its own 64-bit integer,
#: so the library loaded into Python is built with that type.
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Dcasadi_int=long long", *SPEED_FLAGS)
#: A robot's dynamics functions longer than this (bytes of C) compile with :data:`LARGE_CFLAGS`. GCC's
#: -O2 passes grow faster than the file on long straight-line code and buy nothing there: on solo12
#: with a free-flyer, C (180 KB) compiled in 4.5 s at -O2 and 2.7 s at -O1, fd (94 KB) in 1.2 and
#: 0.66 s, and -O1 ran them as fast (called through casadi.external, inputs mode: M 0.84 against
#: 0.83-0.87 us, rnea 1.01-1.04 against 1.01-1.11, fd 1.77-1.83 against 1.90-1.94). The cold build of
#: solo12 went from 11.7 to 8.7 s, talos_reduced's from 30.6 to 28.3 s (measured before SPEED_FLAGS). The
#: built-in robot's dynamics files are all shorter (28 KB at most), so its library is built as before.
LARGE_SOURCE_BYTES = 32 * 1024
LARGE_CFLAGS = ("-std=c99", "-O1", "-fPIC", "-Dcasadi_int=long long", *SPEED_FLAGS)

#: Temporaries in the cache older than this (s) are left-overs of killed builds.
STALE_SECONDS = 3600.0


def find_compiler() -> list[str]:
    """The C compiler to use: ``$CC`` if set (with any flags it holds), else ``cc``.

    Returns
    -------
    list of str
        The compiler as an absolute path, followed by the flags of ``$CC``
        (``CC="gcc -m64"`` keeps ``-m64``).

    Raises
    ------
    CompilerNotFound
        The compiler is not on PATH, cannot be run, or fails ``--version``.
    """
    cc = os.environ.get("CC", "cc")
    argv = shlex.split(cc) or ["cc"]
    src = f"$CC={cc!r}" if "CC" in os.environ else "the default 'cc'"
    path = shutil.which(argv[0])
    if path is None:
        raise CompilerNotFound(
            f"no C compiler: {src} is not on PATH. Install one (for example 'apt-get install gcc') or set CC; "
            "backend='casadi' works without a compiler.")
    full = [path, *argv[1:]]
    _compiler_id(tuple(full), src)
    return full


@functools.cache
def _compiler_id(cc: tuple[str, ...], src: str) -> str:
    """The compiler's first ``--version`` line (part of every cache key); CompilerNotFound if it fails."""
    try:
        out = subprocess.run([*cc, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise CompilerNotFound(f"C compiler {src} cannot be run: {exc}") from None
    if out.returncode != 0:
        raise CompilerNotFound(f"C compiler {src} does not work: `{shlex.join([*cc, '--version'])}` exited "
                               f"{out.returncode}. Set CC to a working compiler; backend='casadi' needs none.")
    first = (out.stdout or out.stderr).splitlines()[:1]
    return f"{shlex.join(cc)}|{first[0] if first else ''}"


def _cc_id(cc: list[str]) -> str:
    return _compiler_id(tuple(cc), shlex.join(cc))


@functools.cache
def _refused_flags(cc: tuple[str, ...]) -> frozenset:
    """The flags of :data:`SPEED_FLAGS` not to give ``cc``: every group with a flag it refuses (warned once).

    A group counts as refused only if the probe compiles without it: a compiler that fails the probe
    anyway (a broken set-up, ``-Werror`` with warnings of its own) keeps every flag, and the build itself
    then says what is wrong. The probe runs on a build only (a cache hit needs none), so the library keys
    name the flags asked for; the objects', which are compiled, name the flags used.
    """
    refused = set()
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "probe.c"
        src.write_text("int mmgen_probe(void);\nint mmgen_probe(void) { return 0; }\n", encoding="ascii")

        def compiles(flags) -> bool:
            try:
                out = subprocess.run([*cc, "-Werror", *flags, "-c", str(src), "-o", str(Path(tmp) / "probe.o")],
                                     capture_output=True, text=True, timeout=120)
            except (OSError, subprocess.TimeoutExpired):
                return False
            return out.returncode == 0

        if compiles(()):
            for group in SPEED_FLAG_GROUPS:
                if not compiles(group):
                    refused.update(group)
    if refused:
        log.warning("the C compiler %s does not take %s: mmgen's libraries are built without (the same results, "
                    "slower calls)", shlex.join(cc), " ".join(f for f in SPEED_FLAGS if f in refused))
    return frozenset(refused)


def usable_flags(cc: list[str], flags: tuple[str, ...]) -> tuple[str, ...]:
    """``flags`` without those of :data:`SPEED_FLAGS` that the compiler ``cc`` refuses.

    Parameters
    ----------
    cc : list of str
        The compiler (:func:`find_compiler`).
    flags : tuple of str

    Returns
    -------
    tuple of str
    """
    if not any(f in SPEED_FLAGS for f in flags):
        return flags
    refused = _refused_flags(tuple(cc))
    return tuple(f for f in flags if f not in refused)


def cache_dir() -> Path:
    """Root of the compiled-artifact cache (``MMGEN_CACHE_DIR`` or the user cache folder)."""
    env = os.environ.get("MMGEN_CACHE_DIR")
    return Path(env) if env else Path(platformdirs.user_cache_dir("mmgen"))


def _usable_cache() -> Path:
    """The cache root, created if needed; CacheError if it is not a writable folder."""
    root = cache_dir()
    try:
        for sub in ("objects", "libs", "sources", "locks"):
            (root / sub).mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=root / "locks", prefix=".probe-", delete=True)
        probe.close()
    except OSError as exc:
        raise CacheError(f"the compiled-artifact cache {root} is not usable ({exc.strerror or exc}). "
                         "Set MMGEN_CACHE_DIR to a writable folder, or use backend='casadi'") from None
    return root


def check_toolchain() -> None:
    """Fail now, not after minutes of work, if compiled C cannot be built here.

    Raises
    ------
    CompilerNotFound, CacheError
    """
    find_compiler()
    _usable_cache()


def _sha(data: bytes | str) -> str:
    return hashlib.sha256(data.encode() if isinstance(data, str) else data).hexdigest()


def _file_sha(path: Path) -> str | None:
    try:
        return _sha(path.read_bytes())
    except OSError:
        return None


def _run(argv: list[str], what: str) -> None:
    out = subprocess.run(argv, capture_output=True, text=True)
    if out.returncode != 0:
        raise CompileError(f"{what} failed (exit {out.returncode}):\n$ {shlex.join(argv)}\n"
                           f"{out.stdout}{out.stderr}")


def _clean_stale(root: Path) -> None:
    """Remove temporaries of killed builds (older than :data:`STALE_SECONDS`)."""
    now = time.time()
    for pattern in ("objects/tmp*", "objects/*.tmp", "libs/*/*.tmp", "libs/*/lib-*.so", "sources/*/*.tmp",
                    "sources/*/lib-*.so"):
        for p in root.glob(pattern):
            try:
                if now - p.stat().st_mtime < STALE_SECONDS:
                    continue
                if p.name.startswith("lib-") and p.suffix == ".so":
                    meta = _read_meta(p.parent / "meta.json")
                    if meta and meta.get("library") == p.name:
                        continue  # the current library of its folder
                if p.is_dir():
                    shutil.rmtree(p, ignore_errors=True)
                else:
                    p.unlink()
                log.debug("removed stale cache entry %s", p)
            except OSError:
                pass


def _object(cc: list[str], flags: tuple[str, ...], name: str, text: str, root: Path,
            include: str | None, header_key: str) -> tuple[Path, bool]:
    """Compile one source into the object cache; returns (path, compiled_now).

    A cached object is used only if it matches the checksum written beside it.
    """
    key = _sha("\0".join([_cc_id(cc), *flags, header_key, text]))
    obj = root / "objects" / f"{key}.o"
    sums = obj.with_name(obj.name + ".sha256")
    if obj.exists():
        try:
            want = sums.read_text(encoding="ascii").strip() if sums.exists() else None
        except (OSError, UnicodeDecodeError):
            want = None
        if want is not None and _file_sha(obj) == want:
            return obj, False
        log.warning("cached object %s %s; rebuilding it", obj,
                    "has no checksum" if want is None else "does not match its checksum")
    with tempfile.TemporaryDirectory(dir=obj.parent) as tmp:
        src = Path(tmp) / name
        src.write_text(text, encoding="utf-8")
        tmp_obj = Path(tmp) / "out.o"
        inc = ["-I", include] if include else []
        _run([*cc, *flags, *inc, "-c", str(src), "-o", str(tmp_obj)], f"compiling {name}")
        digest = _file_sha(tmp_obj)
        os.replace(tmp_obj, obj)
    atomic_write(sums, digest + "\n")
    return obj, True


def build_shared_library(sources: dict[str, str], dest: Path, flags: tuple[str, ...] = CFLAGS,
                         headers: dict[str, str] | None = None,
                         large_flags: tuple[str, ...] | None = None, libs: tuple[str, ...] = ()) -> list[str]:
    """Compile ``sources`` (file name -> text) and link them into ``dest``.

    Objects are reused from the cache when their source (and the headers,
    given in ``headers`` as name -> text) did not change and they match
    their checksums.

    Parameters
    ----------
    sources : dict of str -> str
        File name -> C source.
    dest : Path
        The shared library to write (atomically).
    flags : tuple of str
        Compiler flags.
    headers : dict of str -> str or None
        Headers the sources include, placed in a temporary include folder.
    large_flags : tuple of str or None
        Flags for sources longer than :data:`LARGE_SOURCE_BYTES` (default: ``flags``).
    libs : tuple of str
        Libraries to link besides libm (``-lNAME``).

    Returns
    -------
    list of str
        The sources that were compiled now (the rest came from the cache).

    Raises
    ------
    CompilerNotFound, CompileError, CacheError
    """
    cc = find_compiler()
    root = _usable_cache()
    flags = usable_flags(cc, flags)
    large_flags = usable_flags(cc, large_flags) if large_flags else large_flags
    headers = headers or {}
    header_key = "\0".join(f"{k}\0{headers[k]}" for k in sorted(headers))
    built, objs = [], []
    with tempfile.TemporaryDirectory() as inc:
        for hname, htext in headers.items():
            Path(inc, hname).write_text(htext, encoding="utf-8")
        items = sorted(sources.items())
        # One compiler process per core: the files are independent, and the compiler, not
        # Python, does the work (threads only wait on the subprocesses).
        t0 = time.perf_counter()
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, min(len(items), os.cpu_count() or 1))) as ex:
            # Longest first (compile time grows faster than the file): the last file to start is a
            # short one, so the workers finish together.
            futures = {ex.submit(_object, cc, large_flags if (large_flags and len(text) > LARGE_SOURCE_BYTES)
                                 else flags, name, text, root, inc if headers else None, header_key): name
                       for name, text in sorted(items, key=lambda it: -len(it[1]))}
            done = 0
            for fut in concurrent.futures.as_completed(futures):
                done += 1
                obj, new = fut.result()
                if new:
                    # Progress of a cold build (the CLI shows mmgen's INFO messages).
                    log.info("compiled %s (%d of %d, %.1f s)", futures[fut], done, len(items),
                             time.perf_counter() - t0)
            by_name = {futures[f]: f.result() for f in futures}
            results = [by_name[name] for name, _ in items]
        for (name, _), (obj, new) in zip(items, results):
            objs.append(obj)
            if new:
                built.append(name)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=dest.parent, suffix=".so.tmp")
    os.close(fd)
    try:
        _run([*cc, "-shared", *flags, *map(str, objs), "-o", tmp, *libs, "-lm"], f"linking {dest.name}")
        os.replace(tmp, dest)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return built


@functools.cache
def code_fingerprint() -> str:
    """Hash of mmgen's own sources, every subpackage included, and of its C templates.

    A changed derivation or generator never serves a library built by an
    older one (the key cannot hold the generated text itself, or a warm hit
    would need a derivation).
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
    return _sha(json.dumps({"structure": model.structure_hash(mode), "params": mode, "functions": functions,
                            "precision": "double", "versions": tool_versions(), "code": code_fingerprint(),
                            "compiler": _cc_id(find_compiler()), "flags": CFLAGS}, sort_keys=True))


def _read_meta(path: Path) -> dict | None:
    """A cache entry's meta.json if it is a JSON object naming a library, else None (rebuild)."""
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(meta, dict) or not isinstance(meta.get("library"), str) \
            or not isinstance(meta.get("functions"), dict) or not isinstance(meta.get("sha256"), str):
        return None
    return meta


def _load(folder: Path, meta: dict | None) -> dict[str, ca.Function] | None:
    """Load a cached library, or None if it is missing, truncated or corrupted."""
    if meta is None:
        return None
    lib = folder / meta["library"]
    if Path(meta["library"]).name != meta["library"]:
        return None
    digest = _file_sha(lib)
    if digest is None:
        return None
    if digest != meta["sha256"]:
        log.warning("cached library %s is corrupted (checksum mismatch); rebuilding", lib)
        return None
    try:
        options = meta.get("options") if isinstance(meta.get("options"), dict) else {}
        return {name: ca.external(cname, str(lib), options.get(name) or {})
                for name, cname in meta["functions"].items()}
    except (RuntimeError, TypeError) as exc:
        log.warning("cached library %s cannot be loaded (%s); rebuilding", lib, exc)
        return None


def _build_into(folder: Path, sources: dict[str, str], functions: dict[str, str], extra: dict,
                large_flags: tuple[str, ...] | None = None, flags: tuple[str, ...] = CFLAGS,
                libs: tuple[str, ...] = ()) -> dict:
    """Link ``sources`` into a new ``folder/lib-<token>.so`` and write meta.json naming it."""
    folder.mkdir(parents=True, exist_ok=True)
    name = f"lib-{secrets.token_hex(8)}.so"
    built = build_shared_library(sources, folder / name, flags, large_flags=large_flags, libs=libs)
    log.info("compiled %s; reused %d cached objects", ", ".join(built) or "nothing", len(sources) - len(built))
    meta = {"library": name, "functions": functions, "sha256": _file_sha(folder / name), **extra}
    atomic_write(folder / "meta.json", json.dumps(meta, indent=2, sort_keys=True))
    return meta


def _cached(key: str, folder: Path, build) -> dict[str, ca.Function]:
    """The library of cache entry ``key``: loaded if it verifies, else built under the key's lock."""
    funcs = _load(folder, _read_meta(folder / "meta.json"))
    if funcs is not None:
        return funcs
    root = _usable_cache()
    try:
        lock = FileLock(str(root / "locks" / f"{key}.lock"))
        lock.acquire()
    except OSError as exc:
        raise CacheError(f"cannot lock the cache entry in {root} ({exc}); set MMGEN_CACHE_DIR to a writable "
                         "folder, or use backend='casadi'") from None
    try:
        _clean_stale(root)
        funcs = _load(folder, _read_meta(folder / "meta.json"))  # another process may have built it meanwhile
        if funcs is not None:
            return funcs
        try:
            meta = build()
        except OSError as exc:
            raise CacheError(f"cannot write the compiled-artifact cache {root} ({exc.strerror or exc}); set "
                             "MMGEN_CACHE_DIR to a writable folder, or use backend='casadi'") from None
        funcs = _load(folder, meta)
        if funcs is None:
            raise CompileError(f"the freshly built library {folder / meta['library']} cannot be loaded")
        return funcs
    finally:
        lock.release()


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
    CompilerNotFound, CompileError, CacheError
    """
    _usable_cache()
    key = _library_key(model, mode, tuple(functions))
    folder = cache_dir() / "libs" / key

    def build():
        reg = registry_factory()
        if tuple(reg) != tuple(functions):
            raise ValueError(f"registry holds {tuple(reg)}, the cache key names {tuple(functions)}")
        tree = emit(model, reg, mode, "double")
        sources = {f"{model.name}_{name}.c": tree.files[f"{model.name}_{name}.c"] for name in reg}
        log.info("compiling %d functions of %s (%s mode) into %s", len(sources), model.name, mode, folder)
        return _build_into(folder, sources, {name: casadi_name(model.name, name) for name in reg},
                           {"robot": model.name, "params": mode}, LARGE_CFLAGS)

    return _cached(key, folder, build)


def differentiable_function(model: ModelInfo, mode: str, functions: tuple[str, ...], name: str,
                            registry_factory) -> ca.Function:
    """One function of a robot's compiled library, loaded from a library that also holds its derivatives.

    The library holds the function ``F`` (the object file of :func:`compiled_functions`'
    library, reused from the cache) and the derivative functions of
    :data:`mmgen.codegen.emit.AD_PREFIXES`, all compiled C, so that CasADi differentiates the
    loaded ``casadi.external`` (Jacobians, forward and reverse mode, exact Hessians) without a
    Python callback. Built on first use, in a cache entry of its own, and loaded with the
    options of :func:`mmgen.functions.routing.routing_options` (recorded in the entry).

    Parameters
    ----------
    model : ModelInfo
    mode : {"inputs", "baked"}
    functions : tuple of str
        The registry's functions (part of the key, as in :func:`compiled_functions`).
    name : str
        The function to load (one of ``functions``).
    registry_factory : callable () -> Registry
        Called only on a cache miss.

    Returns
    -------
    casadi.Function

    Raises
    ------
    CompilerNotFound, CompileError, CacheError
    """
    if name not in functions:
        raise KeyError(name)
    _usable_cache()
    # The entry records the routing options it is loaded with (routing_options; its jac_F is formed
    # under them): the rule's version is part of the key, so that no entry outlives its rule.
    key = _sha(_library_key(model, mode, tuple(functions)) + "\0derivatives\0routing 2\0" + name)
    folder = cache_dir() / "libs" / key
    cname = casadi_name(model.name, name)

    def build():
        f = registry_factory()[name].function
        options = routing_options(f)
        first = banner(model.name, model.structure_hash("inputs"))  # as emit's: the object is shared
        sources = {f"{model.name}_{name}.c": function_source(cname, f, "double", first)[0]}
        sources.update({f"{model.name}_{name}_{prefix.rstrip('_')}.c": code
                        for prefix, code in derivatives_source(cname, f, first, options).items()})
        log.info("compiling %s of %s with its derivatives (%s) for CasADi, once", name, model.name,
                 ", ".join(p + cname for p in AD_PREFIXES))
        return _build_into(folder, sources, {name: cname}, {"robot": model.name, "params": mode,
                                                            "derivatives": list(AD_PREFIXES),
                                                            "options": {name: options}}, LARGE_CFLAGS)

    return _cached(key, folder, build)[name]


class DifferentiableFunctions(Mapping):
    """A robot's compiled functions as CasADi can differentiate them, each built on first use.

    ``functions[name]`` is a ``casadi.external`` whose library also holds its derivatives
    (:func:`differentiable_function`): the first access of a function compiles them (seconds to a
    minute, logged; cached afterwards), later ones load the cached library.

    Parameters
    ----------
    model : ModelInfo
    mode : {"inputs", "baked"}
    functions : tuple of str
        The names, in the registry's order.
    registry_factory : callable () -> Registry
        Called only on a cache miss.
    """

    def __init__(self, model: ModelInfo, mode: str, functions: tuple[str, ...], registry_factory):
        self._args = (model, mode, tuple(functions))
        self._factory = registry_factory
        self._loaded: dict[str, ca.Function] = {}
        self._lock = threading.Lock()

    def __getitem__(self, name: str) -> ca.Function:
        if name not in self._args[2]:
            raise KeyError(name)
        with self._lock:  # one build per name, whichever thread asks first
            if name not in self._loaded:
                self._loaded[name] = differentiable_function(*self._args, name, self._factory)
            return self._loaded[name]

    def __contains__(self, name) -> bool:
        return name in self._args[2]  # without building (Mapping's default would index)

    def __iter__(self):
        return iter(self._args[2])

    def __len__(self) -> int:
        return len(self._args[2])

    def __repr__(self) -> str:
        return f"DifferentiableFunctions({', '.join(self._args[2])}; loaded: {', '.join(self._loaded) or 'none'})"


def compiled_library(name: str, code: str, flags: tuple[str, ...] = CFLAGS, libs: tuple[str, ...] = ()) -> Path:
    """Compile one C file into the cache, keyed by its text, and return the shared library's path.

    For C that is not a CasADi function (the rollout loop of
    :mod:`mmgen.sim.rollout`, called through ctypes); the library is
    checksummed and built under the key's lock like every other.

    Parameters
    ----------
    name : str
        The source file's stem.
    code : str
        The C source.
    flags : tuple of str
        Compiler flags (part of the key).
    libs : tuple of str
        Libraries to link besides libm (``-lNAME``; part of the key).

    Returns
    -------
    Path

    Raises
    ------
    CompilerNotFound, CompileError, CacheError
    """
    _usable_cache()
    key = _sha("\0".join([code, _cc_id(find_compiler()), *flags, *libs]))
    folder = cache_dir() / "sources" / key
    _cached(key, folder, lambda: _build_into(folder, {f"{name}.c": code}, {}, {}, flags=flags, libs=libs))
    return folder / _read_meta(folder / "meta.json")["library"]


def compiled_source(cname: str, code: str) -> ca.Function:
    """Compile one generated C file into the cache, keyed by its text, and load ``cname``.

    For functions whose source is cheap to produce on every run (closed-loop
    rollouts); the library of a robot's registry uses :func:`compiled_functions`,
    whose key needs no generation.

    Parameters
    ----------
    cname : str
        The C symbol to load.
    code : str
        The C source.

    Returns
    -------
    casadi.Function

    Raises
    ------
    CompilerNotFound, CompileError, CacheError
    """
    _usable_cache()
    key = _sha("\0".join([code, _cc_id(find_compiler()), *CFLAGS]))
    folder = cache_dir() / "sources" / key
    return _cached(key, folder, lambda: _build_into(folder, {f"{cname}.c": code}, {cname: cname}, {}))[cname]
