"""Lemaitre damage in a shell's layers (method.md section 9, test 12, on a whole shell): the strip of
tests/shell/test_plastic_tension.py pulled at 1 m/s, with damage eps_s = 0.01, eps_c = 0.08, D_c = 0.3 and
the local model (tau_c = 0: D_r = D).

In uniaxial tension (eta = 1/3, R_nu = 1) D = D_c (p - eps_s) / (eps_c - eps_s) for eps_s <= p <= eps_c,
the layer carries (1 - D) times its effective stress, and it fails at p = eps_c, where D reaches D_c; in
any tension between uniaxial and equibiaxial (1 <= R_nu <= 1.4) it fails between eps_c / 1.4 and eps_c.
The nominal stress (1 - D) sigma_y(p) softens (D_c / (eps_c - eps_s) sigma_y > (1 - D) H), so the strain
localises: the closed form is checked at 3 ms, before it does, failure at 10 ms.

The failed layers carry nothing. The case keeps its failed stress points in place (``fracture =
false``): with the damage alone, the MLS supports of the stress points on either side of a failed row
still span it. Cracks and fragments are tested in tests/fracture/test_notched_strip.py.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.io.history import read_history
from sphfsi.model import build_model
from sphfsi.run import run_case
from sphfsi.shell.layers import DAMAGE, DELAYED_DAMAGE, PLASTIC_STRAIN

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_plastic_tension import CASE as TENSION, assert_case_error  # noqa: E402

EPS_S, EPS_C, D_C = 0.01, 0.08, 0.3
CASE = TENSION.replace(
    'hardening_modulus = "2 GPa" } }',
    f'hardening_modulus = "2 GPa" }}, damage = {{ threshold_strain = {EPS_S}, rupture_strain = {EPS_C}, '
    f"critical_damage = {D_C}, fracture = false }} }}",
).replace('"0.2 m/s"', '"1 m/s"')


def pull(tmp_path_factory, name, end):
    out = tmp_path_factory.mktemp(name)
    path = out / "damage.toml"
    path.write_text(CASE)
    case = load_case(path, [f'time.end="{end}"'])
    summary = run_case(case, out / "run", quiet=True)
    arrays, _ = load_checkpoint(out / "run" / "checkpoint.h5")
    return summary, arrays, build_model(case).shells[0], read_history(out / "run" / "history.csv")


@pytest.fixture(scope="module")
def damaging(tmp_path_factory):
    return pull(tmp_path_factory, "damaging", "3 ms")


@pytest.fixture(scope="module")
def failed(tmp_path_factory):
    return pull(tmp_path_factory, "failed", "10 ms")


def test_damage_grows_as_lemaitre_s_law_before_the_strain_localises(damaging):
    """Middle half at 3 ms (p = 0.027 ... 0.051): D within 1 % of D_c (p - eps_s) / (eps_c - eps_s) at
    every thickness point (measured 0.43 %), D_r = D exactly (local model), and no layer has failed."""
    _, arrays, body, _ = damaging
    middle = (body.surface.Xs[:, 0] > 0.025) & (body.surface.Xs[:, 0] < 0.075)
    layers = arrays["shell.strip.sp_layers"][middle]
    p, damage = layers[..., PLASTIC_STRAIN], layers[..., DAMAGE]
    assert p.min() > EPS_S
    assert np.allclose(damage, D_C * (p - EPS_S) / (EPS_C - EPS_S), rtol=0.01)
    assert np.array_equal(layers[..., DELAYED_DAMAGE], damage)
    assert damage.max() < D_C


def test_failed_layers_carry_nothing_and_the_budget_closes(failed):
    """At 10 ms some layers have failed (D_r = D_c), each at a plastic strain between eps_c / 1.4 and
    eps_c (measured 0.072 ... 0.080), and their stress is zero. The budget closes within 1e-4 of the
    support's work (measured 6e-6): the fracture release (the elastic energy the failed layers held)
    and the damage work are positive, and the stored strain energy falls below a quarter of its peak
    (measured a tenth)."""
    summary, arrays, _, history = failed
    layers = arrays["shell.strip.sp_layers"]
    broken = layers[..., DELAYED_DAMAGE] >= D_C
    assert broken.sum() >= 8
    p = layers[..., PLASTIC_STRAIN][broken]
    assert p.min() >= EPS_C / 1.4 and p.max() <= EPS_C * (1 + 1e-3)
    assert np.all(arrays["shell.strip.sp_stress"][broken] == 0.0)
    energy = summary["energy"]
    assert energy["max_relative_error"] < 1e-4
    assert energy["shell_fracture"] > 0.0 and energy["shell_damage"] > 0.0
    assert history["energy_shell_strain"][-1] < 0.25 * history["energy_shell_strain"].max()


@pytest.mark.parametrize("override, key, message", [
    ("shells.0.material.damage.rupture_strain=0.005", "rupture_strain", "above threshold_strain"),
    ("shells.0.material.damage.critical_damage=1.5", "critical_damage", ""),
])
def test_bad_damage_input_names_the_key(tmp_path, override, key, message):
    assert_case_error(tmp_path, CASE, override, key, message)


def test_frames_show_the_layers(failed):
    """The stress-point frames of a damaging shell carry its layers' state, and the nominal stress."""
    from sphfsi.shell.output import stress_point_fields

    _, arrays, body, _ = failed
    for key in ("sp_stress", "sp_layers", "sp_F", "sp_energy", "sp_dissipation"):
        setattr(body.state, key, arrays[f"shell.strip.{key}"])
    fields = stress_point_fields(body)
    layers = arrays["shell.strip.sp_layers"]
    assert np.array_equal(fields["damage_max"], layers[..., DELAYED_DAMAGE].max(axis=1))
    assert np.array_equal(fields["failed_layers"], (layers[..., DELAYED_DAMAGE] >= D_C).sum(axis=1))
    assert np.array_equal(fields["plastic_strain_max"], layers[..., PLASTIC_STRAIN].max(axis=1))
    broken = fields["failed_layers"] == layers.shape[1]
    assert broken.any() and np.all(fields["von_mises_middle"][broken] == 0.0)
