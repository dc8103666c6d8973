"""Headline results from a history: the frequency estimator and the summary entries."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.case.schema import Result
from sphfsi.results import dominant_frequency, evaluate_results
from sphfsi.shell.loads import Ramp


@settings(max_examples=30, deadline=None)
@given(
    frequency=st.floats(5.0, 200.0),
    phase=st.floats(0.0, 2 * np.pi),
    offset=st.floats(-10.0, 10.0),
)
def test_frequency_of_a_sampled_cosine(frequency, phase, offset):
    """A cosine with an offset, 50 samples per period over 10 periods: the period from the upward
    crossings is exact up to the linear interpolation of the crossing times (1e-3 relative)."""
    t = np.linspace(0.0, 10.0 / frequency, 501)
    y = offset + np.cos(2 * np.pi * frequency * t + phase)
    assert abs(dominant_frequency(t, y) / frequency - 1.0) < 1e-3


def test_a_small_second_mode_does_not_shift_the_frequency():
    """The plate-vibration signal: first mode plus a 1/75 share of a mode five times as fast."""
    f = 49.17
    t = np.linspace(0.0, 0.2, 2001)
    y = 1.0 - np.cos(2 * np.pi * f * t) + (1.0 - np.cos(2 * np.pi * 5 * f * t)) / 75
    assert abs(dominant_frequency(t, y) / f - 1.0) < 2e-3


def test_no_oscillation_gives_nan():
    t = np.linspace(0.0, 1.0, 11)
    assert np.isnan(dominant_frequency(t, t))


def test_summary_entries():
    history = {"time": np.array([0.0, 1.0, 2.0]), "tip_x": np.array([0.0, -1.0, -3.0])}
    specs = [
        Result(name="tip_u", kind="at_times", column="tip_x", times=(0.5, 2.0), scale=-1.0, reference=(0.5, 0.0),
               source="table"),
        Result(name="last", kind="final", column="tip_x", reference=-2.0),
        Result(name="fraction", kind="load_factor", load="strip.moment", times=(0.0, 1.0, 3.0)),
    ]
    ramps = {"strip.moment": Ramp((0.0, 2.0), (0.0, 1.0))}
    out = evaluate_results(specs, history, ramps)
    assert out["tip_u"] == [0.5, 3.0]
    assert out["tip_u_reference"] == [0.5, 0.0]
    assert out["tip_u_relative_error"] == [0.0, None]
    assert out["tip_u_source"] == "table"
    assert out["last"] == -3.0 and out["last_relative_error"] == -0.5
    assert out["fraction"] == [0.0, 0.5, 1.0]
    assert "fraction_reference" not in out
