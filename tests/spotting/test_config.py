"""Tests of spotting/config.py: the enums of SpotterConfig and its JSON round trip."""

from __future__ import annotations

import dataclasses
import json

import pytest

from spotting.config import (
    NONGESTURE_MODES,
    BackpropMode,
    NonGestures,
    SpotterConfig,
    Trainer,
)
from spotting.errors import SpottingError


@pytest.mark.parametrize(
    "word, flag",
    [
        ("none", NonGestures.NONE),
        ("manual", NonGestures.MANUAL),
        ("mined", NonGestures.MINED),
        ("random", NonGestures.RANDOM),
        ("mined+random", NonGestures.MINED | NonGestures.RANDOM),
    ],
)
def test_every_nongesture_word_parses_and_is_written_back_the_same(word, flag):
    assert NonGestures.parse(word) is flag
    assert flag.word == word and str(flag) == word
    assert SpotterConfig(nongestures=word).nongestures is flag


def test_the_cli_words_are_exactly_the_documented_modes():
    assert NONGESTURE_MODES == ("none", "manual", "mined", "random", "mined+random")
    assert {NonGestures.parse(w).word for w in NONGESTURE_MODES} == set(NONGESTURE_MODES)


def test_sources_combine_in_any_order_and_are_written_in_definition_order():
    assert NonGestures.parse("random+mined").word == "mined+random"
    assert (NonGestures.MANUAL | NonGestures.RANDOM).word == "manual+random"


@pytest.mark.parametrize("word", ["", "Random", "mined+", "none+random", "all", "mined,random"])
def test_unknown_nongesture_words_are_refused_naming_the_field(word):
    with pytest.raises(SpottingError, match="SpotterConfig.nongestures: unknown non-gesture mode"):
        SpotterConfig(nongestures=word)


def test_trainer_accepts_its_word_and_refuses_others():
    assert SpotterConfig(trainer="fast").trainer is Trainer.FAST
    assert SpotterConfig().trainer == "backprop"  # a StrEnum: equal to the word
    with pytest.raises(SpottingError, match="trainer must be one of backprop, fast, got 'adam'"):
        SpotterConfig(trainer="adam")


def test_presets_use_the_enums():
    assert SpotterConfig.paper().trainer is Trainer.BACKPROP
    assert SpotterConfig.paper().nongestures is NonGestures.NONE
    ours = SpotterConfig.ours()
    assert ours.trainer is Trainer.FAST
    assert ours.nongestures == NonGestures.MINED | NonGestures.RANDOM


def test_json_round_trip_writes_the_words_and_reads_them_back():
    cfg = SpotterConfig.ours(n_lag=2, seed=7)
    d = cfg.to_dict()
    assert d["trainer"] == "fast" and type(d["trainer"]) is str
    assert d["nongestures"] == "mined+random" and type(d["nongestures"]) is str
    back = SpotterConfig.from_dict(json.loads(json.dumps(d)))
    assert back == cfg


def test_a_config_written_with_words_before_the_enums_still_loads():
    old = {
        **SpotterConfig().to_dict(),
        "trainer": "backprop",
        "nongestures": "manual",
        "n_lag": 1,
    }
    cfg = SpotterConfig.from_dict(old)
    assert cfg.trainer is Trainer.BACKPROP and cfg.nongestures is NonGestures.MANUAL
    assert cfg.replace(nongestures="random").nongestures is NonGestures.RANDOM


def test_backprop_mode_round_trips_as_its_word_and_old_configs_load_as_batch():
    cfg = SpotterConfig.paper(backprop_mode="online")
    assert cfg.backprop_mode is BackpropMode.ONLINE
    d = json.loads(json.dumps(cfg.to_dict()))
    assert d["backprop_mode"] == "online" and type(d["backprop_mode"]) is str
    assert SpotterConfig.from_dict(d) == cfg
    old = SpotterConfig().to_dict()  # at their defaults the added fields are not written ...
    assert not {"backprop_mode", "stillness_window", "stillness_deg_s", "stillness_scale"} & set(
        old
    )
    back = SpotterConfig.from_dict(old)  # ... and a header without them loads as before
    assert back.backprop_mode is BackpropMode.BATCH and back.stillness_window == 0
    with pytest.raises(SpottingError, match=r"SpotterConfig.backprop_mode must be one of batch"):
        SpotterConfig(backprop_mode="sgd")


def test_make_trainer_passes_the_backprop_mode():
    from spotting.training.steps import make_trainer

    assert make_trainer(SpotterConfig.paper(backprop_mode="online")).mode is BackpropMode.ONLINE
    assert make_trainer(SpotterConfig.paper(backprop_mode="batch")).mode is BackpropMode.BATCH


def test_the_added_fields_defaults_are_the_dataclass_defaults():
    from spotting.config import ADDED_FIELDS

    d = dataclasses.asdict(SpotterConfig())
    assert {k: d[k] for k in ADDED_FIELDS} == ADDED_FIELDS
