"""Bad input and faults: nothing lost, nothing wrong, nothing injected.

One test (or a few) per defect class of the hostile-input review: files
outside the output folder, silently wrong numbers, code injection through
names, exit codes and strict JSON, resource limits. Every test is seeded or
deterministic.
"""

from __future__ import annotations

import json
import math
import os
import stat
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import mmgen
from mmgen import SpecError
from mmgen.codegen import emit, export, write
from mmgen.codegen.emit import MANIFEST_FORMAT
from mmgen.errors import CacheError, CompileError, CompilerNotFound, OutputError
from mmgen.model.spec import MAX_JOINTS
from mmgen.model.toml_reader import parse_toml
from mmgen.model.urdf import parse_urdf
from mmgen.study.scenario import check_against_robot, load_scenario

SEED = 20261216


def tiny(names=("j1", "l1", "j2", "l2"), robot="tiny", extra2: str = "", mass2: str = "0.5",
         inertia2: str = "{ ixx = 0.001, iyy = 0.002, izz = 0.002 }") -> str:
    """A two-joint robot description in TOML with the given joint and link names."""
    j1, l1, j2, l2 = (json.dumps(n) for n in names)
    return f"""
name = {json.dumps(robot)}
[[joints]]
name = {j1}
type = "revolute"
axis = [0.0, 0.0, 1.0]
[joints.link]
name = {l1}
mass = 1.0
com = [0.1, 0.0, 0.0]
inertia = {{ ixx = 0.01, iyy = 0.02, izz = 0.02 }}
[[joints]]
name = {j2}
type = "prismatic"
axis = [1.0, 0.0, 0.0]
xyz = [0.2, 0.0, 0.0]
{extra2}
[joints.link]
name = {l2}
mass = {mass2}
inertia = {inertia2}
"""


def cli(*args, env=None, timeout=600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mmgen", *map(str, args)], capture_output=True, text=True,
                          env=env, timeout=timeout)


@pytest.fixture(scope="module")
def tiny_robot():
    return mmgen.Robot(parse_toml(tiny(), "tiny.toml"))


@pytest.fixture(scope="module")
def tiny_tree(tiny_robot):
    return emit(tiny_robot.info, tiny_robot.registry("inputs"), "inputs", "double")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MMGEN_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


# -- 1-5: data loss and files outside the output folder ---------------------------------------------------------

def _forged_manifest(folder: Path, robot: str | None, files: list[str], format_=MANIFEST_FORMAT):
    import hashlib

    def sha(f):
        p = folder / f
        return hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() and not p.is_symlink() else "0" * 64

    m = {"files": {f: sha(f) for f in files}}
    if robot is not None:
        m.update(format=format_, robot=robot)
    (folder / "manifest.json").write_text(json.dumps(m))


@pytest.mark.parametrize("own", [False, True], ids=["foreign-manifest", "forged-own-manifest"])
def test_write_never_deletes_outside_the_folder_or_what_mmgen_did_not_write(tiny_tree, tmp_path, own):
    out, victim, outside = tmp_path / "out", tmp_path / "victim.txt", tmp_path / "elsewhere"
    out.mkdir()
    outside.mkdir()
    victim.write_text("precious")
    (outside / "keep.c").write_text("precious")
    (out / "link").symlink_to(outside, target_is_directory=True)
    (out / "mine.txt").write_text("the user's")
    listed = ["../victim.txt", str(victim), "link/keep.c", "mine.txt", "/etc/hostname"]
    _forged_manifest(out, "tiny" if own else None, listed)
    if not own:
        with pytest.raises(OutputError, match="mmgen did not create"):
            write(tiny_tree, out)
    else:
        write(tiny_tree, out)
        assert not (out / "mine.txt").exists()  # listed by "our" manifest, inside the folder: removed
    assert victim.read_text() == "precious" and (outside / "keep.c").read_text() == "precious"
    assert Path("/etc/hostname").exists()


