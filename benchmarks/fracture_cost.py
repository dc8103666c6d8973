"""What a crack costs a shell step: a step in which 1 % of the stress points crack against one without.

Measured: a clamped 1 mm ES-steel plate (Rusinek-Klepaczko flow, Lemaitre damage, 5 Lobatto points
through the thickness, as the built-in plate-perforation), ``--cells`` x ``--cells`` cells of the
default layout (2x2 + centre per cell), built from a case file by ``sphfsi.model.build_model`` as a run
builds it. One step is the shell's own ``forces`` (internal forces, then the crack events of
:func:`sphfsi.fracture.topology.crack`: the cracks' segments, the visibility update of the supports
they touch, the local MLS rebuild, the re-based deformation gradients, the hourglass rows, the
fragment labels) followed by its kick, its supports and its drift (``sphfsi.step``).

How: after a warm-up (JIT compilation or cache load), ``--steps`` plain steps are timed. Then, before
each of ``--events`` further steps, the delayed damage of every layer of 1 % of the stress points
(those nearest a line across the plate, as a crack that runs) is set to D_c, so that this step's
``forces`` cracks them; those steps are timed one by one. Printed: the plain step (ms, mean), the
cracking steps (ms, each and mean), their ratio, and the time of the crack events alone within them.

    python3 benchmarks/fracture_cost.py                 # 140 x 140 cells, 98 000 stress points
    python3 benchmarks/fracture_cost.py --cells 60      # quicker
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

CASE = """
[case]
description = "clamped ES steel plate, for the cost of fracture"
dimension = 3
[time]
end = "1 ms"
[physics]
gravity = [0, 0, 0]
[[shells]]
name = "plate"
thickness = "1 mm"
thickness_points = 5
thickness_rule = "lobatto"
geometry = {{ kind = "plate", lx = "0.06 m", ly = "0.06 m", nx = {n}, ny = {n}, origin = [-0.03, -0.03, 0] }}
material = {{ library = "ES-mild-steel-RK", damage = {{ threshold_strain = 0.0, rupture_strain = 0.8, critical_damage = 0.3 }} }}
velocity = [0, 0, "1 m/s"]
[[shells.supports]]
kind = "clamped"
plane = {{ point = [-0.03, 0, 0], normal = [1, 0, 0] }}
[[shells.supports]]
kind = "clamped"
plane = {{ point = [0.03, 0, 0], normal = [1, 0, 0] }}
[output]
frames = 0
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=140)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--events", type=int, default=3)
    args = parser.parse_args()

    from sphfsi.case.loader import load_case
    from sphfsi.fracture import topology
    from sphfsi.model import build_model
    from sphfsi.shell.layers import DELAYED_DAMAGE
    from sphfsi import step as stepper
    from sphfsi.step import Clock

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plate.toml"
        path.write_text(CASE.format(n=args.cells))
        body = build_model(load_case(path)).shells[0]
    clock = Clock()
    critical = float(body.model.plasticity.damage[2])

    crack_time = [0.0]
    original = topology.crack

    def timed_crack(*a, **k):
        start = time.perf_counter()
        result = original(*a, **k)
        crack_time[0] += time.perf_counter() - start
        return result

    supports, ties = body.constraints()
    constraints = supports + ties

    def step() -> float:
        start = time.perf_counter()
        dt = stepper.forces([body], clock, constraints=constraints)
        stepper.advance([body], constraints, clock, dt)
        return time.perf_counter() - start

    from sphfsi.shell import stepping

    stepping.topology.crack = timed_crack
    try:
        for _ in range(3):
            step()
        plain = [step() for _ in range(args.steps)]
        Xs = body.surface.Xs
        n_points = body.model.n_stress_points
        per_event = max(1, n_points // 100)
        # lines across the plate at successive x, each 1 % of the stress points
        order = np.argsort(np.abs(Xs[:, 0]), kind="stable")
        cracking, event_crack = [], []
        for k in range(args.events):
            chosen = order[k * per_event:(k + 1) * per_event]
            body.state.sp_layers[chosen, :, DELAYED_DAMAGE] = critical
            crack_time[0] = 0.0
            cracking.append(step())
            event_crack.append(crack_time[0])
    finally:
        stepping.topology.crack = original
    mean_plain = 1e3 * float(np.mean(plain))
    mean_cracking = 1e3 * float(np.mean(cracking))
    print(f"plate: {body.n_nodes} nodes, {n_points} stress points, {per_event} cracking per event (1 %)")
    print(f"plain step           {mean_plain:8.1f} ms (mean of {args.steps})")
    print("cracking steps       " + ", ".join(f"{1e3 * t:.1f}" for t in cracking) + " ms")
    print(f"  of which cracking  " + ", ".join(f"{1e3 * t:.1f}" for t in event_crack) + " ms")
    print(f"ratio                {mean_cracking / mean_plain:8.2f} (cracking step / plain step)")


if __name__ == "__main__":
    main()
