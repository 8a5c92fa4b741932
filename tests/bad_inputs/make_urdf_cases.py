#!/usr/bin/env python3
"""Writes the malformed-URDF corpus in tests/bad_inputs/urdf/ from the shipped URDF, one defect
per file, with cases.toml naming the message fragment (and line) each must be rejected with.

    python3 tests/bad_inputs/make_urdf_cases.py
"""
import json
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = (ROOT / "urdf" / "fire_manipulator.urdf").read_text()
OUT = ROOT / "tests" / "bad_inputs" / "urdf"


def element(kind, name):
    """The text of <kind name="name"> ... </kind>."""
    m = re.search(rf'<{kind} name="{name}".*?</{kind}>', SHIPPED, re.S)
    assert m, (kind, name)
    return m.group(0)


def line_of(text, needle):
    if isinstance(text, bytes):
        needle, newline = needle.encode(), b"\n"
    else:
        newline = "\n"
    return text[: text.index(needle)].count(newline) + 1


def replace_in(kind, name, old, new):
    block = element(kind, name)
    assert old in block, (kind, name, old)
    return SHIPPED.replace(block, block.replace(old, new, 1))


CASES = []


def case(file, text, message, line_needle=None):
    CASES.append((file, text, message, line_of(text, line_needle) if line_needle else None))


BROKEN = replace_in("link", "link_3", "</visual>", "</visul>")
case("broken_xml.urdf", BROKEN, "broken XML", "</visul>")
case("truncated.urdf", SHIPPED[: SHIPPED.index('<link name="link_4">')], "broken XML")
case("not_a_robot.urdf", "<?xml version=\"1.0\"?>\n<model name=\"x\"/>\n", "a URDF's is <robot>",
     None)
case("missing_joint_d.urdf", SHIPPED.replace(element("joint", "joint_d"), ""),
     "the arm joint 'joint_d' is missing")
case("joint_b_prismatic.urdf",
     replace_in("joint", "joint_b", 'type="revolute"', 'type="prismatic"'),
     "joint 'joint_b': must be of type revolute", '<joint name="joint_b"')
case("joint_g_continuous.urdf",
     replace_in("joint", "joint_g", 'type="revolute"', 'type="continuous"'),
     "joint 'joint_g': must be of type revolute", '<joint name="joint_g"')
case("unknown_joint_type.urdf",
     replace_in("joint", "joint_a", 'type="revolute"', 'type="hinge"'),
     "unknown variant `hinge`")
case("zero_mass_link_3.urdf", replace_in("link", "link_3", '<mass value="22"/>', '<mass value="0"/>'),
     "link 'link_3': an arm link needs a mass > 0", '<link name="link_3"')
case("negative_mass_link_2.urdf",
     replace_in("link", "link_2", '<mass value="28"/>', '<mass value="-28"/>'),
     "link 'link_2': <inertial> mass must be a finite number ≥ 0", '<link name="link_2"')
case("nan_mass_chassis.urdf",
     replace_in("link", "chassis", '<mass value="300"/>', '<mass value="NaN"/>'),
     "link 'chassis': <inertial> mass must be a finite number ≥ 0", '<link name="chassis"')
case("mass_not_a_number.urdf",
     replace_in("link", "link_4", '<mass value="4"/>', '<mass value="four"/>'),
     "link 'link_4' <mass value=\"four\">: 'four' is not a number", '<mass value="four"/>')
case("unphysical_inertia.urdf",
     replace_in("link", "link_5", 'ixx="0.0032"', 'ixx="0.5"'),
     "link 'link_5': <inertial> inertia is not physical", '<link name="link_5"')
case("kinematic_loop.urdf",
     SHIPPED.replace("</robot>",
                     '  <joint name="loop_back" type="fixed">\n'
                     '    <parent link="link_3"/>\n    <child link="link_1"/>\n  </joint>\n</robot>'),
     "kinematic loop: link 'link_1' is already the child of joint 'joint_a'",
     '<joint name="loop_back"')
