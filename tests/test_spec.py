"""Robot descriptions: bad input gets a SpecError naming file, field and rule."""

from __future__ import annotations

import dataclasses
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from conftest import DATA
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mmgen
from mmgen import SpecError
from mmgen.bench.chains import random_chain
from mmgen.model.spec import validate
from mmgen.model.toml_reader import parse_toml, spec_from_dict
from mmgen.model.urdf import parse_urdf

BUILTIN = (Path(mmgen.__file__).parent / "model" / "robots" / "mobile_manipulator.toml").read_text()

SMALL = """
name = "two_link"
[[joints]]
name = "j1"
type = "revolute"
axis = [0.0, 0.0, 1.0]
[joints.link]
name = "l1"
mass = 1.0
com = [0.1, 0.0, 0.0]
inertia = { ixx = 0.01, iyy = 0.02, izz = 0.02 }
[[joints]]
name = "j2"
type = "prismatic"
axis = [1.0, 0.0, 0.0]
xyz = [0.2, 0.0, 0.0]
[joints.link]
name = "l2"
mass = 0.5
inertia = { ixx = 0.001, iyy = 0.002, izz = 0.002 }
"""


def test_small_robot_loads():
    spec = parse_toml(SMALL, "small.toml")
    assert [j.name for j in spec.joints] == ["j1", "j2"]


def test_builtin_robot_is_the_paper_s_layout():
    r = mmgen.load_robot("mobile_manipulator")
    assert r.joint_names == ["x", "y", "psi", "d1", "theta2", "theta3", "theta4"]
    assert [j.type for j in r.spec.joints] == ["prismatic", "prismatic", "revolute",
                                               "prismatic", "revolute", "revolute", "revolute"]
    chassis = r.spec.joints[2].link
    assert 10 <= chassis.mass <= 100
    for j in r.spec.joints[3:]:
        assert 1 <= j.link.mass <= 5


# (description, edit of the SMALL text, field path expected in the message, rule fragment)
BAD = [
    ("non-positive mass", ("mass = 0.5", "mass = -0.5"), "joints[1].link.mass", "positive"),
    ("inertia not positive semi-definite",
     ("ixx = 0.01, iyy = 0.02, izz = 0.02", "ixx = 0.01, iyy = 0.02, izz = -0.02"),
     "joints[0].link.inertia", "positive semi-definite (no negative principal moment)"),
    ("triangle inequality", ("ixx = 0.01, iyy = 0.02, izz = 0.02", "ixx = 0.01, iyy = 0.01, izz = 0.05"),
     "joints[0].link.inertia", "triangle inequality"),
    ("zero axis", ("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 0.0]"), "joints[0].axis", "zero vector"),
    ("non-unit axis", ("axis = [0.0, 0.0, 1.0]", "axis = [0.0, 0.0, 2.0]"), "joints[0].axis", "unit vector"),
    ("unknown joint type", ('type = "prismatic"', 'type = "helical"'), "joints[1].type", "unknown joint type"),
    ("NaN", ("com = [0.1, 0.0, 0.0]", "com = [nan, 0.0, 0.0]"), "joints[0].link.com[0]", "finite"),
    ("infinity", ("xyz = [0.2, 0.0, 0.0]", "xyz = [inf, 0.0, 0.0]"), "joints[1].xyz[0]", "finite"),
    ("missing key", ('name = "l2"\nmass = 0.5', 'name = "l2"'), "joints[1].link.mass", "missing"),
    ("unknown key", ("mass = 1.0", "mass = 1.0\ncolour = \"red\""), "joints[0].link.colour", "unknown key"),
    ("duplicate name", ('name = "j2"', 'name = "j1"'), "joints[1].name", "duplicate"),
    ("wrong type", ("mass = 1.0", 'mass = "heavy"'), "joints[0].link.mass", "must be a number"),
    ("short vector", ("xyz = [0.2, 0.0, 0.0]", "xyz = [0.2, 0.0]"), "joints[1].xyz", "3 entries"),
    ("bad robot name", ('name = "two_link"', 'name = "two link"'), "name", "C identifier"),
    ("syntax", ("mass = 1.0", "mass = = 1.0"), "<syntax>", "not valid TOML"),
]


@pytest.mark.parametrize("what,edit,field,rule", BAD, ids=[b[0] for b in BAD])
def test_malformed_robot_files(tmp_path, what, edit, field, rule):
    old, new = edit
    assert old in SMALL
    path = tmp_path / "bad.toml"
    path.write_text(SMALL.replace(old, new, 1))
    with pytest.raises(SpecError) as exc:
        mmgen.load_robot(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)), msg
    assert field in msg, msg
    assert rule in msg, msg


