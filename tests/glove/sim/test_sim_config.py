"""SimConfig: validation with messages naming the field, JSON round trip, fitted defaults."""

import dataclasses
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glove.errors import GloveValueError
from glove.layout import N_SENSORS
from glove.sim.config import SimConfig


def test_config_validates_and_round_trips():
    c = SimConfig(noise_std_deg=0.3, tremor_hz=(9.0, 10.0))
    assert SimConfig.from_dict(json.loads(json.dumps(c.to_dict()))) == c
    with pytest.raises(
        GloveValueError,
        match=r"unknown SimConfig field\(s\) \['noise'\]; "
        r"valid fields: sensor_gain, user_offset_std_deg",
    ):
        SimConfig.from_dict({"noise": 1})
    with pytest.raises(
        GloveValueError, match="SimConfig.noise_std_deg: expected a finite number >= 0, got -1"
    ):
        SimConfig(noise_std_deg=-1)
    with pytest.raises(
        GloveValueError, match=r"tremor_hz: expected \(lo, hi\) with 0 < lo <= hi < 33.3333 Hz"
    ):
        SimConfig(tremor_hz=(8.0, 40.0))
    with pytest.raises(GloveValueError, match="style_std_deg: expected 22 finite values >= 0"):
        SimConfig(style_std_deg=(1.0,) * 21)
    with pytest.raises(
        GloveValueError, match="period_s: expected a positive number of seconds, got 0"
    ):
        SimConfig(period_s=0)
    assert len(SimConfig().style_std_deg) == N_SENSORS


_JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-10, 10)
    | st.floats(allow_nan=True)
    | st.text(max_size=3),
    lambda inner: (
        st.lists(inner, max_size=23) | st.dictionaries(st.text(max_size=3), inner, max_size=2)
    ),
    max_leaves=25,
)


@settings(max_examples=200, deadline=None)
@given(
    st.dictionaries(
        st.sampled_from([f.name for f in dataclasses.fields(SimConfig)]), _JSON, max_size=3
    )
)
def test_config_from_any_json_object_is_a_config_or_a_glove_value_error(d):
    try:
        c = SimConfig.from_dict(d)
    except GloveValueError:
        return
    assert SimConfig.from_dict(c.to_dict()) == c


def test_a_common_finger_lag_is_added_to_every_users_own_random_lag():
    import numpy as np

    from glove.sim.simulated import make_users

    bias = (0.2, 0.2, 0.0, 0.0, 0.0, 0.0)
    plain = make_users(3, np.random.default_rng(5), SimConfig())
    biased = make_users(3, np.random.default_rng(5), SimConfig(finger_lag_bias=bias))
    for a, b in zip(plain, biased, strict=True):
        assert np.array_equal(b.finger_lag, a.finger_lag + np.array(bias))


@pytest.mark.parametrize("bad", [(0.1,) * 5, (0.0, 0.0, 0.0, 0.0, 0.0, float("nan")), "thumb"])
def test_a_finger_lag_bias_must_be_one_finite_number_per_finger_group(bad):
    with pytest.raises(
        GloveValueError,
        match=r"SimConfig.finger_lag_bias: expected 6 finite numbers \(one per finger group\)",
    ):
        SimConfig(finger_lag_bias=bad)
