"""sandbox.compare.ik_methods: the IK methods side by side on the same targets.

Oracle: our FK of every method's answer (inside ik_methods), and the
behaviour pinned in test_pybullet_ik.py (PyBullet's defaults never reach 1e-6).
"""

from __future__ import annotations

import pytest

import sandbox  # noqa: E402
from sandbox.compare import format_ik_methods, ik_methods  # noqa: E402

pytestmark = pytest.mark.oracle


def test_ur5_all_methods():
    rows = ik_methods(sandbox.load_robot("ur5"), samples=30, rng=0)
    by = {r.method: r for r in rows}
    assert list(by) == [
        "analytic",
        "analytic (batch)",
        "numeric",
        "numeric (batch)",
        "pybullet (defaults)",
        "pybullet (200 it, damping 1e-6)",
        "pybullet (200 it, damping 1e-6, null space)",
    ]
    assert by["analytic"].success_rate == 1.0
    assert by["analytic (batch)"].success_rate == 1.0
    assert by["numeric"].success_rate == 1.0
    assert by["numeric (batch)"].success_rate == 1.0
    assert by["pybullet (defaults)"].success_rate == 0.0
    assert by["pybullet (defaults)"].pos_median > 1e-3
    for r in rows:
        assert r.samples == 30 and r.time_median > 0
        assert r.pos_median <= r.pos_p95 and r.rot_median <= r.rot_p95
    text = format_ik_methods(rows)
    assert text.splitlines()[0].startswith("UR5: IK on 30 random reachable targets")
    assert "numeric (batch)" in text


def test_panda_has_no_closed_form_rows():
    rows = ik_methods(sandbox.load_robot("panda"), samples=10, rng=1, bullet=False)
    assert [r.method for r in rows] == ["numeric", "numeric (batch)"]
    assert "no closed form" in rows[0].note
    assert rows[1].success_rate == 1.0


def test_bad_samples():
    with pytest.raises(
        sandbox.errors.SandboxError, match="samples: expected a positive integer, got 0"
    ):
        ik_methods(sandbox.load_robot("ur5"), samples=0)