def test_export_refuses_a_users_folder_unless_forced_and_updates_its_own(tiny_robot, tmp_path):
    out = tmp_path / "proj"
    out.mkdir()
    for name in ("Makefile", "main.c", "CMakeLists.txt", "manifest.json", "notes.txt"):
        (out / name).write_text(f"user's {name}")
    reg = tiny_robot.registry("baked")
    with pytest.raises(OutputError, match="refusing"):
        export(tiny_robot.info, reg, "host", out, "double", "baked")
    assert (out / "Makefile").read_text() == "user's Makefile"
    export(tiny_robot.info, reg, "host", out, "double", "baked", force=True)
    assert (out / "notes.txt").read_text() == "user's notes.txt"
    fresh = tmp_path / "fresh"
    first = export(tiny_robot.info, reg, "host", fresh, "double", "baked")
    assert set(first.values()) == {"new"}
    again = export(tiny_robot.info, reg, "host", fresh, "double", "baked")  # mmgen's own: updated in place
    assert set(again.values()) == {"unchanged"}


def test_cli_generate_and_export_refuse_a_foreign_folder(tmp_path):
    out = tmp_path / "x"
    out.mkdir()
    (out / "manifest.json").write_text('{"files": {"../victim.txt": "0"}}')
    (tmp_path / "victim.txt").write_text("precious")
    for cmd in (["generate", "--out", out], ["export", "--out", out]):
        r = cli(*cmd)
        assert r.returncode == 6 and "refusing" in r.stderr, r.stderr
    assert (tmp_path / "victim.txt").read_text() == "precious"


@pytest.mark.parametrize("name", ["../x", "/abs/olute", "", ".", "a/b", "x" * 65])
def test_scenario_name_is_a_plain_file_name(tmp_path, name):
    f = tmp_path / "s.toml"
    f.write_text(f"name = {json.dumps(name)}\n")
    with pytest.raises(SpecError, match=r"s\.toml: name: must be a plain file name"):
        load_scenario(f)


def test_a_folder_in_place_of_a_generated_file_is_refused_before_any_write(tiny_tree, tmp_path):
    out = tmp_path / "gen"
    write(tiny_tree, out)
    manifest = (out / "manifest.json").read_text()
    (out / "tiny_g.c").unlink()
    (out / "tiny_g.c").mkdir()
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    changed = emit(mmgen.Robot(parse_toml(tiny(mass2="0.7"), "t.toml")).info,
                   mmgen.Robot(parse_toml(tiny(mass2="0.7"), "t.toml")).registry("baked"), "baked", "double")
    with pytest.raises(OutputError, match="tiny_g.c: is not a regular file"):
        write(changed, out)
    assert (out / "manifest.json").read_text() == manifest
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before


@pytest.mark.parametrize("fresh", [True, False], ids=["new-folder", "update-in-place"])
def test_a_write_that_fails_half_way_leaves_the_folder_as_it_was(tiny_tree, tmp_path, monkeypatch, fresh):
    emit_module = sys.modules["mmgen.codegen.emit"]
    out = tmp_path / "gen"
    if not fresh:
        write(tiny_tree, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()} if out.exists() else None
    real, calls = emit_module._stage, []

    def full_disk(tmp, rel, text):
        calls.append(rel)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real(tmp, rel, text)

    monkeypatch.setattr(emit_module, "_stage", full_disk)
    other = mmgen.Robot(parse_toml(tiny(mass2="0.9"), "t.toml"))
    with pytest.raises(OSError, match="No space"):
        write(emit(other.info, other.registry("baked"), "baked", "double"), out)
    if fresh:
        assert not out.exists() and not list(tmp_path.glob(".gen.mmgen-*"))
    else:
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_written_files_honour_the_umask(tiny_tree, tmp_path):
    old = os.umask(0o022)
    try:
        out = tmp_path / "gen"
        write(tiny_tree, out)
        modes = {stat.S_IMODE(p.stat().st_mode) for p in out.iterdir()}
        assert modes == {0o644}, sorted(map(oct, modes))
        assert stat.S_IMODE(out.stat().st_mode) == 0o755
        from mmgen.fsutil import atomic_write
        assert stat.S_IMODE(atomic_write(tmp_path / "r.json", "{}").stat().st_mode) == 0o644
    finally:
        os.umask(old)


