"""Lesson 3: Forward kinematics checked against PyBullet.

Learning goals
--------------
1. Take a DH table through URDF into PyBullet (DIRECT mode, no window) and
   compare its link frames with our FK over many configurations, to 1e-15 m.
2. Know which PyBullet reading is which: the centre-of-mass fields are double
   precision, the URDF link-frame fields are rounded to single precision, and
   on a vendor URDF the centre of mass is centimetres away from the link frame.
3. Check a vendor URDF (Franka's, from pybullet_data) against its published DH
   table, and turn the debugging checklist (twist sign, product order, units,
   offsets) into measurements: each mistake injected and its error shown;
   then go the other way, URDF -> DH, and see the base and tool frames that
   make "the same robot" give the same FK.

MATLAB habit being unlearned
----------------------------
Trusting FK because two of your own functions agree, or because the plot
"looks right", instead of checking it against an independent simulator, and
reading whatever pose field the simulator returns first.

Run
---
    python -m lessons.l03_fk_vs_pybullet [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 3
"""

from __future__ import annotations

import dataclasses

import numpy as np

import sandbox
from sandbox import bullet, compare, dh, plot, spatial, tables, units, urdf
from sandbox.bullet import pb
from sandbox.lesson import Narrator

ROBOT = "ur5"
#: Random configurations compared with PyBullet (quick mode: a fifth).
N_CONFIGS = 300
#: Samples for the three-oracle table (pytransform3d is the slow one).
N_TABLE = 40
#: Franka's URDF shipped with PyBullet, and the link that is DH frame 7 + flange.
PANDA_URDF = "pybullet_data:franka_panda/panda.urdf"
PANDA_EE = "panda_link8"
#: A Franka configuration (RTB's "qr"), radians.
PANDA_QR = (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, np.pi / 4)
#: The link (0-based) whose twist sign the checklist flips.
FLIP_LINK = 3
#: The joint-2 zero offset of the IRB 140 variant in the checklist [rad].
THETA2_OFFSET = -np.pi / 2
#: The cell of step 6: a pedestal under the arm [m] and a gripper on it [m].
PEDESTAL_XYZ = (0.3, -0.2, 0.5)
GRIPPER_M = 0.15
#: Double-precision agreement we expect from PyBullet's exact fields [m, rad].
DOUBLE_ATOL = 1e-12
#: Single precision: float32 eps times a metre-sized arm, with margin [m, rad].
SINGLE_ATOL = 1e-6


