"""The demo's closed loop end to end: a known false command is counted and corrected, and the
oracle is a lower bound of the operator's task time."""

from __future__ import annotations

import dataclasses

import pytest

from teleop.operator.demo import demo_user, run_demo, train_demo_spotter
from teleop.operator.tasks import task_by_name


class _SavePoseAfterGrip:
    """The demo's spotter, but right after its first report of G10 (the grip) ends it reports G8
    (SAVE_POSE) for 15 samples: one false motion command at a known place."""

    def __init__(self, inner, samples: int = 15) -> None:
        self.inner = inner
        self.gesture_classes = inner.gesture_classes
        self.nongesture_classes = inner.nongesture_classes
        self.config = inner.config
        self.samples = samples

    def reset(self) -> None:
        self.inner.reset()
        self._seen_grip = False
        self._left = -1
        self._last = None

    def push(self, sample):
        spot = self.inner.push(sample)
        if spot.gesture == "G10":
            self._seen_grip = True
        elif self._seen_grip and self._left < 0:
            self._left = self.samples
        if self._left > 0:
            self._left -= 1
            spot = dataclasses.replace(spot, gesture="G8", fresh=self._last != "G8")
        self._last = spot.gesture
        return spot


@pytest.fixture(scope="module")
def spotter_u2s10(tmp_path_factory):
    cache = tmp_path_factory.mktemp("demo") / "spotter.npz"
    return train_demo_spotter(demo_user(2), 10, cache=cache)[0]


@pytest.mark.slow
def test_a_false_save_pose_after_the_grip_is_counted_corrected_and_the_box_still_placed(
    spotter_u2s10,
):
    # user 2, seed 10 once met this by chance (an insertion right after the grip: the operator
    # retried the grip goal, found the box attached and forgot where it sat on the cup); now it is
    # injected, so the operator's recovery is tested whatever the spotter does
    r = run_demo(
        task_by_name("pick-place"), demo_user(2), _SavePoseAfterGrip(spotter_u2s10), seed=10
    )
    d = r.to_dict()
    assert r.task_success and d["placement_error_m"] < 0.02
    injected = [f for f in d["false_command_list"] if f["command"] == "SAVE_POSE"]
    assert len(injected) == 1 and injected[0]["motion"]
    assert d["false_motion_commands"] >= 1 and d["false_commands_per_hour"] > 0
    assert any("SAVE_POSE was not asked for" in e["text"] for e in d["events"])
    assert r.corrections >= 1


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_oracle_is_below_the_operators_task_time(seed, tmp_path):
    user = demo_user(1)
    spotter = train_demo_spotter(user, seed, cache=tmp_path / "s.npz")[0]
    r = run_demo(task_by_name("pick-place"), user, spotter, seed=seed)
    d = r.to_dict()
    assert r.task_success
    assert 0 < d["oracle_time_s"] < d["task_time_s"] <= r.sim_s
    assert 0 < d["efficiency"] < 1
