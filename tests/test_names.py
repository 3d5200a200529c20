"""Names with ``.`` and ``/``, point masses and large robots: what real files hold loads.

Names keep their spelling in the Python API and become C-safe macros
(:mod:`mmgen.model.names`); two names that would give the same macro are
refused, naming both. A link with mass and a singular inertia tensor (a
point mass, a thin rod) loads with one warning, unless it ends a branch on
a joint that moves none of its inertia. Dynamics are checked against
Pinocchio reading the same file, at seeded random states, to 1e-9 relative.
"""

from __future__ import annotations

import logging
import re
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from ctools import need, run, write_tree
from pinref import PinRef, random_params

import mmgen
from mmgen import SpecError, codegen
from mmgen.cli.info import _structure_lines
from mmgen.model.names import NAME_RE, c_key, c_macro, c_name, c_renames, c_renames_line
from mmgen.model.params import param_parts
from mmgen.model.spec import MAX_JOINTS
from mmgen.model.toml_reader import parse_toml
from mmgen.model.urdf import parse_urdf

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror"]
RTOL = 1e-9


def _inertial(mass, com, ixx, iyy, izz, ixy=0.0, ixz=0.0, iyz=0.0, rpy="0 0 0") -> str:
    return (f'<inertial><origin xyz="{com}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="{ixz}" iyz="{iyz}"/></inertial>')


#: A tree whose joint, link and frame names hold '.' and '/', as the Allegro hand, Iris and Romeo do.
DOTTED = f"""<robot name="dotted">
  <link name="base/link"/>
  <link name="link_0.0">{_inertial(1.2, "0.02 0.01 0.1", 0.011, 0.012, 0.009, 0.001, -0.0005, 0.0002)}</link>
  <joint name="joint_0.0" type="revolute"><parent link="base/link"/><child link="link_0.0"/>
    <origin xyz="0.01 0 0.1" rpy="0.1 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <link name="arm/upper.link">{_inertial(0.9, "0.15 0 0.01", 0.002, 0.02, 0.021, 0.0003, 0.0001, 0.0)}</link>
  <joint name="arm/shoulder" type="continuous"><parent link="link_0.0"/><child link="arm/upper.link"/>
    <origin xyz="0 0.03 0.2" rpy="0 0.3 0"/><axis xyz="0 1 0"/></joint>
  <link name="arm/fore.arm">{_inertial(0.6, "0.1 0.01 0", 0.001, 0.008, 0.0085, 0.0, 0.0002, 0.0)}</link>
  <joint name="arm/elbow.1" type="prismatic"><parent link="arm/upper.link"/><child link="arm/fore.arm"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.2" effort="80" velocity="0.5"/></joint>
  <link name="tool/flange.0"/>
  <joint name="tool/mount" type="fixed"><parent link="arm/fore.arm"/><child link="tool/flange.0"/>
    <origin xyz="0.2 0 0.01"/></joint>
  <link name="side/link.1">{_inertial(0.4, "0 0.05 0.02", 0.0009, 0.0007, 0.001)}</link>
  <joint name="side.joint/1" type="revolute"><parent link="link_0.0"/><child link="side/link.1"/>
    <origin xyz="0.05 0 0.15" rpy="0.5 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="3"/></joint>
</robot>
"""
DOTTED_EE = "tool/flange.0"


def _dotted(**options):
    return mmgen.Robot(parse_urdf(DOTTED, "dotted.urdf", ee=DOTTED_EE, snap=None, **options))


def _close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(float(np.max(np.abs(b))), 1.0)
    err = float(np.max(np.abs(a - b)))
    assert err <= RTOL * scale, f"{what}: max error {err:.3e} at scale {scale:.3e}"


def _agree(robot, ref, rng, states=10, p=None):
    """M, rnea and fd of the CasADi backend equal Pinocchio's at seeded random states."""
    dyn = robot.dynamics(backend="casadi")
    n = robot.n
    for _ in range(states):
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        qdd, tau = rng.uniform(-5, 5, n), rng.uniform(-20, 20, n)
        _close(dyn.M(q, p=p), ref.M(q), "M")
        _close(dyn.rnea(q, qd, qdd, p=p), ref.rnea(q, qd, qdd), "rnea")
        _close(dyn.fd(q, qd, tau, p=p), ref.fd(q, qd, tau), "fd")
        _close(dyn.g(q, p=p), ref.g(q), "g")


