"""Lesson 1: Radians everywhere.

Learning goals
--------------
1. Convert units once, at the boundary (table files, CLI flags, encoder
   counts), and keep metres and radians everywhere inside.
2. Recognise what degrees fed as radians do to an arm, and measure it: the
   tool lands tens of centimetres away, with no error message.
3. Read encoder counts with the gear ratio and round to the nearest count:
   ``int()`` truncation is a bias of half a count that always points at zero.

MATLAB habit being unlearned
----------------------------
Sprinkling ``*pi/180`` and ``deg2rad`` through the code wherever a number
"looks like degrees", and storing tables in whatever unit the data sheet used.

Run
---
    python -m lessons.l01_units [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 1
"""

from __future__ import annotations

import re
from importlib import resources

import numpy as np
from matplotlib.figure import Figure

import sandbox
from sandbox import limits, plot, spatial, tables, units
from sandbox.lesson import Narrator

ROBOT = "ur5"
#: A joint vector as a person types it, in degrees.
Q_READY_DEG = (30.0, -60.0, 60.0, -90.0, -90.0, 0.0)
#: Random configurations for the degree-as-radian statistics.
N_CONFIGS = 2000
#: Random angles for the truncation bias (quick mode uses a tenth).
N_ANGLES = 200_000
#: An encoder of 4096 counts per motor turn behind a 100:1 gearbox.
COUNTS_PER_REV = 4096
GEAR_RATIO = 100.0
#: The [units] block of a table file: its header line up to the next table.
UNITS_BLOCK = re.compile(r"^\[units\]\n(?:[^\[\n].*\n|\n)*", re.MULTILINE)


def step_1_units_at_the_boundary(nr: Narrator) -> None:
    nr.step("Units at the boundary: degrees in, radians inside")
    robot = sandbox.load_robot(ROBOT)
    q_deg = np.array(Q_READY_DEG)
    nr.say(
        f"""A person types joint angles in degrees. We convert them exactly once,
        where they enter, with sandbox.units.rad_from_deg, and from then on the
        {robot.name} only ever sees radians. (The CLI does the same:
        'sandbox fk {ROBOT} {" ".join(f"{v:g}" for v in q_deg)} --deg'.)"""
    )
    q = units.rad_from_deg(q_deg)
    nr.show_value("q typed", q_deg, "deg")
    nr.show_value("q inside", q, "rad")
    T = robot.fkine(q)
    nr.show_value("tool position", T[:3, 3], "m")
    revolute = ~robot.is_prismatic
    nr.check(
        units.looks_like_degrees(q_deg, revolute)
        and not units.looks_like_degrees(q, revolute),
        "the 'looks like degrees' hint flags the typed vector and not the "
        "converted one",
    )
    back = units.deg_from_rad(q)
    nr.check(
        np.max(np.abs(back - q_deg)) < 1e-12,
        "deg -> rad -> deg returns the typed values (to 1e-12 deg)",
    )


def step_2_degrees_fed_as_radians(nr: Narrator) -> None:
    nr.step("What the arm does when degrees are fed as radians")
    robot = sandbox.load_robot(ROBOT)
    q_deg = np.array(Q_READY_DEG)
    q = units.rad_from_deg(q_deg)
    T_right, T_wrong = robot.fkine(q), robot.fkine(q_deg)
    pos_err, rot_err = spatial.pose_error(T_wrong, T_right)
    nr.say(
        f"""Forget the conversion and fkine happily reads {q_deg[1]:g} as
        {q_deg[1]:g} radians: about {abs(q_deg[1]) / (2 * np.pi):.1f} turns.
        Nothing fails, nothing warns inside the library; the angle is simply a
        different one. Wrapped to [-180, 180] the joint
        angles the arm actually used were:"""
    )
    nr.show_value(
        f"{q_deg[1]:g} read as radians, in degrees", units.deg_from_rad(q_deg[1]), "deg"
    )
    wrapped = units.deg_from_rad(limits.wrap_to_pi(q_deg))
    nr.show_value("joint angles used", wrapped, "deg")
    nr.show_value("tool position error", 1000 * pos_err, "mm")
    nr.show_value("tool rotation error", units.deg_from_rad(rot_err), "deg")
    nr.check(pos_err > 0.05, "degrees fed as radians move the tool by more than 5 cm")

    n = N_CONFIGS // (10 if nr.quick else 1)
    q_rand = sandbox.dh.random_q(robot, nr.rng, size=n)
    err, _ = spatial.pose_error(
        robot.fkine(units.deg_from_rad(q_rand)), robot.fkine(q_rand)
    )
    nr.say(
        f"""One pose could be bad luck, so we repeat it for {n} random
        configurations within the joint limits."""
    )
    nr.show_value("median tool error", 1000 * np.median(err), "mm")
    nr.show_value("share within 1 mm", np.mean(err < 1e-3))
    nr.check(
        np.median(err) > 0.1,
        "over random configurations the median error exceeds 10 cm",
    )

    fig = plot.robot(
        robot,
        np.stack([q, q_deg]),
        labels=["converted to radians (right)", "degrees fed as radians"],
        title=f"{robot.name}: the same six numbers, {1000 * pos_err:.0f} mm and "
        f"{float(units.deg_from_rad(rot_err)):.0f} deg apart at the tool",
    )
    nr.save(fig, "degrees_as_radians.png", caption="Degrees fed as radians: two arms")


