"""Loading case files: built-in cases, paths, overrides, errors, and the resolved TOML round trip."""

import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.case.loader import list_builtin_cases, load_case, parse_override, resolved_case_toml
from sphfsi.errors import CaseError

BUILTIN = [
    "cantilever-roll-up", "dam-break-2d", "dam-break-3d", "dam-break-elastic-obstacle", "dam-break-lobovsky",
        "dam-break-lobovsky-3d", "elastic-gate",
    "hydrodynamic-ram", "hydrostatic-2d", "notched-plate-tension", "plate-perforation", "plate-vibration",
    "pressurised-tank", "ring-expansion", "scordelis-lo-roof", "sphere-on-plate", "tank-impact", "water-on-plate",
]
VARIANTS = {"hydrodynamic-ram": "full", "tank-impact": "filled"}  # the built-ins with variants, and the one each runs by default

MINIMAL = """
[case]
dimension = 2

[time]
end = "0.1 s"

[discretisation]
dx = "1 cm"

[[fluid.blocks]]
min = [0, 0]
max = [0.1, 0.1]

[output]
frames = 2
"""


def test_builtin_cases_are_listed_by_name_with_a_description():
    cases = list_builtin_cases()
    assert [name for name, _ in cases] == BUILTIN
    assert all(description for _, description in cases)


@pytest.mark.parametrize("name", BUILTIN)
def test_builtin_cases_load(name):
    case = load_case(name)
    assert case.name == (f"{name}-{VARIANTS[name]}" if name in VARIANTS else name)
    assert case.case.variant == VARIANTS.get(name)
    assert case.output.frames > 0
    assert case.probes


def test_builtin_values():
    dam = load_case("dam-break-2d")
    assert dam.discretisation.dx == pytest.approx(0.146 / 60, rel=1e-15)
    assert dam.fluid.sound_speed == 24.0
    assert dam.time.end == 0.26
    assert dam.probes[0].height_max == pytest.approx(0.005)
    hydro = load_case("hydrostatic-2d")
    assert hydro.fluid.sound_speed == 1480.0
    assert [p.point[1] for p in hydro.probes if p.kind == "pressure"] == [0.375, 0.25, 0.125]
    dam3 = load_case("dam-break-3d")
    assert dam3.dim == 3 and dam3.walls[1].min == (2.3955, 0.295, 0.0)
    roof = load_case("scordelis-lo-roof").shells[0]
    assert roof.geometry.angle == pytest.approx(np.deg2rad(80.0), rel=1e-15)
    assert roof.loads[0].value == (0.0, -0.9, 0.0)
    roll = load_case("cantilever-roll-up").shells[0]
    assert roll.loads[0].ramp[-1] == (98.4, 1.0) and roll.damping == 1.544


def test_a_path_loads_and_the_name_defaults_to_its_stem(tmp_path):
    path = tmp_path / "my-case.toml"
    path.write_text(MINIMAL)
    assert load_case(path).name == "my-case"
    assert load_case(str(path)).name == "my-case"
    path.write_text(MINIMAL.replace("dimension = 2", 'dimension = 2\nname = "other"'))
    assert load_case(path).name == "other"


@pytest.mark.parametrize("source", ["no-such-case", "../cases/dam-break-2d", "/nonexistent/x.toml", "dam-break-2d.toml"])
def test_missing_cases(source):
    with pytest.raises(CaseError) as err:
        load_case(source)
    assert err.value.key == "CASE"
    assert err.value.reason == f"no case file or built-in case named '{source}' (see `sphfsi cases`)"


