"""Nothing lost, whatever the output path is (issue 18, section 1).

Every class of output path gets several members: links (to files, chains,
dangling), FIFOs, character devices, descriptors (``/dev/stdout``), folders,
block devices, sockets; Markdown files with malformed regions, CRLF line
endings, a byte-order mark, behind a link; sweep folders holding a user's
files under the names mmgen writes or locks; and writes that fail half-way
(a full disk, a quota, a read-only file system, a refused rename). Each test
checks that the user's bytes are untouched, the exit code, and that the
message is one line naming the path and the cause.

Device nodes are made with ``mknod`` (a copy of ``/dev/full`` or
``/dev/null``), which needs root: those tests are skipped otherwise.
"""

from __future__ import annotations

import errno
import json
import os
import re
import socket
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from mmgen.cli.common import check_output_file, emit_json, write_output
from mmgen.controllers import CONTROLLERS
from mmgen.errors import OutputError
from mmgen.fsutil import atomic_write, output_target
from mmgen.study.report import check_markdown, update_markdown

#: Runs per point of a sweep's paper rule: every registered controller's paper gains, and NTSMC with zeta by eq. 21.
PAPER_RUNS = len(CONTROLLERS) + 1

ROOT = Path(__file__).resolve().parents[1]

TINY = """name = "tiny"
[[joints]]
name = "j1"
type = "revolute"
axis = [0.0, 0.0, 1.0]
[joints.link]
name = "l1"
mass = 1.0
com = [0.1, 0.0, 0.0]
inertia = { ixx = 0.01, iyy = 0.02, izz = 0.02 }
"""


