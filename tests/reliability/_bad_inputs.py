"""The bad-input matrix of the command line: every command, the classic mistakes.

Each :class:`CliCase` is an argv (with ``{name}`` placeholders for the files
that :func:`make_files` writes), the exit code docs/contract.md asks for
(2 bad input, 1 a failed verdict, 0 a warning that still runs) and a regular
expression the one stderr line must match, so that "answered correctly" means
the message names the problem, not only that the code was right.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from sandbox.tables import _robot_files

#: Eight bytes of a real PNG signature and a header chunk: a picture, not a table.
PNG_BYTES = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01"

UR5_TEXT = _robot_files()["ur5"].read_text(encoding="utf-8")
UR5_HEADER = "q1,q2,q3,q4,q5,q6"
PANDA_HEADER = "q1,q2,q3,q4,q5,q6,q7"
M_UR5 = """% UR5, Corke's toolbox style
L(1) = Link('d', 0.089159, 'a', 0, 'alpha', pi/2);
L(2) = Link('d', 0, 'a', -0.425, 'alpha', 0);
L(3) = Link('d', 0, 'a', -0.39225, 'alpha', 0);
L(4) = Link('d', 0.10915, 'a', 0, 'alpha', pi/2);
L(5) = Link('d', 0.09465, 'a', 0, 'alpha', -pi/2);
L(6) = Link('d', 0.0823, 'a', 0, 'alpha', 0);
ur5 = SerialLink(L, 'name', 'UR5');
"""


def _urdf(joints: str, links: str = "a b c") -> str:
    """A small URDF: the links named, the joints given as XML."""
    body = "".join(f'<link name="{name}"/>' for name in links.split())
    return f'<?xml version="1.0"?>\n<robot name="bad">{body}{joints}</robot>\n'


def _joint(name: str, parent: str, child: str, kind: str = "revolute") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
        f'<child link="{child}"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )


URDF_CHAIN = _joint("j1", "a", "b") + _joint("j2", "b", "c")
URDF_BAD = {
    "urdf_notxml": ("notxml.urdf", "robot: ur5\njoints: 6\n"),
    "urdf_nojoints": ("nojoints.urdf", _urdf("")),
    "urdf_cycle": (
        "cycle.urdf",
        _urdf(_joint("j1", "a", "b") + _joint("j2", "b", "a"), "a b"),
    ),
    "urdf_loop": (
        "loop.urdf",
        _urdf(URDF_CHAIN + _joint("j3", "a", "c")),
    ),
    "urdf_missing_link": ("missing_link.urdf", _urdf(_joint("j1", "a", "zz"), "a")),
    "urdf_branching": (
        "branching.urdf",
        _urdf(URDF_CHAIN + _joint("j3", "b", "d"), "a b c d"),
    ),
    "urdf_floating": (
        "floating.urdf",
        _urdf(_joint("free", "a", "b", "floating") + _joint("j2", "b", "c")),
    ),
    "urdf_only_fixed": (
        "only_fixed.urdf",
        _urdf(_joint("f1", "a", "b", "fixed") + _joint("f2", "b", "c", "fixed")),
    ),
}


@dataclass(frozen=True)
class CliCase:
    id: str
    argv: tuple[str, ...]
    code: int
    match: str  # regex the first stderr line must match (case-insensitive)

    def expand(self, files: dict[str, Path]) -> list[str]:
        return [a.format(**{k: str(v) for k, v in files.items()}) for a in self.argv]


def make_files(folder: Path) -> dict[str, Path]:
    """Write every broken (and a few good) input files; return name -> path."""
    folder.mkdir(parents=True, exist_ok=True)
    texts = {
        "empty_toml": ("empty.toml", ""),
        "truncated_toml": ("truncated.toml", UR5_TEXT[: len(UR5_TEXT) // 2 + 7]),
        "reversed_toml": (
            "reversed.toml",
            UR5_TEXT.replace('qlim = ["-2*pi", "2*pi"]', 'qlim = ["2*pi", "-2*pi"]', 1),
        ),
        "nan_toml": ("nan.toml", UR5_TEXT.replace("d = 0.089159", "d = nan", 1)),
        "inf_toml": ("inf.toml", UR5_TEXT.replace("a = -0.425", "a = inf", 1)),
        "string_toml": (
            "string.toml",
            UR5_TEXT.replace("a = -0.425", 'a = "minus 0.425"', 1),
        ),
        "deg_toml": (
            "deg.toml",
            UR5_TEXT.replace('alpha = "pi/2"', 'alpha = "90deg"', 1),
        ),
        "badconv_toml": (
            "badconv.toml",
            UR5_TEXT.replace('convention = "standard"', 'convention = "sdh"', 1),
        ),
        "nolinks_toml": ("nolinks.toml", 'name = "x"\nconvention = "standard"\n'),
        "rad90_toml": (
            "rad90.toml",
            UR5_TEXT.replace('alpha = "pi/2"', "alpha = 90", 1),
        ),
        "wp_degrees_wide": (  # within +-4 pi limits, but degrees all the same
            "wp_degrees_wide.csv",
            f"{UR5_HEADER}\n0,0,0,0,0,0\n0,0,0,0,0,9\n",
        ),
        "wide_toml": (
            "wide.toml",
            UR5_TEXT.replace('qlim = ["-2*pi", "2*pi"]', 'qlim = ["-4*pi", "4*pi"]'),
        ),
        "mm_in_m_toml": (
            "mm_in_m.toml",
            UR5_TEXT.replace("d = 0.089159", "d = 89.159", 1),
        ),
        "wp_good": ("good.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n0.5,-0.5,0.5,0,0,0\n"),
        "wp_panda": (
            "panda.csv",
            f"{PANDA_HEADER}\n0,0,0,-1.5,0,1.5,0\n0.5,0.3,0,-1.2,0,1.8,0.3\n",
        ),
        "wp_empty": ("wp_empty.csv", ""),
        "wp_header": ("wp_header.csv", "a,b,c,d,e,f\n0,0,0,0,0,0\n1,1,1,1,1,1\n"),
        "wp_noheader": ("wp_noheader.csv", "0,0,0,0,0,0\n1,1,1,1,1,1\n"),
        "wp_short": ("wp_short.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n1,1,1,1,1\n"),
        "wp_nan": ("wp_nan.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n1,nan,1,1,1,1\n"),
        "wp_inf": ("wp_inf.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n1,1,inf,1,1,1\n"),
        "wp_text": ("wp_text.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n1,one,1,1,1,1\n"),
        "wp_one": ("wp_one.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n"),
        "wp_degrees": (
            "wp_degrees.csv",
            f"{UR5_HEADER}\n0,0,0,0,0,0\n90,-45,30,0,0,0\n",
        ),
        "wp_panda_outside": (
            "panda_outside.csv",
            f"{PANDA_HEADER}\n0,0,0,-1.5,0,1.5,0\n3.5,0,0,-1.5,0,1.5,0\n",
        ),
        "wp_truncated": ("wp_truncated.csv", f"{UR5_HEADER}\n0,0,0,0,0,0\n0.5,-0."),
        "student_syntax": ("syntax.py", "def link_transform(a, alpha, d, theta)\n"),
        "student_nofunc": ("nofunc.py", "def something_else():\n    return 1\n"),
        "student_empty": ("student_empty.py", ""),
        "latin1_toml": ("latin1.toml", None),
        "latin1_csv": ("latin1.csv", None),
        "dupkey_toml": (
            "dupkey.toml",
            UR5_TEXT.replace("a = -0.425", "a = -0.425\na = 1", 1),
        ),
        "equal_qlim_toml": (
            "equal_qlim.toml",
            UR5_TEXT.replace('qlim = ["-2*pi", "2*pi"]', "qlim = [1.0, 1.0]", 1),
        ),
        "qlim3_toml": (
            "qlim3.toml",
            UR5_TEXT.replace('qlim = ["-2*pi", "2*pi"]', "qlim = [-1, 0, 1]", 1),
        ),
        "typo_toml": (
            "typo.toml",
            UR5_TEXT.replace('alpha = "pi/2"', 'alhpa = "pi/2"', 1),
        ),
        "m_ur5": ("ur5.m", M_UR5),
        "m_empty": ("empty.m", ""),
        "m_garbage": ("garbage.m", "L(1) = Link([0 0 0 pi/2]\nrobot = SerialLink(\n"),
        "m_noarm": ("noarm.m", "x = 1;\ny = 2;\n"),
        **URDF_BAD,
        "m_syms": ("syms.m", "syms a1 real\nr = SerialLink(Link('a', a1));\n"),
        "m_calls": ("p8.m", "mdl_puma560;\np8 = SerialLink(p560);\n"),
        "m_opaque": (
            "opaque.m",
            "r0 = SerialLink(Link('a', 1));\nT = r0.fkine(0);\n"
            "r = SerialLink(Link('d', T.t(3)));\n",
        ),
        "m_two": (
            "two.m",
            "a = SerialLink(Link('a', 1));\nb = SerialLink(Link('a', 2));\n",
        ),
    }
    files = {key: folder / name for key, (name, _) in texts.items()}
    for key, (_, text) in texts.items():
        if text is not None:
            files[key].write_text(text, encoding="utf-8")
    files["latin1_toml"].write_bytes(
        UR5_TEXT.replace("UR5", "UR5 \xe9t\xe9").encode("latin-1")
    )
    files["latin1_csv"].write_bytes(
        f"{UR5_HEADER}\n0,0,0,0,0,0\n\xe9,0,0,0,0,0\n".encode("latin-1")
    )
    for key, name in (
        ("png", "robot.png"),
        ("png_toml", "picture.toml"),
        ("png_csv", "picture.csv"),
        ("png_py", "picture.py"),
        ("png_m", "picture.m"),
    ):
        files[key] = folder / name
        files[key].write_bytes(PNG_BYTES)
    files["dir"] = folder / "a_folder"
    files["dir"].mkdir(exist_ok=True)
    files["missing"] = folder / "missing.toml"
    files["missing_csv"] = folder / "missing.csv"
    files["missing_py"] = folder / "missing.py"
    files["missing_m"] = folder / "missing.m"
    files["out"] = folder / "out"
    files["a_file"] = folder / "a_file.txt"
    files["out_csv"] = folder / "out" / "traj.csv"
    files["a_file"].write_text("not a folder\n", encoding="utf-8")
    return files


ZERO6 = ("0",) * 6


def _c(id: str, argv: str | tuple[str, ...], code: int, match: str) -> CliCase:
    if isinstance(argv, str):
        argv = tuple(argv.split())
    return CliCase(id, argv, code, match)


CLI_CASES: list[CliCase] = [
    # -- no command, unknown command, unknown flag --------------------------------
    _c("no-command-flag", "--nope", 2, r"unrecognized arguments|--nope"),
    _c("unknown-command", "fkk ur5", 2, r"invalid choice: 'fkk'"),
    # -- robots / show -----------------------------------------------------------
    _c("robots-extra-arg", "robots ur5", 2, r"unrecognized arguments: ur5"),
    _c("robots-bad-flag", "robots --jsn", 2, r"unrecognized arguments: --jsn"),
    _c("show-unknown", "show ur6", 2, r"unknown robot 'ur6'.*ur5"),
    _c("show-missing-file", "show {missing}", 2, r"missing\.toml: no such file"),
    _c("show-dir", "show {dir}", 2, r"a_folder: is a folder"),
    _c("show-png", "show {png}", 2, r"robot\.png.*(not a text file|TOML)"),
    _c("show-png-toml", "show {png_toml}", 2, r"picture\.toml.*(not a text|TOML)"),
    _c("show-empty", "show {empty_toml}", 2, r"empty\.toml.*(links|convention|empty)"),
    _c("show-truncated", "show {truncated_toml}", 2, r"truncated\.toml"),
    _c("show-reversed-qlim", "show {reversed_toml}", 2, r"reversed\.toml.*qlim"),
    _c(
        "show-nan",
        "show {nan_toml}",
        2,
        r"nan\.toml, links\[0\].*\.d: expected a finite number",
    ),
    _c(
        "show-inf",
        "show {inf_toml}",
        2,
        r"inf\.toml, links\[1\].*\.a: expected a finite number",
    ),
    _c(
        "show-string",
        "show {string_toml}",
        2,
        r"string\.toml, links\[1\].*\.a: expected a number",
    ),
    _c(
        "show-degrees-string",
        "show {deg_toml}",
        2,
        r"deg\.toml, links\[0\].*\.alpha: expected a number or a pi",
    ),
    _c("show-convention", "show {badconv_toml}", 2, r"badconv\.toml.*convention"),
    _c("show-no-links", "show {nolinks_toml}", 2, r"nolinks\.toml.*links"),
    # -- fk ------------------------------------------------------------------------
    _c("fk-too-few", "fk ur5 0 0 0 0 0", 2, r"6 joints, got 5 values"),
    _c("fk-too-many", "fk ur5 0 0 0 0 0 0 0", 2, r"6 joints, got 7 values"),
    _c("fk-none", "fk ur5", 2, r"required: Q"),
    _c("fk-string", "fk ur5 0 0 zero 0 0 0", 2, r"invalid float value: 'zero'"),
    _c("fk-config", "fk ur5 qx", 2, r"'qx' is neither joint values nor a named config"),
    _c("fk-nan", "fk ur5 0 nan 0 0 0 0", 2, r"finite"),
    _c("fk-inf", "fk ur5 0 0 0 inf 0 0", 2, r"finite"),
    _c("fk-degrees", "fk ur5 90 -45 30 0 0 0", 0, r"looks like degrees.*--deg"),
    _c("fk-unknown-robot", ("fk", "uR-5", *ZERO6), 2, r"unknown robot 'uR-5'"),
    _c("fk-png-robot", ("fk", "{png}", *ZERO6), 2, r"robot\.png"),
    _c("fk-dir-robot", ("fk", "{dir}", *ZERO6), 2, r"is a folder"),
    _c("fk-missing-robot", ("fk", "{missing}", *ZERO6), 2, r"no such file"),
    _c("fk-truncated-robot", ("fk", "{truncated_toml}", *ZERO6), 2, r"truncated"),
    _c("fk-reversed-robot", ("fk", "{reversed_toml}", *ZERO6), 2, r"qlim"),
    # -- ik ------------------------------------------------------------------------
    _c("ik-unreachable", "ik ur5 --xyz 5 0 0 --rpy 0 0 0", 1, r"unreachable"),
    _c("ik-xyz-count", "ik ur5 --xyz 0.3 0.1 --rpy 0 0 0", 2, r"--xyz.*3 arguments"),
    _c("ik-xyz-string", "ik ur5 --xyz a b c --rpy 0 0 0", 2, r"invalid float"),
    _c("ik-xyz-nan", "ik ur5 --xyz nan 0 0 --rpy 0 0 0", 2, r"finite|nan"),
    _c("ik-rpy-inf", "ik ur5 --xyz 0.3 0.1 0.2 --rpy 0 inf 0", 2, r"finite|inf"),
    _c("ik-no-target", "ik ur5", 2, r"--xyz|required"),
    _c(
        "ik-method",
        "ik ur5 --xyz 0.3 0.1 0.2 --rpy 0 0 0 --method magic",
        2,
        r"invalid choice: 'magic'",
    ),
    _c("ik-tol-negative", "ik ur5 --xyz 0.3 0.1 0.2 --rpy 0 0 0 --tol -1", 2, r"--tol"),
    _c(
        "ik-no-closed-form",
        "ik panda --xyz 0.3 0.1 0.5 --rpy 3.14 0 0 --method analytic",
        2,
        r"closed.form",
    ),
    _c(
        "ik-unknown-robot",
        "ik ur55 --xyz 0.3 0.1 0.2 --rpy 0 0 0",
        2,
        r"unknown robot 'ur55'",
    ),
    # -- urdf ----------------------------------------------------------------------
    _c("urdf-unknown", "urdf pumma", 2, r"unknown robot 'pumma'.*puma"),
    _c("urdf-no-robot", "urdf", 2, r"expected ROBOT"),
    _c("urdf-out-dir", "urdf ur5 -o {dir}", 2, r"folder"),
    _c("urdf-out-under-file", "urdf ur5 -o {a_file}/x.urdf", 2, r"a_file\.txt"),
    _c("urdf-all-no-out", "urdf --all", 2, r"-o DIR"),
    _c("urdf-all-out-file", "urdf --all -o {a_file}", 2, r"not a folder"),
    # -- compare -------------------------------------------------------------------
    _c("compare-samples-zero", "compare ur5 --samples 0", 2, r"--samples"),
    _c("compare-samples-negative", "compare ur5 --samples -5", 2, r"--samples"),
    _c("compare-samples-text", "compare ur5 --samples many", 2, r"invalid int"),
    _c("compare-unknown", "compare ur4 --samples 2", 2, r"unknown robot 'ur4'"),
    _c("compare-urdf-alone", "compare panda --urdf x.urdf", 2, r"--link"),
    _c(
        "compare-urdf-missing",
        "compare panda --urdf {missing} --link l",
        2,
        r"missing\.toml",
    ),
    _c(
        "compare-urdf-png",
        "compare panda --urdf {png} --link panda_link8",
        2,
        r"robot\.png",
    ),
    # -- plot ----------------------------------------------------------------------
    _c("plot-no-output", "plot ur5 0 0 0 0 0 0", 2, r"-o"),
    _c("plot-not-png", "plot ur5 0 0 0 0 0 0 -o {out}/arm.txt", 2, r"\.png"),
    _c("plot-count", "plot ur5 0 0 0 0 0 -o {out}/arm.png", 2, r"6 joints, got 5"),
    _c("plot-nan", "plot ur5 0 0 nan 0 0 0 -o {out}/arm.png", 2, r"finite"),
    _c("plot-string", "plot ur5 0 0 x 0 0 0 -o {out}/arm.png", 2, r"invalid float"),
    _c(
        "plot-under-file", "plot ur5 0 0 0 0 0 0 -o {a_file}/arm.png", 2, r"a_file\.txt"
    ),
    _c("plot-out-is-dir", "plot ur5 0 0 0 0 0 0 -o {dir}", 2, r"\.png|folder"),
    _c("plot-solutions-no-target", "plot ur5 --solutions -o {out}/s.png", 2, r"--xyz"),
    _c(
        "plot-xyz-without-solutions",
        "plot ur5 0 0 0 0 0 0 --xyz 0 0 0 --rpy 0 0 0 -o {out}/s.png",
        2,
        r"--solutions",
    ),
    _c(
        "plot-unreachable",
        "plot ur5 --solutions --xyz 5 0 0 --rpy 0 0 0 -o {out}/u.png",
        1,
        r"unreachable",
    ),
    _c("plot-png-robot", "plot {png} 0 -o {out}/arm.png", 2, r"robot\.png"),
    _c("plot-html-not-html", "plot ur5 0 0 0 0 0 0 --html {out}/a.htm", 2, r"\.html"),
    _c(
        "plot-html-both",
        "plot ur5 0 0 0 0 0 0 --frames both --html {out}/a.html",
        2,
        r"one convention",
    ),  # fmt: skip
    # -- teach (refused before any window opens, so no display is needed) ---------
    _c("teach-count", "teach ur5 0 0", 2, r"6 joints, got 2"),
    _c("teach-frames-zero", "teach ur5 --frames 0", 2, r"--frames must be a positive"),
    _c("teach-shot-not-png", "teach ur5 --screenshot {out}/a.jpg", 2, r"\.png"),
    _c("teach-rpy-alone", "teach ur5 --rpy 0 0 0", 2, r"--target"),
    _c("teach-outside-limits", "teach panda 0 0 0 0 0 0 0", 2, r"joint limits"),
    _c("teach-robot-missing", "teach nosuch", 2, r"nosuch"),
    # -- traj ----------------------------------------------------------------------
    _c(
        "traj-missing-csv",
        "traj ur5 {missing_csv} --vmax 1 --amax 2",
        2,
        r"missing\.csv",
    ),
    _c("traj-dir-csv", "traj ur5 {dir} --vmax 1 --amax 2", 2, r"a_folder"),
    _c("traj-png-csv", "traj ur5 {png_csv} --vmax 1 --amax 2", 2, r"picture\.csv"),
    _c("traj-empty-csv", "traj ur5 {wp_empty} --vmax 1 --amax 2", 2, r"empty"),
    _c(
        "traj-bad-header",
        "traj ur5 {wp_header} --vmax 1 --amax 2",
        2,
        r"wp_header\.csv, line 1.*header",
    ),
    _c(
        "traj-no-header",
        "traj ur5 {wp_noheader} --vmax 1 --amax 2",
        2,
        r"line 1.*header",
    ),
    _c(
        "traj-short-row",
        "traj ur5 {wp_short} --vmax 1 --amax 2",
        2,
        r"line 3: expected 6 values, got 5",
    ),
    _c("traj-truncated", "traj ur5 {wp_truncated} --vmax 1 --amax 2", 2, r"line 3"),
    _c("traj-nan", "traj ur5 {wp_nan} --vmax 1 --amax 2", 2, r"line 3, column q2"),
    _c("traj-inf", "traj ur5 {wp_inf} --vmax 1 --amax 2", 2, r"line 3, column q3"),
    _c(
        "traj-text",
        "traj ur5 {wp_text} --vmax 1 --amax 2",
        2,
        r"line 3, column q2.*'one'",
    ),
    _c("traj-one-waypoint", "traj ur5 {wp_one} --vmax 1 --amax 2", 2, r"waypoint|two"),
    _c("traj-degrees", "traj ur5 {wp_degrees} --vmax 1 --amax 2", 2, r"limit|deg"),
    _c("traj-outside-limits", "traj panda {wp_panda_outside}", 2, r"limit"),
    _c("traj-wrong-robot", "traj panda {wp_good}", 2, r"header"),
    _c("traj-no-limits", "traj ur5 {wp_good}", 2, r"vmax|limit"),
    _c(
        "traj-video-not-gif",
        "traj ur5 {wp_good} --vmax 1 --video {out}/v.mp4",
        2,
        r"\.gif",
    ),  # fmt: skip
    _c("traj-shot-without-gui", "traj ur5 {wp_good} --vmax 1 --frames 3", 2, r"--gui"),
    _c("traj-vmax-zero", "traj ur5 {wp_good} --vmax 0 --amax 2", 2, r"vmax"),
    _c("traj-vmax-negative", "traj ur5 {wp_good} --vmax -1 --amax 2", 2, r"vmax"),
    _c("traj-vmax-nan", "traj ur5 {wp_good} --vmax nan --amax 2", 2, r"vmax"),
    _c("traj-amax-inf", "traj ur5 {wp_good} --vmax 1 --amax inf", 2, r"amax"),
    _c(
        "traj-vmax-count", "traj ur5 {wp_good} --vmax 1 2 3 --amax 2", 2, r"vmax.*(6|3)"
    ),
    _c("traj-rate-zero", "traj ur5 {wp_good} --vmax 1 --amax 2 --rate 0", 2, r"--rate"),
    _c("traj-jmax-zero", "traj ur5 {wp_good} --vmax 1 --amax 2 --jmax 0", 2, r"jmax"),
    _c(
        "traj-jmax-count",
        "traj ur5 {wp_good} --vmax 1 --amax 2 --jmax 10 20",
        2,
        r"jmax needs 1 or 6",
    ),
    _c(
        "traj-ruckig-no-jmax",
        "traj ur5 {wp_good} --vmax 1 --amax 2 --baseline ruckig",
        2,
        r"--baseline ruckig needs jerk limits",
    ),
    _c(
        "traj-counts-negative",
        "traj ur5 {wp_good} --vmax 1 --amax 2 --counts-per-rev -4096",
        2,
        r"--counts-per-rev",
    ),
    _c(
        "traj-out-under-file",
        "traj ur5 {wp_good} --vmax 1 --amax 2 -o {a_file}/t.csv",
        2,
        r"a_file\.txt",
    ),
    _c(
        "traj-plot-not-png",
        "traj ur5 {wp_good} --vmax 1 --amax 2 --plot {out}/t.txt",
        2,
        r"\.png",
    ),
    # -- lesson --------------------------------------------------------------------
    _c("lesson-unknown-number", "lesson 99", 2, r"no lesson '99'"),
    _c("lesson-unknown-name", "lesson units_and_stuff", 2, r"no lesson"),
    _c("lesson-out-is-file", "lesson 1 --quick --out {a_file}", 2, r"not a folder"),
    _c("lesson-seed-text", "lesson 1 --seed abc", 2, r"invalid int"),
    # -- grade ---------------------------------------------------------------------
    _c("grade-unknown-exercise", "grade link-sdhh {student_nofunc}", 2, r"link-sdhh"),
    _c("grade-missing-file", "grade link-sdh {missing_py}", 2, r"missing\.py"),
    _c("grade-syntax-error", "grade link-sdh {student_syntax}", 2, r"syntax"),
    _c(
        "grade-missing-function",
        "grade link-sdh {student_nofunc}",
        2,
        r"link_transform",
    ),
    _c("grade-empty-file", "grade link-sdh {student_empty}", 2, r"link_transform"),
    _c("grade-png", "grade link-sdh {png_py}", 2, r"picture\.py"),
    _c("grade-no-args", "grade", 2, r"EXERCISE"),
    _c(
        "grade-timeout-negative",
        "grade link-sdh {student_nofunc} --timeout -1",
        2,
        r"--timeout|time",
    ),
    # -- import-matlab -------------------------------------------------------------
    _c("matlab-missing", "import-matlab {missing_m}", 2, r"missing\.m.*no such"),
    _c("matlab-dir", "import-matlab {dir}", 2, r"a_folder"),
    _c("matlab-empty", "import-matlab {m_empty}", 2, r"empty\.m"),
    _c("matlab-png", "import-matlab {png_m}", 2, r"picture\.m"),
    _c("matlab-garbage", "import-matlab {m_garbage}", 2, r"garbage\.m, line \d+"),
    _c("matlab-no-arm", "import-matlab {m_noarm}", 2, r"noarm\.m"),
    _c("matlab-syms", "import-matlab {m_syms}", 2, r"syms\.m, line 1: symbolic models"),
    _c("matlab-calls-model", "import-matlab {m_calls}", 2, r"calls .*mdl_puma560"),
    _c(
        "matlab-opaque-in-arm",
        "import-matlab {m_opaque}",
        2,
        r"opaque\.m, line 3: .*cannot compute \(fkine\(\.\.\.\) of the arm, line 2\)",
    ),
    _c("matlab-several-arms", "import-matlab {m_two}", 2, r"several robots .*'a', 'b'"),
    # -- one file kind given for another, odd encodings -----------------------------
    _c("show-csv-as-table", "show {wp_good}", 2, r"good\.csv"),
    _c("show-latin1", "show {latin1_toml}", 2, r"latin1\.toml.*(text|UTF)"),
    _c("show-duplicate-key", "show {dupkey_toml}", 2, r"dupkey\.toml"),
    _c("show-qlim-count", "show {qlim3_toml}", 2, r"qlim3\.toml.*qlim"),
    _c("show-unknown-key", "show {typo_toml}", 2, r"typo\.toml.*alhpa"),
    _c("fk-huge", "fk ur5 1e400 0 0 0 0 0", 2, r"finite"),
    _c("fk-csv-robot", ("fk", "{wp_good}", *ZERO6), 2, r"good\.csv"),
    _c(
        "traj-table-as-csv",
        "traj ur5 {truncated_toml} --vmax 1 --amax 2",
        2,
        r"truncated\.toml.*header",
    ),
    _c("traj-latin1", "traj ur5 {latin1_csv} --vmax 1 --amax 2", 2, r"latin1\.csv"),
    _c(
        "traj-counts-nan",
        "traj ur5 {wp_good} --vmax 1 --amax 2 --counts-per-rev nan",
        2,
        r"--counts-per-rev",
    ),
    _c(
        "traj-out-is-dir",
        "traj ur5 {wp_good} --vmax 1 --amax 2 -o {dir}",
        2,
        r"a_folder",
    ),
    _c("grade-csv-as-student", "grade link-sdh {wp_good}", 2, r"good\.csv"),
    _c("grade-empty-folder", "grade link-sdh {dir}", 2, r"a_folder|submission"),
    _c(
        "grade-timeout-nan",
        "grade link-sdh {student_nofunc} --timeout nan",
        2,
        r"--timeout|time",
    ),
    _c("matlab-csv", "import-matlab {wp_good}", 2, r"good\.csv"),
    _c(
        "matlab-out-under-file",
        "import-matlab {m_ur5} -o {a_file}/x.toml",
        2,
        r"a_file\.txt",
    ),
    _c("matlab-out-is-dir", "import-matlab {m_ur5} -o {dir}", 2, r"a_folder"),
    _c("lesson-negative", "lesson -3", 2, r"-3"),
    # -- second round: verdicts, oracles, empty names --------------------------------
    _c(
        "ik-numeric-unreachable",
        "ik ur5 --xyz 5 0 0 --rpy 0 0 0 --method numeric",
        1,
        r"unreachable|beyond|fail",
    ),
    _c(
        "ik-json-unreachable",
        "ik ur5 --xyz 5 0 0 --rpy 0 0 0 --json",
        1,
        r'"solutions": \[\]',
    ),
    _c(
        "ik-all-unreachable",
        "ik panda --xyz 3 0 0 --rpy 0 0 0 --method all",
        1,
        r"unreachable|beyond|fail",
    ),
    _c(
        "compare-vendor-missing",
        "compare panda --urdf pybullet_data:nonexistent/arm.urdf --link l",
        2,
        r"nonexistent",
    ),
    _c(
        "compare-vendor-link",
        "compare panda --urdf pybullet_data:franka_panda/panda.urdf --link nope",
        2,
        r"nope",
    ),
    _c(
        "traj-plot-under-file",
        "traj panda {wp_panda} --plot {a_file}/t.png",
        2,
        r"a_file\.txt",
    ),
    _c("lesson-out-png", "lesson all --quick --out {png}", 2, r"not a folder"),
    _c("fk-empty-robot", ("fk", "", *ZERO6), 2, r"built-in name.*got ''"),
    _c("show-empty-robot", ("show", " "), 2, r"built-in name.*got ' '"),
    _c("urdf-png-robot", "urdf {png}", 2, r"robot\.png"),
    _c(
        "plot-frames",
        "plot ur5 0 0 0 0 0 0 --frames xyz -o {out}/f.png",
        2,
        r"invalid choice: 'xyz'",
    ),
    _c("matlab-robot-unknown", "import-matlab {m_ur5} --robot puma", 2, r"puma"),
    _c("show-convention-flag", "show ur5 --convention sdh", 2, r"sdh"),
    # -- import-urdf -------------------------------------------------------------
    _c("import-urdf-missing", "import-urdf {out}/none.urdf", 2, r"none\.urdf"),
    _c("import-urdf-not-xml", "import-urdf {urdf_notxml}", 2, r"expected XML"),
    _c("import-urdf-png", "import-urdf {png}", 2, r"robot\.png.*(XML|UTF-8)"),
    _c("import-urdf-no-joints", "import-urdf {urdf_nojoints}", 2, r"no <joint>"),
    _c("import-urdf-cycle", "import-urdf {urdf_cycle}", 2, r"cycle"),
    _c("import-urdf-loop", "import-urdf {urdf_loop}", 2, r"link 'c'.*two.*loop"),
    _c(
        "import-urdf-missing-link",
        "import-urdf {urdf_missing_link}",
        2,
        r"'zz'.*not defined",
    ),
    _c(
        "import-urdf-branching",
        "import-urdf {urdf_branching}",
        2,
        r"--tip LINK, one of: c, d",
    ),
    _c(
        "import-urdf-floating",
        "import-urdf {urdf_floating}",
        2,
        r"joint 'free'.*floating",
    ),
    _c("import-urdf-only-fixed", "import-urdf {urdf_only_fixed}", 2, r"only fixed"),
    _c("import-urdf-tip", "import-urdf {urdf_branching} --tip e", 2, r"--tip 'e'"),
    _c(
        "import-urdf-root-below",
        "import-urdf {urdf_branching} --root c --tip d",
        2,
        r"--root 'c' above --tip 'd'",
    ),
    _c(
        "import-urdf-convention",
        "import-urdf {urdf_branching} --tip c --convention craig",
        2,
        r"invalid choice: 'craig'",
    ),
    _c(
        "import-urdf-out-under-file",
        "import-urdf {urdf_branching} --tip c -o {a_file}/arm.toml",
        2,
        r"a_file\.txt",
    ),
    # -- bench ---------------------------------------------------------------------
    _c(
        "bench-only",
        "bench --quick --only everything",
        2,
        r"invalid choice: 'everything'",
    ),
    _c("bench-extra", "bench ur5", 2, r"unrecognized arguments: ur5"),
    # -- the units policy at every door (warn; --strict anywhere makes it exit 2)
    _c(
        "show-alpha-90-rad",
        "show {rad90_toml}",
        0,
        r"alpha = 90 rad .*looks like degrees.*angle = \"deg\" under \[units\]",
    ),
    _c(
        "show-alpha-90-strict",
        "show {rad90_toml} --strict",
        2,
        r"rad90\.toml, links\[0\] \(joint 1\)\.alpha = 90 rad",
    ),
    _c(
        "show-d-mm-in-m",
        "show {mm_in_m_toml}",
        0,
        r"d = 89\.159 m .*millimetres.*length = \"mm\" under \[units\]",
    ),
    _c(
        "ik-rpy-degrees",
        "ik ur5 --xyz 0.3 0.2 0.4 --rpy 180 0 0",
        0,
        r"--rpy roll = 180 rad .*looks like degrees.*--deg",
    ),
    _c(
        "ik-xyz-mm",
        "ik ur5 --xyz 300 200 400 --rpy 0 0 0",
        1,
        r"--xyz distance from the base = 538\.516 m .*millimetres.*give metres",
    ),
    _c(
        "ik-xyz-mm-strict",
        "--strict ik ur5 --xyz 300 200 400 --rpy 0 0 0",
        2,
        r"538\.516 m .*millimetres",
    ),
    _c(
        "fk-degrees-strict",
        "fk ur5 90 -45 30 0 0 0 --strict",
        2,
        r"q1 = 90 rad .*--deg",
    ),
    _c(
        "ik-unreachable-reason",
        "ik ur5 --xyz 3 0 0 --rpy 0 0 0",
        1,
        r"target 1\.8\d m beyond reach \(3 m from the base",
    ),
    _c(
        "traj-degrees-within-limits",
        "traj {wide_toml} {wp_degrees_wide} --vmax 1 --amax 2 -o {out_csv}",
        0,
        r"wp_degrees_wide\.csv, line 3, column q6 = 9 rad .*--deg",
    ),
    # -- CLI habits: names in any case, suggestions for typos
    _c("show-upper-case-name", "show UR5", 0, r"UR5 +\(6 joints"),
    _c("command-typo", "iks ur5", 2, r"invalid choice: 'iks'.*did you mean 'ik'\?"),
    _c(
        "grade-exercise-typo",
        "grade fkin {wp_good}",
        2,
        r"unknown exercise 'fkin' \(did you mean 'fkine'\?\)",
    ),
]

IDS = [case.id for case in CLI_CASES]
assert len(set(IDS)) == len(IDS), "duplicate case ids"


def verdict(case: CliCase, code: object, out: str, err: str) -> str:
    """Empty when the command answered ``case`` correctly, else what was wrong.

    Bad input (2): exactly one line on stderr, matching, no traceback.  A
    failed verdict (1) or a warning (0): the text matches somewhere in the
    output, no traceback.
    """
    if code != case.code:
        return f"exit {code!r}, expected {case.code}"
    if "Traceback" in err:
        return "a traceback on stderr"
    if case.code == 2:
        lines = err.strip().splitlines()
        if len(lines) != 1:
            return f"{len(lines)} lines on stderr, expected 1: {err!r}"
        text = lines[0]
    else:
        text = out + err
    if re.search(case.match, text, re.IGNORECASE) is None:
        return f"message does not match {case.match!r}: {text[-300:]!r}"
    return ""
