"""The spotter's model file: a versioned ``.npz`` archive (:mod:`glove.io.archive`).

Members: ``header`` (UTF-8 JSON as uint8: ``format`` = ``glove-teleop-spotter``, ``version`` = 1,
``config``, ``gesture_classes``, ``nongesture_classes``, ``meta``), ``scaler_offset``,
``scaler_gain``, ``net1_W1``/``_b1``/``_W2``/``_b2`` and, with net 2, ``net2_*``. Float64
throughout, so a load gives bit-identical outputs and decisions. Written uncompressed and
atomically.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from glove.io.archive import ArchiveSpec, read_archive, write_archive
from glove.layout import N_SENSORS
from glove.validation import check_text, require_dict, require_list
from spotting.config import SpotterConfig
from spotting.errors import ModelFileError, SpottingError
from spotting.features import Scaler
from spotting.mlp import MLP

if TYPE_CHECKING:
    from spotting.spotter import Spotter

MODEL_FORMAT = "glove-teleop-spotter"
MODEL_VERSION = 1

_WEIGHTS = ("W1", "b1", "W2", "b2")

# n_lag is in samples of the 15 ms glove period: 1000 is 15 s, far beyond any gesture (the paper
# uses 1 and 3); a larger value is a damaged file, and 1e9 would allocate a 1e9-row ring buffer.
MAX_N_LAG = 1000

# Bounds of what training can produce. ``Scaler.fit`` floors the standard deviation at 1e-6, so a
# gain is at most 1e6; an offset is a mean of angles [deg]. Weights and biases: the largest of 445
# trained models (paper backprop, iRprop+, enrollment; December 2026) was 19.6; 1e4 is 500 times
# that and still far from overflow (a finite 1e308 weight passes ``isfinite`` but overflows the
# first matrix product to inf and NaN).
MAX_SCALER_GAIN = 1e6
MAX_SCALER_OFFSET = 1e6
MAX_WEIGHT = 1e4

MODEL_SPEC = ArchiveSpec(
    name=MODEL_FORMAT,
    version=MODEL_VERSION,
    noun="model",
    required=("scaler_offset", "scaler_gain", *(f"net1_{w}" for w in _WEIGHTS)),
    optional=tuple(f"net2_{w}" for w in _WEIGHTS),
    compressed=False,
    max_bytes=2**26,  # 64 MiB: a 44-1000-1000 net is 0.4 MB
)


def model_header(spotter: Spotter) -> dict:
    """The JSON header of ``spotter``'s model file."""
    return {
        "format": MODEL_FORMAT,
        "version": MODEL_VERSION,
        "config": spotter.config.to_dict(),
        "gesture_classes": list(spotter.gesture_classes),
        "nongesture_classes": list(spotter.nongesture_classes),
        "meta": spotter.meta,
    }


def save_spotter(spotter: Spotter, path: str | os.PathLike) -> Path:
    """Write ``spotter`` atomically (``.npz`` appended when missing); returns the path written."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    arrays = {
        "scaler_offset": np.array(spotter.scaler.offset),
        "scaler_gain": np.array(spotter.scaler.gain),
        **spotter.net1.to_arrays("net1"),
    }
    if spotter.net2 is not None:
        arrays.update(spotter.net2.to_arrays("net2"))
    _check_arrays(str(path), arrays)  # what load_spotter would refuse is never written
    return write_archive(path, MODEL_SPEC, arrays, ModelFileError, header=model_header(spotter))


def load_spotter(path: str | os.PathLike, cls: type[Spotter]) -> Spotter:
    """Read a model file into a ``cls``; problems raise :class:`ModelFileError` naming the file."""
    archive = read_archive(path, MODEL_SPEC, ModelFileError)
    where, header, arrays = archive.where, archive.header, archive.arrays
    names = {}
    for field in ("gesture_classes", "nongesture_classes"):
        names[field] = require_list(
            header,
            field,
            f"{where}: header",
            ModelFileError,
            non_empty=field == "gesture_classes",
            item=lambda c: isinstance(c, str) and c != "",
            item_kind="class names (non-empty strings)",
        )
        for i, c in enumerate(names[field]):
            check_text(c, f"{field}[{i}]", f"{where}: header", ModelFileError, control_ok=True)
    ng = names["nongesture_classes"]
    if ng:
        archive.require(*(f"net2_{w}" for w in _WEIGHTS))
    elif any(k.startswith("net2_") for k in arrays):
        archive.fail(
            "holds net 2 but header nongesture_classes is empty, expected the non-gesture "
            "classes net 2 recognises (a damaged header would silently drop net 2)"
        )
    meta = require_dict(header, "meta", f"{where}: header", ModelFileError, default={})
    _check_arrays(where, arrays)
    try:
        config_d: Any = header.get("config")  # from_dict refuses anything but an object
        config = SpotterConfig.from_dict(config_d, where=f"{where}: header config", complete=True)
        scaler = Scaler(offset=arrays["scaler_offset"], gain=arrays["scaler_gain"])
        net1 = MLP.from_arrays(arrays, "net1", where=where)
        net2 = MLP.from_arrays(arrays, "net2", where=where) if ng else None
        if not 0 <= config.n_lag <= MAX_N_LAG:
            raise SpottingError(
                f"header config n_lag is {config.n_lag}, expected 0 to {MAX_N_LAG} samples"
            )
        if scaler.n_features != 2 * N_SENSORS:
            raise SpottingError(
                f"scaler maps {scaler.n_features} features, expected {2 * N_SENSORS}"
            )
        return cls(
            net1,
            names["gesture_classes"],
            scaler,
            config,
            net2,
            ng,
            meta=meta,
        )
    except (SpottingError, TypeError, ValueError) as exc:
        msg = str(exc)
        raise ModelFileError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def _check_arrays(where: str, arrays: dict[str, np.ndarray]) -> None:
    """Every member a real, finite number; scaler gains nonzero (a zero gain silences a feature).

    A single ``inf`` in a weight turns some gestures into others (a G2 into ``RX+``); a NaN in net 2
    makes every comparison false, which silently disables the non-gesture veto.
    """
    for name, a in arrays.items():
        if a.dtype.kind not in "fiu":
            raise ModelFileError(f"{where}: {name} has dtype {a.dtype}, expected float64 numbers")
        bad = ~np.isfinite(a)
        if np.any(bad):
            i = tuple(int(v) for v in np.argwhere(bad)[0])
            raise ModelFileError(
                f"{where}: {name}{list(i)} is {float(a[i])!r}, expected a finite number"
            )
    for name, a in arrays.items():
        bound = (
            MAX_SCALER_GAIN
            if name == "scaler_gain"
            else MAX_SCALER_OFFSET
            if name == "scaler_offset"
            else MAX_WEIGHT
        )
        big = np.abs(a) > bound
        if np.any(big):
            i = tuple(int(v) for v in np.argwhere(big)[0])
            raise ModelFileError(
                f"{where}: {name}{list(i)} is {float(a[i])!r}, expected at most {bound:g} in "
                f"magnitude (more than training can produce)"
            )
    gain = arrays["scaler_gain"]
    if np.any(gain == 0):
        k = int(np.flatnonzero(gain.reshape(-1) == 0)[0])
        raise ModelFileError(f"{where}: scaler_gain[{k}] is 0, expected a nonzero gain")
