"""The case schema: defaults, and one clear CaseError naming the key for every kind of bad input."""

import copy

import pytest

from sphfsi.case.loader import validate_case
from sphfsi.case.schema import Case
from sphfsi.errors import CaseError

BASE = {
    "case": {"name": "t", "dimension": 2},
    "time": {"end": "0.3 s"},
    "discretisation": {"dx": "1 cm"},
    "fluid": {"blocks": [{"name": "column", "min": [0.0, 0.0], "max": [0.1, 0.2]}]},
    "walls": [{"name": "tank", "shape": "container", "min": [0.0, 0.0], "max": [0.5, 0.5], "open": ["+y"]}],
    "output": {"frames": 4},
    "probes": [
        {"name": "p1", "kind": "pressure", "point": [0.05, 0.05]},
        {"name": "front", "kind": "front", "axis": "x"},
        {"name": "force", "kind": "wall_force", "wall": "tank"},
    ],
}


def case_with(edit=None, dimension=2) -> Case:
    raw = copy.deepcopy(BASE)
    if dimension == 3:
        raw["case"]["dimension"] = 3
        raw["fluid"]["blocks"][0].update(min=[0, 0, 0], max=[0.1, 0.1, 0.2])
        raw["walls"][0].update(min=[0, 0, 0], max=[0.5, 0.5, 0.5], open=["+z"])
        raw["probes"][0]["point"] = [0.05, 0.05, 0.05]
    if edit is not None:
        edit(raw)
    return validate_case(raw)


def test_defaults_are_filled_in():
    case = case_with()
    assert case.time.cfl == 0.25 and case.time.max_steps is None
    assert case.discretisation.h_over_dx == 1.3 and case.discretisation.reorder_every == 20
    assert case.physics.gravity == (0.0, -9.81)
    fluid = case.fluid
    assert (fluid.density, fluid.sound_speed, fluid.background_pressure) == (1000.0, 1480.0, 0.0)
    assert (fluid.alpha, fluid.beta, fluid.pressure_min, fluid.shepard_every) == (0.05, 0.0, None, 0)
    block = fluid.blocks[0]
    assert block.shape == "box" and block.velocity == (0.0, 0.0) and block.hydrostatic is True
    wall = case.walls[0]
    assert wall.layers == 3 and wall.slip == "no-slip" and wall.velocity == (0.0, 0.0)
    assert case.output.checkpoint_every == 0.0
    assert case.output.history_every == pytest.approx(0.3 / 500)
    assert case.probes[1].direction == "+"
    assert case.domain is None
    assert case.case.description == ""
    assert (case.name, case.dim, case.h) == ("t", 2, pytest.approx(0.013))


def test_quantities_are_converted_to_si():
    def edit(raw):
        raw["time"]["end"] = "300 ms"
        raw["fluid"].update(density="1 g/cm^3", sound_speed="30 m/s", pressure_min="-1 bar")
        raw["fluid"]["blocks"][0]["velocity"] = ["1 km/h", 0]
        raw["physics"] = {"gravity": [0, "-1 m/s^2"]}

    case = case_with(edit)
    assert case.time.end == pytest.approx(0.3)
    assert case.fluid.density == pytest.approx(1000.0)
    assert case.fluid.pressure_min == pytest.approx(-1e5)
    assert case.fluid.blocks[0].velocity == pytest.approx((1 / 3.6, 0.0))
    assert case.physics.gravity == (0.0, -1.0)


def test_gravity_default_depends_on_dimension():
    assert case_with(dimension=3).physics.gravity == (0.0, 0.0, -9.81)

    def one_d(raw):
        raw["case"]["dimension"] = 1
        raw["fluid"]["blocks"][0].update(min=[0.0], max=[0.1])
        raw["walls"][0].update(min=[0.0], max=[0.5], open=["+x"])
        raw["probes"] = [{"name": "p", "kind": "pressure", "point": [0.05]}]

    assert case_with(one_d).physics.gravity == (0.0,)


def test_names_default_by_position_and_layers_follow_h():
    def edit(raw):
        del raw["fluid"]["blocks"][0]["name"]
        raw["walls"].append({"shape": "box", "min": [0.3, 0.0], "max": [0.35, 0.1]})
        raw["discretisation"]["h_over_dx"] = 2.0

    case = case_with(edit)
    assert case.fluid.blocks[0].name == "fluid0"
    assert case.walls[1].name == "wall1"
    assert [w.layers for w in case.walls] == [4, 4]


