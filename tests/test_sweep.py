"""Sweeps: bad files refused before work, identical results for any number of workers, nothing lost to a kill.

The Dask tests start a real ``dask scheduler`` and two ``dask worker``
processes on localhost (from this environment's ``dask`` command, in a
folder of their own), bounded by timeouts and killed at the end.
"""

from __future__ import annotations

import csv
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from dasktools import free_port, local_cluster

from mmgen import SpecError
from mmgen.controllers import CONTROLLERS
from mmgen.study.sweep import AXES, BUILTIN_SWEEPS, COLUMNS, load_sweep, plan, read_rows, run_sweep

#: Runs per point of a sweep's paper rule: every registered controller's paper gains, and NTSMC with zeta by eq. 21.
PAPER_RUNS = len(CONTROLLERS) + 1

SCENARIO = """name = "short"
duration = {duration}
[path]
amplitude = [0.2, 0.1, 0.05]
"""

SWEEP = """name = "small"
scenario = "short.toml"
rules = ["paper"]
[axes.payload_mass]
values = [0.0, 2.0]
[axes.uncertainty_factor]
start = 0.6
stop = 1.4
num = {num}
"""


def _files(folder: Path, duration: float = 1.0, num: int = 2) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "short.toml").write_text(SCENARIO.format(duration=duration))
    (folder / "small.toml").write_text(SWEEP.format(num=num))
    return folder / "small.toml"


def _content(rows):
    """Rows without their wall times, in table order."""
    return [{k: v for k, v in r.items() if k != "wall_seconds"} for r in rows]


def _table(folder: Path):
    return _content(read_rows(folder / "runs.csv"))


def _close(a, b, rtol=1e-9):
    """Two tables equal up to round-off in their numbers (they come from separate processes); keys, labels
    and axis values exactly."""
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra.keys() == rb.keys()
        for k in ra:
            try:
                x, y = float(ra[k]), float(rb[k])
            except ValueError:
                assert ra[k] == rb[k], k
                continue
            if k in ("key", "point", "diverged", "limit_contacts", *AXES):
                assert ra[k] == rb[k], k
            else:
                assert x == pytest.approx(y, rel=rtol, abs=1e-12), k
    return True