def _n(nr: Narrator, n: int) -> int:
    return max(n // 5, 10) if nr.quick else n


def _tool_errors(wrong: sandbox.DHRobot | None, arm, Q, fk=None):
    """Tool position errors [m] of a (possibly wrong) FK against PyBullet."""
    truth = np.stack([arm.fk(q) for q in Q])
    ours = fk(Q) if fk is not None else wrong.fkine(Q)
    return spatial.pose_error(ours, truth)[0]


def step_1_table_urdf_pybullet(nr: Narrator) -> None:
    nr.step("Table -> URDF -> PyBullet DIRECT -> compare")
    robot = sandbox.load_robot(ROBOT)
    text = urdf.to_urdf(robot)
    joint = text[text.index('<joint name="j2"') :]
    joint = joint[: joint.index("</joint>") + len("</joint>")]
    nr.say(
        f"""sandbox.urdf.to_urdf writes the {robot.name} table as URDF
        ({len(text.splitlines())} lines); in a standard-DH table joint i turns
        about z of frame i-1, so every joint gets a helper link on its axis. Its
        second joint:"""
    )
    nr.block(joint)
    q = units.rad_from_deg([10.0, -70.0, 80.0, -100.0, -90.0, 30.0])
    with bullet.BulletArm(robot) as arm:
        T_bullet = arm.fk(q)
        T_ours = robot.fkine(q)
        pos, rot = spatial.pose_error(T_ours, T_bullet)
        nr.say("PyBullet loads it in DIRECT mode (no window); at one configuration:")
        nr.show_value("tool position, ours", T_ours[:3, 3], "m", digits=12)
        nr.show_value("tool position, PyBullet", T_bullet[:3, 3], "m", digits=12)
        nr.show_value("position difference", pos, "m")
        nr.show_value("rotation difference", rot, "rad")
        nr.check(
            pos < DOUBLE_ATOL and rot < DOUBLE_ATOL,
            f"ours and PyBullet agree to {DOUBLE_ATOL:g} at this configuration",
        )
        n = _n(nr, N_CONFIGS)
        Q = dh.random_q(robot, nr.rng, size=n)
        frames_b = np.stack([arm.link_frames(qk) for qk in Q])
    frames_o = robot.fkine_all(Q)[:, 1:]
    fig = plot.simulator_view(robot, q)
    nr.save(fig, "ours_vs_pybullet.png", caption="Our DH frames and PyBullet's view")
    fpos, frot = spatial.pose_error(frames_o, frames_b)
    nr.say(f"Now every DH frame 1..{robot.n}, at {n} random configurations:")
    nr.show_value("max frame position difference", fpos.max(), "m")
    nr.show_value("max frame rotation difference", frot.max(), "rad")
    nr.check(
        fpos.max() < DOUBLE_ATOL and frot.max() < DOUBLE_ATOL,
        f"every frame agrees to {DOUBLE_ATOL:g} m and rad over {n} configurations",
    )


def step_2_single_vs_double_precision(nr: Narrator) -> None:
    nr.step("Single vs double precision: which field of getLinkState you read")
    robot = sandbox.load_robot(ROBOT)
    nr.say(
        """getLinkState returns two poses per link. Fields 0/1 are the centre of
        mass (double precision); fields 4/5 are the URDF link frame, rounded to
        single precision on the way out. In our URDF the inertial origin is the
        link origin, so both are the link frame, and the rounding shows:"""
    )
    nr.show_value(
        "0.088 m stored in float32, read as float64",
        float(np.float32(0.088)),
        "m",
        digits=12,
    )
    n = _n(nr, N_CONFIGS)
    Q = dh.random_q(robot, nr.rng, size=n)
    with bullet.BulletArm(robot) as arm:
        exact = np.stack([arm.fk(q, exact=True) for q in Q])
        single = np.stack([arm.fk(q, exact=False) for q in Q])
    ours = robot.fkine(Q)
    e_exact = spatial.pose_error(ours, exact)[0]
    e_single = spatial.pose_error(ours, single)[0]
    nr.show_value("max tool error, COM fields 0/1", e_exact.max(), "m")
    nr.show_value("max tool error, link-frame fields 4/5", e_single.max(), "m")
    nr.check(e_exact.max() < DOUBLE_ATOL, "the COM fields agree to double precision")
    nr.check(
        DOUBLE_ATOL < e_single.max() < SINGLE_ATOL,
        f"the link-frame fields agree only to single precision (1e-12 .. "
        f"{SINGLE_ATOL:g} m)",
    )
    rows = compare.fk_agreement(robot, samples=_n(nr, N_TABLE), rng=nr.rng)
    nr.say(
        """sandbox.compare puts the readings and a third, independent oracle
        (pytransform3d's URDF transform manager, a different parser and a
        different chain product) in one table:"""
    )
    nr.block(compare.format_agreement(rows))
    nr.check(all(r.passed for r in rows), "all three oracles pass their tolerance")
    fig = plot.error_histograms(
        {
            "PyBullet COM fields 0/1 (double)": e_exact,
            "PyBullet link-frame fields 4/5 (single)": e_single,
        },
        xlabel="tool position difference from our FK [m]",
        title=f"{robot.name} vs PyBullet, {n} random configurations",
    )
    nr.save(fig, "precision_of_readings.png", caption="Double vs single precision")


def step_3_link_frame_vs_centre_of_mass(nr: Narrator) -> None:
    nr.step("Link frame vs centre of mass on a vendor URDF")
    nr.say(
        f"""Franka's own URDF ({PANDA_URDF}) puts each link's inertial origin at
        its centre of mass, where it belongs. Read fields 0/1 of getLinkState
        there, the habit from our URDF, and you get the centre of mass, not the
        link frame:"""
    )
    panda = sandbox.load_robot("panda")
    with bullet.BulletArm.from_urdf(PANDA_URDF, ee_link=PANDA_EE) as arm:
        arm.set_q(PANDA_QR)
        gaps = []
        for link in arm.frame_indices:
            state = pb.getLinkState(
                arm.body,
                link,
                computeForwardKinematics=True,
                physicsClientId=arm.client,
            )
            gaps.append(np.linalg.norm(np.subtract(state[0], state[4])))
        link_frames = arm.link_frames(PANDA_QR, exact=False)
    gaps = np.array(gaps)
    nr.show_value("|COM - link origin|, links 1..7", 1000 * gaps, "mm")
    ours = panda.fkine_all(PANDA_QR)[1:]
    err = spatial.pose_error(ours, link_frames)[0]
    nr.show_value("our DH frames vs link-frame fields 4/5", err, "m")
    nr.check(
        gaps.min() > 0.01, "on the vendor URDF every COM is over 1 cm off its frame"
    )
    nr.check(
        err.max() < SINGLE_ATOL,
        "the link-frame fields 4/5 match our DH frames (to single precision)",
    )


def step_4_vendor_urdf_vs_published_table(nr: Narrator) -> None:
    nr.step("A vendor URDF against its published DH table")
    panda = sandbox.load_robot("panda")
    n = _n(nr, 50)
    v = compare.compare_vendor(
        panda, PANDA_URDF, ee_link=PANDA_EE, samples=n, rng=nr.rng
    )
    nr.say(
        f"""sandbox.compare.compare_vendor fits the constant base and tool
        offsets between the two models (a hand-eye problem) and then checks
        every frame over {n} random configurations:"""
    )
    nr.block(compare.format_vendor(v))
    nr.check(v.passed, "Franka's URDF matches the published MDH table of the Panda")
    hand = compare.compare_vendor(
        panda, PANDA_URDF, ee_link="panda_hand", samples=n, rng=nr.rng
    )
    yaw = float(units.deg_from_rad(urdf.rpy_from_matrix(hand.T_tool[:3, :3])[2]))
    nr.say(
        """Compared up to 'panda_hand' instead, the fit finds the hand's mounting
        rotation about the flange axis, which a DH table does not contain:"""
    )
    nr.show_value("tool offset to panda_hand: yaw", yaw, "deg")
    nr.show_value("tool offset to panda_hand: xyz", hand.T_tool[:3, 3], "m")
    nr.check(
        abs(yaw + 45.0) < 0.01, "the hand is mounted at -45 deg about the flange z"
    )


def step_5_debugging_checklist(nr: Narrator) -> None:
    nr.step("The debugging checklist, measured: each mistake injected")
    ur5 = sandbox.load_robot(ROBOT)
    links = list(ur5.links)
    # a table with a theta offset, the kind MATLAB files put in 'offset'
    offset_links = list(sandbox.load_robot("irb140").links)
    offset_links[1] = dataclasses.replace(offset_links[1], theta=THETA2_OFFSET)
    offset_deg = float(units.deg_from_rad(THETA2_OFFSET))
    irb = sandbox.DHRobot(offset_links, name="IRB 140, joint-2 zero offset")
    flipped = links.copy()
    flipped[FLIP_LINK] = dataclasses.replace(
        links[FLIP_LINK], alpha=-links[FLIP_LINK].alpha
    )
    in_degrees = [
        dataclasses.replace(lk, alpha=float(units.deg_from_rad(lk.alpha)))
        for lk in links
    ]
    no_offset = [dataclasses.replace(lk, theta=0.0) for lk in offset_links]

    def reversed_product(Q):
        A = dh.link_transforms(ur5, Q)
        T = np.broadcast_to(np.eye(4), Q.shape[:-1] + (4, 4)).copy()
        for i in reversed(range(ur5.n)):
            T = T @ A[..., i, :, :]
        return ur5.base @ T @ ur5.tool

    n = _n(nr, N_CONFIGS)
    Q = dh.random_q(ur5, nr.rng, size=n)
    Q_irb = dh.random_q(irb, nr.rng, size=n)
    errors = {}
    with bullet.BulletArm(ur5) as arm:
        errors["right table"] = _tool_errors(ur5, arm, Q)
        errors[f"twist sign (alpha{FLIP_LINK + 1} negated)"] = _tool_errors(
            sandbox.DHRobot(flipped), arm, Q
        )
        errors["product order (A6 ... A1)"] = _tool_errors(
            None, arm, Q, fk=reversed_product
        )
        errors["units (alpha in degrees)"] = _tool_errors(
            sandbox.DHRobot(in_degrees), arm, Q
        )
    with bullet.BulletArm(irb) as arm:
        errors[f"offsets (theta2 = {offset_deg:g} deg dropped)"] = _tool_errors(
            sandbox.DHRobot(no_offset), arm, Q_irb
        )
    nr.say(
        f"""PyBullet, on the URDF of the right table, is the referee. Each row
        is our FK with one mistake from the checklist; median and worst tool
        position error over {n} random configurations (the offset mistake on
        an IRB 140 whose joint-2 zero is offset by {offset_deg:g} deg, as in
        some MATLAB files):"""
    )
    lines = [f"{'mistake':<36} {'median [mm]':>12} {'max [mm]':>10}"]
    for label, e in errors.items():
        lines.append(
            f"{label:<36} {1000 * np.median(e):>12.4g} {1000 * e.max():>10.4g}"
        )
    nr.block("\n".join(lines))
    nr.check(
        errors["right table"].max() < DOUBLE_ATOL,
        "the right table agrees with PyBullet to double precision",
    )
    wrong = {k: v for k, v in errors.items() if k != "right table"}
    nr.check(
        all(np.median(e) > 0.01 for e in wrong.values()),
        "every injected mistake moves the tool by more than 1 cm in the median",
    )
    fig = plot.error_histograms(
        errors,
        xlabel="tool position error against PyBullet [m]",
        title="The debugging checklist, measured",
    )
    nr.save(fig, "checklist_errors.png", caption="Each checklist mistake, measured")


def step_6_urdf_back_to_dh(nr: Narrator) -> None:
    nr.step("From a URDF back to DH: the base and tool frames")
    robot = sandbox.load_robot(ROBOT)
    mounted = dataclasses.replace(
        robot,
        base=tables.pose_from_xyz_rpy(PEDESTAL_XYZ, (0.0, 0.0, np.pi)),
        tool=tables.pose_from_xyz_rpy((0.0, 0.0, GRIPPER_M), (0.0, 0.0, 0.0)),
    )
    text = urdf.to_urdf(mounted)
    Q = dh.random_q(robot, nr.rng, size=_n(nr, 100))
    nr.say(
        f"""The complaint "the DH and the URDF version of the same robot give
        different FK": here the URDF of the cell puts the {robot.name} on a
        {PEDESTAL_XYZ[2]} m pedestal, turned by 180 deg about z (as ROS's
        base_link is against UR's base), with a {GRIPPER_M} m gripper. The
        joints, and the DH table of the arm, are the same:"""
    )
    with bullet.BulletArm(mounted) as arm:
        truth = np.stack([arm.fk(q) for q in Q])
    pos, _ = spatial.pose_error(robot.fkine(Q), truth)
    nr.show_value("table alone vs the URDF in PyBullet, max", pos.max(), "m")
    nr.check(pos.min() > 0.1, "without base and tool every pose misses by > 0.1 m")
    result = urdf.import_urdf(text, tip="tool0")
    nr.say(
        """sandbox.urdf.from_urdf (and 'sandbox import-urdf FILE.urdf') reads
        the joint axes of the URDF as lines in space, puts DH frames on their
        common normals and returns the table together with the base and tool
        transforms that make its FK equal the URDF's:"""
    )
    nr.block("\n".join(f"- {c}" for c in result.choices))
    for key in ("base", "tool"):
        xyz, rpy = tables.xyz_rpy_from_pose(getattr(result.robot, key))
        nr.show_value(f"extracted {key} xyz", xyz, "m")
        nr.show_value(f"extracted {key} rpy", units.deg_from_rad(rpy), "deg")
    got = result.robot
    nr.say(
        """Joint 1 is not on the root's z axis (the pedestal is off-centre), so
        frame 0 is frame 1 at q = 0: d1 moved into the base. The gripper lies
        on the last axis, so it went into d6 and the tool is the identity."""
    )
    nr.check(
        abs(got.base[2, 3] - PEDESTAL_XYZ[2] - robot.links[0].d) < DOUBLE_ATOL
        and abs(got.links[5].d - robot.links[5].d - GRIPPER_M) < DOUBLE_ATOL,
        "base height = pedestal + d1, and d6 = flange + gripper",
    )
    pos, rot = spatial.pose_error(got.fkine(Q), truth)
    nr.show_value("extracted table + base + tool vs PyBullet, max", pos.max(), "m")
    nr.check(
        pos.max() < DOUBLE_ATOL and rot.max() < DOUBLE_ATOL,
        "with the extracted base and tool the mismatch is gone (double precision)",
    )
    arm_only = urdf.from_urdf(text, root="link0", tip="link6")
    rows = [(lk.a, lk.alpha, lk.d, lk.theta) for lk in arm_only.links]
    want = [(lk.a, lk.alpha, lk.d, lk.theta) for lk in robot.links]
    nr.say(
        """Cut at the links that are DH frames 0 and 6 of the arm, the same
        URDF gives back the UR5 table itself, with no base and no tool. A DH
        table is not unique (signs, where frame 0 sits): what must agree is
        FK, which from_urdf checks before it returns."""
    )
    nr.check(
        np.allclose(rows, want, rtol=0, atol=DOUBLE_ATOL)
        and np.array_equal(arm_only.base, np.eye(4)),
        "link0 -> link6 of the URDF is UR's table, row for row",
    )


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_table_urdf_pybullet(nr)
    step_2_single_vs_double_precision(nr)
    step_3_link_frame_vs_centre_of_mass(nr)
    step_4_vendor_urdf_vs_published_table(nr)
    step_5_debugging_checklist(nr)
    step_6_urdf_back_to_dh(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