def test_empty_chain():
    with pytest.raises(SpecError, match=r"joints: .*empty"):
        parse_toml('name = "r"\njoints = []\n', "empty.toml")


def test_missing_file(tmp_path):
    with pytest.raises(SpecError, match="cannot read"):
        mmgen.load_robot(tmp_path / "nope.toml")


def test_unknown_robot_name():
    with pytest.raises(SpecError, match="not a built-in robot"):
        mmgen.load_robot("no_such_robot")


# ---------------------------------------------------------------- URDF

ARM = (DATA / "rpr_arm.urdf").read_text()


BRANCH = ARM.replace("</robot>", """
  <link name="extra"/>
  <joint name="side" type="revolute"><parent link="slider"/><child link="extra"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>""")


MASSIVE_BRANCH = BRANCH.replace('<link name="extra"/>', """<link name="extra"><inertial><mass value="0.3"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001"/></inertial></link>""")


def test_urdf_tree_needs_its_end_effector_named():
    with pytest.raises(SpecError, match=r"branch.urdf: <end effector>: .*tree with 2 tips \(hand, extra\): .*ee="):
        parse_urdf(MASSIVE_BRANCH, "branch.urdf")


@pytest.mark.parametrize("ee", [None, "tool", "hand"])
def test_a_urdf_tree_breaking_a_rule_says_so_whether_or_not_its_end_effector_is_named(ee):
    """The file's own rules come before the end-effector option: the same error with or without ee=."""
    with pytest.raises(SpecError, match=r"link\[@name='extra'\]/mass.*end of a branch must have mass"):
        parse_urdf(BRANCH, "branch.urdf", ee=ee)
    bad_name = MASSIVE_BRANCH.replace('name="side"', 'name="si de"')
    with pytest.raises(SpecError, match=r"si de") as info:
        parse_urdf(bad_name, "branch.urdf", ee=ee)
    assert "end effector" not in str(info.value)


def test_a_tree_with_many_tips_lists_eight_and_says_there_are_more():
    extra = "".join(f"""<link name="t{k}"><inertial><mass value="0.1"/><inertia ixx="0.001" iyy="0.001" izz="0.001"/>
      </inertial></link><joint name="j{k}" type="revolute"><parent link="slider"/><child link="t{k}"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>""" for k in range(9))
    # Tips in joint order: children sorted by joint name (j0..j8 before shoulder and side), as Pinocchio does.
    with pytest.raises(SpecError, match=r"tree with 11 tips \(t0, t1, t2, t3, t4, t5, t6, t7, \.\.\.\)"):
        parse_urdf(MASSIVE_BRANCH.replace("</robot>", extra + "</robot>"), "branch.urdf")
    with pytest.raises(SpecError, match=r"tree with 2 tips \(hand, extra\):"):  # no "..." when all are listed
        parse_urdf(MASSIVE_BRANCH, "branch.urdf")


def test_urdf_tree_branch_without_mass_refused():
    with pytest.raises(SpecError, match=r"link\[@name='extra'\]/mass.*end of a branch must have mass"):
        parse_urdf(BRANCH, "branch.urdf", ee="tool")


def test_urdf_tree_loads_with_parents_and_a_named_end_effector():
    text = MASSIVE_BRANCH
    spec = parse_urdf(text, "branch.urdf", ee="tool")
    names = [j.name for j in spec.joints]
    assert set(names) == {"lift", "shoulder", "elbow", "extend", "roll", "pitch", "side"}
    par = spec.parents
    side = names.index("side")
    assert spec.joints[par[side]].link.name == "slider"
    assert all(p < i for i, p in enumerate(par))
    assert spec.end_effector.frame == "tool" and spec.joints[spec.ee_index].name == "pitch"
    # A sub-chain: the branch is locked and its link kept as a fixed body of "slider".
    sub = parse_urdf(text, "branch.urdf", tip="tool")
    assert "side" not in [j.name for j in sub.joints] and sub.locked == ("side",)
    slider = next(j.link for j in sub.joints if j.link.name == "slider")
    full = next(j.link for j in spec.joints if j.link.name == "slider")
    assert slider.mass == pytest.approx(full.mass + 0.3)