def step_3_tables_in_mm_and_deg(nr: Narrator) -> None:
    nr.step("Tables in millimetres and degrees: converted when the file is read")
    text = resources.files("sandbox.robots").joinpath("puma560.toml").read_text()
    nr.say(
        """The built-in Puma 560 table is written the way the data sheet prints
        it, in millimetres and degrees. Its [units] block tells the loader,
        which converts every field to metres and radians before a DHRobot
        exists. Its [units] block and its third link:"""
    )
    units_block = UNITS_BLOCK.search(text).group(0).strip()
    third_link = text.split("[[links]]")[3].strip()
    nr.block(units_block + "\n\n[[links]]\n" + third_link)
    robot_mm = sandbox.load_robot("puma560")
    robot_si = tables.loads(tables.dumps(robot_mm), where="puma560 in SI")
    nr.say("The same arm written back in metres and radians reads:")
    si_third = tables.dumps(robot_mm).split("[[links]]")[3].strip()
    nr.block(si_third)
    nr.show_value("link 3 d", robot_mm.links[2].d, "m", digits=8)
    q = sandbox.dh.random_q(robot_mm, nr.rng, size=200)
    diff = np.abs(robot_mm.fkine(q) - robot_si.fkine(q)).max()
    nr.show_value("max |T_mm/deg file - T_SI file|", diff)
    nr.check(robot_mm == robot_si, "the mm/deg table and the SI table are the same arm")
    nr.check(robot_mm.links[2].d == 0.15005, "150.05 mm reads as exactly 0.15005 m")
    nr.check(diff == 0.0, "their tool poses agree exactly at 200 random configurations")

    nr.say(
        """Now delete the [units] block, as a copy-paste into a SI-only tool
        would: millimetres are read as metres and degrees as radians."""
    )
    bare = UNITS_BLOCK.sub("", text)
    robot_bare = tables.loads(bare, where="puma560 without [units]")
    p_right = robot_mm.fkine(np.zeros(6))[:3, 3]
    p_bare = robot_bare.fkine(np.zeros(6))[:3, 3]
    nr.show_value("tool at q = 0, with [units]", p_right, "m")
    nr.show_value("tool at q = 0, [units] deleted", p_bare, "m")
    ratio = np.linalg.norm(p_bare) / np.linalg.norm(p_right)
    nr.show_value("distance ratio", ratio)
    nr.check(ratio > 100, "without [units] the tool lands over 100 times farther away")


def step_4_encoder_counts_and_gears(nr: Narrator) -> None:
    nr.step("Encoder counts and the gear ratio")
    enc = units.EncoderConverter(counts_per_rev=COUNTS_PER_REV, gear_ratio=GEAR_RATIO)
    per_rad = float(enc.counts_per_unit)
    nr.say(
        f"""The encoder sits on the motor: {COUNTS_PER_REV} counts per motor turn
        and {GEAR_RATIO:g} motor turns per joint turn, so one joint turn is
        {COUNTS_PER_REV * GEAR_RATIO:g} counts. One count is:"""
    )
    res = 1.0 / per_rad
    nr.show_value("one count", res, "rad")
    nr.show_value("one count", 3600 * units.deg_from_rad(res), "arcsec")
    robot = sandbox.load_robot(ROBOT)
    reach = np.linalg.norm(robot.fkine(units.rad_from_deg(Q_READY_DEG))[:2, 3])
    nr.show_value("tool distance from joint 1 axis", reach, "m")
    nr.show_value("tool motion per count of joint 1", 1e6 * reach * res, "um")
    q = 1.0
    counts = int(enc.counts_from_q(q))
    back = float(enc.q_from_counts(counts))
    nr.show_value("counts for q = 1 rad", counts)
    nr.show_value("read back", back, "rad", digits=10)
    nr.show_value("read-back error", (back - q) * per_rad, "counts")
    nr.check(
        abs(back - q) <= 0.5 * res,
        "rounding to the nearest count is off by <= 1/2 count",
    )
    no_gear = units.EncoderConverter(counts_per_rev=COUNTS_PER_REV, gear_ratio=1.0)
    wrong = float(no_gear.q_from_counts(counts))
    nr.say("Decode the same counts forgetting the gearbox:")
    nr.show_value("angle read without the gear ratio", wrong, "rad")
    nr.check(
        abs(wrong / back - GEAR_RATIO) < 1e-9,
        f"forgetting the gear ratio scales every angle by {GEAR_RATIO:g}",
    )