# -- 6-10: silently wrong numbers --------------------------------------------------------------------------------

def _pin_M(robot, q):
    pinref = pytest.importorskip("pinref")
    return pinref.PinRef(robot).M(q)


def test_a_link_named_payload_keeps_its_mass(rng):
    robot = mmgen.Robot(parse_toml(tiny(names=("j1", "l1", "j2", "payload")), "p.toml"))
    assert len(set(robot.param_names)) == len(robot.param_names)
    assert "link.payload.mass" in robot.param_names and "payload.mass" in robot.param_names
    q = rng.uniform(-1, 1, 2)
    np.testing.assert_allclose(robot.dynamics(backend="casadi").M(q), _pin_M(robot, q), rtol=1e-10, atol=1e-12)


def test_parameter_names_cannot_collide_whatever_the_names(rng):
    """Joint and link names that look like other entries stay apart (namespaces)."""
    for names in [("gravity", "payload", "joint", "link"), ("payload", "gravity", "viscous", "mass")]:
        robot = mmgen.Robot(parse_toml(tiny(names=names), "n.toml"))
        assert len(set(robot.param_names)) == len(robot.param_names)


MASS0_URDF = """<robot name="m0">
  <link name="base"/>
  <link name="a"><inertial><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="rotor"><inertial><mass value="0.0"/>
    <inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="rotor"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/></joint>
</robot>"""


def test_a_massless_link_keeps_its_rotational_inertia_in_both_readers(rng):
    robot = mmgen.Robot(parse_urdf(MASS0_URDF, "m0.urdf"))
    assert robot.spec.joints[1].link.inertia.izz == pytest.approx(0.03)
    q = rng.uniform(-1, 1, 2)
    M = robot.dynamics(backend="casadi").M(q)
    assert M[1, 1] == pytest.approx(0.03)  # Pinocchio keeps the rotor's izz; mmgen 0.1 dropped it
    pinref = pytest.importorskip("pinref")
    np.testing.assert_allclose(M, pinref.PinRef(robot, MASS0_URDF, frame="rotor").M(q), rtol=1e-10, atol=1e-12)
    # The same rotor on a revolute joint (on tiny's prismatic one, sliding it would move nothing: refused).
    rotor = tiny(mass2="0.0", inertia2="{ ixx = 0.02, iyy = 0.02, izz = 0.03 }").replace(
        'type = "prismatic"\naxis = [1.0, 0.0, 0.0]', 'type = "revolute"\naxis = [0.0, 0.0, 1.0]')
    toml = mmgen.Robot(parse_toml(rotor, "t.toml"))
    assert toml.spec.joints[1].link.inertia.izz == 0.03  # the TOML reader takes the same body


def _tiny_dyn(cache_robot_toml: str):
    return mmgen.Robot(parse_toml(cache_robot_toml, "c.toml")).dynamics(backend="c")


