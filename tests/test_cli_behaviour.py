"""The command line as a process: exit codes, signals, pipes, start-up cost, partial inputs.

Every test runs ``python -m mmgen`` (or :func:`mmgen.cli.main`) the way a
user or a script does and checks the exit code of :data:`EXIT_CODES` and
the one line the command prints, never a traceback.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from mmgen.cli import EXIT_CODES
from mmgen.cli.main import BROKEN_PIPE, COMMANDS, INTERRUPTED, build_parser
from mmgen.controllers import CONTROLLERS

PACKAGE = Path(__file__).resolve().parents[1] / "mmgen"
HEAVY = ("numpy", "casadi", "sympy", "scipy")


def cli(*args, cwd=None, timeout=600, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mmgen", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout, env=None if env is None else {**os.environ, **env})


def _one_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


# -- the exit-code table ----------------------------------------------------------------------------------------

def test_every_exit_code_is_documented_once_and_shown_by_help():
    assert {0, 1, 2, 3, 4, 5, 6, INTERRUPTED, BROKEN_PIPE} == set(EXIT_CODES)
    assert INTERRUPTED == 130 and "SIGTERM" in EXIT_CODES[130] and "kept" in EXIT_CODES[130]
    assert BROKEN_PIPE == 141
    out = cli("--help").stdout
    for code, meaning in EXIT_CODES.items():
        assert f"{code}  {meaning}" in out


# -- start-up: --version and --help import no numerical library -------------------------------------------------

# The CLI's own import chain, with the package's __init__ (which the CLI does not control) replaced by a bare
# package: what `mmgen --version` costs once mmgen/__init__.py imports its stages lazily.
_LIGHT = """
import sys, types
pkg = types.ModuleType("mmgen"); pkg.__path__ = [{path!r}]; sys.modules["mmgen"] = pkg
from mmgen.cli.main import main
try:
    main({argv!r})
except SystemExit as exc:
    code = exc.code
print("HEAVY", sorted(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)
"""


@pytest.mark.parametrize("argv", [["--version"], ["--help"], ["-q", "--help"], ["--version", "compare"]],
                         ids=["version", "help", "quiet-help", "version-before-command"])
def test_version_and_help_import_no_numerical_library(argv):
    r = subprocess.run([sys.executable, "-c", _LIGHT.format(path=str(PACKAGE), argv=argv, heavy=HEAVY)],
                       capture_output=True, text=True, timeout=120)
    assert "HEAVY []" in r.stderr, r.stderr
    assert "mmgen 0." in r.stdout or "exit codes:" in r.stdout, r.stdout


@pytest.mark.parametrize("argv", [["--version"], ["--help"], *([c, "--help"] for c in COMMANDS)],
                         ids=["version", "help", *(f"{c}-help" for c in COMMANDS)])
def test_the_entry_point_itself_starts_without_numerical_libraries(argv):
    """``python -m mmgen`` as installed (the package's lazy __init__ included): no numerical library for help."""
    probe = ("import sys, runpy\nsys.argv = ['mmgen'] + {argv!r}\ntry:\n    runpy.run_module('mmgen', "
             "run_name='__main__')\nexcept SystemExit:\n    pass\nprint('HEAVY', sorted(m for m in {heavy!r} "
             "if m in sys.modules), file=sys.stderr)").format(argv=argv, heavy=HEAVY)
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert "HEAVY []" in r.stderr, r.stderr


def test_the_overview_lists_every_command_with_the_help_its_module_registers():
    """The light table of commands (COMMANDS) and the modules' own parsers say the same."""
    full = build_parser()
    sub = next(a for a in full._actions if a.dest == "command")
    assert list(sub.choices) == list(COMMANDS)
    shown = {a.dest: a.help for a in sub._choices_actions}
    assert shown == {c: h for c, (_, h) in COMMANDS.items()}
    light = build_parser(())
    assert list(next(a for a in light._actions if a.dest == "command").choices) == list(COMMANDS)


def test_the_parsers_light_constants_are_the_studys():
    import importlib
    cli_study, cli_tune = (importlib.import_module(f"mmgen.cli.{m}") for m in ("study", "tune"))
    rules, tune = (importlib.import_module(f"mmgen.study.{m}") for m in ("rules", "tune"))  # the modules, not
    # the functions of the same names that mmgen.study exports
    assert cli_study.RULES == rules.RULES
    assert (cli_tune.COSTS, cli_tune.AGGREGATES, cli_tune.METHODS) == (tune.COSTS, tune.AGGREGATES, tune.METHODS)
    assert cli_tune.TORQUE_WINDOWS == tune.TORQUE_WINDOWS
    assert cli_tune.FREE == tune.FREE
    d = tune.TuneOptions()
    assert cli_tune.DEFAULTS == {k: getattr(d, k) for k in cli_tune.DEFAULTS}
    cli_sweep, sweep = importlib.import_module("mmgen.cli.sweep"), importlib.import_module("mmgen.study.sweep")
    assert cli_sweep.BUILTIN_SWEEPS == tuple(sweep.BUILTIN_SWEEPS)
    assert cli_sweep.SCHEDULER_TIMEOUT == sweep.SCHEDULER_TIMEOUT == importlib.import_module(
        "mmgen.study.cluster").SCHEDULER_TIMEOUT


# -- a closed standard output -----------------------------------------------------------------------------------

@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["compare", "--help"], ["info"], ["info", "--json", "-"],
                                  ["urdf"]], ids=["help", "version", "compare-help", "info", "info-json", "urdf"])
