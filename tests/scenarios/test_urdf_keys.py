"""The scenario keys of a URDF arm: [arm] urdf, base_link, tip_link, wrist_link."""

from pathlib import Path

import pytest

from uvms.scenarios import load_scenario, load_scenario_with_overrides


def _write(folder: Path, arm_table: str) -> Path:
    path = folder / "s.toml"
    path.write_text(f'name = "u"\n[arm]\n{arm_table}\n')
    return path


def test_relative_urdf_is_taken_from_the_scenario_files_folder(tmp_path):
    (tmp_path / "arms").mkdir()
    path = _write(tmp_path, 'urdf = "arms/a.urdf"\nbase_link = "b"\ntip_link = "t"')
    s = load_scenario(path)
    assert Path(s.arm.urdf) == tmp_path.resolve() / "arms" / "a.urdf"
    assert (s.arm.base_link, s.arm.tip_link, s.arm.wrist_link) == ("b", "t", None)


def test_absolute_urdf_is_kept(tmp_path):
    target = tmp_path / "elsewhere" / "a.urdf"
    path = _write(tmp_path, f'urdf = "{target}"\nbase_link = "b"\ntip_link = "t"')
    assert Path(load_scenario(path).arm.urdf) == target


def test_urdf_set_on_the_command_line_is_relative_to_the_working_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    s = load_scenario_with_overrides(
        "line-contact", ["arm.urdf=my.urdf", "arm.base_link=b", "arm.tip_link=t"]
    )
    assert Path(s.arm.urdf) == tmp_path / "my.urdf"


def test_built_ins_use_the_closed_form_arm():
    assert load_scenario("line-contact").arm.urdf is None


@pytest.mark.parametrize(
    ("table", "named"),
    [
        ('urdf = "a.urdf"\ntip_link = "t"', "arm.base_link: required"),
        ('urdf = "a.urdf"\nbase_link = "b"', "arm.tip_link: required"),
        ('wrist_link = "w"', "arm.wrist_link: a link of arm.urdf"),
        ('urdf = ""', "arm.urdf: expected a path"),
        ('urdf = "a.urdf"\nbase_link = ""\ntip_link = "t"', "arm.base_link: expected a link"),
    ],
)
def test_bad_urdf_keys_are_named(tmp_path, table, named):
    with pytest.raises(ValueError, match=named):
        load_scenario(_write(tmp_path, table))
