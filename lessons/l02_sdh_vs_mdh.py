"""Lesson 2: SDH vs MDH, one arm in two conventions.

Learning goals
--------------
1. Read the two link transforms side by side: standard DH is
   Rz(theta) Tz(d) Tx(a) Rx(alpha), modified DH is Rx(alpha) Tx(a) Rz(theta)
   Tz(d): the same four motions in a different order.
2. See that one physical arm written in both conventions gives the same tool
   pose at every q while its intermediate frames differ, and that MDH row i
   carries the (a, alpha) of SDH row i-1.
3. Measure what mixing them costs: an MDH table read with the SDH formula (or
   an SDH table pasted into an MDH tool) puts the tool decimetres away.

MATLAB habit being unlearned
----------------------------
Copying a DH table from a paper into ``Link([...])`` without checking whether
the paper is Craig (``'modified'``) or Spong/Corke (``'standard'``), because
the numbers look the same and nothing complains.

Run
---
    python -m lessons.l02_sdh_vs_mdh [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 2
"""

from __future__ import annotations

import numpy as np

import sandbox
from sandbox import dh, plot, spatial, units
from sandbox.lesson import Narrator

#: One DH row with every field non-zero, to show the two formulas apart.
ROW = {"a": 0.3, "alpha": np.pi / 2, "d": 0.1, "theta": np.pi / 6}
#: A configuration of the Puma 560 for the frame picture, in degrees.
Q_PICTURE_DEG = (20.0, 45.0, -120.0, 30.0, 40.0, 10.0)
#: Random configurations for the agreement and the mixing statistics.
N_CONFIGS = 5000
#: How close two tool poses must be to "agree" [m and rad]: float64
#: round-off of a 6-link chain is around 1e-15, so this leaves a wide margin.
AGREE_ATOL = 1e-12

# The link transforms written out entry by entry, as a textbook prints them
# (Spong eq. 3.10; Craig eq. 3.6). ct = cos(theta), sa = sin(alpha), ...
SDH_SYMBOLIC = (
    ("ct", "-st*ca", "st*sa", "a*ct"),
    ("st", "ct*ca", "-ct*sa", "a*st"),
    ("0", "sa", "ca", "d"),
    ("0", "0", "0", "1"),
)
MDH_SYMBOLIC = (
    ("ct", "-st", "0", "a"),
    ("st*ca", "ct*ca", "-sa", "-sa*d"),
    ("st*sa", "ct*sa", "ca", "ca*d"),
    ("0", "0", "0", "1"),
)


def _evaluate(symbolic, a, alpha, d, theta):
    """Evaluate a symbolic 4x4 (strings of products of named factors)."""
    names = {
        "ct": np.cos(theta),
        "st": np.sin(theta),
        "ca": np.cos(alpha),
        "sa": np.sin(alpha),
        "a": a,
        "d": d,
    }

    def entry(text):
        sign = -1.0 if text.startswith("-") else 1.0
        value = sign
        for factor in text.lstrip("-").split("*"):
            value *= names[factor] if factor in names else float(factor)
        return value

    return np.array([[entry(e) for e in row] for row in symbolic])


def _elementary(kind, value):
    """Rz, Tz, Tx or Rx as a 4x4 matrix."""
    T = np.eye(4)
    c, s = np.cos(value), np.sin(value)
    if kind == "Rz":
        T[:2, :2] = [[c, -s], [s, c]]
    elif kind == "Rx":
        T[1:3, 1:3] = [[c, -s], [s, c]]
    elif kind == "Tz":
        T[2, 3] = value
    elif kind == "Tx":
        T[0, 3] = value
    return T


def _table(robot):
    lines = [f"{'row':>3} {'a [m]':>8} {'alpha [deg]':>11} {'d [m]':>9}"]
    for i, lk in enumerate(robot.links, start=1):
        lines.append(
            f"{i:>3} {lk.a:>8.4f} {float(units.deg_from_rad(lk.alpha)):>11.1f} "
            f"{lk.d:>9.5f}"
        )
    return lines