def _cli(*args, timeout=900, **kw):
    return subprocess.run([sys.executable, "-m", "mmgen", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **kw)


@pytest.mark.parametrize("patch, field", [
    ("[axes.speed]\nvalues = [1.0]\n", "axes.speed"),
    ("[axes.noise_scale]\nvalues = []\n", "axes.noise_scale.values"),
    ("[axes.noise_scale]\nstart = 1.0\nstop = 0.5\nnum = 3\n", "axes.noise_scale.stop"),
    ("[axes.payload_mass]\nvalues = [-1.0]\n", "axes.payload_mass"),
    ("[axes.random_seed]\nvalues = [1.0, 2.0]\n", "axes.random_seed"),
])
def test_bad_sweep_files_name_the_field(tmp_path, patch, field):
    path = _files(tmp_path)
    text = path.read_text()
    if "payload_mass" in patch:
        text = text.replace("[axes.payload_mass]\nvalues = [0.0, 2.0]\n", "")
    path.write_text(text + patch)
    with pytest.raises(SpecError, match=field.replace(".", r"\.")):
        load_sweep(path)


def test_a_sweep_over_its_time_budget_is_refused_before_any_work(tmp_path):
    path = _files(tmp_path)
    path.write_text("budget_seconds = 0.01\n" + path.read_text())
    with pytest.raises(SpecError, match="budget_seconds.*estimated"):
        plan(load_sweep(path))
    assert not (tmp_path / "out").exists()


def test_paper_ranges_covers_the_paper_ranges():
    spec = BUILTIN_SWEEPS["paper-ranges"]
    ax = {a.name: a.values for a in spec.axes}
    assert min(ax["payload_mass"]) == 0 and max(ax["payload_mass"]) == 2.5 and len(ax["payload_mass"]) >= 6
    assert min(ax["uncertainty_factor"]) == pytest.approx(0.6) and max(ax["uncertainty_factor"]) == 1.4
    assert min(ax["disturbance_frequency"]) == 0 and max(ax["disturbance_frequency"]) == 2
    assert len(ax["uncertainty_factor"]) >= 5 and len(ax["disturbance_frequency"]) >= 5
    assert "paper" in spec.rules  # four controllers: NTSMC twice, CTC, PID


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """The small sweep in this process: the reference of every other run."""
    folder = tmp_path_factory.mktemp("sweep")
    spec = load_sweep(_files(folder, duration=1.0, num=2))
    res = run_sweep(spec, folder / "one", workers=1)
    return folder, spec, res


def test_one_row_per_run_with_every_column(local):
    folder, spec, res = local
    rows = read_rows(folder / "one" / "runs.csv")
    assert len(rows) == 4 * PAPER_RUNS and len({r["key"] for r in rows}) == len(rows)
    with open(folder / "one" / "runs.csv") as fh:
        assert next(csv.reader(fh)) == COLUMNS
    assert all(r["diverged"] == "0" and float(r["rms_norm"]) > 0 for r in rows)
    assert {r["payload_mass"] for r in rows} == {"0.0", "2.0"}


def test_two_workers_give_the_same_table(local):
    folder, spec, res = local
    run_sweep(spec, folder / "two", workers=2)
    assert _table(folder / "two") == _table(folder / "one")


def test_resume_completes_only_the_missing_runs(local):
    folder, spec, res = local
    out = folder / "cut"
    run_sweep(spec, out, workers=1)
    lines = (out / "runs.csv").read_text().splitlines(keepends=True)
    (out / "runs.csv").write_text("".join(lines[:1 + 6]) + lines[7][:20])  # 6 rows, then a write cut short
    with pytest.raises(Exception, match="--resume"):
        run_sweep(spec, out, workers=1)
    again = run_sweep(spec, out, workers=1, resume=True)
    assert again["skipped"] == 1 and again["computed"] == 3  # point 0 complete; points 1-3 (re)run
    assert _table(out) == _table(folder / "one")


@pytest.fixture
def cluster(tmp_path):
    """A dask scheduler and two single-threaded workers on localhost; killed afterwards."""
    with local_cluster(tmp_path / "workers") as c:
        yield c


def test_a_dask_cluster_gives_the_local_table_and_survives_a_killed_worker(local, cluster, tmp_path):
    folder, spec, res = local
    addr, procs = cluster
    run_sweep(spec, tmp_path / "dask", scheduler=addr)
    assert _close(_table(tmp_path / "dask"), _table(folder / "one"))
    # A longer sweep; one worker is killed once the first point has landed.
    big = load_sweep(_files(tmp_path / "big", duration=10.0, num=6))
    ref = run_sweep(big, tmp_path / "big-local", workers=1)
    out = tmp_path / "big-dask"
    p = subprocess.Popen([sys.executable, "-m", "mmgen", "-q", "sweep", tmp_path / "big" / "small.toml", "--out",
                          out, "--scheduler", addr], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not ((out / "runs.csv").is_file() and len(read_rows(out / "runs.csv")) > 0):
        assert p.poll() is None and time.monotonic() < deadline, p.communicate()
        time.sleep(0.05)
    procs[1].kill()
    _, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    rows = read_rows(out / "runs.csv")
    assert len(rows) == len({r["key"] for r in rows}) == 12 * PAPER_RUNS  # each run once
    assert _close(_content(rows), _content(ref["rows"]))


def test_resume_after_the_client_is_killed(tmp_path):
    spec_path = _files(tmp_path / "files", duration=10.0, num=6)
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "mmgen", "-q", "sweep", spec_path, "--out", out, "--workers", "1"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while not ((out / "runs.csv").is_file() and len(read_rows(out / "runs.csv")) >= 8):
        assert p.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    before = {r["key"] for r in read_rows(out / "runs.csv")}
    runs = len(CONTROLLERS) + 1  # the paper rule: every controller's paper gains and NTSMC with zeta by eq. 21
    assert 0 < len(before) < 12 * runs
    r = _cli("sweep", spec_path, "--out", out, "--resume", "--workers", "1", "--json", "-")
    assert r.returncode == 0, r.stderr
    import json
    summary = json.loads(r.stdout)
    assert summary["skipped_points"] == len(before) // runs
    assert summary["computed_points"] == 12 - len(before) // runs
    rows = read_rows(out / "runs.csv")
    assert len(rows) == len({x["key"] for x in rows}) == 12 * runs and before <= {x["key"] for x in rows}


def test_paper_ranges_runs_and_the_readme_summary_is_this_run(tmp_path):
    """`mmgen sweep paper-ranges` end to end (all local cores); README's summary region must match it."""
    from test_experiment import _readme_block

    from mmgen.study.sweep_report import summary_markdown, write_heatmaps
    res = run_sweep(BUILTIN_SWEEPS["paper-ranges"], tmp_path / "pr")
    assert res["computed"] == 150 and len(res["rows"]) == 150 * (PAPER_RUNS + len(CONTROLLERS))
    assert not any(r["diverged"] == "1" for r in res["rows"])
    figs = write_heatmaps(res["plan"], res["rows"], tmp_path / "pr")
    assert len(figs) == 6 and all(f.stat().st_size > 10_000 for f in figs)
    got = _readme_block("sweep:paper-ranges")
    if got is None:
        pytest.skip("no README.md with result regions (tests run outside the repository)")
    assert got == summary_markdown(res["plan"], res["rows"]), \
        "README's sweep summary is stale: run `mmgen sweep paper-ranges --markdown README.md --figures docs/figures`"


def test_repeated_grid_values_are_refused(tmp_path):
    path = _files(tmp_path)
    path.write_text(path.read_text().replace("values = [0.0, 2.0]", "values = [2.0, 2.0]"))
    with pytest.raises(SpecError, match=r"axes\.payload_mass\.values.*repeats"):
        load_sweep(path)


def test_an_lhs_sweep_draws_seeded_points_inside_its_ranges(tmp_path):
    path = _files(tmp_path)
    text = path.read_text().replace("values = [0.0, 2.0]", "start = 0.0\nstop = 2.0").replace("num = 2\n", "")
    path.write_text('sampling = "lhs"\nsamples = 9\nseed = 3\n' + text)
    a, b = plan(load_sweep(path)), plan(load_sweep(path))
    assert a.points == b.points and len(a.points) == 9
    assert all(0 <= p["payload_mass"] <= 2 and 0.6 <= p["uncertainty_factor"] <= 1.4 for p in a.points)
    # one point per ninth of each range: a Latin hypercube
    assert sorted(int(p["payload_mass"] / 2 * 9) for p in a.points) == list(range(9))


def test_force_never_overwrites_a_table_mmgen_did_not_write(local, tmp_path):
    folder, spec, res = local
    out = tmp_path / "mine"
    out.mkdir()
    (out / "runs.csv").write_text("my,own,table\n")
    with pytest.raises(Exception, match="not empty"):
        run_sweep(spec, out, workers=1)
    with pytest.raises(Exception, match="runs.csv would be overwritten"):
        run_sweep(spec, out, workers=1, force=True)
    assert (out / "runs.csv").read_text() == "my,own,table\n"


def test_equal_bandwidth_alone_is_compared_with_the_eq21_design(tmp_path):
    from mmgen.study.sweep_report import rule_rows
    path = _files(tmp_path)
    path.write_text(path.read_text().replace('rules = ["paper"]', 'rules = ["equal-bandwidth"]'))
    pl = plan(load_sweep(path))
    labels, ntsmc, base = rule_rows(pl, "equal-bandwidth")
    assert ntsmc in [r.label for r in pl.runs] and len(base) == len(CONTROLLERS) - 1


# -- issue 18, section 3: refuse before work, never exhaust the machine -----------------------------------------

def _one_line(exc_info) -> str:
    msg = str(exc_info.value)
    assert "\n" not in msg, msg
    return msg


@pytest.mark.parametrize("axes, field, count", [
    ("[axes.payload_mass]\nstart = 0.0\nstop = 2.0\nnum = 2000000000\n", r"axes\.payload_mass\.num", None),
    ("[axes.payload_mass]\nstart = 0.0\nstop = 2.0\nnum = 9223372036854775807\n", r"axes\.payload_mass\.num", None),
    ("".join(f"[axes.{a}]\nstart = 0.5\nstop = 1.0\nnum = 65536\n" for a in
             ("payload_mass", "disturbance_frequency", "noise_scale", "offset_scale")), "axes", 2 ** 64),
    ("".join(f"[axes.{a}]\nstart = 0.5\nstop = 1.0\nnum = 65536\n" for a in
             ("payload_mass", "disturbance_frequency", "noise_scale", "offset_scale", "disturbance_amplitude",
              "uncertainty_factor")), "axes", 2 ** 96),
    ("".join(f"[axes.{a}]\nstart = 0.1\nstop = 1.0\nnum = 7\n" for a in
             ("payload_mass", "disturbance_frequency", "noise_scale", "offset_scale", "disturbance_amplitude",
              "uncertainty_factor")), "axes", 7 ** 6),
    ("[axes.payload_mass]\nvalues = [" + ", ".join(str(i) for i in range(100_001)) + "]\n",
     r"axes\.payload_mass\.values", None),
    ("[axes.payload_mass]\nstart = 0.0\nstop = 2.0\nnum = 400\n[axes.noise_scale]\nstart = 0.0\nstop = 2.0\n"
     "num = 400\n", "axes", 160_000),
])
def test_huge_grids_are_refused_in_exact_integers_before_any_allocation(tmp_path, axes, field, count):
    import tracemalloc
    path = _files(tmp_path)
    path.write_text(path.read_text().split("[axes.payload_mass]")[0] + axes)
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(SpecError, match=field) as exc:
            load_sweep(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    msg = _one_line(exc)
    assert msg.startswith(f"{path}: ")
    if count is not None:
        assert f"the grid has {count} points; at most 100000" in msg  # not wrapped to 0 or a negative count
    assert peak < 200 * 2 ** 20 and time.perf_counter() - t0 < 30


@pytest.mark.parametrize("samples", [100_001, 10 ** 12, 2 ** 63 - 1, 0, -5])
def test_lhs_samples_beyond_the_limit_are_refused(tmp_path, samples):
    path = _files(tmp_path)
    text = path.read_text().replace("values = [0.0, 2.0]", "start = 0.0\nstop = 2.0").replace("num = 2\n", "")
    path.write_text(f'sampling = "lhs"\nsamples = {samples}\n' + text)
    with pytest.raises(SpecError, match=r"samples: must be an integer in \[1, 100000\]"):
        load_sweep(path)


def test_plan_refuses_a_huge_spec_built_in_code_before_loading_anything(tmp_path, monkeypatch):
    import dataclasses

    from mmgen.study.sweep import Axis
    spec = load_sweep(_files(tmp_path))

    def no(*a, **k):
        raise AssertionError("planning went on past the point count")

    from mmgen.study import scenario
    monkeypatch.setattr(scenario, "load_scenario_fields", no)  # plan() imports it when it runs
    big = tuple(float(i) for i in range(65536))
    huge = dataclasses.replace(spec, axes=tuple(Axis(a, big) for a in ("payload_mass", "noise_scale",
                                                                       "offset_scale", "disturbance_frequency")))
    with pytest.raises(SpecError, match=f"axes: the grid has {2 ** 64} points"):
        plan(huge)
    with pytest.raises(SpecError, match="samples"):
        plan(dataclasses.replace(spec, sampling="lhs", samples=10 ** 15,
                                 axes=(Axis("payload_mass", (0.0, 1.0)),)))


class _Server:
    """A TCP server on localhost that is not a Dask scheduler: each connection gets ``reply`` (or nothing)."""

    def __init__(self, reply: bytes | None, close: bool = True):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.reply, self.close_after = reply, close
        self.held = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            if self.reply is not None:
                conn.sendall(self.reply)
            if self.close_after:
                conn.close()
            else:
                self.held.append(conn)  # say nothing, keep the connection open

    def stop(self):
        self.sock.close()
        for c in self.held:
            c.close()


SERVERS = {
    "http": (b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n", True, "does not speak Dask's protocol"),
    "ssh": (b"SSH-2.0-OpenSSH_9.6\r\n", False, "does not speak Dask's protocol"),
    "silent": (None, False, "no Dask handshake within 0.5 s"),
    "closes": (b"", True, "closed the connection without a Dask handshake"),
    "length-then-garbage": (struct.pack("<Q", 16) + b"\xff" * 16, True, "does not speak Dask's protocol"),
    "short": (struct.pack("<Q", 1000) + b"abc", True, "closed the connection without a Dask handshake"),
}


@pytest.mark.parametrize("kind", list(SERVERS))
def test_a_scheduler_address_that_is_not_dask_fails_fast_before_planning(tmp_path, monkeypatch, kind):
    from mmgen.study import cluster, sweep
    reply, close, why = SERVERS[kind]
    monkeypatch.setattr(cluster, "SCHEDULER_TIMEOUT", 0.5)
    spec = load_sweep(_files(tmp_path))

    def no(*a, **k):
        raise AssertionError("planned before the scheduler was reached")

    monkeypatch.setattr(sweep, "plan", no)
    server = _Server(reply, close)
    t0 = time.perf_counter()
    try:
        with pytest.raises(sweep.SchedulerError) as exc:
            run_sweep(spec, tmp_path / "out", scheduler=server.address)
    finally:
        server.stop()
    msg = _one_line(exc)
    assert msg.startswith(f"--scheduler {server.address}: ") and why in msg, msg
    assert time.perf_counter() - t0 < 10
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:{port}", "127.0.0.1:{port}", "tcp://localhost:{port}"])
def test_a_closed_scheduler_port_fails_at_once_and_leaves_nothing(tmp_path, monkeypatch, address):
    from mmgen.study import sweep
    spec = load_sweep(_files(tmp_path))
    monkeypatch.setattr(sweep, "plan", lambda *a, **k: pytest.fail("planned before the scheduler was reached"))
    t0 = time.perf_counter()
    addr = address.format(port=free_port())
    with pytest.raises(sweep.SchedulerError, match="cannot connect.*refused.*dask scheduler") as exc:
        run_sweep(spec, tmp_path / "out", scheduler=addr)
    assert _one_line(exc).startswith(f"--scheduler {addr}: ")
    assert time.perf_counter() - t0 < 5 and not (tmp_path / "out").exists()


def test_cli_bad_scheduler_is_a_usage_error_in_one_line(tmp_path):
    spec = _files(tmp_path)
    server = _Server(b"HTTP/1.1 400 Bad Request\r\n\r\n")
    try:
        for addr in (server.address, f"tcp://127.0.0.1:{free_port()}"):
            t0 = time.perf_counter()
            r = _cli("sweep", spec, "--out", tmp_path / "out", "--scheduler", addr, timeout=120)
            assert r.returncode == 2, r.stderr
            lines = [ln for ln in r.stderr.splitlines() if ln.startswith("mmgen: error:")]
            assert len(lines) == 1 and f"--scheduler {addr}" in lines[0] and "Traceback" not in r.stderr, r.stderr
            assert time.perf_counter() - t0 < 60 and not (tmp_path / "out").exists()
    finally:
        server.stop()


def _copy(local, name, tmp_path) -> Path:
    import shutil
    folder, spec, res = local
    out = tmp_path / name
    shutil.copytree(folder / "one", out)
    return out


def _lines(out: Path) -> list[str]:
    return (out / "runs.csv").read_text(encoding="utf-8", errors="replace").splitlines()


def test_resume_of_an_emptied_table_starts_it_again_and_never_duplicates(local, tmp_path, caplog):
    folder, spec, res = local
    for content in (b"", b"key,point,lab"):  # emptied; the header's write cut short
        out = _copy(local, f"empty{len(content)}", tmp_path)
        (out / "runs.csv").write_bytes(content)
        with caplog.at_level("WARNING", logger="mmgen"):
            again = run_sweep(spec, out, workers=1, resume=True)
        assert "no complete header" in caplog.text
        assert again["computed"] == 4 and _table(out) == _table(folder / "one")
        for _ in range(2):  # further resumes write nothing again
            again = run_sweep(spec, out, workers=1, resume=True)
            assert again["computed"] == 0 and len(_lines(out)) == 1 + 4 * PAPER_RUNS


def test_resume_repairs_a_damaged_table_from_what_it_can_read(local, tmp_path, caplog):
    folder, spec, res = local
    out = _copy(local, "damaged", tmp_path)
    raw = (out / "runs.csv").read_bytes().split(b"\n")
    header, rows = raw[0], raw[1:-1]
    broken = [header, rows[0], rows[0], b"\xff\xfe not utf-8 " + rows[1][12:], rows[2], b"", b"a,b,c",
              rows[3].replace(b",", b";"), *rows[4:12], rows[12], rows[12], rows[13], rows[14], rows[15][:30]]
    (out / "runs.csv").write_bytes(b"\n".join(broken))
    with caplog.at_level("WARNING", logger="mmgen"):
        again = run_sweep(spec, out, workers=1, resume=True)
    assert "dropped 4 damaged line(s)" in caplog.text and "2 duplicate row(s)" in caplog.text, caplog.text
    assert again["computed"] == 2  # the points of rows 1, 3 and 15: points 0 and 3
    assert _table(out) == _table(folder / "one") and len(_lines(out)) == 1 + 4 * PAPER_RUNS


def test_resume_never_appends_what_is_there_already(local, tmp_path):
    folder, spec, res = local
    out = _copy(local, "twice", tmp_path)
    lines = _lines(out)
    (out / "runs.csv").write_text("\n".join(lines[:1] + lines[1:6] + lines[1:6]) + "\n")  # 5 rows, each twice
    for _ in range(3):
        run_sweep(spec, out, workers=1, resume=True)
        rows = read_rows(out / "runs.csv")
        assert len(_lines(out)) == 1 + 4 * PAPER_RUNS and len({r["key"] for r in rows}) == 4 * PAPER_RUNS


@pytest.mark.parametrize("header", [
    ",".join(f"c{i}" for i in range(len(COLUMNS))),  # a foreign header with the right column count
    ",".join(COLUMNS).upper(),
    ",".join(reversed(COLUMNS)),
    "\ufeff" + ",".join(COLUMNS),
])
def test_a_table_with_a_foreign_header_is_refused_and_untouched(local, tmp_path, header):
    from mmgen.errors import OutputError
    folder, spec, res = local
    out = _copy(local, "foreign", tmp_path)
    lines = _lines(out)
    raw = ("\n".join([header] + lines[1:9]) + "\n").encode()
    (out / "runs.csv").write_bytes(raw)
    meta = (out / "sweep.json").read_bytes()
    with pytest.raises(OutputError, match="first line is not the header this mmgen writes") as exc:
        run_sweep(spec, out, workers=1, resume=True)
    assert _one_line(exc)
    assert (out / "runs.csv").read_bytes() == raw and (out / "sweep.json").read_bytes() == meta
    with pytest.raises(OutputError, match="not the header of an mmgen sweep table"):
        read_rows(out / "runs.csv")


@pytest.mark.parametrize("damage, why", [
    (lambda b: b[: len(b) // 2], "sweep.json is damaged: "),
    (lambda b: b"", "sweep.json is damaged: the file is empty"),
    (lambda b: b"\xff" + b[1:], "sweep.json is damaged: "),
    (lambda b: b'{"format": "mmgen-sweep/1", "name": "small"}', "sweep.json is damaged: it has no fingerprint"),
    (lambda b: b'{"a": 1}', "was not written by mmgen sweep"),
    (lambda b: b"[1, 2]", "was not written by mmgen sweep"),
])
def test_a_damaged_sweep_json_is_called_damaged_and_kept(local, tmp_path, damage, why):
    from mmgen.errors import OutputError
    folder, spec, res = local
    out = _copy(local, "meta", tmp_path)
    raw = damage((out / "sweep.json").read_bytes())
    (out / "sweep.json").write_bytes(raw)
    table = (out / "runs.csv").read_bytes()
    for resume in (True, False):
        with pytest.raises(OutputError, match=why) as exc:
            run_sweep(spec, out, workers=1, resume=resume)
        assert _one_line(exc)
    assert (out / "sweep.json").read_bytes() == raw and (out / "runs.csv").read_bytes() == table


def test_a_folder_named_sweep_json_in_a_force_folder_is_refused_without_a_stray_lock(local, tmp_path):
    from mmgen.errors import OutputError
    from mmgen.study.sweep import _folder_lock
    folder, spec, res = local
    out = tmp_path / "mine"
    (out / "sweep.json").mkdir(parents=True)
    (out / "sweep.json" / "notes").write_text("mine\n")
    for resume in (False, True):
        with pytest.raises(OutputError, match="sweep.json is not a regular file") as exc:
            run_sweep(spec, out, workers=1, force=True, resume=resume)
        assert _one_line(exc)
    assert sorted(p.name for p in out.rglob("*")) == ["notes", "sweep.json"]
    _folder_lock(out).release()  # free: the refused sweeps released their lock


def test_the_sweeps_axes_are_the_shared_schemas_condition_columns():
    from mmgen.study.runs_table import CONDITION_COLUMNS, RUN_COLUMNS
    assert list(AXES) == CONDITION_COLUMNS
    assert COLUMNS == ["key", "point", *RUN_COLUMNS, "wall_seconds"]


def test_the_summary_counts_near_ties_as_ties_and_reports_saturation_and_chattering_while_tracking():
    """Hand-made rows with known answers: a 0.3 % lead is a tie, not a win; a diverged run is never lowest; the
    saturation and chattering counts read the tracking-window columns against the tuned file's budget."""
    from types import SimpleNamespace

    from mmgen.study.sweep_report import summary, summary_markdown
    labels = {"N": "ntsmc", "C": "ctc", "P": "pid"}
    runs = [SimpleNamespace(label=lb, controller=c, rule="tuned") for lb, c in labels.items()]
    plan_ = SimpleNamespace(spec=SimpleNamespace(rules=("tuned",)), runs=runs, points=[{}] * 4,
                            chattering_budget=100.0)
    # point -> label -> (rms_norm, peak |tau|/effort after the transient, chattering there), None: diverged
    table = {0: {"N": (1.0, 0.9, 50), "C": (1.003, 0.9, 50), "P": (2.0, 0.9, 50)},   # N ahead by 0.3 %: a tie
             1: {"N": (1.0, 1.2, 50), "C": (1.5, 0.9, 50), "P": (2.0, 0.9, 50)},     # N lowest, but it saturates
             2: {"N": (1.0, 0.9, 50), "C": (0.5, 0.9, 150), "P": (1.0, 0.9, 50)},    # C lowest, over the budget
             3: {"N": (1.0, 0.9, 50), "C": (1.0, 0.9, 50), "P": None}}               # N and C equal, P diverged
    rows = []
    for i, per in table.items():
        for lb, v in per.items():
            row = {"point": str(i), "label": lb, "diverged": "1" if v is None else "0"}
            if v is not None:
                row.update({"rms_norm": str(v[0]), "peak_tau_over_limit_tracking": str(v[1]),
                            "chattering_tracking_N": str(v[2]), "chattering_N": str(v[2]),
                            **{f"{a}_ITAE": str(v[0]) for a in "xyz"}})
            rows.append(row)
    s = summary(plan_, rows)["tuned"]
    assert s["ntsmc"] == "N" and s["points"] == 4
    assert s["ntsmc_wins"] == 1 and s["ties"] == 2
    got = {lb: (v["lowest"], v["saturated"], v["over_budget"], v["diverged"]) for lb, v in s["labels"].items()}
    assert got == {"N": (1, 1, 0, 0), "C": (1, 0, 1, 0), "P": (0, 0, 0, 1)}
    md = summary_markdown(plan_, rows)
    assert "| tuned | C | 1.5 | 1 | 0.5 | 1 | 0 | 1 | 0 |" in md and "near-ties 2" in md


def test_a_sweep_with_glibcs_vector_math_is_another_sweep_and_its_workers_compute_with_it(tmp_path, monkeypatch):
    """MMGEN_VECTOR_MATH=1 changes the plan's fingerprint (a folder is never resumed under the other math) and
    the rows, by round-off amplified by the closed loop (1.2e-5 in one run's error RMS here, where it
    saturates and chatters; 1e-3 would still catch a wrong function); the worker state is kept per math."""
    from mmgen.codegen.lanes import VECTOR_MATH_ENV, vector_math
    if not vector_math():
        pytest.skip("no glibc vector math here (glibc 2.35+, x86-64)")
    path = _files(tmp_path / "spec")
    monkeypatch.setenv(VECTOR_MATH_ENV, "0")
    libm = plan(load_sweep(path))
    a = run_sweep(load_sweep(path), tmp_path / "libm", workers=1, plan_=libm)
    monkeypatch.setenv(VECTOR_MATH_ENV, "1")
    vec = plan(load_sweep(path))
    assert vec.fingerprint != libm.fingerprint
    b = run_sweep(load_sweep(path), tmp_path / "vector", workers=1, plan_=vec)
    ra, rb = _content(a["rows"]), _content(b["rows"])
    assert len(ra) == len(rb) > 0
    moved = False
    for x, y in zip(ra, rb):
        # Tracking indices; chattering (tau's total variation) of a chattering law moves by 0.7 % here.
        for k in ("rms_norm", "x_ITAE", "y_RMS", "z_IAE"):
            assert float(y[k]) == pytest.approx(float(x[k]), rel=1e-3, abs=1e-12), k
            moved |= y[k] != x[k]
    assert moved  # the second sweep did compute with the other math (not the first one's cached simulator)