# -- the mapping -------------------------------------------------------------------------------------------------

def test_the_mapping_turns_every_character_but_letters_digits_and_underscore_into_underscore():
    assert c_name("joint_8.0") == "joint_8_0"
    assert c_name("iris__/imu_link") == "iris___imu_link"
    assert c_name("LFoot/FSR/CenterFront_sensor") == "LFoot_FSR_CenterFront_sensor"
    assert c_name("wrist-2") == "wrist_2" and c_name("plain_name") == "plain_name"
    assert c_key("Joint_8.0") == c_key("joint-8/0") == "JOINT_8_0"
    assert c_macro("link.joint_8.0.mass") == "LINK_JOINT_8_0_MASS"
    for nm in ("joint_8.0", "iris__/imu_link", "a-b", "0lead"):
        assert NAME_RE.fullmatch(nm) and len(c_name(nm)) == len(nm)


def test_dotted_and_slashed_names_load_and_keep_their_spelling():
    robot = _dotted()
    spec = robot.spec
    assert robot.joint_names == ["joint_0.0", "arm/shoulder", "arm/elbow.1", "side.joint/1"]
    assert [j.link.name for j in spec.joints] == ["link_0.0", "arm/upper.link", "arm/fore.arm", "side/link.1"]
    assert spec.base == "base/link" and spec.end_effector.frame == DOTTED_EE
    assert [f.name for f in spec.frames] == [DOTTED_EE]
    lay = robot.layout
    assert "link.arm/upper.link.mass" in lay.names and "joint.arm/elbow.1.viscous" in lay.names
    assert lay.names[lay.index("link.link_0.0.com_x")] == "link.link_0.0.com_x"
    assert lay.unit("link.link_0.0.mass") == "kg" and lay.unit("link.link_0.0.ixy") == "kg m^2"
    # Every name reads back one way: the link or joint lies between the first and the last '.'.
    links, joints = set(lay.links), set(lay.joints)
    for nm in lay.names:
        head, owner, key = param_parts(nm)
        assert owner in (links if head == "link" else joints if head == "joint" else {None}), nm
        assert ".".join(x for x in (head, owner, key) if x is not None) == nm
    # The decoded vector and a round trip through apply() keep the names too.
    d = lay.decode()
    assert list(d.links) == list(lay.links) and d.links["link_0.0"].mass == pytest.approx(1.2)
    again = lay.apply(spec, lay.values)
    assert [j.name for j in again.joints] == [j.name for j in spec.joints]
    # The URDF export writes them back as they were.
    back = parse_urdf(robot.to_urdf(), "back.urdf", ee=DOTTED_EE, snap=None)
    assert [j.name for j in back.joints] == robot.joint_names


def test_mmgen_info_says_which_names_c_sees_differently():
    spec = _dotted().spec
    pairs = dict(c_renames(spec))
    assert pairs["joint_0.0"] == "joint_0_0" and pairs["arm/upper.link"] == "arm_upper_link"
    assert "base/link" not in pairs and DOTTED_EE not in pairs  # they never reach C
    line = c_renames_line(spec)
    assert line.startswith("C names: 'joint_0.0' -> joint_0_0, 'arm/shoulder' -> arm_shoulder")
    assert line in _structure_lines(spec)
    assert not any(ln.startswith("C names") for ln in _structure_lines(mmgen.load_robot("mobile_manipulator").spec))


def test_dotted_names_agree_with_pinocchio_reading_the_same_file():
    robot = _dotted()
    rng = np.random.default_rng(11)
    _agree(robot, PinRef(robot, urdf_text=DOTTED, frame=DOTTED_EE), rng)
    # At random parameters too: the parameter names reach Pinocchio through decode().
    p = random_params(robot, rng)
    _agree(robot, PinRef(robot, urdf_text=DOTTED, frame=DOTTED_EE, p=p), rng, states=3, p=p)


