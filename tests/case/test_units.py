"""Quantities with units: conversion to SI, and the messages for wrong ones."""

import math

import pytest

from sphfsi.case.units import to_si
from sphfsi.errors import CaseError

LENGTH = "[length]"
TIME = "[time]"
SPEED = "[length]/[time]"
DENSITY = "[mass]/[length]^3"
PRESSURE = "[mass]/[length]/[time]^2"
ACCELERATION = "[length]/[time]^2"
NUMBER = "[]"


@pytest.mark.parametrize(
    "text, dimensionality, si",
    [
        ("1480 m/s", SPEED, 1480.0),
        ("2 mm", LENGTH, 2e-3),
        ("2mm", LENGTH, 2e-3),
        ("210 GPa", PRESSURE, 210e9),
        ("-1e5 Pa", PRESSURE, -1e5),
        ("1000 kg/m^3", DENSITY, 1000.0),
        ("1 g/cm^3", DENSITY, 1000.0),
        ("0.3 s", TIME, 0.3),
        ("1 ms", TIME, 1e-3),
        ("9.81 m/s^2", ACCELERATION, 9.81),
        ("36 km/h", SPEED, 10.0),
        ("5 %", NUMBER, 0.05),
    ],
)
def test_strings_with_units_convert_to_si(text, dimensionality, si):
    assert to_si(text, dimensionality, "k") == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("value", [3, 2.5, -1.0, "2.5", "1e-3"])
def test_plain_numbers_are_taken_as_si(value):
    assert to_si(value, LENGTH, "k") == float(value)
    assert isinstance(to_si(value, LENGTH, "k"), float)


def test_wrong_dimension_names_the_expected_kind_and_the_key():
    with pytest.raises(CaseError) as err:
        to_si("3 kg", SPEED, "fluid.sound_speed")
    assert err.value.key == "fluid.sound_speed"
    assert err.value.reason == "expected a speed such as '1480 m/s', got '3 kg'"
    assert str(err.value) == "fluid.sound_speed: expected a speed such as '1480 m/s', got '3 kg'"


@pytest.mark.parametrize(
    "dimensionality, kind",
    [
        (LENGTH, "length"),
        (TIME, "time"),
        (SPEED, "speed"),
        (DENSITY, "density"),
        (PRESSURE, "pressure"),
        (ACCELERATION, "acceleration"),
        (NUMBER, "dimensionless"),
    ],
)
def test_every_kind_is_named(dimensionality, kind):
    with pytest.raises(CaseError, match=f"expected an? {kind}"):
        to_si("1 A", dimensionality, "k")


@pytest.mark.parametrize("value", ["abc", "", "  ", "1 m)", "2 parsecs per fortnight per", "{x}"])
def test_unparsable_strings_are_rejected(value):
    with pytest.raises(CaseError, match=r"k: expected a length such as '2 mm'"):
        to_si(value, LENGTH, "k")


@pytest.mark.parametrize("value", [True, None, [1.0], {"a": 1}])
def test_other_types_are_rejected(value):
    with pytest.raises(CaseError, match="expected a time such as '0.3 s'"):
        to_si(value, TIME, "k")


@pytest.mark.parametrize("value", [math.inf, math.nan, "inf m", "1e400 m"])
def test_non_finite_values_are_rejected(value):
    with pytest.raises(CaseError, match="expected a finite length"):
        to_si(value, LENGTH, "k")
