"""A small shell case file for tests of the case format, the run loop and the outputs.

A 0.4 m x 0.2 m steel plate, 10 mm thick, clamped along x = 0, 8 x 4 cells, with a tip force.
"""

PLATE = """
[case]
name = "small-plate"
dimension = 3

[time]
end = "2 ms"

[physics]
gravity = [0, 0, 0]

[[shells]]
name = "plate"
thickness = "10 mm"
geometry = { kind = "plate", lx = "0.4 m", ly = "0.2 m", nx = 8, ny = 4 }
material = { young = "210 GPa", poisson = 0.3, density = "7850 kg/m^3" }

[[shells.supports]]
kind = "clamped"
plane = { point = [0, 0, 0], normal = [1, 0, 0] }

[[shells.loads]]
name = "tip"
kind = "force"
value = ["0 N", "0 N", "-100 N"]
plane = { point = [0.4, 0, 0], normal = [1, 0, 0] }
ramp = [[0, 0], ["0.5 ms", 1]]

[[probes]]
name = "tip"
kind = "shell_displacement"
shell = "plate"
point = [0.4, 0.1, 0]

[output]
frames = 3
"""


def write_case(tmp_path, text=PLATE, name="plate.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path