def cli(*args, timeout=600, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mmgen", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **kw)


def one_error_line(stderr: str, *needles: str) -> str:
    """The single ``mmgen: error:`` line of a failed command, which must hold every needle."""
    assert "Traceback" not in stderr, stderr
    lines = [ln for ln in stderr.splitlines() if ln.startswith("mmgen: error:")]
    assert len(lines) == 1, stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def snapshot(folder: Path) -> dict:
    """Every entry under ``folder``: its kind and bytes (files), target (links) or mode (others)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st = os.lstat(p)
        if stat.S_ISLNK(st.st_mode):
            out[str(p.relative_to(folder))] = ("link", os.readlink(p))
        elif stat.S_ISREG(st.st_mode):
            out[str(p.relative_to(folder))] = ("file", p.read_bytes(), stat.S_IMODE(st.st_mode))
        else:
            out[str(p.relative_to(folder))] = ("other", stat.S_IFMT(st.st_mode))
    return out


def needs_root():
    if os.geteuid() != 0:
        pytest.skip("mknod of a character or block device needs root")


def device_copy(path: Path, major: int, minor: int, kind=stat.S_IFCHR) -> Path:
    needs_root()
    os.mknod(path, 0o666 | kind, os.makedev(major, minor))
    return path


class FifoReader:
    """A thread reading a FIFO to its end (what a user's `cat fifo` does)."""

    def __init__(self, path: Path):
        self.data = None
        self.thread = threading.Thread(target=self._read, args=(path,), daemon=True)
        self.thread.start()

    def _read(self, path):
        with open(path, "rb") as fh:
            self.data = fh.read()

    def result(self, timeout=30) -> bytes:
        self.thread.join(timeout)
        assert not self.thread.is_alive(), "the reader never got an end of file"
        return self.data


# -- what a write lands on: links, FIFOs, devices, descriptors --------------------------------------------------

def test_a_link_is_written_through_to_its_file_which_keeps_its_mode(tmp_path):
    real = tmp_path / "docs" / "real.json"
    real.parent.mkdir()
    real.write_text("old")
    os.chmod(real, 0o600)
    (tmp_path / "rel.json").symlink_to("docs/real.json")  # relative
    (tmp_path / "abs.json").symlink_to(real)  # absolute
    (tmp_path / "chain.json").symlink_to("rel.json")  # a link to a link
    (tmp_path / "dirlink").symlink_to("docs", target_is_directory=True)  # a linked folder on the way
    for i, name in enumerate(["rel.json", "abs.json", "chain.json", "dirlink/real.json"]):
        atomic_write(tmp_path / name, f"new {i}")
        assert real.read_text() == f"new {i}"
        assert stat.S_IMODE(real.stat().st_mode) == 0o600
    assert [p.is_symlink() for p in map(tmp_path.joinpath, ["rel.json", "abs.json", "chain.json", "dirlink"])] \
        == [True] * 4
    assert sorted(os.listdir(real.parent)) == ["real.json"]  # the temporary file went beside the target, and away


def test_a_dangling_link_creates_its_target_only_if_its_folder_exists(tmp_path):
    (tmp_path / "ok.json").symlink_to("made.json")
    atomic_write(tmp_path / "ok.json", "{}")
    assert (tmp_path / "ok.json").is_symlink() and (tmp_path / "made.json").read_text() == "{}"
    for target in ["missing/x.json", str(tmp_path / "no" / "such" / "x.json")]:
        link = tmp_path / f"bad-{len(target)}.json"
        link.symlink_to(target)
        with pytest.raises(OSError, match="whose folder does not exist") as exc:
            atomic_write(link, "{}")
        assert exc.value.filename == str(link)
        with pytest.raises(OutputError, match=re.escape(f"--json {link}: is a link to ") + ".*whose folder does not"):
            check_output_file(link, "--json")
        assert link.is_symlink() and not (tmp_path / "missing").exists() and not (tmp_path / "no").exists()


def test_new_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        assert stat.S_IMODE(atomic_write(tmp_path / "a" / "new.json", "{}").stat().st_mode) == 0o640
        (tmp_path / "l.json").symlink_to("t.json")
        atomic_write(tmp_path / "l.json", "{}")
        assert stat.S_IMODE((tmp_path / "t.json").stat().st_mode) == 0o640
    finally:
        os.umask(old)


def test_json_onto_fifos_reaches_their_readers_and_the_fifo_stays(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    (tmp_path / "to-pipe").symlink_to("pipe")
    for i, path in enumerate([fifo, tmp_path / "to-pipe"]):
        check_output_file(path, "--json")
        reader = FifoReader(fifo)
        emit_json(str(path), {"n": i})
        assert json.loads(reader.result()) == {"n": i}
        assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert (tmp_path / "to-pipe").is_symlink()


def test_cli_json_onto_a_fifo(tmp_path):
    (tmp_path / "tiny.toml").write_text(TINY)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = FifoReader(fifo)
    r = cli("-q", "info", tmp_path / "tiny.toml", "--json", fifo)
    assert r.returncode == 0, r.stderr
    assert json.loads(reader.result())["robot"] == "tiny"
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_character_devices_are_written_in_place_and_kept(tmp_path):
    null = device_copy(tmp_path / "null", 1, 3)
    (tmp_path / "to-null").symlink_to("null")
    for path in [null, tmp_path / "to-null"]:
        assert output_target(path).kind == "stream"
        atomic_write(path, "x" * 100_000)
        assert stat.S_ISCHR(os.lstat(null).st_mode)
    assert sorted(os.listdir(tmp_path)) == ["null", "to-null"]


def test_a_full_device_is_an_output_error_and_the_node_stays(tmp_path):
    full = device_copy(tmp_path / "full", 1, 7)
    (tmp_path / "to-full").symlink_to("full")
    for path in [full, tmp_path / "to-full"]:
        with pytest.raises(OSError) as exc:
            atomic_write(path, "{}")
        assert exc.value.errno == errno.ENOSPC and exc.value.filename == str(path)
        with pytest.raises(OutputError, match="^" + re.escape(f"--json {path}: cannot be written (No space left "
                                                              "on device)") + "$"):
            emit_json(str(path), {"a": 1})
        assert stat.S_ISCHR(os.lstat(full).st_mode)


def test_cli_json_onto_a_full_device_exits_6_in_one_line(tmp_path):
    (tmp_path / "tiny.toml").write_text(TINY)
    full = device_copy(tmp_path / "full", 1, 7)
    r = cli("-q", "info", tmp_path / "tiny.toml", "--json", full)
    assert r.returncode == 6, r.stderr
    one_error_line(r.stderr, str(full), "No space left on device")
    assert stat.S_ISCHR(os.lstat(full).st_mode)


def stdout_link(tmp_path: Path) -> str:
    """A link made like ``/dev/stdout`` (to ``/proc/self/fd/1``), private to the test.

    The tests never write to ``/dev/stdout`` itself: run as root, a regression that replaces links (what this
    module tests against) would replace the system's ``/dev/stdout`` with a file.
    """
    link = tmp_path / "stdout"
    link.symlink_to("/proc/self/fd/1")
    return str(link)


@pytest.mark.parametrize("target", ["stdout-link", "/dev/fd/1", "/proc/self/fd/1"])
def test_json_to_a_descriptor_reaches_it_in_order(tmp_path, target):
    """Standard output redirected to a pipe and to a file: the JSON lands between what is printed around it."""
    if target == "stdout-link":
        target = stdout_link(tmp_path)
    code = ("import sys; from mmgen.cli.common import emit_json; print('before'); "
            f"emit_json({target!r}, {{'x': 1}}); print('after')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout == 'before\n{\n  "x": 1\n}\nafter\n'
    out = tmp_path / "out.txt"
    with open(out, "w") as fh:
        r = subprocess.run([sys.executable, "-c", code], stdout=fh, stderr=subprocess.PIPE, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_text() == 'before\n{\n  "x": 1\n}\nafter\n'


def test_cli_json_to_dev_stdout_reaches_stdout(tmp_path):
    (tmp_path / "tiny.toml").write_text(TINY)
    r = cli("-q", "info", tmp_path / "tiny.toml", "--json", stdout_link(tmp_path))
    assert os.path.islink(tmp_path / "stdout")
    assert r.returncode == 0, r.stderr
    start = r.stdout.index('{\n  "')
    data, _ = json.JSONDecoder().raw_decode(r.stdout[start:])
    assert data["robot"] == "tiny"


def test_paths_that_are_not_files_are_refused_before_any_work(tmp_path):
    (tmp_path / "folder").mkdir()
    (tmp_path / "to-folder").symlink_to("folder")
    (tmp_path / "loop-a").symlink_to("loop-b")
    (tmp_path / "loop-b").symlink_to("loop-a")
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp_path / "sock"))
    cases = {"folder": "is a folder", "to-folder": "is a folder", "loop-a": "is a loop of symbolic links",
             "sock": "is a socket"}
    if os.geteuid() == 0:
        device_copy(tmp_path / "disk", 7, 0, stat.S_IFBLK)  # a loop device's node: never opened
        cases["disk"] = "is a block device"
    before = snapshot(tmp_path)
    try:
        for name, why in cases.items():
            with pytest.raises(OutputError, match=re.escape(f"--json {tmp_path / name}: {why}")):
                check_output_file(tmp_path / name, "--json")
            with pytest.raises(OSError, match=why):
                atomic_write(tmp_path / name, "{}")
            with pytest.raises(OutputError, match="^" + re.escape(f"--json {tmp_path / name}: cannot be written (")
                               + f".*{why}"):
                write_output(tmp_path / name, "{}", "--json")
    finally:
        sock.close()
    assert snapshot(tmp_path) == before


# -- a write that fails half-way: no partial file, one line, the old file unchanged ------------------------------

def _fail(monkeypatch, name, code, *, after=0):
    """Make ``os.<name>`` fail with ``code`` (after ``after`` successful calls)."""
    real = getattr(os, name)
    calls = {"n": 0}

    def failing(*a, **k):
        calls["n"] += 1
        if calls["n"] > after:
            raise OSError(code, os.strerror(code))
        return real(*a, **k)

    monkeypatch.setattr(os, name, failing)


@pytest.mark.parametrize("fault, code", [
    ("fsync", errno.ENOSPC),   # a full disk that says so at the flush
    ("fsync", errno.EDQUOT),   # a quota
    ("replace", errno.EACCES),  # the rename refused
    ("fchmod", errno.EROFS),   # a read-only file system
    ("mkstemp", errno.EROFS),  # the temporary file cannot even be created
    ("mkstemp", errno.ENOSPC),
])
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch, fault, code):
    dest = tmp_path / "results.json"
    dest.write_bytes(b"the user's old bytes\r\n")
    link = tmp_path / "link.json"
    link.symlink_to("results.json")
    new = tmp_path / "new.json"
    for path in (dest, link, new):
        with monkeypatch.context() as m:
            if fault == "mkstemp":
                import tempfile

                def refuse(*a, **k):
                    raise OSError(code, os.strerror(code))

                m.setattr(tempfile, "mkstemp", refuse)
            else:
                _fail(m, fault, code)
            with pytest.raises(OSError) as exc:
                atomic_write(path, "{}" * 1000)
            assert exc.value.errno == code and exc.value.filename == str(path)
            with pytest.raises(OutputError) as exc:
                emit_json(str(path), {"a": 1})
        msg = str(exc.value)
        assert "\n" not in msg and msg.startswith(f"--json {path}: cannot be written (") and os.strerror(code) in msg
        assert dest.read_bytes() == b"the user's old bytes\r\n" and link.is_symlink()
        assert sorted(os.listdir(tmp_path)) == ["link.json", "results.json"]  # no temporary, no new file


def test_cli_info_json_onto_a_full_disk_is_exit_6(tmp_path, monkeypatch, capsys):
    from mmgen.cli.main import main
    (tmp_path / "tiny.toml").write_text(TINY)
    out = tmp_path / "info.json"
    _fail(monkeypatch, "fsync", errno.ENOSPC)
    assert main(["-q", "info", str(tmp_path / "tiny.toml"), "--json", str(out)]) == 6
    one_error_line(capsys.readouterr().err, str(out), "No space left on device")
    assert sorted(os.listdir(tmp_path)) == ["tiny.toml"]


# -- --markdown: only the region's bytes change -------------------------------------------------------------------

REGION = "<!-- mmgen:X -->\nold table\n<!-- /mmgen:X -->\n"


@pytest.mark.parametrize("text, line, marker, rule", [
    ("intro\n<!-- mmgen:X -->\nuser text\n<!-- mmgen:X -->\nold\n<!-- /mmgen:X -->\n", 4, "<!-- mmgen:X -->",
     "a second opening marker"),
    ("<!-- mmgen:X -->\nold\n<!-- /mmgen:X -->\nuser text\n<!-- /mmgen:X -->\n", 5, "<!-- /mmgen:X -->",
     "a second closing marker"),
    ("<!-- mmgen:X -->\nold\n<!-- mmgen:Y -->\nmine\n<!-- /mmgen:Y -->\n<!-- /mmgen:X -->\n", 3,
     "<!-- mmgen:Y -->", "cannot nest"),
    ("<!-- mmgen:X -->\nold\n<!-- mmgen:Y -->\nmine\n<!-- /mmgen:X -->\n<!-- /mmgen:Y -->\n", 3,
     "<!-- mmgen:Y -->", "interleave"),
    ("<!-- mmgen:Y -->\nmine\n<!-- /mmgen:X -->\n<!-- /mmgen:Y -->\n<!-- mmgen:X -->\n", 3,
     "<!-- /mmgen:X -->", "interleave"),
    ("text\n<!-- /mmgen:X -->\nuser text\n<!-- mmgen:X -->\nold\n", 2, "<!-- /mmgen:X -->",
     "a closing marker before its opening marker"),
    ("text\n<!-- mmgen:X -->\nuser text to the end\n", 2, "<!-- mmgen:X -->", "without its closing marker"),
    (REGION + "between\n" + REGION, 5, "<!-- mmgen:X -->", "the region appears twice"),
    ("<!-- mmgen:Z -->\nnot ours to fix\n" + REGION, 3, "<!-- mmgen:X -->", "opens inside region Z"),
    ("<!-- mmgen:Z -->\nnot ours to fix\n", 1, "<!-- mmgen:Z -->", "without its closing marker"),
])
def test_malformed_regions_are_refused_and_the_file_untouched(tmp_path, text, line, marker, rule):
    path = tmp_path / "README.md"
    raw = text.replace("\n", "\r\n").encode()  # CRLF, to be sure nothing is rewritten either
    path.write_bytes(raw)
    for call in (lambda: update_markdown(path, {"X": "new"}), lambda: check_markdown(path, ["X"])):
        with pytest.raises(OutputError) as exc:
            call()
        msg = str(exc.value)
        assert msg.startswith(f"{path}: line {line}: {marker}: ") and rule in msg and "\n" not in msg, msg
        assert path.read_bytes() == raw
    assert os.listdir(tmp_path) == ["README.md"]


@pytest.mark.parametrize("eol", ["\n", "\r\n"])
@pytest.mark.parametrize("bom", [b"", b"\xef\xbb\xbf"])
def test_only_the_regions_bytes_change(tmp_path, eol, bom):
    head = f"# Title{eol}  keep   spaces \t{eol}{eol}mixed LF here\nand CRLF here\r\n"
    region_a = f"<!-- mmgen:a -->{eol}old a{eol}old a2{eol}<!-- /mmgen:a -->{eol}"
    middle = f"inline <!-- mmgen:a --> mention is prose{eol}"
    region_b = f"  <!-- mmgen:b -->{eol}<!-- /mmgen:b -->"  # indented; empty; at the end, no final newline
    path = tmp_path / "README.md"
    path.write_bytes(bom + (head + region_a + middle + region_b).encode())
    update_markdown(path, {"a": "| x |\n|---|\n| 1 |\n", "b": "B", "absent": "skipped"})
    want = (head + f"<!-- mmgen:a -->{eol}| x |{eol}|---|{eol}| 1 |{eol}<!-- /mmgen:a -->{eol}" + middle
            + f"  <!-- mmgen:b -->{eol}B{eol}<!-- /mmgen:b -->")
    assert path.read_bytes() == bom + want.encode()


def test_a_region_keeps_its_own_line_ending_in_a_mixed_file(tmp_path):
    path = tmp_path / "README.md"
    path.write_bytes(b"lf\n<!-- mmgen:a -->\r\nold\r\n<!-- /mmgen:a -->\r\n"
                     b"lf\n<!-- mmgen:b -->\nold\n<!-- /mmgen:b -->\n")
    update_markdown(path, {"a": "1\n2", "b": "3\r\n4\n"})
    assert path.read_bytes() == (b"lf\n<!-- mmgen:a -->\r\n1\r\n2\r\n<!-- /mmgen:a -->\r\nlf\n"
                                 b"<!-- mmgen:b -->\n3\n4\n<!-- /mmgen:b -->\n")


def test_the_readme_rewritten_with_its_own_regions_is_byte_identical(tmp_path):
    readme = ROOT / "README.md"
    if not readme.is_file():
        pytest.skip("no README.md (tests run outside the repository)")
    raw = readme.read_bytes()
    text = raw.decode("utf-8")
    blocks = dict(re.findall(r"^<!-- mmgen:(\S+) -->\n(.*?)\n<!-- /mmgen:\1 -->$", text, re.S | re.M))
    assert len(blocks) >= 10
    for eol in ("\n", "\r\n"):
        copy = tmp_path / f"README{len(eol)}.md"
        copy.write_bytes(raw.replace(b"\n", eol.encode()))
        update_markdown(copy, blocks)
        assert copy.read_bytes() == raw.replace(b"\n", eol.encode())


def test_markdown_through_a_link_updates_the_real_file(tmp_path):
    real = tmp_path / "docs" / "README.md"
    real.parent.mkdir()
    real.write_bytes(b"a\r\n" + REGION.replace("\n", "\r\n").encode())
    os.chmod(real, 0o640)
    links = [tmp_path / "README.md", tmp_path / "chain.md"]
    links[0].symlink_to("docs/README.md")
    links[1].symlink_to("README.md")
    for i, link in enumerate(links):
        update_markdown(link, {"X": f"new {i}"})
        assert link.is_symlink()
        assert real.read_bytes() == f"a\r\n<!-- mmgen:X -->\r\nnew {i}\r\n<!-- /mmgen:X -->\r\n".encode()
        assert stat.S_IMODE(real.stat().st_mode) == 0o640
    assert sorted(os.listdir(real.parent)) == ["README.md"]


def test_markdown_that_is_not_a_text_file_is_refused(tmp_path):
    bad = {"latin1.md": (b"caf\xe9\n" + REGION.encode(), "cannot be read as UTF-8"),
           "missing.md": (None, "no such file"), "folder.md": ("dir", "is a folder"),
           "fifo.md": ("fifo", "not a regular file"), "none.md": (b"# no region\n", "no region")}
    for name, (content, _) in bad.items():
        p = tmp_path / name
        if content == "dir":
            p.mkdir()
        elif content == "fifo":
            os.mkfifo(p)  # never opened: reading it would wait for a writer
        elif content is not None:
            p.write_bytes(content)
    before = snapshot(tmp_path)
    for name, (_, why) in bad.items():
        with pytest.raises(OutputError, match=why):
            update_markdown(tmp_path / name, {"X": "new"})
    assert snapshot(tmp_path) == before


def test_a_failed_markdown_write_leaves_the_file(tmp_path, monkeypatch):
    path = tmp_path / "README.md"
    raw = ("x\r\n" + REGION.replace("\n", "\r\n")).encode()
    path.write_bytes(raw)
    for code in (errno.ENOSPC, errno.EROFS):
        with monkeypatch.context() as m:
            _fail(m, "fsync", code)
            with pytest.raises(OutputError, match="^" + re.escape(f"{path}: cannot be written ({os.strerror(code)})")):
                update_markdown(path, {"X": "new"})
        assert path.read_bytes() == raw and os.listdir(tmp_path) == ["README.md"]


# -- sweep folders: nothing of the user's is taken over -----------------------------------------------------------

def _sweep_files(folder: Path) -> Path:
    from test_sweep import _files
    return _files(folder, duration=1.0, num=2)


def test_sweep_force_keeps_every_user_file_whatever_its_name(tmp_path):
    """`--force` into a folder holding files named like mmgen's lock and temporaries: all kept, byte for byte."""
    spec = _sweep_files(tmp_path / "files")
    out = tmp_path / "mine"
    out.mkdir()
    names = [".sweep.lock", "sweep.lock", ".runs.csv.lock", ".sweep.json.lock", ".runs.csv.tmp",
             ".sweep.json.x.tmp", "notes.txt", "heatmap-notes.txt"]
    for i, name in enumerate(names):
        (out / name).write_bytes(f"user file {i}\r\n".encode() + bytes(range(256)))
    (out / "link-to-notes").symlink_to("notes.txt")
    before = snapshot(out)
    r = cli("-q", "sweep", spec, "--out", out, "--force", "--workers", "1")
    assert r.returncode == 0, r.stderr
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before
    assert set(after) - set(before) >= {"sweep.json", "runs.csv"}
    assert not [k for k in set(after) - set(before) if k.endswith((".tmp", ".lock"))]


@pytest.mark.parametrize("name, make", [
    ("sweep.json", "folder"), ("sweep.json", "link-to-file"), ("sweep.json", "dangling"), ("sweep.json", "fifo"),
    ("runs.csv", "folder"), ("runs.csv", "dangling"), ("runs.csv", "link-to-file"),
    ("heatmap-paper-rms_norm.png", "file"), ("heatmap-paper-rms_norm.png", "dangling"),
])
def test_sweep_force_never_takes_over_the_names_mmgen_writes(tmp_path, name, make):
    from mmgen.study.sweep import _folder_lock, load_sweep, run_sweep
    spec = load_sweep(_sweep_files(tmp_path / "files"))
    out = tmp_path / "mine"
    out.mkdir()
    (out / "mine.txt").write_text("the user's\n")
    target = out / name
    if make == "folder":
        target.mkdir()
        (target / "inside").write_text("kept\n")
    elif make == "link-to-file":
        target.symlink_to("mine.txt")
    elif make == "dangling":
        target.symlink_to("nowhere")
    elif make == "fifo":
        os.mkfifo(target)
    else:
        target.write_bytes(b"\x89PNG not mmgen's")
    before = snapshot(out)
    with pytest.raises(OutputError, match=name.replace(".", r"\.")) as exc:
        run_sweep(spec, out, workers=1, force=True)
    assert "\n" not in str(exc.value)
    assert snapshot(out) == before
    _folder_lock(out).release()  # the failed sweep left no lock behind


def test_a_second_sweep_into_a_locked_folder_is_refused_and_the_lock_is_mmgens(tmp_path, monkeypatch):
    from mmgen.study.sweep import _folder_lock, load_sweep, run_sweep
    monkeypatch.setenv("MMGEN_CACHE_DIR", str(tmp_path / "cache"))
    spec = load_sweep(_sweep_files(tmp_path / "files"))
    out = tmp_path / "out"
    held = _folder_lock(out)
    try:
        for path in (out, tmp_path / "." / "out", tmp_path / "files" / ".." / "out"):
            with pytest.raises(OutputError, match="another mmgen sweep is writing into this folder"):
                run_sweep(spec, path, workers=1)
        assert not out.exists()  # nothing created for the lock, nor before it
    finally:
        held.release()
    assert len(list((tmp_path / "cache" / "locks").glob("sweep-*.lock"))) == 1  # one folder, one lock


def _fail_writes_to(monkeypatch, suffix: str, after: int, partial: int = 7):
    """``os.write`` to a file ending in ``suffix`` writes ``partial`` bytes, then fails with ENOSPC, after
    ``after`` successful writes to it."""
    real = os.write
    seen = {"n": 0}

    def write(fd, data):
        try:
            name = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            name = ""
        if name.endswith(suffix):
            seen["n"] += 1
            if seen["n"] > after:
                if seen["n"] == after + 1 and partial:
                    return real(fd, bytes(data)[:partial])  # a short write, then the disk is full
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(os, "write", write)


@pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="needs /proc to tell the table's descriptor")
@pytest.mark.parametrize("after", [0, 2])
def test_a_full_disk_while_appending_keeps_the_rows_written_before(tmp_path, monkeypatch, after):
    from mmgen.study.sweep import load_sweep, read_rows, run_sweep
    spec = load_sweep(_sweep_files(tmp_path / "files"))
    out = tmp_path / "out"
    with monkeypatch.context() as m:
        _fail_writes_to(m, "runs.csv", after)
        with pytest.raises(OutputError) as exc:
            run_sweep(spec, out, workers=1)
    msg = str(exc.value)
    assert msg.startswith(f"{out / 'runs.csv'}: cannot append") and "No space left on device" in msg
    assert "--resume" in msg and "\n" not in msg
    text = (out / "runs.csv").read_text()
    assert text.endswith("\n") and len(text.splitlines()) == 1 + PAPER_RUNS * after  # complete rows only
    assert len(read_rows(out / "runs.csv")) == PAPER_RUNS * after
    res = run_sweep(spec, out, workers=1, resume=True)
    assert res["skipped"] == after and len(res["rows"]) == 4 * PAPER_RUNS == len({r["key"] for r in res["rows"]})


def test_a_full_disk_at_the_final_rewrite_keeps_the_table(tmp_path, monkeypatch):
    from mmgen.study import sweep
    spec = sweep.load_sweep(_sweep_files(tmp_path / "files"))
    out = tmp_path / "out"
    real = sweep._write

    def write(path, data):
        if path.name == "runs.csv" and data.count("\n") > 1:  # the complete table, in point order
            with monkeypatch.context() as m:
                _fail(m, "fsync", errno.ENOSPC)
                return real(path, data)
        return real(path, data)

    monkeypatch.setattr(sweep, "_write", write)
    with pytest.raises(OutputError, match=r"runs\.csv: cannot be written \(No space left on device\)"):
        sweep.run_sweep(spec, out, workers=1)
    assert len(sweep.read_rows(out / "runs.csv")) == 4 * PAPER_RUNS
    assert sorted(os.listdir(out)) == ["runs.csv", "sweep.json"]


def test_cli_sweep_onto_bad_outputs_fails_before_the_work(tmp_path):
    spec = _sweep_files(tmp_path / "files")
    md = tmp_path / "README.md"
    md.write_bytes(b"<!-- mmgen:sweep:small -->\r\nmine\r\n<!-- mmgen:sweep:small -->\r\n"
                   b"<!-- /mmgen:sweep:small -->\r\n")
    other = tmp_path / "OTHER.md"
    other.write_bytes(b"<!-- mmgen:sweep:other -->\n<!-- /mmgen:sweep:other -->\n")
    (tmp_path / "folder.json").mkdir()
    (tmp_path / "dangling.json").symlink_to("no/such/folder.json")
    cases = [(["--markdown", md], ["--markdown", str(md), "line 3", "a second opening marker"]),
             (["--markdown", other], ["--markdown", str(other), "no region", "sweep:small"]),
             (["--json", tmp_path / "folder.json"], ["--json", "is a folder"]),
             (["--json", tmp_path / "dangling.json"], ["--json", "whose folder does not exist"]),
             (["--figures", tmp_path / "folder.json"], ["--figures", "sweep-small-heatmap-paper-rms_norm.png",
                                                         "is a folder"])]
    (tmp_path / "folder.json" / "sweep-small-heatmap-paper-rms_norm.png").mkdir()
    for extra, needles in cases:
        before = snapshot(tmp_path)
        r = cli("sweep", spec, "--out", tmp_path / "out", "--workers", "1", *extra)
        assert r.returncode == 6, r.stderr
        one_error_line(r.stderr, *needles)
        assert not (tmp_path / "out").exists()
        assert snapshot(tmp_path) == before


def test_cli_sweep_writes_through_links_and_into_fifos(tmp_path):
    spec = _sweep_files(tmp_path / "files")
    real = tmp_path / "docs" / "README.md"
    real.parent.mkdir()
    real.write_bytes(b"top\r\n<!-- mmgen:sweep:small -->\r\nold\r\n<!-- /mmgen:sweep:small -->\r\nend\r\n")
    (tmp_path / "README.md").symlink_to("docs/README.md")
    fifo = tmp_path / "summary.fifo"
    os.mkfifo(fifo)
    reader = FifoReader(fifo)
    r = cli("-q", "sweep", spec, "--out", tmp_path / "out", "--workers", "1", "--markdown", tmp_path / "README.md",
            "--json", fifo)
    assert r.returncode == 0, r.stderr
    assert json.loads(reader.result())["sweep"] == "small"
    assert (tmp_path / "README.md").is_symlink() and stat.S_ISFIFO(os.lstat(fifo).st_mode)
    text = real.read_bytes()
    assert text.startswith(b"top\r\n<!-- mmgen:sweep:small -->\r\n| rule |") and text.endswith(
        b"\r\n<!-- /mmgen:sweep:small -->\r\nend\r\n")
    assert b"\n" not in text.replace(b"\r\n", b"")  # every line ending is still CRLF


def test_write_output_names_the_option(tmp_path):
    assert write_output(tmp_path / "a" / "b.txt", b"x", "--figures") == tmp_path / "a" / "b.txt"
    assert (tmp_path / "a" / "b.txt").read_bytes() == b"x"
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="^" + re.escape(f"--figures {tmp_path / 'file' / 'c.png'}: cannot be "
                                                          "written (")):
        write_output(tmp_path / "file" / "c.png", b"png", "--figures")
    assert (tmp_path / "file").read_text() == "x"


@pytest.mark.parametrize("target, exc", [("stdout-link", "BrokenPipeError"), ("/dev/fd/1", "BrokenPipeError"),
                                         ("FIFO", "OutputError")])
def test_a_reader_that_goes_away_is_a_broken_pipe_for_stdout_and_an_output_error_for_a_fifo(tmp_path, target, exc):
    if target == "stdout-link":
        target = stdout_link(tmp_path)
    elif target == "FIFO":
        target = str(tmp_path / "fifo")
        os.mkfifo(target)
    code = ("import sys\nfrom mmgen.cli.common import emit_json\n"
            "try:\n    emit_json(sys.argv[1], {'x': 'y' * 1_000_000})\n"
            "except Exception as e:\n    print(type(e).__name__, e, file=sys.stderr)\n")
    p = subprocess.Popen([sys.executable, "-c", code, target], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    if target.endswith("fifo"):
        with open(target, "rb") as fh:
            fh.read(10)  # then the reader goes away
    else:
        p.stdout.read(10)
    p.stdout.close()
    _, err = p.communicate(timeout=120)
    assert err.startswith(exc), err
    if exc == "OutputError":
        assert f"--json {target}: cannot be written (Broken pipe)" in err