def test_urdf_closed_loop_refused():
    text = ARM.replace("</robot>", """
  <joint name="loop" type="fixed"><parent link="upper"/><child link="slider"/></joint>
</robot>""")
    with pytest.raises(SpecError, match=r"joint\[@name='loop'\].*two parent joints.*closed kinematic loops"):
        parse_urdf(text, "loop.urdf")


def test_urdf_rounded_angles_snap_and_are_reported():
    text = ARM.replace("</robot>", """
  <link name="cam"/>
  <joint name="cam_mount" type="fixed"><parent link="upper"/><child link="cam"/>
    <origin rpy="1.5708 0 0"/></joint>
</robot>""")
    spec = parse_urdf(text, "r.urdf")
    cam = next(f for f in spec.frames if f.name == "cam")
    assert cam.rpy[0] == np.pi / 2
    where, change = max(spec.adjustments, key=lambda c: c[1])
    assert "cam_mount" in where and change == pytest.approx(1.5708 - np.pi / 2, rel=1e-6)
    raw = parse_urdf(text, "r.urdf", snap=None)
    assert next(f for f in raw.frames if f.name == "cam").rpy[0] == pytest.approx(1.5708, abs=1e-12)
    assert raw.adjustments == ()


def _roll_as(jtype: str, axis: str) -> str:
    """The arm with its joint ``roll`` of type ``jtype`` and axis element ``axis``."""
    head, tail = ARM.split('<joint name="roll" type="continuous">')
    block, rest = tail.split("</joint>", 1)
    block = block.replace('<axis xyz="1 0 0"/>', axis)
    return f'{head}<joint name="roll" type="{jtype}">{block}</joint>{rest}'


@pytest.mark.parametrize("jtype, model, nq, nv", [("floating", "free-flyer", 7, 6), ("planar", "planar", 4, 3)])
def test_urdf_floating_and_planar_joints_load_as_joint_models(jtype, model, nq, nv):
    text = _roll_as(jtype, '<axis xyz="0 0 1"/>' if jtype == "planar" else '<axis xyz="1 0 0"/>')
    spec = parse_urdf(text, "f.urdf")
    roll = next(j for j in spec.joints if j.name == "roll")
    assert roll.type == model and roll.limits.lower is None
    assert (spec.nq, spec.nv) == (spec.n - 1 + nq, spec.n - 1 + nv)


def test_urdf_planar_joint_moves_in_the_xy_plane_of_its_frame():
    text = _roll_as("planar", '<axis xyz="1 0 0"/>')
    with pytest.raises(SpecError, match=r"joint\[@name='roll'\]/axis@xyz.*xy plane.*0 0 1"):
        parse_urdf(text, "f.urdf")


def test_urdf_mimic_joint_coupled_by_default_locked_or_refused_on_request():
    text = ARM.replace('<axis xyz="1 0 0"/>', '<axis xyz="1 0 0"/><mimic joint="elbow" multiplier="-2" offset="0.25"/>',
                       1)
    name = next(el.get("name") for el in ET.fromstring(text).findall("joint") if el.find("mimic") is not None)
    spec = parse_urdf(text, "m.urdf")
    assert [(m.joint.name, m.leader, m.multiplier, m.offset) for m in spec.mimics] == [(name, "elbow", -2.0, 0.25)]
    assert name not in [j.name for j in spec.joints] and spec.locked == ()
    assert sum(b.mimic for b in spec.tree) == 1 and len(spec.tree) == spec.n + 1
    with pytest.raises(SpecError, match=rf"joint\[@name='{name}'\]/mimic.*mimic='error'.*mimic='couple'"):
        parse_urdf(text, "m.urdf", mimic="error")
    locked = parse_urdf(text, "m.urdf", mimic="lock")
    assert locked.locked == (name,) and locked.mimics == () and locked.n == spec.n


