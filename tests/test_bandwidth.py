"""The energy band that sets the longest communication step a ride may use."""

from __future__ import annotations

import numpy as np
import pytest

from orchestrator.inputs.bandwidth import energy_band, longest_step


def test_a_sine_has_its_own_frequency_as_band():
    t = np.arange(0.0, 100.0, 0.02)
    # The band lands on an FFT bin: 1 / 100 s apart.
    assert energy_band(t, 3.0 * np.sin(2 * np.pi * 0.3 * t)) == pytest.approx(0.3, abs=0.011)
    assert longest_step(0.3) == pytest.approx(1.0 / 3.0)


def test_the_band_is_where_95_percent_of_the_energy_lies():
    t = np.arange(0.0, 200.0, 0.01)
    slow, fast = np.sin(2 * np.pi * 0.2 * t), np.sin(2 * np.pi * 2.0 * t)
    # Energy shares 0.96 / 0.04: the slow sine alone holds 95 %.
    assert energy_band(t, np.sqrt(0.96) * slow + np.sqrt(0.04) * fast) == pytest.approx(0.2,
                                                                                       abs=0.01)
    # 0.90 / 0.10: it takes the fast one too.
    assert energy_band(t, np.sqrt(0.90) * slow + np.sqrt(0.10) * fast) == pytest.approx(2.0,
                                                                                       abs=0.01)


def test_a_ramp_or_a_constant_asks_for_no_step():
    t = np.linspace(0.0, 2.0, 200)
    assert energy_band(t, 45.0 * t) == 0.0  # the record's ends joined: nothing repeats
    assert energy_band(t, np.full_like(t, 7.0)) == 0.0
    assert longest_step(0.0) == np.inf
