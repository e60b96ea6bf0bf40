"""The glove's sensor model: physiological tremor, abduction/flexion cross-coupling, slow drift,
white noise and quantisation on the raw-byte path (true angles → the user's reading → 8-bit bytes →
degrees through the calibration the driver applies). Every function works on whole sessions at once.
"""

from __future__ import annotations

import numpy as np

from glove.calibration import Calibration
from glove.layout import N_SENSORS, channel_index
from glove.sim.config import SimConfig
from glove.sim.synthetic_user import SyntheticUser

COUPLED_ABDUCTION: tuple[tuple[int, tuple[int, int]], ...] = (
    (channel_index("thumb_abd"), (channel_index("thumb_mcp"), channel_index("index_mcp"))),
    (channel_index("middle_index_abd"), (channel_index("index_mcp"), channel_index("middle_mcp"))),
    (channel_index("ring_middle_abd"), (channel_index("middle_mcp"), channel_index("ring_mcp"))),
    (channel_index("little_ring_abd"), (channel_index("ring_mcp"), channel_index("little_mcp"))),
)
"""Each abduction sensor and the two knuckle-flexion channels on either side of it."""

DRIFT_KNOT_S = 1.0
"""Drift is drawn on a 1 s grid and interpolated: it varies over tens of seconds."""


def tremor_deg(
    t_s: np.ndarray, user: SyntheticUser, config: SimConfig, rng: np.random.Generator
) -> np.ndarray:
    """(N, 22) physiological tremor: a sinusoid per channel at the user's 8–12 Hz frequency whose
    phase random-walks (a narrow-band oscillation), amplitude ``user.tremor_amp_deg``."""
    n = t_s.shape[0]
    phase0 = rng.uniform(0.0, 2 * np.pi, N_SENSORS)
    walk = np.cumsum(config.tremor_phase_walk * rng.standard_normal((n, N_SENSORS)), axis=0)
    return user.tremor_amp_deg * np.sin(2 * np.pi * user.tremor_hz * t_s[:, None] + phase0 + walk)


def cross_couple(angles_deg: np.ndarray, gain: float) -> np.ndarray:
    """Abduction readings pick up ``gain`` × the mean flexion of their two neighbouring knuckles."""
    out = np.array(angles_deg, dtype=np.float64, copy=True)
    if gain:
        for abd, (a, b) in COUPLED_ABDUCTION:
            out[..., abd] += gain * 0.5 * (angles_deg[..., a] + angles_deg[..., b])
    return out


def drift_deg(t_s: np.ndarray, config: SimConfig, rng: np.random.Generator) -> np.ndarray:
    """(N, 22) slow sensor drift: an Ornstein–Uhlenbeck process of stationary std ``drift_std_deg``
    and correlation time ``drift_tau_s``, drawn on a 1 s grid and linearly interpolated."""
    n_knots = int(np.ceil((t_s[-1] if t_s.size else 0.0) / DRIFT_KNOT_S)) + 2
    a = np.exp(-DRIFT_KNOT_S / config.drift_tau_s)
    w = rng.standard_normal((n_knots, N_SENSORS))
    knots = np.empty((n_knots, N_SENSORS))
    knots[0] = config.drift_std_deg * w[0]
    step = config.drift_std_deg * np.sqrt(1.0 - a * a)
    for k in range(1, n_knots):  # n_knots ~ session seconds: a short loop over 22-vectors
        knots[k] = a * knots[k - 1] + step * w[k]
    grid = np.arange(n_knots) * DRIFT_KNOT_S
    return np.stack([np.interp(t_s, grid, knots[:, c]) for c in range(N_SENSORS)], axis=1)


def sense(
    true_deg: np.ndarray,
    t_s: np.ndarray,
    user: SyntheticUser,
    config: SimConfig,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, Calibration]:
    """What the glove reports for a hand moving through ``true_deg`` (N, 22) at times ``t_s`` (N,).

    Returns:
        (raw bytes (N, 22) uint8, angles (N, 22) [deg] through the applied calibration, that
        calibration).
    """
    moving = true_deg + tremor_deg(t_s, user, config, rng)
    coupled = cross_couple(moving, config.cross_coupling_gain)
    reading = user.reading_deg(coupled) + drift_deg(t_s, config, rng)
    reading += config.noise_std_deg * rng.standard_normal(reading.shape)
    raw = Calibration.default().to_raw(reading)
    cal = user.applied_calibration
    return raw, cal.to_degrees(raw), cal