def step_1_two_link_transforms(nr: Narrator) -> None:
    nr.step("The two link transforms, side by side")
    nr.say(
        """Both conventions build a link from the same four elementary motions:
        a rotation theta and a shift d along z, a shift a and a twist alpha
        along x. Standard DH (Spong, Corke, MATLAB 'standard') does z first,
        modified DH (Craig, MATLAB 'modified') does x first:"""
    )
    width = max(len(e) for row in SDH_SYMBOLIC + MDH_SYMBOLIC for e in row) + 1
    left = ["[" + "".join(f"{e:>{width}}" for e in row) + " ]" for row in SDH_SYMBOLIC]
    right = ["[" + "".join(f"{e:>{width}}" for e in row) + " ]" for row in MDH_SYMBOLIC]
    titles = (
        "SDH = Rz(theta) Tz(d) Tx(a) Rx(alpha)",
        "MDH = Rx(alpha) Tx(a) Rz(theta) Tz(d)",
    )
    col = max(len(titles[0]), len(left[0])) + 4
    lines = [
        f"{lft:<{col}}{rgt}"
        for lft, rgt in zip((titles[0], *left), (titles[1], *right), strict=True)
    ]
    nr.block("\n".join(lines))
    nr.say(
        f"""(ct = cos theta, sa = sin alpha, ...). The same row, a = {ROW["a"]} m,
        alpha = {float(units.deg_from_rad(ROW["alpha"])):g} deg, d = {ROW["d"]} m,
        theta = {float(units.deg_from_rad(ROW["theta"])):g} deg, through
        sandbox.dh.sdh_transform and sandbox.dh.mdh_transform:"""
    )
    A_sdh = dh.sdh_transform(**ROW)
    A_mdh = dh.mdh_transform(**ROW)
    nr.show_value("A_sdh", A_sdh)
    nr.show_value("A_mdh", A_mdh)
    nr.check(
        np.allclose(_evaluate(SDH_SYMBOLIC, **ROW), A_sdh, rtol=0, atol=1e-15)
        and np.allclose(_evaluate(MDH_SYMBOLIC, **ROW), A_mdh, rtol=0, atol=1e-15),
        "the printed symbolic forms evaluate to sandbox's matrices",
    )
    sdh_product = np.linalg.multi_dot(
        [_elementary(k, ROW[v]) for k, v in (("Rz", "theta"), ("Tz", "d"), ("Tx", "a"))]
        + [_elementary("Rx", ROW["alpha"])]
    )
    mdh_product = np.linalg.multi_dot(
        [
            _elementary(k, ROW[v])
            for k, v in (("Rx", "alpha"), ("Tx", "a"), ("Rz", "theta"))
        ]
        + [_elementary("Tz", ROW["d"])]
    )
    nr.check(
        np.allclose(sdh_product, A_sdh, rtol=0, atol=1e-15)
        and np.allclose(mdh_product, A_mdh, rtol=0, atol=1e-15),
        "each equals the product of its four elementary motions",
    )
    gap = np.abs(A_sdh - A_mdh).max()
    nr.show_value("max |A_sdh - A_mdh|", gap)
    nr.check(gap > 0.1, "the same numbers give two different link transforms")


