"""A short real run shared by the replay tests: the line-contact case, 0.2 m in 2 s."""

import dataclasses

import pytest

from uvms import load_scenario, simulate


@pytest.fixture(scope="session")
def short_run():
    """line-contact shortened to 2 s: the tool moves 0.2 m along -y pressing 10 N on the plane."""
    s = load_scenario("line-contact")
    timing = dataclasses.replace(s.task.timing, t_start_s=0.2, t_end_s=1.8, ramp_s=0.4)
    task = dataclasses.replace(s.task, displacement_m=(0.0, -0.2, 0.0), timing=timing)
    result = simulate(dataclasses.replace(s, duration_s=2.0, task=task))
    assert result.complete, result.stop_reason
    return result