def test_generated_c_of_dotted_names_compiles_with_the_mapped_macros(tmp_path):
    need("gcc")
    robot = _dotted()
    tree = codegen.emit(robot.info, robot.registry("inputs"), "inputs", "double")
    header = tree.files["dotted.h"]
    lay = robot.layout
    for nm, macro in (("link.link_0.0.mass", "DOTTED_P_LINK_LINK_0_0_MASS"),
                      ("link.arm/upper.link.izz", "DOTTED_P_LINK_ARM_UPPER_LINK_IZZ"),
                      ("joint.arm/elbow.1.viscous", "DOTTED_P_JOINT_ARM_ELBOW_1_VISCOUS"),
                      ("joint.side.joint/1.coulomb", "DOTTED_P_JOINT_SIDE_JOINT_1_COULOMB")):
        m = re.search(rf"^#define {macro} (\d+)  /\* {re.escape(nm)} ", header, re.M)
        assert m and int(m.group(1)) == lay.index(nm), macro
    q = [0.3, -0.7, 0.05, 0.4]
    main = f"""#include <stdio.h>
#include "dotted.h"
int main(void) {{
  static const dotted_real p[DOTTED_NP] = DOTTED_DEFAULT_PARAMS;
  const dotted_real q[DOTTED_NQ] = {{ {", ".join(map(repr, q))} }};
  dotted_real M[DOTTED_NQ * DOTTED_NQ];
  int i;
  if (dotted_M(q, p, M) != 0) return 1;
  printf("%d %.17g\\n", DOTTED_P_LINK_ARM_UPPER_LINK_MASS, p[DOTTED_P_LINK_ARM_UPPER_LINK_MASS]);
  for (i = 0; i < DOTTED_NQ * DOTTED_NQ; ++i) printf("%.17g\\n", M[i]);
  return 0;
}}
"""
    folder = write_tree(tree, tmp_path / "src")
    (folder / "test_main.c").write_text(main)
    exe = folder / "test_main"
    run(["gcc", *STRICT, *map(str, sorted(folder.glob("*.c"))), "-lm", "-o", str(exe)])
    first, *rest = run([str(exe)]).stdout.split("\n")
    index, mass = first.split()
    assert int(index) == lay.index("link.arm/upper.link.mass") and float(mass) == pytest.approx(0.9, rel=1e-15)
    M = np.array([float(x) for x in rest if x]).reshape(robot.n, robot.n, order="F")
    _close(M, robot.dynamics(backend="casadi").M(np.array(q)), "M of the compiled C")


# -- what stays refused -------------------------------------------------------------------------------------------

@pytest.mark.parametrize("pair,key", [(("joint_8.0", "joint_8_0"), "JOINT_8_0"), (("arm/a", "arm.a"), "ARM_A"),
                                      (("Wrist-1", "wrist.1"), "WRIST_1")])
@pytest.mark.parametrize("kind", ["joint", "link"])
def test_names_that_map_to_the_same_c_name_are_refused_naming_both(pair, key, kind):
    a, b = pair
    names = {"joint": (a, "l1", b, "l2"), "link": ("j1", a, "j2", b)}[kind]
    text = _toml(*names)
    with pytest.raises(SpecError) as exc:
        parse_toml(text, "clash.toml")
    msg = str(exc.value)
    assert msg.startswith("clash.toml: joints[1]."), msg
    assert repr(a) in msg and repr(b) in msg and key in msg and "C macros" in msg, msg


def test_the_same_clash_in_a_urdf_names_both_joints():
    text = DOTTED.replace('name="side.joint/1"', 'name="joint_0_0"')
    with pytest.raises(SpecError) as exc:
        parse_urdf(text, "clash.urdf", ee=DOTTED_EE)
    msg = str(exc.value)
    assert re.match(r"clash\.urdf: joint\[@name='joint_0[._]0'\]/name: name 'joint_0[._]0' collides with "
                    r"'joint_0[._]0': both are JOINT_0_0 in C macros", msg), msg
    assert "'joint_0.0'" in msg and "'joint_0_0'" in msg, msg


@pytest.mark.parametrize("bad", ["has space", "quote'name", 'dq"name', "star*name", "a*/b", "colon:name",
                                 "back\\slash", ".hidden", "/root", "-lead", "x" * 65, "", "nul\x00name",
                                 "tab\tname", "caf\u00e9"])