def test_a_closed_pipe_exits_141_without_a_traceback(argv):
    """As `mmgen info | head -1` when head has exited: the reader is gone before mmgen writes."""
    p = subprocess.Popen([sys.executable, "-m", "mmgen", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    p.stdout.close()
    err = p.stderr.read()
    assert p.wait(timeout=300) == BROKEN_PIPE, err
    assert "Traceback" not in err and "Exception ignored" not in err and "BrokenPipe" not in err, err


def test_a_pipe_read_to_the_end_is_not_affected(tmp_path):
    r = subprocess.run(f"{shlex.quote(sys.executable)} -m mmgen --help | head -1", shell=True, capture_output=True,
                       text=True, timeout=120)
    assert r.stdout.startswith("usage: mmgen") and r.stderr == "", r.stderr


# -- SIGINT and SIGTERM -----------------------------------------------------------------------------------------

def _start(argv, cwd, new_group=False) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "mmgen", *map(str, argv)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=cwd, start_new_session=new_group)


def _watchdog(p: subprocess.Popen, seconds: float) -> threading.Timer:
    t = threading.Timer(seconds, p.kill)  # a hung child must fail the test, not hang it
    t.daemon = True
    t.start()
    return t


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_compare_exits_130_with_one_line(tmp_path, sig):
    p = _start(["compare", "--scenario", "nominal", "--out", tmp_path / "out", "--backend", "casadi"], tmp_path)
    dog = _watchdog(p, 300)
    before = []
    for line in p.stderr:  # the handler is installed once the command prints its first step
        before.append(line)
        if line.startswith("mmgen: reference:"):
            break
    p.send_signal(sig)
    after = p.stderr.read()
    code = p.wait()
    dog.cancel()
    assert code == INTERRUPTED, "".join(before) + after
    line = _one_line(after)
    assert line.startswith(f"mmgen: interrupted ({sig.name}): ") and "run the same command again" in line, line
    assert not (tmp_path / "out" / "results.json").exists()


def test_an_interrupted_compare_keeps_the_runs_that_finished(tmp_path):
    """SIGINT while the second run is under way: the first run's results are written, marked interrupted."""
    p = _start(["compare", "--scenario", "nominal", "--out", tmp_path / "out", "--backend", "casadi"], tmp_path)
    dog = _watchdog(p, 600)
    before = []
    for line in p.stderr:
        before.append(line)
        if line.startswith("mmgen: running CTC"):  # NTSMC, the first run, has finished
            break
    p.send_signal(signal.SIGINT)
    after = p.stderr.read()
    code = p.wait()
    dog.cancel()
    assert code == INTERRUPTED, "".join(before) + after
    line = _one_line(after)
    assert "runs that had finished are in" in line, line
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    assert data["interrupted"] is True and [r["label"] for r in data["runs"]][:1] == ["NTSMC"]
    assert all(r["indices"] is not None for r in data["runs"])  # only finished runs, each with its indices
    assert not any(f.suffix == ".png" for f in (tmp_path / "out").iterdir())


def test_an_interrupted_tune_writes_the_controllers_it_finished_as_a_partial_tuned_file(tmp_path):
    """SIGINT while CTC is being tuned: NTSMC's tuned gains are written (a partial file compare can read).

    One process (``--workers 1``), so that the controllers are tuned one after another, NTSMC first.
    """
    (tmp_path / "short.toml").write_text('name = "short"\nduration = 1.0\n')
    p = _start(["tune", "--scenario", "short.toml", "--out", "g.toml", "--budget", "300", "--conditions", "1",
                "--workers", "1"], tmp_path)
    dog = _watchdog(p, 600)
    before = []
    for line in p.stderr:
        before.append(line)
        if line.lstrip().startswith("ctc it"):  # NTSMC's tuning has finished
            break
    p.send_signal(signal.SIGINT)
    after = p.stderr.read()
    code = p.wait()
    dog.cancel()
    assert code == INTERRUPTED, "".join(before[-5:]) + after
    lines = [ln for ln in after.splitlines() if ln.startswith("mmgen: interrupted")]
    assert len(lines) == 1 and "tuned gains of ntsmc are in g.toml" in lines[0] and "Traceback" not in after, after
    from mmgen.study.scenario import load_scenario
    from mmgen.study.tune import load_tuned
    tuned = load_tuned(tmp_path / "g.toml", load_scenario(tmp_path / "short.toml"))
    assert "ntsmc" in tuned and "ctc" not in tuned and "pid" not in tuned


@pytest.mark.parametrize("how", ["SIGINT to the group", "SIGTERM to mmgen"])
def test_an_interrupted_parallel_tune_exits_130_with_one_line(tmp_path, how):
    """Ctrl-C (SIGINT to the process group), or SIGTERM to mmgen alone (its workers are then stopped by it),
    while the controllers are tuned side by side on two processes: one line, and no search left running (each
    has minutes to go: 3 s rollouts, a budget of 3000, so that an exit within 30 s, allowed for a loaded machine,
    cannot come from searches that ran to their end)."""
    (tmp_path / "short.toml").write_text('name = "short"\nduration = 3.0\n')
    p = _start(["tune", "--scenario", "short.toml", "--out", "g.toml", "--budget", "3000", "--conditions", "1",
                "--workers", "2"], tmp_path, new_group=True)
    dog = _watchdog(p, 600)
    seen = set()
    for line in p.stderr:
        if " it " in line:
            seen.add(line.split()[0])
        if len(seen) >= 2:  # two controllers' searches are running at once
            break
    if how.endswith("group"):
        os.killpg(p.pid, signal.SIGINT)
    else:
        p.send_signal(signal.SIGTERM)
    t0 = time.perf_counter()
    after = p.stderr.read()
    code = p.wait()
    waited = time.perf_counter() - t0
    dog.cancel()
    assert code == INTERRUPTED and len(seen) == 2, after
    assert waited < 30, f"{waited:.1f} s from the signal to the exit: the searches were waited for"
    lines = [ln for ln in after.splitlines() if ln.startswith("mmgen: interrupted")]
    assert len(lines) == 1 and "Traceback" not in after, after
    time.sleep(0.5)
    assert not _group_members(p.pid), "worker processes left running"  # the group held mmgen and its workers


def _group_members(pgid: int) -> list[int]:
    """Live processes of a process group (Linux /proc; empty where there is none)."""
    out = []
    for d in os.listdir("/proc") if os.path.isdir("/proc") else ():
        try:
            stat = Path("/proc", d, "stat").read_text()
        except (OSError, ValueError):
            continue
        fields = stat.rsplit(")", 1)[-1].split()  # after "pid (comm)": state, ppid, pgrp, ...
        if d.isdigit() and len(fields) > 2 and fields[2] == str(pgid) and fields[0] != "Z":
            out.append(int(d))
    return out


SWEEP_BASE = """
name = "base"
duration = 5.0
[design]
zeta = false
"""

SWEEP = """
name = "tiny"
scenario = "base.toml"
rules = ["paper"]
[axes.payload_mass]
values = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
[axes.uncertainty_factor]
values = [0.6, 1.4]
"""


@pytest.mark.parametrize("how", ["SIGTERM to mmgen", "SIGINT to the group"])
def test_an_interrupted_sweep_keeps_its_rows_and_prints_the_command_that_resumes_it(tmp_path, how):
    """Two local workers; Ctrl-C reaches them too (the process group), SIGTERM only the parent."""
    (tmp_path / "base.toml").write_text(SWEEP_BASE)
    (tmp_path / "sw.toml").write_text(SWEEP)
    table = tmp_path / "out" / "runs.csv"
    p = _start(["-q", "sweep", "sw.toml", "--out", "out", "--workers", "2", "--backend", "casadi"], tmp_path,
               new_group=how.endswith("group"))
    dog = _watchdog(p, 300)
    t0 = time.perf_counter()
    while not (table.is_file() and len(table.read_text().splitlines()) > 4):  # a point or more written
        assert p.poll() is None and time.perf_counter() - t0 < 240, p.stderr.read()
        time.sleep(0.2)
    if how.endswith("group"):
        os.killpg(p.pid, signal.SIGINT)
    else:
        p.send_signal(signal.SIGTERM)
    err = p.stderr.read()
    code = p.wait()
    dog.cancel()
    assert code == INTERRUPTED, err
    line = _one_line(err)
    runs = len(CONTROLLERS) + 1  # per point: every controller's paper gains and NTSMC with zeta by eq. 21
    m = re.fullmatch(rf"mmgen: interrupted \((SIGINT|SIGTERM)\): (\d+) of {12 * runs} runs are saved in (\S+); "
                     r"continue with: (mmgen .*--resume)", line)
    assert m, line
    from mmgen.study.sweep import read_rows
    saved = int(m.group(2))
    assert saved >= 4 and saved == len(read_rows(table)), line
    assert not (tmp_path / "out" / ".sweep.lock").exists()  # released on the way out
    if how.endswith("group"):
        return
    again = shlex.split(m.group(4))
    assert again[:2] == ["mmgen", "-q"] and "--resume" in again
    r = subprocess.run([sys.executable, "-m", *again], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    assert len(read_rows(table)) == 12 * runs and f"({saved // runs} already there)" in r.stdout, r.stdout


# -- a sweep with diverged runs ---------------------------------------------------------------------------------

DIVERGING_BASE = """
name = "diverging"
duration = 0.5
[limits]
effort = false   # saturation would keep this PID's torques, and the run, bounded
[pid]
kp = 1.0
ki = 0.0
kd = 1e6         # N s/m on every joint: the 1 ms hold makes the loop unstable
form = "literal"
"""


@pytest.mark.parametrize("payloads,frequencies", [([0.0, 1.0], [0.0, 1.0]), ([0.0, 0.5, 1.0], None)],
                         ids=["2x2-grid", "3-points"])
def test_a_sweep_with_diverged_runs_exits_5_after_writing_everything(tmp_path, payloads, frequencies):
    (tmp_path / "base.toml").write_text(DIVERGING_BASE)
    axes = f"[axes.payload_mass]\nvalues = {payloads}\n"
    if frequencies:
        axes += f"[axes.disturbance_frequency]\nvalues = {frequencies}\n"
    (tmp_path / "sw.toml").write_text(f'name = "div"\nscenario = "base.toml"\nrules = ["paper"]\n{axes}')
    r = cli("-q", "sweep", "sw.toml", "--out", "out", "--workers", "1", "--backend", "casadi",
            "--json", "summary.json", cwd=tmp_path)
    assert r.returncode == 5, r.stderr
    points = len(payloads) * len(frequencies or [0])
    runs = (len(CONTROLLERS) + 1) * points  # the paper rule: each controller's paper gains and the eq. 21 design
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith(f"mmgen: error: {points} of {runs} runs diverged"), line
    assert "Traceback" not in r.stderr
    from mmgen.study.sweep import read_rows
    rows = read_rows(tmp_path / "out" / "runs.csv")
    assert len(rows) == runs and sum(row["diverged"] == "1" for row in rows) == points
    assert {row["label"] for row in rows if row["diverged"] == "1"} == {"PID (literal)"}
    assert (tmp_path / "summary.json").is_file() and "runs; computed" in r.stdout  # written before the exit code
    if frequencies:  # a heatmap needs a pair of axes
        assert list((tmp_path / "out").glob("heatmap-*.png"))


# -- partial tuned files ----------------------------------------------------------------------------------------

SHORT = 'name = "short"\nduration = 1.0\n'


def test_tune_of_one_controller_then_compare_as_it_suggests(tmp_path):
    """The issue's sequence: `mmgen tune --controller ctc` prints a compare command, which must then work."""
    (tmp_path / "short.toml").write_text(SHORT)
    r = cli("-q", "tune", "--scenario", "short.toml", "--controller", "ctc", "--budget", "2", "--conditions", "1",
            "--out", "tune_ctc.toml", "--backend", "casadi", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    others = ", ".join(c for c in CONTROLLERS if c != "ctc")
    m = re.search(rf"compare with: (mmgen compare [^\n(]*?)\s+\(({others}): not in the file", r.stdout)
    assert m, r.stdout
    r = subprocess.run([sys.executable, "-m", *shlex.split(m.group(1)), "--out", "out", "--backend", "casadi"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    warning = _one_line("\n".join(ln for ln in r.stderr.splitlines() if ln.startswith("mmgen: warning:")))
    assert f"tune_ctc.toml has no tuned gains for {others}" in warning and "paper gains" in warning, warning
    runs = json.loads((tmp_path / "out" / "results.json").read_text())["runs"]
    tuned = {run["label"]: run for run in runs if run["rule"] == "tuned"}
    assert list(tuned) == ["NTSMC [not tuned: paper gains]", "CTC [tuned]", "PID (scaled) [not tuned: paper gains]",
                           "SMC [not tuned: paper gains]"]
    paper = {run["label"]: run["gains"] for run in runs if run["rule"] == "paper"}
    assert tuned["NTSMC [not tuned: paper gains]"]["gains"] == paper["NTSMC"]
    assert tuned["PID (scaled) [not tuned: paper gains]"]["gains"] == paper["PID (scaled)"]
    assert tuned["SMC [not tuned: paper gains]"]["gains"] == paper["SMC"]
    assert tuned["CTC [tuned]"]["gains"] != paper["CTC"]
    assert "CTC [tuned]" in r.stdout and "NTSMC [not tuned: paper gains]" in r.stdout


TUNED_HEAD = 'format = "mmgen-tuned/1"\nscenario = "short"\n'
TABLES = {"ntsmc": "[ntsmc]\nbeta = 8.0\nzeta = 20.0\nphi = 0.01\n",
          "ctc": "[ctc]\nk1 = 20.0\nk2 = 100.0\n",
          "pid": "[pid]\nkp = 100.0\nki = 50.0\nkd = 20.0\n"}


@pytest.mark.parametrize("present", [("ctc",), ("ntsmc", "pid"), ("pid",)], ids=["ctc", "ntsmc+pid", "pid"])
def test_a_partial_tuned_file_tunes_what_it_holds_and_labels_the_rest(tmp_path, present, capsys):
    from mmgen.cli import main
    (tmp_path / "short.toml").write_text(SHORT)
    (tmp_path / "t.toml").write_text(TUNED_HEAD + "".join(TABLES[c] for c in present))
    code = main(["compare", "--scenario", str(tmp_path / "short.toml"), "--tuned", str(tmp_path / "t.toml"),
                 "--rule", "tuned", "--out", str(tmp_path / "out"), "--backend", "casadi", "--json", "-"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    runs = {r["controller"]: r for r in json.loads(cap.out)["runs"] if r["rule"] == "tuned"}
    assert set(runs) == set(CONTROLLERS)
    for ctrl, run in runs.items():
        assert run["label"].endswith("[tuned]" if ctrl in present else "[not tuned: paper gains]"), run["label"]
        assert run["calibration"]["tuned"] is (ctrl in present)
    missing = [c for c in CONTROLLERS if c not in present]
    assert f"has no tuned gains for {', '.join(missing)}" in cap.err


def test_a_tuned_file_without_any_controller_is_refused(tmp_path, capsys):
    from mmgen.cli import main
    (tmp_path / "t.toml").write_text(TUNED_HEAD)
    (tmp_path / "short.toml").write_text(SHORT)
    code = main(["compare", "--scenario", str(tmp_path / "short.toml"), "--tuned", str(tmp_path / "t.toml"),
                 "--out", str(tmp_path / "out"), "--backend", "casadi"])
    err = capsys.readouterr().err
    line = _one_line("\n".join(ln for ln in err.splitlines() if ln.startswith("mmgen: error:")))
    assert code == 3 and "t.toml" in line and "holds no tuned gains" in line, line
    assert "mmgen: running" not in err  # refused before any rollout


# -- gains that break their rule, on the command line -----------------------------------------------------------

@pytest.mark.parametrize("where,text,field,rule", [
    ("scenario", "[ctc]\nk1 = -4.56\n", "ctc.k1", "must be > 0"),
    ("scenario", "[pid]\nkp = -6.5\n", "pid.kp", "must be > 0"),
    ("scenario", "[pid]\nkd = [1, 1, 1, -1, 1, 1, 1]\n", "pid.kd", "at index 3"),
    ("tuned", "[ctc]\nk1 = -4.56\nk2 = 6.32\n", "ctc.k1", "must be > 0"),
    ("tuned", "[ntsmc]\nbeta = 8.0\nzeta = -1.0\nphi = 0.01\n", "ntsmc.zeta", "must be >= 0"),
    ("tuned", "[pid]\nkp = 6.5\nki = -3.5\nkd = 1.25\n", "pid.ki", "must be >= 0"),
], ids=["scenario-ctc-k1", "scenario-pid-kp", "scenario-pid-kd-entry", "tuned-ctc-k1", "tuned-ntsmc-zeta",
        "tuned-pid-ki"])
def test_bad_gains_in_a_file_exit_3_naming_file_and_field_before_any_work(tmp_path, capsys, where, text, field,
                                                                          rule):
    from mmgen.cli import main
    sc, tuned = tmp_path / "s.toml", tmp_path / "t.toml"
    sc.write_text(SHORT + (text if where == "scenario" else ""))
    tuned.write_text(TUNED_HEAD + (text if where == "tuned" else TABLES["ctc"]))
    code = main(["compare", "--scenario", str(sc), "--tuned", str(tuned), "--out", str(tmp_path / "o"),
                 "--backend", "casadi"])
    line = _one_line(capsys.readouterr().err)
    assert code == 3, line
    src = sc if where == "scenario" else tuned
    assert line.startswith(f"mmgen: error: {src}: {field}: ") and rule in line, line


def test_equal_bandwidth_on_a_scenario_without_disturbance_is_refused(tmp_path, capsys):
    """nominal: zeta by eq. 21 is 0 everywhere, so the rule would give CTC and PID no feedback at all."""
    from mmgen.cli import main
    code = main(["-q", "compare", "--scenario", "nominal", "--rule", "equal-bandwidth", "--out",
                 str(tmp_path / "o"), "--backend", "casadi"])
    line = _one_line(capsys.readouterr().err)
    assert code == 3 and "rules: the equal-bandwidth rule" in line and "no feedback" in line, line


# -- compare's outputs: folders named by what they hold, optional figures and series, the true total ------------

def test_compare_output_folders_are_named_by_their_rules_and_never_replaced_by_another_comparison(tmp_path,
                                                                                                monkeypatch):
    from mmgen.cli.main import main
    monkeypatch.chdir(tmp_path)  # the default folders are under ./results
    (tmp_path / "short.toml").write_text('name = "short"\nduration = 0.3\n')
    sc = tmp_path / "short.toml"
    # Default rules (no tuned gains for this scenario: paper only) and two others: three folders, none replaced.
    for rules, folder in (((), "short"), (("paper", "equal-bandwidth"), "short-rules-paper-equal-bandwidth"),
                          (("equal-bandwidth",), "short-rules-equal-bandwidth")):
        argv = ["-q", "compare", "--scenario", str(sc), "--no-figures", "--no-series"]
        for r in rules:
            argv += ["--rule", r]
        assert main(argv) == 0
        data = json.loads((tmp_path / "results" / folder / "results.json").read_text())
        assert data["rules"] == list(rules or ("paper",))
        assert set(rules) <= {r["rule"] for r in data["runs"]}
        assert main(argv) == 0  # the same comparison again replaces its own results
    # Another comparison into a folder holding one: refused before any work, the folder as it was.
    before = (tmp_path / "results" / "short" / "results.json").read_bytes()
    r = cli("-q", "compare", "--scenario", sc, "--rule", "equal-bandwidth", "--out", tmp_path / "results" / "short",
            cwd=tmp_path)
    assert r.returncode == 6 and "holds the results of scenario 'short' under the rules paper" in _one_line(r.stderr)
    assert (tmp_path / "results" / "short" / "results.json").read_bytes() == before


def test_compare_without_figures_or_series_writes_neither_and_states_its_true_total(tmp_path):
    sc = tmp_path / "short.toml"
    sc.write_text('name = "short"\nduration = 0.3\n')
    t0 = time.perf_counter()
    r = cli("compare", "--scenario", sc, "--out", tmp_path / "a", "--no-figures", "--no-series")
    wall = time.perf_counter() - t0
    assert r.returncode == 0, r.stderr
    names = {p.name for p in (tmp_path / "a").iterdir()}
    assert names == {"results.json", "table.csv", "runs.csv"}
    m = re.search(r"\(study ([\d.]+) s, outputs ([\d.]+) s; ([\d.]+) s in all", r.stdout)
    assert m, r.stdout[-500:]
    study, outputs, total = map(float, m.groups())
    assert study + outputs <= total + 0.1 and total <= wall  # the total includes loading and checks, not more
    r = cli("compare", "--scenario", sc, "--out", tmp_path / "b", "--no-series")
    assert r.returncode == 0, r.stderr
    names = {p.name for p in (tmp_path / "b").iterdir()}
    assert {"torques.png", "path3d.png"} <= names and not any(n.endswith(".npz") for n in names)
    r = cli("-q", "compare", "--scenario", sc, "--out", tmp_path / "c", "--no-figures", "--figures", tmp_path / "f")
    assert r.returncode == 2 and "choose one" in _one_line(r.stderr)


# -- the exit-code table against every command's behaviour on a failing run --------------------------------------

BAD_ROBOT = 'name = "bad"\n[[joints]]\nname = "j"\ntype = "revolute"\naxis = [0.0, 0.0, 1.0]\n' \
            '[joints.link]\nname = "l"\nmass = -1.0\n'
BAD_SCENARIO = 'name = "bad"\nduration = -1.0\n'
BAD_SWEEP = 'name = "bad"\n[axes.payload_mass]\nvalues = [-1.0]\n'
#: command -> (argv with ROBOT/SCENARIO/SPEC placeholders for exit 3, argv with OUT for exit 6, or None)
FAILING = {
    "info": (["info", "{robot}"], ["info", "--json", "{out}"]),
    "urdf": (["urdf", "{robot}"], ["urdf", "-o", "{out}"]),
    "generate": (["generate", "{robot}"], ["generate", "--out", "{out}"]),
    "export": (["export", "{robot}", "--out", "{ok}"], ["export", "--out", "{out}"]),
    "compare": (["compare", "--scenario", "{scenario}"], ["compare", "--out", "{out}"]),
    "analyze": (["analyze", "--scenario", "{scenario}"], None),
    "tune": (["tune", "--scenario", "{scenario}"], ["tune", "--out", "{out}.toml"]),
    "sweep": (["sweep", "{sweep}"], ["sweep", "paper-ranges", "--out", "{out}"]),
    "bench": (["bench", "{robot}"], ["bench", "--json", "{out}"]),
}


def test_the_exit_code_table_holds_for_every_command_on_a_failing_run(tmp_path):
    """Every command: a bad option exits 2, a file that breaks a rule 3, an output path that cannot be written
    6 (a path inside a regular file: refused for root too), each with one `mmgen: error:` line and before any
    work. The codes are the README's table (EXIT_CODES)."""
    assert set(FAILING) == set(COMMANDS)
    files = {"robot": tmp_path / "bad.toml", "scenario": tmp_path / "bad_scenario.toml",
             "sweep": tmp_path / "bad_sweep.toml"}
    files["robot"].write_text(BAD_ROBOT)
    files["scenario"].write_text(BAD_SCENARIO)
    files["sweep"].write_text(BAD_SWEEP)
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder\n")
    subs = {k: str(v) for k, v in files.items()} | {"out": str(blocker / "out"), "ok": str(tmp_path / "exported")}
    for command, (bad_input, bad_output) in FAILING.items():
        r = cli(command, "--no-such-option", cwd=tmp_path, timeout=120)
        assert r.returncode == 2 and EXIT_CODES[2].startswith("usage error"), (command, r.stderr)
        r = cli("-q", *(a.format(**subs) for a in bad_input), cwd=tmp_path, timeout=300)
        assert r.returncode == 3, (command, r.returncode, r.stderr[-2000:])
        line = _one_line(r.stderr)
        assert line.startswith("mmgen: error: ") and "bad" in line, (command, line)
        if bad_output is not None:
            # Refused before the work: with the compiled-artifact cache unusable, any work would exit 4 first.
            r = cli("-q", *(a.format(**subs) for a in bad_output), cwd=tmp_path, timeout=300,
                    env={"MMGEN_CACHE_DIR": str(blocker)})
            assert r.returncode == 6, (command, r.returncode, r.stderr[-2000:])
            line = _one_line(r.stderr)
            assert line.startswith("mmgen: error: ") and "a_file" in line, (command, line)
    assert not (tmp_path / "results").exists() and not (tmp_path / "exported").exists()  # nothing was written


@pytest.mark.parametrize("text", [
    "<!-- mmgen:short:continuous -->\nmine\n<!-- mmgen:short:continuous -->\nx\n<!-- /mmgen:short:continuous -->\n",
    "<!-- mmgen:short:continuous -->\nno end\n",
    "<!-- /mmgen:short:paper -->\n<!-- mmgen:short:paper -->\n",
], ids=["opened-twice", "unclosed", "closed-before-opened"])
def test_compare_refuses_a_malformed_markdown_file_before_any_work(tmp_path, text):
    (tmp_path / "short.toml").write_text('name = "short"\nduration = 0.3\n')
    md = tmp_path / "README.md"
    md.write_bytes(text.encode())
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("x")
    # Before the study: with the compiled-artifact cache unusable, the study would exit 4 first.
    r = cli("-q", "compare", "--scenario", tmp_path / "short.toml", "--out", tmp_path / "out", "--markdown", md,
            env={"MMGEN_CACHE_DIR": str(blocker)})
    assert r.returncode == 6 and "--markdown" in _one_line(r.stderr), r.stderr
    assert md.read_bytes() == text.encode() and not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, named", [(["--settle", "20"], "settle (20 s) leaves no tracking window"),
                                         (["--settle", "-1"], "settle must be a number of seconds >= 0"),
                                         (["--budget-per-gain", "1"], "budget_per_gain must be an integer in")])
def test_tune_refuses_a_window_or_budget_out_of_range_before_any_work(tmp_path, args, named):
    r = cli("tune", "--out", "g.toml", *args, cwd=tmp_path, timeout=120)
    assert r.returncode == 2 and named in _one_line(r.stderr), r.stderr
    assert not (tmp_path / "g.toml").exists()