def test_a_corrupted_cached_object_is_rebuilt_not_linked(cache, rng):
    q = rng.uniform(-1, 1, 2)
    want = _tiny_dyn(tiny()).M(q)
    objs = sorted((cache / "objects").glob("*.o"))
    assert objs and all(o.with_name(o.name + ".sha256").exists() for o in objs)
    for lib in (cache / "libs").iterdir():  # force a relink from the objects
        for f in lib.iterdir():
            f.unlink()
    raw = bytearray(objs[0].read_bytes())
    raw[len(raw) // 2] ^= 0xFF  # one changed byte
    objs[0].write_bytes(bytes(raw))
    objs[1].write_bytes(b"garbage")
    np.testing.assert_allclose(_tiny_dyn(tiny()).M(q), want, rtol=1e-14)


def test_one_dynamics_object_from_four_threads_gives_right_answers(mm_robot, rng):
    dyn = mm_robot.dynamics(backend="c")
    qs = rng.uniform(-2, 2, (4, 500, mm_robot.n))
    want = np.array([[dyn.M(q) for q in block] for block in qs])
    wrong = []

    def work(k):
        for _ in range(5):
            for i, q in enumerate(qs[k]):
                if not np.array_equal(dyn.M(q), want[k, i]):
                    wrong.append((k, i))

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not wrong, f"{len(wrong)} wrong results from shared use"


def test_a_rebuilt_library_is_a_new_file_and_is_the_one_loaded(cache, rng):
    q = rng.uniform(-1, 1, 2)
    want = _tiny_dyn(tiny()).M(q)
    (folder,) = (cache / "libs").iterdir()
    first = json.loads((folder / "meta.json").read_text())["library"]
    lib = folder / first
    lib.write_bytes(lib.read_bytes()[:1000])  # truncated in place by someone else
    dyn = _tiny_dyn(tiny())  # same process: verified, rebuilt, loaded from the new path
    second = json.loads((folder / "meta.json").read_text())["library"]
    assert second != first
    np.testing.assert_allclose(dyn.M(q), want, rtol=1e-14)


# -- 11-14: code injection and invalid C ---------------------------------------------------------------------------

HOSTILE_NAMES = ["a*/ int evil(void){return 1;} /*", "has space", "comma,name", "colon:name", "new\nline",
                 "star*/name", "x" * 5000, "", "-lead", "semi;colon", 'quote"name']


@pytest.mark.parametrize("bad", HOSTILE_NAMES, ids=range(len(HOSTILE_NAMES)))
@pytest.mark.parametrize("where", [0, 1], ids=["joint", "link"])
def test_names_that_could_reach_c_or_sympy_are_rejected_with_the_rule(bad, where):
    names = ["j1", "l1", "j2", "l2"]
    names[where] = bad
    with pytest.raises(SpecError) as exc:
        parse_toml(tiny(names=tuple(names)), "h.toml")
    msg = str(exc.value)
    assert "ASCII letters, digits" in msg and len(msg) < 400, msg


def test_hostile_names_in_urdf_are_rejected_too():
    text = MASS0_URDF.replace('name="rotor"', 'name="r*/ int evil(void){return 1;} /*"').replace(
        '<child link="rotor"/>', '<child link="r*/ int evil(void){return 1;} /*"/>')
    with pytest.raises(SpecError, match="ASCII letters, digits"):
        parse_urdf(text, "evil.urdf")


def test_generated_header_holds_only_what_mmgen_writes(tiny_tree):
    header = tiny_tree.files["tiny.h"]
    code, continued = [], False
    for line in header.splitlines():
        s = line.strip()
        if continued or s.startswith("#"):  # preprocessor lines and their continuations
            continued = s.endswith("\\")
            continue
        if s and not s.startswith(("/*", "*")):
            code.append(s)
    # Outside comments and preprocessor lines: only the typedef, declarations and extern "C" guards.
    for line in code:
        assert line.startswith(("typedef ", "int tiny_", "extern ", "}")), line
    assert header.count("/*") == header.count("*/")


@pytest.mark.parametrize("pair", [("l1", "L1"), ("a-b", "a_b"), ("Arm", "ARM")])
def test_names_equal_up_to_case_or_dash_collide(pair):
    with pytest.raises(SpecError) as exc:
        parse_toml(tiny(names=("j1", pair[0], "j2", pair[1])), "c.toml")
    msg = str(exc.value)
    assert "collides" in msg and "joints[0].link.name" in msg and "joints[1].link.name" in msg, msg


@pytest.mark.parametrize("robot", ["tiny_", "ti__ny", "_tiny", "9tiny", "x" * 49, "ti-ny"])
def test_robot_names_casadi_or_c_reject_are_refused_by_the_toml_reader(robot):
    with pytest.raises(SpecError, match="name: must be a C identifier"):
        parse_toml(tiny(robot=robot), "r.toml")


def test_the_urdf_reader_maps_robot_names_and_says_so(caplog):
    spec = parse_urdf(MASS0_URDF.replace('name="m0"', 'name="ur5-"'), "u.urdf")
    assert spec.name == "ur5"
    assert "is used as 'ur5'" in caplog.text


def test_exported_urdf_always_loads_in_pinocchio(rng):
    pin = pytest.importorskip("pinocchio")
    alphabet = "abcXYZ019_-"
    loaded = 0
    for trial in range(8):
        def name(k):
            return "n" + "".join(rng.choice(list(alphabet), size=int(rng.integers(1, 12)))) + str(k)
        names = tuple(name(k) for k in range(4))
        if trial == 0:
            names = ("j1", "tiny_end_effector", "j2", "tiny_end_effector_joint")
        try:
            robot = mmgen.Robot(parse_toml(tiny(names=names), "g.toml"))
        except SpecError:
            continue  # a generated pair collided up to case: refused, as it must be
        model = pin.buildModelFromXML(robot.to_urdf())
        assert model.nv == 2
        from mmgen.model.urdf import ee_link_name
        assert model.existFrame(ee_link_name(robot.spec))
        loaded += 1
    assert loaded >= 4, "too few generated robots were valid for the check to mean anything"


# -- 15-20: exit codes, machine-readable output, clear messages --------------------------------------------------

DIVERGING = """
name = "diverging"
duration = 0.5
[limits]
effort = false   # saturation would keep this PID's torques, and the run, bounded
[pid]                # valid gains (kp > 0, ki, kd >= 0) whose derivative term is unstable at 1 kHz
kp = 1.0
ki = 0.0
kd = 1e6
form = "literal"
[design]
zeta = false
"""


@pytest.fixture(scope="module")
def diverged_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("div")
    (tmp / "d.toml").write_text(DIVERGING)
    r = cli("compare", "--scenario", tmp / "d.toml", "--out", tmp / "out", "--json", tmp / "out.json")
    return r, tmp


def test_compare_exits_non_zero_when_a_run_diverges_and_says_which(diverged_run):
    r, tmp = diverged_run
    assert r.returncode == 5, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("mmgen: error:") and "PID (literal)" in last and "diverged" in last, last
    assert (tmp / "out" / "results.json").exists()


def test_results_json_is_strict_after_a_divergence(diverged_run):
    _, tmp = diverged_run

    def refuse(c):
        raise ValueError(f"non-standard JSON constant {c}")

    for path in (tmp / "out" / "results.json", tmp / "out.json"):
        data = json.loads(path.read_text(), parse_constant=refuse)
        (run,) = [r for r in data["runs"] if r["label"] == "PID (literal)"]
        assert run["diverged"] and run["effort"] is None and run["indices"] is None
        assert data["diverged"] == ["PID (literal)"]


def test_strict_json_replaces_non_finite_numbers():
    from mmgen.study.report import strict_json
    text = strict_json({"a": math.nan, "b": [math.inf, 1.0], "c": {"d": -math.inf}})
    assert json.loads(text) == {"a": None, "b": [None, 1.0], "c": {"d": None}}


def test_a_cache_path_that_is_a_file_falls_back_once_in_the_api_and_exits_4_in_the_cli(tmp_path, monkeypatch):
    bad = tmp_path / "a_file"
    bad.write_text("not a folder")
    monkeypatch.setenv("MMGEN_CACHE_DIR", str(bad))
    robot = mmgen.Robot(parse_toml(tiny(), "t.toml"))
    with pytest.raises(CacheError, match="MMGEN_CACHE_DIR"):
        robot.dynamics(backend="c")
    import mmgen.robot as robot_module
    monkeypatch.setattr(robot_module, "_fallback_warned", False)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        d1 = robot.dynamics()
        d2 = robot.dynamics()
    assert d1.backend == d2.backend == "casadi"
    assert len([x for x in w if "Falling back" in str(x.message)]) == 1
    r = cli("compare", "--scenario", "nominal", "--out", tmp_path / "o", env=dict(os.environ))
    assert r.returncode == 4 and "MMGEN_CACHE_DIR" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and "running" not in r.stderr


@pytest.mark.parametrize("cc,exc", [("/bin/false", CompilerNotFound), ("no-such-compiler-xyz", CompilerNotFound),
                                    ("gcc --no-such-flag-xyz", CompileError)])
def test_compiler_faults_are_errors_with_the_cause_and_flags_are_honoured(cache, monkeypatch, cc, exc):
    monkeypatch.setenv("CC", cc)
    with pytest.raises(exc, match="backend='casadi'" if exc is CompilerNotFound else "no-such-flag-xyz"):
        mmgen.Robot(parse_toml(tiny(), "t.toml")).dynamics(backend="c")


def test_cli_compiler_fault_is_one_line_with_the_way_out(tmp_path):
    env = dict(os.environ, CC="/bin/false", MMGEN_CACHE_DIR=str(tmp_path / "c"))
    r = cli("compare", "--scenario", "nominal", "--out", tmp_path / "o", env=env)
    assert r.returncode == 4 and "Traceback" not in r.stderr and "CC" in r.stderr, r.stderr


def test_bad_output_paths_fail_before_any_work(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    t0 = time.perf_counter()
    for args in (["compare", "--out", f], ["generate", "--out", f], ["export", "--out", f],
                 ["urdf", "-o", tmp_path], ["compare", "--out", f / "sub"], ["info", "--json", tmp_path]):
        r = cli(*args)
        assert r.returncode == 6, (args, r.stderr)
        assert "Traceback" not in r.stderr and "mmgen: error:" in r.stderr, r.stderr
        assert "running" not in r.stderr and "deriving" not in r.stderr, r.stderr
    assert time.perf_counter() - t0 < 120


def test_exit_codes_are_distinct_and_in_help():
    assert cli("compare", "--no-such-option").returncode == 2  # usage (argparse)
    help_text = cli("--help").stdout
    from mmgen.cli import EXIT_CODES
    for code, meaning in EXIT_CODES.items():
        assert f"{code}  {meaning}" in help_text


@pytest.mark.parametrize("q", [["1", "2", "3"], ["nan"] * 7, ["inf"] + ["0"] * 6])
def test_analyze_rejects_a_bad_configuration_clearly(q):
    r = cli("analyze", "--q", *q)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "--q" in r.stderr, r.stderr


# -- 21-25: resource limits and validation gaps ------------------------------------------------------------------

@pytest.mark.parametrize("text,field,rule", [
    ("duration = 1e-9\ncontrol_rate = 1e-3", "duration", "at least 2"),
    ("duration = 0.001", "duration", "at least 2"),
    ("substeps = 100000", "substeps", "[1, 64]"),
], ids=["zero-steps", "one-step", "substeps"])
def test_scenario_sizes_are_bounded(tmp_path, text, field, rule):
    f = tmp_path / "s.toml"
    f.write_text(text + "\n")
    with pytest.raises(SpecError) as exc:
        load_scenario(f)
    assert f"{field}:" in str(exc.value) and rule in str(exc.value), str(exc.value)


def test_a_run_that_cannot_fit_in_memory_is_refused_with_the_estimate(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("duration = 1e7\n")
    with pytest.raises(SpecError, match=r"duration: .* need about [\d.e+]+ GiB"):
        check_against_robot(load_scenario(f), 7, 200)


def test_a_path_the_arm_cannot_reach_is_refused(tmp_path):
    """A two-revolute arm of 0.3 m reach asked to draw a 5 m figure-eight."""
    from mmgen.study import prepare
    arm = tiny().replace('type = "prismatic"\naxis = [1.0, 0.0, 0.0]', 'type = "revolute"\naxis = [0.0, 0.0, 1.0]')
    (tmp_path / "arm.toml").write_text(arm)
    f = tmp_path / "far.toml"
    f.write_text('robot = "arm.toml"\nduration = 2.0\n[initial]\noffset = [0.0, 0.0]\n'
                 '[path]\namplitude = [5.0, 5.0, 0.0]\nq_rest = [0.3, 0.6]\n[design]\nzeta = false\n')
    sc = load_scenario(f)
    with pytest.raises(SpecError, match="path.amplitude: the arm cannot follow"):
        prepare(sc, mmgen.load_robot(sc.robot), backend="casadi")


def test_deep_nesting_and_huge_chains_give_spec_errors():
    with pytest.raises(SpecError, match="nested too deeply"):
        parse_toml("x = " + "[" * 5000 + "]" * 5000, "deep.toml")
    joints = "".join(f"""
[[joints]]
name = "j{i}"
type = "revolute"
axis = [0.0, 0.0, 1.0]
[joints.link]
name = "l{i}"
mass = 1.0
inertia = {{ ixx = 0.01, iyy = 0.01, izz = 0.01 }}
""" for i in range(2000))
    t0 = time.perf_counter()
    with pytest.raises(SpecError, match=f"at most {MAX_JOINTS}"):
        parse_toml('name = "long"\n' + joints, "long.toml")
    assert time.perf_counter() - t0 < 30


def test_cache_metadata_that_is_not_an_object_triggers_a_rebuild(cache, rng):
    q = rng.uniform(-1, 1, 2)
    want = _tiny_dyn(tiny()).M(q)
    (folder,) = (cache / "libs").iterdir()
    for junk in ("[1, 2, 3]", '"a string"', "42", '{"library": 5}'):
        (folder / "meta.json").write_text(junk)
        np.testing.assert_allclose(_tiny_dyn(tiny()).M(q), want, rtol=1e-14)


def test_stale_temporaries_of_killed_builds_are_cleaned(cache, rng):
    _tiny_dyn(tiny())
    stale = cache / "objects" / "tmpdeadbeef"
    stale.mkdir()
    (stale / "half.o").write_bytes(b"\0" * 10)
    fresh = cache / "objects" / "tmpfresh"
    fresh.mkdir()
    old = time.time() - 7200
    os.utime(stale, (old, old))
    _tiny_dyn(tiny(mass2="0.8", robot="tiny_b"))  # another build takes the lock
    assert not stale.exists() and fresh.exists()


def test_unknown_key_lists_every_allowed_key(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[pid]\nkpp = 1\n")
    with pytest.raises(SpecError) as exc:
        load_scenario(f)
    msg = str(exc.value)
    assert "pid.kpp: unknown key" in msg and all(k in msg for k in ("form", "kd", "ki", "kp")), msg
    with pytest.raises(SpecError) as exc:
        parse_toml(tiny(extra2="limits = { lower = -1.0, effrot = 3.0 }"), "r.toml")
    msg = str(exc.value)
    assert all(k in msg for k in ("lower", "upper", "effort", "velocity")), msg


@pytest.mark.parametrize("attr", ["effort", "velocity"])
def test_negative_limits_are_errors_in_both_readers(attr):
    text = MASS0_URDF.replace(f'{attr}="{10 if attr == "effort" else 1}"', f'{attr}="-5"')
    with pytest.raises(SpecError, match=f"limit@{attr}: must be positive"):
        parse_urdf(text, "neg.urdf")
    with pytest.raises(SpecError, match=f"limits.{attr}: must be positive"):
        parse_toml(tiny(extra2=f"limits = {{ {attr} = -5.0 }}"), "neg.toml")


def test_deprecated_names_still_work_with_a_warning(mm_robot):
    dyn = mm_robot.dynamics(backend="casadi")
    q = np.zeros(mm_robot.n)
    with pytest.warns(DeprecationWarning):
        np.testing.assert_array_equal(dyn.forward(q, q, q), dyn.fd(q, q, q))
    with pytest.warns(DeprecationWarning):
        assert mm_robot.layout.index("forearm.mass") == mm_robot.layout.index("link.forearm.mass")
    with pytest.warns(DeprecationWarning):
        mm_robot.dynamics(params="inputs", backend="casadi")


# -- found by review --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("where", ["robot", "joint", "scenario"])
def test_a_name_ending_in_a_newline_is_refused(tmp_path, where):
    if where == "scenario":
        f = tmp_path / "s.toml"
        f.write_text('name = "paper\\n"\n')
        with pytest.raises(SpecError, match="name: must be a plain file name"):
            load_scenario(f)
        return
    text = tiny(robot="tiny\n") if where == "robot" else tiny(names=("j1\n", "l1", "j2", "l2"))
    with pytest.raises(SpecError):
        parse_toml(text, "nl.toml")


def test_absurd_run_lengths_are_spec_errors_not_overflows(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("duration = 1e300\ncontrol_rate = 1e300\n")
    with pytest.raises(SpecError, match="duration: duration x control_rate"):
        load_scenario(f)


def test_compare_refuses_a_users_folder_and_figures_before_any_work(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "results.json").write_text('{"mine": true}')
    r = cli("compare", "--scenario", "nominal", "--out", out)
    assert r.returncode == 6 and "refusing" in r.stderr and "running" not in r.stderr, r.stderr
    assert (out / "results.json").read_text() == '{"mine": true}'
    figs = tmp_path / "figs"
    figs.mkdir()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.figure().savefig(figs / "path3d.png")  # a user's figure, without mmgen's tag
    r = cli("compare", "--scenario", "nominal", "--out", tmp_path / "new", "--figures", figs)
    assert r.returncode == 6 and "not written by mmgen" in r.stderr and "running" not in r.stderr, r.stderr


def test_hand_edited_generated_files_are_not_overwritten_without_force(tiny_tree, tiny_robot, tmp_path):
    out = tmp_path / "gen"
    write(tiny_tree, out)
    (out / "tiny_g.c").write_text("/* my fix */\n")
    other = emit(tiny_robot.info, tiny_robot.registry("baked"), "baked", "double")
    with pytest.raises(OutputError, match="tiny_g.c changed since mmgen wrote"):
        write(other, out)
    assert (out / "tiny_g.c").read_text() == "/* my fix */\n"
    write(other, out, force=True)
    assert (out / "tiny_g.c").read_text() == other.files["tiny_g.c"]


def test_json_to_standard_output_is_json_alone():
    r = cli("info", "--json", "-")
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["robot"] == "mobile_manipulator" and data["operation_counts"]["M"] > 0


def test_an_unknown_scenario_name_is_a_usage_error():
    r = cli("compare", "--scenario", "papr")
    assert r.returncode == 2 and "--scenario 'papr'" in r.stderr, r.stderr


def test_tune_refuses_bad_options_and_foreign_output_files(tmp_path):
    r = cli("tune", "--budget", "1", "--out", tmp_path / "g.toml")
    assert r.returncode == 2 and "budget" in r.stderr, r.stderr
    r = cli("tune", "--weights", "0", "0", "0", "--out", tmp_path / "g.toml")
    assert r.returncode == 2 and "weights" in r.stderr, r.stderr
    mine = tmp_path / "mine.toml"
    mine.write_text('title = "not tuned gains"\n')
    r = cli("tune", "--budget", "2", "--conditions", "1", "--controller", "ctc", "--out", mine)
    assert r.returncode == 6 and "not an mmgen tuned-gains file" in r.stderr, r.stderr
    assert mine.read_text() == 'title = "not tuned gains"\n'
    r = cli("compare", "--scenario", "nominal", "--rule", "tuned", "--out", tmp_path / "o")
    assert r.returncode == 2 and "no tuned gains" in r.stderr, r.stderr