def test_invalid_toml_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[time\nend = 1\n")
    with pytest.raises(CaseError) as err:
        load_case(path)
    assert err.value.key == "CASE"
    assert err.value.reason.startswith(f"{path}: invalid TOML: ")
    assert "\n" not in err.value.reason


def test_overrides():
    case = load_case(
        "dam-break-2d",
        ["time.end=0.2", 'discretisation.dx="2 mm"', "fluid.blocks.0.velocity=[1, 0]", "case.description=quick look",
         "walls.0.slip=free-slip", "fluid.alpha = 0.1", "output.frames=0"],
    )
    assert case.time.end == 0.2
    assert case.discretisation.dx == pytest.approx(2e-3)
    assert case.fluid.blocks[0].velocity == (1.0, 0.0)
    assert case.case.description == "quick look"
    assert case.walls[0].slip == "free-slip"
    assert case.fluid.alpha == 0.1
    assert case.output.frames == 0


def test_override_values_fall_back_to_plain_strings():
    assert load_case("dam-break-2d", ["discretisation.dx=2mm"]).discretisation.dx == pytest.approx(2e-3)
    assert parse_override("a.b=2mm") == (["a", "b"], "2mm")
    assert parse_override("a=[1, 2]") == (["a"], [1, 2])
    assert parse_override('a="x = 1"') == (["a"], "x = 1")
    assert parse_override("a=true") == (["a"], True)


def test_overrides_can_add_sections():
    case = load_case("hydrostatic-2d", ["domain.min=[-1, -1]", "domain.max=[2, 2]"])
    assert case.domain.min == (-1.0, -1.0)


@pytest.mark.parametrize(
    "item, reason",
    [
        ("time.end", "expected KEY=VALUE"),
        ("=3", "expected KEY=VALUE"),
        ("time..end=3", "expected KEY=VALUE"),
        ("fluid.blocks.3.velocity=[1, 0]", "fluid.blocks has 1 entries; no index '3'"),
        ("fluid.blocks.first.velocity=[1, 0]", "no index 'first'"),
        ("time.end.unit=s", "time.end is a value, not a table"),
    ],
)
def test_malformed_overrides(item, reason):
    with pytest.raises(CaseError) as err:
        load_case("dam-break-2d", [item])
    assert err.value.key == "--set"
    assert reason in err.value.reason


@pytest.mark.parametrize(
    "item, message",
    [
        ("time.end=-1", "time.end: must be > 0, got -1"),
        ("time.ned=1", "time.ned: unknown key"),
        ("output.frames=many", "output.frames: expected an integer, got 'many'"),
        ("fluid.blocks.0.max=[0.146]", "fluid.blocks[0].max: expected 2 components (dimension 2), got 1"),
    ],
)
def test_overrides_are_validated(item, message):
    with pytest.raises(CaseError) as err:
        load_case("dam-break-2d", [item])
    assert str(err.value) == message


@pytest.mark.parametrize("name", BUILTIN)
def test_resolved_toml_round_trip(name, tmp_path):
    case = load_case(name)
    text = resolved_case_toml(case)
    raw = tomllib.loads(text)
    # Everything is resolved: SI numbers only, the dependent defaults written out.
    if "shells" in raw:
        assert all(isinstance(shell["thickness"], float) and shell["name"] for shell in raw["shells"])
    else:
        assert isinstance(raw["discretisation"]["dx"], float)
    assert isinstance(raw["time"]["end"], float)
    assert "gravity" in raw["physics"] and "history_every" in raw["output"]
    assert all("layers" in wall for wall in raw["walls"])
    path = tmp_path / "resolved.toml"
    path.write_text(text)
    assert load_case(path) == case


def test_resolved_toml_omits_unset_values():
    raw = tomllib.loads(resolved_case_toml(load_case("hydrostatic-2d")))
    assert "max_steps" not in raw["time"]
    assert "pressure_min" not in raw["fluid"]
    assert "domain" not in raw
    assert "radius" not in raw["fluid"]["blocks"][0]


finite = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(dx_mm=finite, end_ms=finite, rho_g_cm3=finite, c_km_h=finite)
def test_quantities_in_units_round_trip(dx_mm, end_ms, rho_g_cm3, c_km_h, tmp_path_factory):
    case = load_case(
        "hydrostatic-2d",
        [f'discretisation.dx="{dx_mm!r} mm"', f'time.end="{end_ms!r} ms"', f'fluid.density="{rho_g_cm3!r} g/cm^3"',
         f'fluid.sound_speed="{c_km_h!r} km/h"'],
    )
    assert case.discretisation.dx == pytest.approx(dx_mm * 1e-3, rel=1e-12)
    assert case.time.end == pytest.approx(end_ms * 1e-3, rel=1e-12)
    assert case.fluid.density == pytest.approx(rho_g_cm3 * 1e3, rel=1e-12)
    assert case.fluid.sound_speed == pytest.approx(c_km_h / 3.6, rel=1e-12)
    path = tmp_path_factory.mktemp("resolved") / "case.toml"
    path.write_text(resolved_case_toml(case))
    assert load_case(path) == case


VARIANT_CASE = MINIMAL.replace("dimension = 2", 'dimension = 2\nvariant = "wide"') + """
[variants.wide]
time = { end = "0.2 s" }
[[variants.wide.fluid.blocks]]
min = [0, 0]
max = [0.3, 0.1]

[variants.tall.discretisation]
dx = "2 cm"
"""


def test_a_variant_is_merged_over_the_case_and_named_after_it(tmp_path):
    path = tmp_path / "column.toml"
    path.write_text(VARIANT_CASE)
    wide = load_case(path)
    assert wide.name == "column-wide" and wide.case.variant == "wide"
    assert wide.time.end == 0.2 and wide.discretisation.dx == 0.01  # tables merged key by key
    assert wide.blocks[0].max == (0.3, 0.1)  # arrays replaced
    tall = load_case(path, ["case.variant=tall"])
    assert tall.name == "column-tall" and tall.time.end == 0.1 and tall.discretisation.dx == 0.02
    # An override wins over the variant it selects.
    assert load_case(path, ["case.variant=wide", "time.end=0.3"]).time.end == 0.3
    # The resolved case of a run reads back as the same case, with no variants left to choose.
    again = tmp_path / "case.toml"
    again.write_text(resolved_case_toml(wide))
    assert load_case(again) == wide


@pytest.mark.parametrize("text, override, message", [
    (VARIANT_CASE, "case.variant=narrow", "case.variant: no variant 'narrow'; this case has wide, tall"),
    (VARIANT_CASE.replace('variant = "wide"', ""), None, "case.variant: required with [variants]: one of wide, tall"),
    (MINIMAL, "case.variant=wide", "case.variant: 'wide': this case has no variants"),
    ("variants = 3\n" + MINIMAL, None, "variants: expected tables [variants.NAME]"),
])
def test_variant_errors(text, override, message, tmp_path):
    path = tmp_path / "column.toml"
    path.write_text(text)
    with pytest.raises(CaseError) as err:
        load_case(path, [override] if override else [])
    assert str(err.value).startswith(message)


def test_the_tank_impact_variants():
    empty, filled = load_case("tank-impact", ["case.variant=empty"]), load_case("tank-impact")
    assert not empty.has_particles and empty.time.end == pytest.approx(200e-6, rel=1e-12)
    assert filled.blocks[0].name == "water" and filled.fluid.pressure_min == -1e5 and filled.time.end == pytest.approx(1e-3, rel=1e-12)
    assert empty.shells == filled.shells and empty.rigid_bodies == filled.rigid_bodies
    assert filled.rigid_bodies[0].velocity[0] == -730.0


@pytest.mark.parametrize("name", BUILTIN)
def test_published_series_in_the_cases_are_verbatim_copies(name):
    """Every [[references]] series of a built-in case is the series of the same name in
    ../shared/data/reference.json (its verbatim copy tests/data/reference.json), points unchanged:
    Martin & Moyce 1952's fronts (dam-break-2d), Lobovsky et al. 2014's sensors P1, P3, P4 (both
    Lobovsky cases), the four published tip curves of the elastic obstacle (reference.json case 4)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from reference import reference_case

    published = {s["name"]: s for cid in ("1", "4") for s in reference_case(cid)["reference_series"]}
    for ref in load_case(name).references:
        data = published[ref.name]
        assert ref.times == tuple(data["x"]) and ref.values == tuple(data["y"])


def test_the_reference_series_scales():
    """Martin & Moyce's T = t sqrt(2 g / a) and Z = x / a with a = 0.146 m; Lobovsky's t* = t sqrt(g / H)
    and p* = p / (rho g H) with H = 0.3 m."""
    fronts = load_case("dam-break-2d").references
    assert len(fronts) == 2 and all(ref.column == "front_x" for ref in fronts)
    for ref in fronts:
        assert ref.time_scale == pytest.approx(np.sqrt(2 * 9.81 / 0.146), rel=1e-12)
        assert ref.value_scale == pytest.approx(1 / 0.146, rel=1e-12)
    sensors = load_case("dam-break-lobovsky").references
    assert [ref.column for ref in sensors] == ["P1", "P3", "P4"]
    for ref in sensors:
        assert ref.time_scale == pytest.approx(np.sqrt(9.81 / 0.3), rel=1e-12)
        assert ref.value_scale == pytest.approx(1 / (1000 * 9.81 * 0.3), rel=1e-12)
    assert len(load_case("dam-break-elastic-obstacle").references) == 4


@pytest.mark.parametrize("override, message", [
    ("references.0.column=nope", "references[0].column: no probe writes a column 'nope'"),
    ("references.0.values=[1.0, 2.0]", "references[0].values: has 2 values for 10 times"),
])
def test_reference_series_errors(override, message):
    with pytest.raises(CaseError) as err:
        load_case("dam-break-2d", [override])
    assert str(err.value).startswith(message)