def test_names_that_would_break_paths_comments_or_files_are_still_refused(bad):
    with pytest.raises(SpecError) as exc:
        parse_toml(_toml("j1", bad, "j2", "l2"), "bad.toml")
    msg = str(exc.value)
    assert msg.startswith("bad.toml: joints[0].link.name: must be 1 to 64 ASCII letters, digits, '_', '-', '.' "
                          "or '/', starting with a letter or digit"), msg


def _toml(j1, l1, j2, l2, mass2="0.5", inertia2="{ ixx = 0.001, iyy = 0.002, izz = 0.002 }", com2="[0.0, 0.0, 0.0]",
          type2="prismatic", axis2="[1.0, 0.0, 0.0]") -> str:
    import json
    j1, l1, j2, l2 = (json.dumps(n) for n in (j1, l1, j2, l2))
    axis2 = "" if axis2 is None else f"axis = {axis2}"
    return f"""
name = "names"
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
type = "{type2}"
{axis2}
xyz = [0.2, 0.0, 0.0]
[joints.link]
name = {l2}
mass = {mass2}
com = {com2}
inertia = {inertia2}
"""


# -- point masses and thin rods ----------------------------------------------------------------------------------

#: A hub that is a point mass, a thin rod (no moment about its own z) and a point-mass tip off its joint's axis.
POINT = f"""<robot name="points">
  <link name="base"/>
  <link name="hub">{_inertial(1.0, "0.1 0 0.05", 0, 0, 0)}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="hub"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="rod">{_inertial(0.5, "0 0 0.2", 0.0067, 0.0067, 0, rpy="0.2 0 0")}</link>
  <joint name="j2" type="revolute"><parent link="hub"/><child link="rod"/><origin xyz="0.2 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="tip">{_inertial(0.3, "0 0.1 0.05", 0, 0, 0)}</link>
  <joint name="j3" type="revolute"><parent link="rod"/><child link="tip"/><origin xyz="0 0 0.4"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
"""


def test_point_masses_and_thin_rods_load_with_one_warning_each_and_agree_with_pinocchio(caplog):
    with caplog.at_level(logging.WARNING, logger="mmgen.model.spec"):
        robot = mmgen.Robot(parse_urdf(POINT, "points.urdf", snap=None))
    warned = [r.getMessage() for r in caplog.records if r.name == "mmgen.model.spec"]
    assert len(warned) == 3, warned
    for link, what in (("hub", "a point mass"), ("rod", "singular inertia tensor"), ("tip", "a point mass")):
        (msg,) = [w for w in warned if f"link[@name='{link}']/inertia" in w]
        assert msg.startswith("points.urdf: ") and what in msg, msg
    rng = np.random.default_rng(12)
    _agree(robot, PinRef(robot, urdf_text=POINT, frame="tip"), rng)
    M = robot.dynamics(backend="casadi").M(rng.uniform(-1, 1, 3))
    assert np.linalg.eigvalsh(M)[0] > 1e-6
    # Re-checking a vector of the same robot (a study's samples) says nothing more.
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="mmgen.model.spec"):
        robot.layout.apply(robot.spec, robot.params * 1.01)
    assert not [r for r in caplog.records if r.name == "mmgen.model.spec"]


@pytest.mark.parametrize("tip,what", [
    (_inertial(0.3, "0.1 0 0", 0, 0, 0), "a point mass on the axis"),
    (_inertial(0.3, "-0.2 0 0", 0, 0.004, 0.004), "a thin rod along the axis"),
    (_inertial(0.3, "0.05 0 0", -1e-21, 0, 1e-20), "round-off of a point mass on the axis"),
])
def test_a_branch_ending_in_inertia_its_joint_cannot_move_is_refused(tip, what):
    text = re.sub(r'<link name="tip">.*?</link>', f'<link name="tip">{tip}</link>', POINT, flags=re.S)
    with pytest.raises(SpecError) as exc:
        parse_urdf(text, "axis.urdf")
    msg = str(exc.value)
    assert msg.startswith("axis.urdf: link[@name='tip']/inertia: link 'tip' ends a branch and turning its joint "
                          "moves none of its inertia"), (what, msg)
    assert "singular at every configuration" in msg, msg


