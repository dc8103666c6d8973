"""Field types of the case file: physical quantities converted to SI, strict integers and booleans.

A quantity is a number (taken as SI) or a string with units (``"2 mm"``), converted by
:func:`sphfsi.case.units.to_si` before pydantic checks its bounds; a failed conversion becomes a
validation error at the field's key path.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field
from pydantic_core import PydanticCustomError

from sphfsi.case.units import to_si
from sphfsi.errors import CaseError

AXES = "xyz"


def invalid(reason: str) -> PydanticCustomError:
    # The reason goes through the context, not the template, so braces in user input are kept as is.
    return PydanticCustomError("case", "{reason}", {"reason": reason})


def quantity(dimensionality: str) -> BeforeValidator:
    def convert(value):
        try:
            return to_si(value, dimensionality, "")
        except CaseError as err:
            raise invalid(err.reason) from None

    return BeforeValidator(convert)


Length = Annotated[float, quantity("[length]")]
PositiveLength = Annotated[float, quantity("[length]"), Field(gt=0)]
PositiveTime = Annotated[float, quantity("[time]"), Field(gt=0)]
NonNegativeTime = Annotated[float, quantity("[time]"), Field(ge=0)]
Speed = Annotated[float, quantity("[length]/[time]")]
PositiveSpeed = Annotated[float, quantity("[length]/[time]"), Field(gt=0)]
PositiveDensity = Annotated[float, quantity("[mass]/[length]^3"), Field(gt=0)]
Pressure = Annotated[float, quantity("[mass]/[length]/[time]^2")]
Acceleration = Annotated[float, quantity("[length]/[time]^2")]
NonNegativeNumber = Annotated[float, quantity("[]"), Field(ge=0)]
Number = Annotated[float, quantity("[]")]
Force = Annotated[float, quantity("[mass]*[length]/[time]^2")]
Moment = Annotated[float, quantity("[mass]*[length]^2/[time]^2")]
NonNegativeRate = Annotated[float, quantity("1/[time]"), Field(ge=0)]
Instant = Annotated[float, quantity("[time]")]

LengthVector = tuple[Length, ...]
SpeedVector = tuple[Speed, ...]
AccelerationVector = tuple[Acceleration, ...]
ForceVector = tuple[Force, ...]
MomentVector = tuple[Moment, ...]
PressureVector = tuple[Pressure, ...]
NumberVector = tuple[Number, ...]

# TOML has real integers and booleans; strictness keeps 2.0 or "yes" from passing as one.
PositiveInt = Annotated[int, Field(strict=True, gt=0)]
NonNegativeInt = Annotated[int, Field(strict=True, ge=0)]
StrictBool = Annotated[bool, Field(strict=True)]
Axis = Literal["x", "y", "z"]
Name = Annotated[str, Field(strict=True, min_length=1)]


class Section(BaseModel):
    """A table of the case file: unknown keys are rejected."""

    model_config = ConfigDict(extra="forbid")