case("unknown_link.urdf", replace_in("joint", "joint_d", '<child link="link_3"/>',
                                     '<child link="link_three"/>'),
     "joint 'joint_d': no link named 'link_three'", '<joint name="joint_d"')
case("inverted_limits_joint_b.urdf",
     replace_in("joint", "joint_b", 'lower="0" upper="2.35619449"', 'lower="2.35619449" upper="0"'),
     "joint 'joint_b': <limit> needs lower < upper", '<joint name="joint_b"')
case("zero_effort_joint_a.urdf", replace_in("joint", "joint_a", 'effort="900"', 'effort="0"'),
     "joint 'joint_a': <limit> effort must be > 0", '<joint name="joint_a"')
case("joint_d_limits_past_singularity.urdf",
     replace_in("joint", "joint_d", 'upper="-0.26179939"', 'upper="0.2"'),
     "joint 'joint_d': <limit> must lie inside (-π, 0)", '<joint name="joint_d"')
case("wrong_axis_joint_d.urdf", replace_in("joint", "joint_d", '<axis xyz="0 -1 0"/>',
                                           '<axis xyz="0 1 0"/>'),
     "joint 'joint_d': axis must be xyz=\"0 -1 0\"", '<joint name="joint_d"')
case("offset_joint_level.urdf",
     replace_in("joint", "joint_level", 'xyz="1.700 0 0"', 'xyz="1.700 0 0.05"'),
     "joint 'joint_level': origin z must be 0", '<joint name="joint_level"')
case("tilted_joint_b.urdf", replace_in("joint", "joint_b", 'rpy="0 0 0"', 'rpy="0.1 0 0"'),
     "joint 'joint_b': origin rpy must be 0 0 0", '<joint name="joint_b"')
case("missing_nozzle.urdf",
     SHIPPED.replace(element("link", "nozzle"), "").replace(element("joint", "joint_nozzle"), ""),
     "no link named 'nozzle'")
case("missing_track.urdf",
     SHIPPED.replace(element("link", "track_right"), "")
     .replace(element("joint", "track_right_joint"), ""),
     "no link named 'track_right'")
case("arm_not_on_chassis.urdf",
     SHIPPED.replace("</robot>",
                     '  <link name="pedestal">\n    <inertial><mass value="5"/>'
                     '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>\n'
                     '  </link>\n  <joint name="pedestal_joint" type="fixed">\n'
                     '    <parent link="chassis"/>\n    <child link="pedestal"/>\n  </joint>\n</robot>')
     .replace(element("joint", "joint_a"),
              element("joint", "joint_a").replace('<parent link="chassis"/>',
                                                  '<parent link="pedestal"/>')),
     "joint 'joint_a': the arm must stand on the root link 'chassis'", '<joint name="joint_a"')

# A Latin-1 byte (é) in a comment: bytes, not text; the line is the comment's.
LATIN1 = SHIPPED.replace('<link name="link_2">', '<!-- pi\u00e9ce -->\n  <link name="link_2">', 1)
case("not_utf8.urdf", LATIN1.encode("utf-8").replace("\u00e9".encode("utf-8"), b"\xe9"),
     "not UTF-8 text (byte 0xe9)", "<!-- pi")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("*.urdf"):
        old.unlink()
    manifest = ["# Generated by tests/bad_inputs/make_urdf_cases.py: one defect per file.", ""]
    for file, text, message, line in CASES:
        if isinstance(text, bytes):
            (OUT / file).write_bytes(text)
        else:
            (OUT / file).write_text(text)
        manifest.append("[[case]]")
        manifest.append(f'file = "{file}"')
        manifest.append("message = " + json.dumps(message, ensure_ascii=False))
        if line is not None:
            manifest.append(f"line = {line}")
        manifest.append("")
    (OUT / "cases.toml").write_text("\n".join(manifest))


if __name__ == "__main__":
    main()
