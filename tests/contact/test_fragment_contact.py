"""Contact between the fragments of a cracked shell (sphfsi.contact.fragments), method.md 9 test 14 on
node pinballs: against the closed form of a perfectly inelastic impact along the line of centres."""

import sys
from pathlib import Path

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.contact.fragments import FragmentContact
from sphfsi.model import build_model
from sphfsi.step import Clock

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fracture"))
import notched_strip as strip  # noqa: E402


@pytest.fixture()
def cracked(tmp_path):
    """The notched strip (no supports), its node I set free next to node J, the two touching."""
    text = strip.case_text("1 m/s", "1 ms")
    text = text[:text.index("[[shells.supports]]")] + text[text.index("[output]"):]
    strip.write_mesh(tmp_path / "strip.obj")
    (tmp_path / "strip.toml").write_text(text)
    body = build_model(load_case(tmp_path / "strip.toml")).shells[0]
    X = body.model.X
    i = int(np.argmin(np.abs(X[:, 0] - 0.05) + np.abs(X[:, 1])))
    j = int(np.argmin(np.abs(X[:, 0] - 0.0525) + np.abs(X[:, 1])))
    body.fracture.labels = np.zeros(body.n_nodes, dtype=np.int64)
    body.fracture.labels[i] = 1
    clock = Clock()
    body.forces(clock)  # at rest: no force, so the contact work is the kinetic energy it takes
    contact = min(body.model.thickness, float(np.linalg.norm(X[i] - X[j])))
    body.state.x[i] = X[j] + contact * (X[i] - X[j]) / np.linalg.norm(X[i] - X[j])  # touching J, gap 0
    return body, i, j, clock


def test_touching_nodes_move_on_together(cracked):
    """Node I thrown at J (10 m/s along the line of centres, 3 m/s across): after the step both have
    the normal velocity m_I V / (m_I + m_J) to round-off, the tangential one is untouched, momentum is
    exact, and the contact work is the kinetic energy lost, (1/2) m_I m_J / (m_I + m_J) V^2."""
    body, i, j, clock = cracked
    m = body.model.mass
    n = (body.state.x[i] - body.state.x[j]) / np.linalg.norm(body.state.x[i] - body.state.x[j])
    across = np.cross(n, [0.0, 0.0, 1.0])
    body.state.v[:] = 0.0
    body.state.v[i] = -10.0 * n + 3.0 * across
    momentum = (m[:, None] * body.state.v).sum(axis=0)
    contact = FragmentContact([body])
    dt = 1e-7  # only the touching pair is active (the others are 0.25 mm apart or more)
    contact.solve(clock, dt)
    v = body.state.v
    common = m[i] * 10.0 / (m[i] + m[j])
    assert contact.pairs["strip"] == 1
    assert v[i] @ n == pytest.approx(-common, rel=1e-10) and v[j] @ n == pytest.approx(-common, rel=1e-10)
    assert v[i] @ across == pytest.approx(3.0, rel=1e-12) and abs(v[j] @ across) < 1e-12
    assert np.allclose((m[:, None] * v).sum(axis=0), momentum, rtol=0, atol=1e-15)
    reduced = m[i] * m[j] / (m[i] + m[j])
    assert contact.energy() == pytest.approx(0.5 * reduced * 100.0, rel=1e-9)


def test_separating_nodes_feel_nothing(cracked):
    """Pulled apart, the same pair carries no impulse: no velocity changes."""
    body, i, j, clock = cracked
    n = (body.state.x[i] - body.state.x[j]) / np.linalg.norm(body.state.x[i] - body.state.x[j])
    body.state.v[:] = 0.0
    body.state.v[i] = 5.0 * n
    before = body.state.v.copy()
    contact = FragmentContact([body])
    contact.solve(clock, 1e-9)
    assert contact.pairs["strip"] == 0 and np.array_equal(body.state.v, before) and contact.energy() == 0.0


def test_one_fragment_has_no_contact(cracked):
    body, i, j, clock = cracked
    body.fracture.labels[:] = 0
    body.state.v[i] = (0.0, 0.0, 0.0)
    contact = FragmentContact([body])
    contact.solve(clock, 1e-6)
    assert contact.pairs["strip"] == 0 and contact.stable_step(clock) == np.inf
