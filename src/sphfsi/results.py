"""Headline results of a run, computed from its history and written into summary.json.

Each ``[[results]]`` entry of the case (:class:`sphfsi.case.schema.Result`) becomes
``results.NAME`` (a number or a list), with ``results.NAME_reference``, ``results.NAME_relative_error``
((value - reference) / |reference|, None where the reference is 0) and ``results.NAME_source`` when
the case gives a reference.
"""

from __future__ import annotations

import math

import numpy as np


def dominant_frequency(t: np.ndarray, y: np.ndarray, start: float = 0.0) -> float:
    """Frequency (Hz) of the oscillation of y(t) for t >= ``start``: the number of periods between the
    first and the last upward crossing of the mean, over the time between them (crossing times by
    linear interpolation). An offset of the mean shifts every upward crossing alike, so it does not
    bias the period. NaN with fewer than two crossings."""
    keep = t >= start
    t, y = t[keep], y[keep] - np.mean(y[keep])
    up = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    if len(up) < 2:
        return math.nan
    crossings = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    return (len(crossings) - 1) / (crossings[-1] - crossings[0])


def _relative_error(value, reference):
    if isinstance(value, list):
        return [_relative_error(v, r) for v, r in zip(value, reference)]
    return None if reference == 0 else (value - reference) / abs(reference)


def evaluate_results(specs, history: dict[str, np.ndarray], ramps: dict) -> dict:
    """``results`` of summary.json from the ``[[results]]`` specs, the history columns and the load
    ramps ({"SHELL.LOAD": Ramp})."""
    out: dict = {}
    t = history.get("time", np.zeros(0))
    for spec in specs:
        if spec.kind == "final":
            value = spec.scale * float(history[spec.column][-1])
        elif spec.kind == "at_times":
            value = [spec.scale * float(v) for v in np.interp(spec.times, t, history[spec.column])]
        elif spec.kind == "dominant_frequency":
            value = spec.scale * dominant_frequency(t, history[spec.column], spec.start)
        else:  # load_factor
            value = [spec.scale * ramps[spec.load](time) for time in spec.times]
        out[spec.name] = value
        if spec.reference is not None:
            reference = list(spec.reference) if isinstance(spec.reference, tuple) else spec.reference
            out[f"{spec.name}_reference"] = reference
            out[f"{spec.name}_relative_error"] = _relative_error(value, reference)
            if spec.source:
                out[f"{spec.name}_source"] = spec.source
    return out