def test_cylinders_in_3d():
    def edit(raw):
        raw["fluid"]["blocks"][0] = {"shape": "cylinder", "center": [0.25, 0.25, 0], "radius": "5 cm", "height": 0.1}

    block = case_with(edit, dimension=3).fluid.blocks[0]
    assert block.axis == "z" and block.radius == pytest.approx(0.05)
    assert block.bounds() == (pytest.approx((0.2, 0.2, 0.0)), pytest.approx((0.3, 0.3, 0.1)))


def test_probe_columns():
    case = case_with()
    assert [p.columns(2) for p in case.probes] == [("p1",), ("front",), ("force_x", "force_y")]


def _set(*path_and_value):
    *path, value = path_and_value

    def edit(raw):
        node = raw
        for part in path[:-1]:
            node = node[part]
        node[path[-1]] = value

    return edit


def _delete(*path):
    def edit(raw):
        node = raw
        for part in path[:-1]:
            node = node[part]
        del node[path[-1]]

    return edit


BAD = [
    # unknown keys and sections
    (_set("time", "ned", 1), "time.ned", "unknown key"),
    (_set("fluid", "blocks", 0, "colour", "blue"), "fluid.blocks[0].colour", "unknown key"),
    (_set("solver", {}), "solver", "unknown key"),
    # missing
    (_delete("time"), "time", "required"),
    (_delete("time", "end"), "time.end", "required"),
    (_delete("discretisation", "dx"), "discretisation.dx", "required"),
    (_delete("output", "frames"), "output.frames", "required"),
    (_delete("case", "dimension"), "case.dimension", "required"),
    # wrong types
    (_set("output", "frames", "many"), "output.frames", "expected an integer, got 'many'"),
    (_set("output", "frames", 4.0), "output.frames", "expected an integer, got 4.0"),
    (_set("case", "dimension", True), "case.dimension", "expected an integer"),
    (_set("fluid", "blocks", 0, "hydrostatic", "yes"), "fluid.blocks[0].hydrostatic", "expected true or false"),
    (_set("case", "description", 3), "case.description", "expected a string"),
    (_set("time", 5), "time", "expected a table"),
    (_set("walls", {}), "walls", "expected a list"),
    (_set("physics", {"gravity": -9.81}), "physics.gravity", "expected a list"),
    # out of range
    (_set("time", "end", -1), "time.end", "must be > 0"),
    (_set("time", "end", "0 s"), "time.end", "must be > 0"),
    (_set("discretisation", "dx", 0), "discretisation.dx", "must be > 0"),
    (_set("discretisation", "dx", "-2 mm"), "discretisation.dx", "must be > 0"),
    (_set("discretisation", "h_over_dx", 0.5), "discretisation.h_over_dx", "must be >= 1.0"),
    (_set("discretisation", "h_over_dx", 3.5), "discretisation.h_over_dx", "must be <= 3.0"),
    (_set("discretisation", "reorder_every", -1), "discretisation.reorder_every", "must be >= 0"),
    (_set("time", "cfl", 0), "time.cfl", "must be > 0"),
    (_set("time", "cfl", 1.5), "time.cfl", "must be <= 1"),
    (_set("time", "max_steps", 0), "time.max_steps", "must be > 0"),
    (_set("fluid", "density", 0), "fluid.density", "must be > 0"),
    (_set("fluid", "density", "-1000 kg/m^3"), "fluid.density", "must be > 0"),
    (_set("fluid", "sound_speed", 0), "fluid.sound_speed", "must be > 0"),
    (_set("fluid", "alpha", -0.1), "fluid.alpha", "must be >= 0"),
    (_set("fluid", "shepard_every", -2), "fluid.shepard_every", "must be >= 0"),
    (_set("case", "dimension", 4), "case.dimension", "must be <= 3"),
    (_set("output", "checkpoint_every", "-1 s"), "output.checkpoint_every", "must be >= 0"),
    (_set("output", "history_every", 0), "output.history_every", "must be > 0"),
    (_set("walls", 0, "layers", 0), "walls[0].layers", "must be > 0"),
    # wrong units
    (_set("time", "end", "3 kg"), "time.end", "expected a time such as '0.3 s', got '3 kg'"),
    (_set("fluid", "sound_speed", "3 kg"), "fluid.sound_speed", "expected a speed such as '1480 m/s'"),
    (_set("fluid", "density", "1000 kg"), "fluid.density", "expected a density"),
    (_set("fluid", "pressure_min", "1 m"), "fluid.pressure_min", "expected a pressure"),
    (_set("physics", {"gravity": [0, "9.81 m/s"]}), "physics.gravity[1]", "expected an acceleration"),
    (_set("fluid", "blocks", 0, "max", [0.1, "2 s"]), "fluid.blocks[0].max[1]", "expected a length"),
    (_set("time", "cfl", "0.2 m"), "time.cfl", "expected a dimensionless number"),
    # choices
    (_set("fluid", "blocks", 0, "shape", "sphere"), "fluid.blocks[0].shape", "expected 'box' or 'cylinder'"),
    (_set("walls", 0, "slip", "sticky"), "walls[0].slip", "expected 'no-slip' or 'free-slip'"),
    (_set("probes", 0, "kind", "speed"), "probes[0].kind",
     "expected 'pressure', 'wall_pressure', 'water_height', 'front', 'wall_force', 'shell_displacement' or 'shell_reaction'"),
    # vector lengths
    (_set("physics", {"gravity": [0, 0, -9.81]}), "physics.gravity", "expected 2 components (dimension 2), got 3"),
    (_set("fluid", "blocks", 0, "min", [0.0]), "fluid.blocks[0].min", "expected 2 components (dimension 2), got 1"),
    (_set("fluid", "blocks", 0, "velocity", [1, 0, 0]), "fluid.blocks[0].velocity", "expected 2 components"),
    (_set("walls", 0, "velocity", [1]), "walls[0].velocity", "expected 2 components"),
    (_set("probes", 0, "point", [0.1, 0.1, 0.1]), "probes[0].point", "expected 2 components"),
    # geometry
    (_set("fluid", "blocks", 0, "max", [0.1, -0.2]), "fluid.blocks[0].max", "must exceed min on every axis"),
    (_set("walls", 0, "max", [0.0, 0.5]), "walls[0].max", "must exceed min on every axis"),
    (_delete("fluid", "blocks", 0, "max"), "fluid.blocks[0].max", "required for shape 'box'"),
    (_set("fluid", "blocks", 0, "radius", 0.1), "fluid.blocks[0].radius", "not used by shape 'box'"),
    (_set("fluid", "blocks", 0, "shape", "cylinder"), "fluid.blocks[0].shape", "'cylinder' needs dimension 3, got 2"),
    (_set("walls", 0, "shape", "cylinder"), "walls[0].shape", "'cylinder' needs dimension 3, got 2"),
    (_set("walls", 0, "open", ["+z"]), "walls[0].open", "unknown face '+z'"),
    (_set("walls", 0, "open", ["+y", "+y"]), "walls[0].open", "lists a face twice"),
    (_set("walls", 0, "shape", "box"), "walls[0].open", "not used by shape 'box'"),
    # sections that need content
    (_set("fluid", "blocks", []), "fluid.blocks", "at least one"),
    (lambda raw: (raw.pop("fluid"), raw.pop("walls"), raw.pop("probes")), "case", "there is nothing to simulate"),
    # domain
    (_set("domain", {"min": [0, 0], "max": [0.05, 1]}), "fluid.blocks[0]", "lies outside the domain [0, 0] - [0.05, 1]"),
    (_set("domain", {"min": [0, 0], "max": [1, 1, 1]}), "domain.max", "expected 2 components"),
    (_set("domain", {"min": [0, 0], "max": [1, 0]}), "domain.max", "must exceed min"),
    (_set("domain", {"min": [0, 0]}), "domain.max", "required"),
    (_set("domain", {"min": [0, 0.06], "max": [1, 1]}), "fluid.blocks[0]", "lies outside the domain"),
    (lambda raw: (raw.update(domain={"min": [0, 0], "max": [1, 1]}), raw["probes"][0].update(point=[2, 0.5])),
     "probes[0].point", "lies outside the domain"),
    # names
    (_set("walls", 0, "name", "column"), "walls[0].name", "'column' is already the name of fluid.blocks[0]"),
    (_set("fluid", "blocks", 0, "name", ""), "fluid.blocks[0].name", "must not be empty"),
    (_set("case", "name", "a/b"), "case.name", "path separator"),
    (_set("probes", 1, "name", "p1"), "probes[1].name", "history column 'p1' is written by probes[0] too"),
    (_set("probes", 1, "name", "force_x"), "probes[2].name", "history column 'force_x'"),
    (_set("probes", 0, "name", "p 1"), "probes[0].name", "letters, digits and '_'"),
    (_set("probes", 0, "name", "time"), "probes[0].name", "reserved"),
    (_set("probes", 0, "name", "energy_total"), "probes[0].name", "reserved"),
    (_delete("probes", 0, "name"), "probes[0].name", "required"),
    # probes
    (_set("probes", 2, "wall", "tnk"), "probes[2].wall", "no [[walls]] entry is named 'tnk'"),
    (_set("probes", 2, "wall", "column"), "probes[2].wall", "no [[walls]] entry is named 'column'"),
    (_delete("probes", 0, "point"), "probes[0].point", "required for kind 'pressure'"),
    (_delete("probes", 1, "axis"), "probes[1].axis", "required for kind 'front'"),
    (_set("probes", 1, "axis", "z"), "probes[1].axis", "'z' is not an axis in dimension 2"),
    (_set("probes", 1, "direction", "up"), "probes[1].direction", "expected '+' or '-'"),
    (_set("probes", 0, "axis", "x"), "probes[0].axis", "not used by kind 'pressure'"),
    (_set("probes", 2, "point", [0, 0]), "probes[2].point", "not used by kind 'wall_force'"),
    # sensors and gauges
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "size": 0.004}),
     "probes[0].normal", "required for kind 'wall_pressure'"),
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "normal": [-1, 0]}),
     "probes[0].size", "required for kind 'wall_pressure'"),
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "normal": [0, 0], "size": 0}),
     "probes[0].normal", "must not be the zero vector"),
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "normal": [-1, 0, 0],
                        "size": 0.004}), "probes[0].normal", "expected 2 components"),
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "normal": [-1, 0],
                        "size": "-4 mm"}), "probes[0].size", "must be >= 0"),
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "normal": [-1, 0],
                        "size": 0.004, "shape": "disc"}), "probes[0].shape", "needs dimension 3"),
    (_set("probes", 0, {"name": "s", "kind": "wall_pressure", "point": [0.5, 0.01], "normal": [-1, 0],
                        "size": 0.004, "shape": "oval"}), "probes[0].shape", "expected 'disc' or 'square'"),
    (_set("probes", 0, {"name": "g", "kind": "water_height", "point": [0.5, 0.0], "size": 0.01}),
     "probes[0].size", "not used by kind 'water_height'"),
    # fluid options
    (_set("fluid", "viscosity", -1e-6), "fluid.viscosity", "must be >= 0"),
    (_set("fluid", "viscosity", "1 m/s"), "fluid.viscosity", "expected a kinematic viscosity such as '1e-6 m^2/s'"),
    (_set("fluid", "density_diffusion", -0.1), "fluid.density_diffusion", "must be >= 0"),
    (_set("fluid", "density_diffusion", 2), "fluid.density_diffusion", "must be <= 1"),
]