def test_point_masses_that_no_joint_of_theirs_can_leave_still_moving_nothing_are_refused():
    # A point mass on a spherical joint: turning about the line through it moves nothing.
    ball = _toml("j1", "l1", "ball", "l2", mass2="0.5", inertia2="{ ixx = 0.0, iyy = 0.0, izz = 0.0 }",
                 com2="[0.1, 0.0, 0.0]", type2="spherical", axis2=None)
    with pytest.raises(SpecError, match=r"joints\[1\]\.link\.inertia: link 'l2' ends a branch and some motion of "
                                        r"its spherical joint moves none of its inertia"):
        parse_toml(ball, "ball.toml")
    # A rotor of mass 0 on a prismatic joint: sliding it moves nothing (accepted before, M was singular).
    rotor = _toml("j1", "l1", "slide", "rotor", mass2="0.0", inertia2="{ ixx = 0.01, iyy = 0.01, izz = 0.02 }")
    with pytest.raises(SpecError, match=r"joints\[1\]\.link\.inertia: link 'rotor' ends a branch and some motion "
                                        r"of its prismatic joint moves none of its inertia"):
        parse_toml(rotor, "rotor.toml")
    # The same point mass on a prismatic joint, or on a revolute one off its axis, moves.
    for type2, axis2, com2 in (("prismatic", "[1.0, 0.0, 0.0]", "[0.1, 0.0, 0.0]"),
                               ("revolute", "[0.0, 0.0, 1.0]", "[0.1, 0.0, 0.0]")):
        spec = parse_toml(_toml("j1", "l1", "j2", "l2", inertia2="{ ixx = 0.0, iyy = 0.0, izz = 0.0 }",
                                com2=com2, type2=type2, axis2=axis2), "ok.toml")
        M = mmgen.Robot(spec).dynamics(backend="casadi").M(np.array([0.4, 0.3]))
        assert np.linalg.eigvalsh(M)[0] > 1e-6, type2


needs_robot_data = pytest.mark.skipif(not ROBOTS.is_dir(), reason="example-robot-data (a test dependency) "
                                                                  "is not installed")


@needs_robot_data
def test_icub_leg_with_point_masses_agrees_with_pinocchio(caplog):
    """iCub's right leg: r_hip_1 is a point mass (tensor 0), r_hip_2 one up to round-off (-5.4e-20)."""
    pin = pytest.importorskip("pinocchio")
    path = ROBOTS / "icub_description" / "robots" / "icub.urdf"
    with caplog.at_level(logging.WARNING, logger="mmgen.model.spec"):
        robot = mmgen.load_robot(path, snap=None, tip="r_ankle_2")
    warned = [r.getMessage() for r in caplog.records if r.name == "mmgen.model.spec"]
    assert any(f"{path}: link[@name='r_hip_1']/inertia: link 'r_hip_1' of mass 0.754 kg is a point mass" in w
               for w in warned), warned
    assert len(warned) == len({w.split(":")[1] for w in warned})  # once per link
    full = pin.buildModelFromUrdf(str(path))
    keep = set(robot.joint_names)
    lock = [jid for jid in range(1, full.njoints) if full.names[jid] not in keep]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    _agree(robot, PinRef(robot, model=model, frame="r_ankle_2"), np.random.default_rng(13))


# -- many joints -------------------------------------------------------------------------------------------------

@needs_robot_data
def test_tiago_dual_loads_and_agrees_with_pinocchio():
    """101 joints: the derivation and CasADi translation take about 30 s (2 cores), so this is the slow one."""
    path = ROBOTS / "tiago_description" / "robots" / "tiago_dual.urdf"
    robot = mmgen.load_robot(path, snap=None, ee="arm_left_tool_link")
    assert robot.n == 101 <= MAX_JOINTS
    _agree(robot, PinRef(robot, urdf_text=path.read_text(), frame="arm_left_tool_link"), np.random.default_rng(14),
           states=2)


def test_the_joint_limit_is_stated_in_the_message():
    joints = "".join(f"""
[[joints]]
name = "j{i}"
type = "revolute"
axis = [0.0, 0.0, 1.0]
[joints.link]
name = "l.{i}"
mass = 1.0
inertia = {{ ixx = 0.01, iyy = 0.01, izz = 0.01 }}
""" for i in range(MAX_JOINTS + 1))
    with pytest.raises(SpecError, match=rf"long.toml: joints: {MAX_JOINTS + 1} joints: at most {MAX_JOINTS} "):
        parse_toml('name = "long"\n' + joints, "long.toml")