def test_urdf_mimic_of_a_mimic_is_composed_and_loops_refused():
    text = BRANCH.replace('<link name="extra"/>', """<link name="extra"><inertial><mass value="0.3"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001"/></inertial></link>""")
    two = text.replace('<axis xyz="1 0 0"/>', '<axis xyz="1 0 0"/><mimic joint="elbow" multiplier="2" offset="0.1"/>',
                       1).replace('<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>',
                                  '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
                                  '<mimic joint="MIMIC" multiplier="3" offset="-0.2"/></joint>')
    first = next(el.get("name") for el in ET.fromstring(two).findall("joint")
                 if el.find("mimic") is not None and el.find("mimic").get("joint") == "elbow")
    spec = parse_urdf(two.replace("MIMIC", first), "m.urdf", ee="tool")
    side = next(m for m in spec.mimics if m.joint.name == "side")
    # q_side = 3 (2 q_elbow + 0.1) - 0.2
    assert (side.leader, side.multiplier, side.offset) == ("elbow", 6.0, pytest.approx(0.1))
    loop = two.replace("MIMIC", "side").replace('<mimic joint="elbow" multiplier="2"',
                                                '<mimic joint="side" multiplier="2"')
    with pytest.raises(SpecError, match="loop"):
        parse_urdf(loop, "m.urdf", ee="tool")
    with pytest.raises(SpecError, match=r"joint\[@name='side'\]/mimic@joint: 'nope' is not a joint"):
        parse_urdf(two.replace("MIMIC", "nope"), "m.urdf", ee="tool")


@pytest.mark.parametrize("field, value, match", [
    ("leader", "ghost", r"mimics\[0\]\.leader: 'ghost' is not a joint"),
    ("multiplier", 0.0, r"mimics\[0\]\.multiplier: must be a finite nonzero number"),
    ("multiplier", float("nan"), r"mimics\[0\]\.multiplier"),
    ("offset", float("inf"), r"mimics\[0\]\.offset: must be a finite number"),
])
def test_spec_mimic_fields_checked(field, value, match):
    spec = random_chain(3, seed=1, mimic=1)
    bad = dataclasses.replace(spec, mimics=(dataclasses.replace(spec.mimics[0], **{field: value}),))
    with pytest.raises(SpecError, match=match):
        validate(bad)


def test_spec_mimic_parent_must_exist_and_not_lie_below_it():
    spec = random_chain(3, seed=1, mimic=1)
    m = spec.mimics[0]
    above = "must be the base or the link of a joint above"
    for parent, match in ((None, "a mimic joint must name its parent link"),
                          ("nowhere", f"parent link .nowhere. {above}"),
                          (m.joint.link.name, f"parent link .* {above}")):
        bad = dataclasses.replace(spec, mimics=(dataclasses.replace(m, joint=dataclasses.replace(m.joint,
                                                                                                  parent=parent)),))
        with pytest.raises(SpecError, match=r"mimics\[0\]\.joint\.parent: " + match):
            validate(bad)


def test_urdf_bad_inertia_names_link():
    text = ARM.replace('ixx="0.004"', 'ixx="-0.004"')
    with pytest.raises(SpecError, match=r"link\[@name='upper'\]/inertia.*positive semi-definite"):
        parse_urdf(text, "i.urdf")


def test_urdf_fixed_joints_merged():
    spec = parse_urdf(ARM, "arm.urdf")
    assert [j.name for j in spec.joints] == ["lift", "shoulder", "elbow", "extend", "roll", "pitch"]
    upper = spec.joints[1].link
    assert upper.mass == pytest.approx(2.1 + 0.4)
    assert spec.end_effector.xyz == pytest.approx((0.05, 0.01, 0.08))


def test_toml_round_trip_through_urdf(mm_robot, tmp_path):
    path = tmp_path / "mm.urdf"
    path.write_text(mm_robot.to_urdf())
    back = mmgen.load_robot(path)
    assert back.joint_names == mm_robot.joint_names
    np.testing.assert_allclose(back.params[:50], mm_robot.params[:50], rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------- fuzzing

toml_scalars = st.one_of(
    st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
toml_values = st.recursive(
    toml_scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=20,
)
KEYS = ["name", "type", "axis", "xyz", "rpy", "link", "mass", "com", "inertia", "ixx", "iyy",
        "izz", "joints", "limits", "friction", "payload", "end_effector", "gravity", "base"]


def _mutate(data, path, value):
    """Replace (or delete, when value is the sentinel) the item at path in a nested structure."""
    cur = data
    for k in path[:-1]:
        cur = cur[k]
    if value is _DELETE:
        if isinstance(cur, dict):
            cur.pop(path[-1], None)
    else:
        cur[path[-1]] = value
    return data


_DELETE = object()


def _paths(data, prefix=()):
    if isinstance(data, dict):
        for k, v in data.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


VALID = tomllib.loads(BUILTIN)
ALL_PATHS = list(_paths(VALID))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_loader_raises_only_spec_error_on_mutated_documents(data):
    import copy
    doc = copy.deepcopy(VALID)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        if not paths:
            break
        path = data.draw(st.sampled_from(paths))
        value = data.draw(st.one_of(st.just(_DELETE), toml_values))
        try:
            _mutate(doc, path, value)
        except (KeyError, IndexError, TypeError):
            pass
    try:
        spec_from_dict(doc, "fuzz.toml")
    except SpecError as exc:
        assert str(exc).startswith("fuzz.toml: ")


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(KEYS), toml_values, max_size=6))
def test_loader_raises_only_spec_error_on_arbitrary_tables(doc):
    try:
        spec_from_dict(doc, "any.toml")
    except SpecError:
        pass


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_loader_raises_only_spec_error_on_arbitrary_text(text):
    try:
        parse_toml(text, "text.toml")
    except SpecError:
        pass