@pytest.mark.parametrize("edit, key, reason", BAD)
def test_bad_input_names_the_key(edit, key, reason):
    with pytest.raises(CaseError) as err:
        case_with(edit)
    assert err.value.key == key
    assert reason in err.value.reason
    assert "\n" not in str(err.value)


BAD_3D = [
    (_set("fluid", "blocks", 0, {"shape": "cylinder", "center": [0.1, 0.1, 0], "radius": 0.05}),
     "fluid.blocks[0].height", "required for shape 'cylinder'"),
    (_set("fluid", "blocks", 0, {"shape": "cylinder", "center": [0.1, 0.1], "radius": 0.05, "height": 0.1}),
     "fluid.blocks[0].center", "expected 3 components"),
    (_set("fluid", "blocks", 0, {"shape": "cylinder", "center": [0.1, 0.1, 0], "radius": 0, "height": 0.1}),
     "fluid.blocks[0].radius", "must be > 0"),
    (_set("walls", 0, {"shape": "cylinder", "center": [0, 0, 0], "radius": 1, "height": 1, "open": ["+z"]}),
     "walls[0].open", "unknown face '+z'; expected some of top, bottom"),
    (_set("walls", 0, {"shape": "cylinder", "center": [0, 0, 0], "radius": 1, "height": 1, "axis": "w"}),
     "walls[0].axis", "expected 'x', 'y' or 'z'"),
]


@pytest.mark.parametrize("edit, key, reason", BAD_3D)
def test_bad_3d_input_names_the_key(edit, key, reason):
    with pytest.raises(CaseError) as err:
        case_with(edit, dimension=3)
    assert err.value.key == key
    assert reason in err.value.reason


def test_a_misspelt_key_is_reported_rather_than_the_missing_one():
    def edit(raw):
        raw["time"] = {"ned": "0.3 s"}

    with pytest.raises(CaseError, match=r"^time\.ned: unknown key$"):
        case_with(edit)


def test_walls_alone_are_a_case():
    def edit(raw):
        del raw["fluid"]
        raw["probes"] = []

    case = case_with(edit)
    assert case.fluid is None and case.blocks == ()


def test_shared_defaults_are_not_shared_between_cases():
    a = case_with()
    b = case_with(dimension=3)
    assert a.physics.gravity == (0.0, -9.81) and b.physics.gravity == (0.0, 0.0, -9.81)
