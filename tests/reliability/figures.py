"""Count what the reliability suite tried: the figures quoted in the README.

Run from the repository root::

    python -m tests.reliability.figures            # the default (CI) profile
    python -m tests.reliability.figures --slow     # + slow fuzzing, 500 examples
    python -m tests.reliability.figures --json

It runs ``tests/reliability`` (and the MATLAB reader's fuzz tests,
``tests/matlab/test_matlab_fuzz.py``) in-process under pytest (warnings as errors,
hypothesis seed 0 so the counts repeat), then prints: bad inputs tried (CLI
and API) and the share answered correctly (exit code, one line naming the
problem, no traceback; or a failure returned as data), fuzz cases run,
property cases run, numeric IK's solved share of reachable targets on
hypothesis-generated general arms, known bugs (tests marked xfail), and
crashes (any test that failed: an exception that was not the project's
own, a NaN, a leaked client, a partial file; lint and type failures of
``test_hygiene.py`` are listed apart).  Exit status 0 when there was no crash.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The MATLAB reader's own fuzz tests (its engineer's file), counted here too.
MATLAB_FUZZ = HERE.parent / "matlab" / "test_matlab_fuzz.py"


class _Outcomes:
    """A pytest plugin that keeps each test's outcome."""

    def __init__(self) -> None:
        self.outcomes: Counter[str] = Counter()
        self.failed: list[str] = []
        self.xfailed: list[str] = []

    def pytest_runtest_logreport(self, report) -> None:  # noqa: ANN001 - pytest's
        if report.when == "call" or (
            report.when == "setup" and report.outcome != "passed"
        ):
            if hasattr(report, "wasxfail"):
                kind = "xfailed" if report.outcome == "skipped" else "xpassed"
                self.xfailed.append(report.nodeid)
            else:
                kind = report.outcome
            self.outcomes[kind] += 1
            if report.outcome == "failed" and kind != "xpassed":
                self.failed.append(report.nodeid)
        elif report.when == "teardown" and report.outcome == "failed":
            self.outcomes["failed"] += 1
            self.failed.append(report.nodeid + " (teardown)")


def _count_matlab_loads() -> None:
    """Count every ``sandbox.matlab.load`` call (made by the MATLAB fuzz tests).

    Installed before pytest imports the test module, whose
    ``from sandbox.matlab import load`` then picks up the counting wrapper.
    """
    import sandbox.matlab as matlab
    from tests.reliability._tally import tally

    if getattr(matlab.load, "_counted", False):
        return
    real = matlab.load

    def load(*args, **kwargs):
        if sys._getframe(1).f_code.co_filename == str(MATLAB_FUZZ):
            tally("fuzz_matlab")  # only the fuzz file's calls, not the API cases
        return real(*args, **kwargs)

    load._counted = True  # type: ignore[attr-defined]
    matlab.load = load  # type: ignore[assignment]


def collect(slow: bool = False, quiet: bool = True) -> dict:
    """Run the reliability suite; return the figures."""
    if slow:
        os.environ["HYPOTHESIS_PROFILE"] = "slow"
    import pytest

    from tests.reliability._tally import COUNTS

    COUNTS.clear()
    _count_matlab_loads()
    plugin = _Outcomes()
    paths = [str(HERE)] + [str(MATLAB_FUZZ)] * MATLAB_FUZZ.is_file()
    args = [*paths, "-p", "no:cacheprovider", "--hypothesis-seed=0"]
    args += ["-q", "--no-header", "-p", "no:terminalreporter"] if quiet else []
    if slow:
        args += ["-m", "slow or not slow"]
    code = pytest.main(args, plugins=[plugin])
    # a lint or type error is not a crash: reported on its own line
    crashed = [n for n in plugin.failed if "test_hygiene.py" not in n]
    tried = COUNTS["bad_input_cli"] + COUNTS["bad_input_api"]
    correct = COUNTS["bad_input_cli_ok"] + COUNTS["bad_input_api_ok"]
    return {
        "profile": "slow" if slow else "ci",
        "bad_inputs_tried": tried,
        "bad_inputs_cli": COUNTS["bad_input_cli"],
        "bad_inputs_api": COUNTS["bad_input_api"],
        "bad_inputs_answered_correctly": correct,
        "share_correct": round(correct / tried, 4) if tried else None,
        "fuzz_cases": COUNTS["fuzz"] + COUNTS["fuzz_matlab"],
        "fuzz_cases_tables_waypoints": COUNTS["fuzz"],
        "fuzz_cases_matlab": COUNTS["fuzz_matlab"],
        "property_cases": COUNTS["property"],
        "ik_general_targets": COUNTS["ik_general_targets"],
        "ik_general_solved": COUNTS["ik_general_solved"],
        "tests": dict(plugin.outcomes),
        "known_bugs_xfail": plugin.xfailed,
        "crashes": len(crashed),
        "crashed_tests": crashed,
        "hygiene_failures": [n for n in plugin.failed if n not in crashed],
        "pytest_exit_code": int(code),
    }


def render(fig: dict) -> str:
    share = fig["share_correct"]
    lines = [
        f"reliability figures (hypothesis profile {fig['profile']!r}, seed 0)",
        f"  bad inputs tried:        {fig['bad_inputs_tried']} "
        f"({fig['bad_inputs_cli']} CLI, {fig['bad_inputs_api']} API)",
        f"  answered correctly:      {fig['bad_inputs_answered_correctly']} "
        f"({100 * share:.1f}%)"
        if share is not None
        else "  answered correctly: -",
        f"  fuzz cases run:          {fig['fuzz_cases']} "
        f"({fig['fuzz_cases_tables_waypoints']} tables and waypoints, "
        f"{fig['fuzz_cases_matlab']} MATLAB reader)",
        f"  property cases run:      {fig['property_cases']}",
        f"  numeric IK, general arms: {fig['ik_general_solved']} of "
        f"{fig['ik_general_targets']} reachable targets solved",
        f"  known bugs (xfail):      {len(fig['known_bugs_xfail'])}",
        f"  crashes:                 {fig['crashes']}",
        f"  tests: {', '.join(f'{k} {v}' for k, v in sorted(fig['tests'].items()))}",
    ]
    lines += [f"    xfail: {name}" for name in fig["known_bugs_xfail"]]
    lines += [f"    CRASH: {name}" for name in fig["crashed_tests"]]
    lines += [f"  hygiene failure: {name}" for name in fig["hygiene_failures"]]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slow", action="store_true", help="slow profile and tests")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument("--verbose", action="store_true", help="show pytest output")
    args = parser.parse_args(argv)
    fig = collect(slow=args.slow, quiet=not args.verbose)
    print(json.dumps(fig, indent=2) if args.json else render(fig))
    return 0 if fig["crashes"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