def test_toml_tree_with_named_parent_and_end_effector_link():
    text = SMALL + """
[[joints]]
name = "j3"
type = "revolute"
parent = "l1"
axis = [0.0, 1.0, 0.0]
xyz = [0.0, 0.1, 0.0]
[joints.link]
name = "l3"
mass = 0.3
inertia = { ixx = 0.001, iyy = 0.001, izz = 0.001 }
[end_effector]
link = "l2"
xyz = [0.1, 0.0, 0.0]
"""
    spec = parse_toml(text, "tree.toml")
    assert spec.parents == (-1, 0, 0) and not spec.is_chain
    assert spec.ee_index == 1
    with pytest.raises(SpecError, match=r"tree.toml: joints\[2\].parent: parent link 'nowhere'"):
        parse_toml(text.replace('parent = "l1"', 'parent = "nowhere"'), "tree.toml")
    with pytest.raises(SpecError, match=r"end_effector.link: 'l9' is not the link of a joint"):
        parse_toml(text.replace('link = "l2"', 'link = "l9"'), "tree.toml")


def test_urdf_tree_order_is_pinocchios_and_survives_round_trips(tmp_path):
    """Joints are numbered depth-first with children in file order (as Pinocchio numbers them), and an
    exported tree reads back with the same order, end effector and frames, twice over."""
    text = BRANCH.replace('<link name="extra"/>', """<link name="extra"><inertial><mass value="0.3"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001"/></inertial></link>""")
    spec = parse_urdf(text, "branch.urdf", ee="tool")
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(text)
    assert [j.name for j in spec.joints] == [model.names[i] for i in range(1, model.njoints)]
    import mmgen
    robot = mmgen.Robot(spec)
    for _ in range(2):
        back = parse_urdf(robot.to_urdf(), "back.urdf")
        assert [j.name for j in back.joints] == [j.name for j in spec.joints]
        assert back.parents == spec.parents
        assert back.joints[back.ee_index].link.name == spec.joints[spec.ee_index].link.name
        assert back.end_effector.xyz == pytest.approx(spec.end_effector.xyz)
        robot = mmgen.Robot(back)