def step_5_truncation_is_a_bias(nr: Narrator) -> None:
    nr.step("Why int() truncation is a bias, and rounding is not")
    enc = units.EncoderConverter(counts_per_rev=COUNTS_PER_REV, gear_ratio=GEAR_RATIO)
    per_rad = float(enc.counts_per_unit)
    n = N_ANGLES // (10 if nr.quick else 1)
    q = nr.rng.uniform(-np.pi, np.pi, size=n)
    exact = q * per_rad  # counts as a real number
    rounded = enc.counts_from_q(q)
    truncated = exact.astype(np.int64)  # what int() does: toward zero
    nr.say(
        f"""int() drops the fraction: int(2.7) = {int(2.7)} and int(-2.7) =
        {int(-2.7)}. Both move toward zero. We convert {n} random angles to counts
        both ways and measure the error in counts, signed so that a negative
        value means 'closer to zero than the truth'."""
    )
    sign = np.sign(q)
    err_round = sign * (rounded - exact)
    err_trunc = sign * (truncated - exact)
    nr.show_value("mean error, rounding", err_round.mean(), "counts")
    nr.show_value("mean error, int()", err_trunc.mean(), "counts")
    nr.show_value("worst error, rounding", np.abs(err_round).max(), "counts", digits=6)
    nr.show_value("worst error, int()", np.abs(err_trunc).max(), "counts", digits=6)
    nr.check(abs(err_round.mean()) < 0.01, "rounding has no bias (|mean| < 0.01 count)")
    nr.check(
        abs(err_trunc.mean() + 0.5) < 0.01,
        "int() is biased by half a count toward zero (mean -0.5 +- 0.01)",
    )
    nr.check(
        np.abs(err_round).max() <= 0.5 and np.abs(err_trunc).max() < 1.0,
        "rounding errs by at most 1/2 count, int() by up to a whole count",
    )

    robot = sandbox.load_robot(ROBOT)
    m = N_CONFIGS // (10 if nr.quick else 1)
    qs = sandbox.dh.random_q(robot, nr.rng, size=m)
    T = robot.fkine(qs)
    q_round = enc.q_from_counts(enc.counts_from_q(qs))
    q_trunc = enc.q_from_counts((qs * per_rad).astype(np.int64))
    e_round, _ = spatial.pose_error(robot.fkine(q_round), T)
    e_trunc, _ = spatial.pose_error(robot.fkine(q_trunc), T)
    nr.say(f"What it does at the tool of the {robot.name}, over {m} configurations:")
    nr.show_value("mean tool error, rounding", 1e6 * e_round.mean(), "um")
    nr.show_value("mean tool error, int()", 1e6 * e_trunc.mean(), "um")
    nr.check(
        e_trunc.mean() > 1.5 * e_round.mean(),
        "int() gives a tool error over 1.5 times that of rounding",
    )

    fig = Figure(figsize=(8, 4.5))
    ax = fig.add_subplot()
    bins = np.linspace(-1.05, 0.55, 65)
    ax.hist(err_round, bins=bins, alpha=0.6, label="round to nearest", color="#1f77b4")
    ax.hist(err_trunc, bins=bins, alpha=0.6, label="int() (truncate)", color="#ff7f0e")
    for value, colour in ((err_round.mean(), "#1f77b4"), (err_trunc.mean(), "#ff7f0e")):
        ax.axvline(value, color=colour, ls="--", lw=2)
    ax.set(
        xlabel="count error, signed toward zero [counts]",
        ylabel="angles",
        title=f"{n} angles: mean error {err_round.mean():+.3f} (round) vs "
        f"{err_trunc.mean():+.3f} counts (int)",
    )
    ax.set_ylim(0, 1.3 * ax.get_ylim()[1])
    ax.legend(loc="upper center", ncol=2)
    nr.save(fig, "truncation_bias.png", caption="Count error: rounding vs int()")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_units_at_the_boundary(nr)
    step_2_degrees_fed_as_radians(nr)
    step_3_tables_in_mm_and_deg(nr)
    step_4_encoder_counts_and_gears(nr)
    step_5_truncation_is_a_bias(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