def step_2_same_arm_two_tables(nr: Narrator) -> None:
    nr.step("The same arm in both conventions: same tool, different frames")
    sdh = sandbox.load_robot("puma560")
    mdh = sandbox.load_robot("puma560_mdh")
    nr.say(
        f"""The built-in '{sdh.name}' is written in SDH, '{mdh.name}' in MDH.
        Their (a, alpha, d) columns side by side; MDH row i carries the a and
        alpha of SDH row i-1, and the last SDH (a, alpha) would move into the
        tool:"""
    )
    left, right = _table(sdh), _table(mdh)
    nr.block(
        "\n".join(
            f"{lft:<38}{rgt}"
            for lft, rgt in zip(["SDH"] + left, ["MDH"] + right, strict=True)
        )
    )
    shifted = all(
        np.isclose(m.a, s.a) and np.isclose(m.alpha, s.alpha)
        for s, m in zip(sdh.links[:-1], mdh.links[1:], strict=True)
    )
    nr.check(shifted, "MDH row i+1 has the (a, alpha) of SDH row i")
    converted = dh.convert(sdh, "modified")
    nr.check(
        all(
            np.isclose(c.a, m.a) and np.isclose(c.alpha, m.alpha) and c.d == m.d
            for c, m in zip(converted.links, mdh.links, strict=True)
        ),
        "sandbox.dh.convert(puma560, 'modified') reproduces the MDH table",
    )

    n = N_CONFIGS // (10 if nr.quick else 1)
    q = dh.random_q(sdh, nr.rng, size=n)
    pos, rot = spatial.pose_error(mdh.fkine(q), sdh.fkine(q))
    nr.show_value(f"max tool position gap over {n} configurations", pos.max(), "m")
    nr.show_value("max tool rotation gap", rot.max(), "rad")
    nr.check(
        pos.max() < AGREE_ATOL and rot.max() < AGREE_ATOL,
        f"SDH and MDH tool poses agree to {AGREE_ATOL:g} m and rad",
    )

    F_sdh, F_mdh = sdh.fkine_all(q), mdh.fkine_all(q)
    frame_gap = np.linalg.norm(F_sdh[..., :3, 3] - F_mdh[..., :3, 3], axis=-1)
    nr.say("But frame i is not the same frame. Largest origin distance per frame:")
    nr.show_value("|o_i(SDH) - o_i(MDH)|, i = 0..6", frame_gap.max(axis=0), "m")
    nr.check(
        frame_gap.max() > 0.1, "some intermediate frames sit more than 10 cm apart"
    )
    z_sdh = F_sdh[..., :-1, :3, 2]  # joint i turns about z_{i-1} in SDH
    z_mdh = F_mdh[..., 1:, :3, 2]  # and about z_i in MDH
    axis_gap = np.abs(z_sdh - z_mdh).max()
    nr.say(
        """The joint axes are the physical thing, and they coincide: joint i
        turns about z of frame i-1 in SDH and about z of frame i in MDH."""
    )
    nr.show_value("max |z_(i-1)(SDH) - z_i(MDH)|", axis_gap)
    nr.check(axis_gap < AGREE_ATOL, "every joint axis is the same line direction")

    q_pic = units.rad_from_deg(Q_PICTURE_DEG)
    fig = plot.conventions(sdh, q_pic)  # a Figure: the index adds a 3D view
    nr.save(fig, "sdh_vs_mdh_frames.png", caption="Puma 560 frames: SDH vs MDH")


def step_3_mixing_them(nr: Narrator) -> None:
    nr.step("Mixing them, measured")
    sdh = sandbox.load_robot("puma560")
    mdh = sandbox.load_robot("puma560_mdh")
    n = N_CONFIGS // (10 if nr.quick else 1)
    q = dh.random_q(sdh, nr.rng, size=n)
    T_true = sdh.fkine(q)
    mdh_read_as_sdh = sandbox.DHRobot(mdh.links, convention="standard", name="mix")
    sdh_read_as_mdh = sandbox.DHRobot(sdh.links, convention="modified", name="mix")
    err_a, _ = spatial.pose_error(mdh_read_as_sdh.fkine(q), T_true)
    err_b, _ = spatial.pose_error(sdh_read_as_mdh.fkine(q), T_true)
    nr.say(
        f"""Two ways to get it wrong: read the MDH rows with the SDH formula
        (a Craig table in a 'standard' tool), or paste the SDH rows into a
        'modified' tool. Tool position error over {n} random configurations:"""
    )
    for label, err in (
        ("MDH table, SDH formula", err_a),
        ("SDH table, MDH formula", err_b),
    ):
        nr.show_value(f"{label}: median", 1000 * np.median(err), "mm")
        nr.show_value(f"{label}: max", 1000 * err.max(), "mm")
    nr.check(
        np.median(err_a) > 0.01 and np.median(err_b) > 0.01,
        "both mix-ups put the tool more than 1 cm off in the median",
    )
    q0_err = spatial.pose_error(
        mdh_read_as_sdh.fkine(np.zeros(6)), sdh.fkine(np.zeros(6))
    )
    nr.say("Even at q = 0, where a quick visual check is usually made:")
    nr.show_value("tool error at q = 0 (MDH read as SDH)", 1000 * q0_err[0], "mm")
    nr.check(q0_err[0] > 0.01, "the mix-up is visible at q = 0 (more than 1 cm)")

    fig = plot.error_histograms(
        {
            "MDH table read with the SDH formula": err_a,
            "SDH table read with the MDH formula": err_b,
            "the right formula (MDH vs SDH table)": spatial.pose_error(
                mdh.fkine(q), T_true
            )[0],
        },
        xlabel="tool position error [m]",
        title=f"{sdh.name}: mixing the conventions, {n} random configurations",
    )
    nr.save(fig, "mixing_errors.png", caption="Tool error when conventions are mixed")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_two_link_transforms(nr)
    step_2_same_arm_two_tables(nr)
    step_3_mixing_them(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