def test_urdf_mimic_joint_of_a_kept_joint_stays_coupled_off_the_chosen_sub_chain():
    text = BRANCH.replace('<link name="extra"/>', """<link name="extra"><inertial><mass value="0.3"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001"/></inertial></link>""").replace(
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>',
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="elbow"/></joint>')
    with pytest.raises(SpecError, match=r"joint\[@name='side'\]/mimic"):
        parse_urdf(text, "m.urdf", ee="tool", mimic="error")
    spec = parse_urdf(text, "m.urdf", tip="tool")
    assert [m.joint.name for m in spec.mimics] == ["side"] and "side" not in spec.locked
    # Its leader off the sub-chain: locked with it.
    short = parse_urdf(text, "m.urdf", tip="upper")
    assert "side" in short.locked and short.mimics == ()


def test_urdf_snapping_leaves_no_residue_through_folded_fixed_joints():
    text = ARM.replace('<origin xyz="0.3 0.02 0.01" rpy="0.0 0.5 -0.2"/>',
                       '<origin xyz="0.3 0.02 0.01" rpy="0 1.5708 0"/>')
    assert text != ARM
    spec = parse_urdf(text, "s.urdf")
    for j in spec.joints:
        for v in (*j.xyz, *j.rpy):
            assert v == 0.0 or abs(v) > 1e-5, f"{j.name}: residue {v!r}"


def test_urdf_export_of_mimic_joints_reads_back_the_same_robot():
    spec = random_chain(8, seed=11, mimic=4)
    back = parse_urdf(mmgen.Robot(spec).to_urdf(), "back.urdf", snap=None)
    assert sorted((m.joint.name, m.leader, m.multiplier, m.offset, m.joint.parent) for m in back.mimics) == \
        sorted((m.joint.name, m.leader, m.multiplier, m.offset, m.joint.parent) for m in spec.mimics)
    # The loader numbers the joints depth-first (Pinocchio's order): compare by name.
    names = [j.name for j in spec.joints]
    perm = [names.index(j.name) for j in back.joints]
    assert sorted(perm) == list(range(spec.n))
    a, b = mmgen.Robot(spec).dynamics(backend="casadi"), mmgen.Robot(back).dynamics(backend="casadi")
    q = np.linspace(-1.0, 1.2, spec.n)
    np.testing.assert_allclose(b.M(q[perm]), a.M(q)[np.ix_(perm, perm)], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(b.fk(q[perm]), a.fk(q), rtol=1e-12, atol=1e-14)


GRIPPER_TOML = """
name = "gripper"
[[joints]]
name = "wrist"
type = "revolute"
axis = [0.0, 0.6, 0.8]
[joints.link]
name = "palm"
mass = 1.0
com = [0.02, 0.0, 0.05]
inertia = { ixx = 0.01, iyy = 0.012, izz = 0.009 }
[[joints]]
name = "left"
type = "prismatic"
axis = [0.0, 1.0, 0.0]
xyz = [0.0, 0.02, 0.1]
[joints.link]
name = "left_finger"
mass = 0.1
com = [0.0, 0.0, 0.02]
inertia = { ixx = 0.001, iyy = 0.001, izz = 0.0005 }
[[joints]]
name = "right"
type = "prismatic"
parent = "palm"
axis = [0.0, -1.0, 0.0]
xyz = [0.0, -0.02, 0.1]
mimic = { joint = "left", multiplier = 1.0, offset = 0.0 }
[joints.link]
name = "right_finger"
mass = 0.1
com = [0.0, 0.0, 0.02]
inertia = { ixx = 0.001, iyy = 0.001, izz = 0.0005 }
[end_effector]
link = "palm"
xyz = [0.0, 0.0, 0.12]
"""


def test_toml_mimic_joint_is_coupled_and_matches_pinocchio():
    from pinref import PinRef
    spec = parse_toml(GRIPPER_TOML, "g.toml")
    assert spec.n == 2
    assert [(m.joint.name, m.leader, m.joint.parent) for m in spec.mimics] == [("right", "left", "palm")]
    robot = mmgen.Robot(spec)
    ref = PinRef(robot)
    dyn = robot.dynamics(backend="casadi")
    for q in ([0.3, 0.01], [-1.1, 0.03]):
        np.testing.assert_allclose(dyn.M(q), ref.M(q), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(dyn.g(q), ref.g(q), rtol=1e-12, atol=1e-14)
    # Symmetric fingers: closing them moves no net mass sideways, so it exerts nothing on the wrist.
    assert abs(dyn.M([0.3, 0.01])[0, 1]) < 1e-15


def test_toml_mimic_errors_name_the_joint_entry():
    bad = GRIPPER_TOML.replace('mimic = { joint = "left", multiplier = 1.0, offset = 0.0 }',
                               'mimic = { joint = "left", multiplier = 0.0 }')
    with pytest.raises(SpecError, match=r"g.toml: joints\[2\]\.mimic\.multiplier: must be a finite nonzero"):
        parse_toml(bad, "g.toml")
    bad = GRIPPER_TOML.replace('mimic = { joint = "left", multiplier = 1.0, offset = 0.0 }',
                               'mimic = { joint = "right" }')
    with pytest.raises(SpecError, match=r"joints\[2\]\.mimic\.joint: 'right' is another mimic joint"):
        parse_toml(bad, "g.toml")
    bad = GRIPPER_TOML.replace('mimic = { joint = "left", multiplier = 1.0, offset = 0.0 }',
                               'mimic = { joint = "left", gain = 2.0 }')
    with pytest.raises(SpecError, match=r"joints\[2\]\.mimic.*gain"):
        parse_toml(bad, "g.toml")
    bad = GRIPPER_TOML.replace('mimic = { joint = "left", multiplier = 1.0, offset = 0.0 }',
                               'mimic = { joint = "left" }\nfriction = { viscous = 0.1 }')
    with pytest.raises(SpecError, match=r"joints\[2\]\.friction: a mimic joint has no friction or limits"):
        parse_toml(bad, "g.toml")
