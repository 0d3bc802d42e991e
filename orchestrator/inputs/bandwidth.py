"""How fast the signals a ride must follow change, and the longest step that resolves them.

The host holds each input piecewise linear between communication steps; with 10 steps per
period of the fastest content a sine loses at most 1 - cos(pi / 10) = 4.9 % of its amplitude,
with fewer the ride itself changes (at the Nyquist step 1/(2 f) a sine is sampled at its
zeros). The fastest content is the sine steering's frequency, or for a road or a recorded
drive the frequency below which 95 % of the energy of what drives the ride lies.
"""

from __future__ import annotations

import numpy as np

#: Fewest communication steps per period of the fastest content a ride must follow.
STEPS_PER_PERIOD = 10
#: Share of a signal's energy (mean removed) below its band frequency.
ENERGY_SHARE = 0.95
#: Sampling interval (s) at which a signal is resampled to find its band.
_DT = 0.01


def energy_band(time: np.ndarray, values: np.ndarray, share: float = ENERGY_SHARE) -> float:
    """Hz below which ``share`` of the energy of ``values`` lies (the line between its ends
    and the mean removed), the signal taken linear between its samples at ``time`` (s); 0 for
    a constant, a straight line or a too short one."""
    ok = np.isfinite(time) & np.isfinite(values)
    t, y = np.asarray(time, dtype=float)[ok], np.asarray(values, dtype=float)[ok]
    if t.size < 2:
        return 0.0
    grid = np.arange(t[0], t[-1], _DT)
    if grid.size < 4:
        return 0.0
    sampled = np.interp(grid, t, y)
    # The FFT repeats the record: the line from its first to its last value is taken off, or
    # the jump between the two would count as content at every frequency (a ramp, a road
    # that ends in another curve than it starts).
    scale = float(np.max(np.abs(sampled)))
    sampled -= np.linspace(sampled[0], sampled[-1], sampled.size)
    sampled -= sampled.mean()
    if not np.max(np.abs(sampled)) > 1e-9 * scale:  # rounding of a line is no content
        return 0.0
    power = np.abs(np.fft.rfft(sampled)) ** 2
    freqs = np.fft.rfftfreq(grid.size, _DT)
    return float(freqs[np.searchsorted(np.cumsum(power) / power.sum(), share)])


def longest_step(band_hz: float) -> float:
    """The longest communication step (s) that resolves content up to ``band_hz``."""
    return 1.0 / (STEPS_PER_PERIOD * band_hz) if band_hz > 0 else np.inf
