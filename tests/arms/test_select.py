"""arm_of_scenario: the closed-form Zebra-Zero without [arm] urdf, else the URDF arm, with the
scenario keys named in every error."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from uvms.arms import UrdfArm, ZebraZero, zebra_zero_urdf_path
from uvms.arms.select import arm_of_scenario
from uvms.scenarios import load_scenario


def _scenario(folder: Path, arm_table: str, extra: str = "") -> Path:
    path = folder / "s.toml"
    path.write_text(f'name = "u"\n{extra}\n[arm]\n{arm_table}\n')
    return path


@pytest.fixture
def urdf_folder(tmp_path):
    (tmp_path / "arms").mkdir()
    shutil.copy(zebra_zero_urdf_path(), tmp_path / "arms" / "zz.urdf")
    return tmp_path


ZZ = 'urdf = "arms/zz.urdf"\nbase_link = "base_link"\ntip_link = "tool_link"\n'


def test_built_ins_get_the_closed_form_arm():
    assert isinstance(arm_of_scenario(load_scenario("line-contact")), ZebraZero)


def test_a_urdf_relative_to_the_scenario_file_gives_the_same_kinematics(urdf_folder):
    spec = load_scenario(_scenario(urdf_folder, ZZ + 'wrist_link = "wrist_link"'))
    arm = arm_of_scenario(spec, urdf_folder)
    assert isinstance(arm, UrdfArm) and arm.n == 6
    assert Path(arm.path) == urdf_folder.resolve() / "arms" / "zz.urdf"
    q = np.deg2rad([0.0, 45.0, -180.0, 180.0, -45.0, 90.0])
    closed = arm_of_scenario(load_scenario("line-contact"))
    np.testing.assert_allclose(arm.fk(q), closed.fk(q), atol=1e-12)


def test_a_relative_path_in_a_spec_built_in_python_uses_scenario_dir(urdf_folder):
    spec = load_scenario(_scenario(urdf_folder, ZZ + 'wrist_link = "wrist_link"'))
    arm_spec = type(spec.arm)(urdf="arms/zz.urdf", base_link="base_link", tip_link="tool_link",
                              wrist_link="wrist_link")  # fmt: skip
    assert arm_of_scenario(arm_spec, urdf_folder).n == 6
    with pytest.raises(ValueError, match="arm.urdf: no such URDF file"):
        arm_of_scenario(arm_spec, urdf_folder / "elsewhere")


@pytest.mark.parametrize(
    ("table", "named"),
    [
        ('urdf = "arms/none.urdf"\nbase_link = "b"\ntip_link = "t"', "arm.urdf: no such URDF"),
        (ZZ.replace('"base_link"', '"nope"') + 'wrist_link = "wrist_link"', "arm.base_link: no"),
        (ZZ.replace('"tool_link"', '"nope"') + 'wrist_link = "wrist_link"', "arm.tip_link: no"),
        (ZZ + 'wrist_link = "nope"', "arm.wrist_link: no link"),
        (ZZ, 'arm.law: "decoupled" .* no arm.wrist_link'),
        (ZZ + 'law = "coupled"\norientation = "rpy"\nqd_max_deg_s = [90, 90]', "arm.qd_max_"),
    ],
)
def test_errors_name_the_scenario_key(urdf_folder, table, named):
    spec = load_scenario(_scenario(urdf_folder, table))
    with pytest.raises(ValueError, match=named):
        arm_of_scenario(spec, urdf_folder)


def test_a_chain_that_is_not_a_serial_arm_file_is_named(urdf_folder):
    (urdf_folder / "arms" / "bad.urdf").write_text("<robot name='x'><link name='a'/>")
    spec = load_scenario(_scenario(urdf_folder, ZZ.replace("zz.urdf", "bad.urdf")))
    with pytest.raises(ValueError, match="arm.urdf: cannot read"):
        arm_of_scenario(spec, urdf_folder)


def test_the_initial_joints_must_fit_the_chain(urdf_folder):
    path = _scenario(urdf_folder, ZZ + 'wrist_link = "wrist_link"', "q0_deg = [0, 45, -180]")
    with pytest.raises(ValueError, match="q0_deg: expected 6 values"):
        arm_of_scenario(load_scenario(path), urdf_folder)
