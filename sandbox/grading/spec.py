"""What an exercise is: its function, its reference, its cases, its mistakes.

Owns the frozen dataclasses :class:`ExerciseSpec`, :class:`Case` and
:class:`Mistake`.  Does not own running student code (``runner``), comparing
outputs (``diagnose``) or the text a student reads (``report``).

A case is a tuple of plain Python arguments (floats, lists, strings) so that it
can cross a process boundary as JSON; a student function is scalar (one link,
one configuration), and so are the references and the mistaken variants.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Case", "Mistake", "ExerciseSpec", "LESSONS"]

#: The guided lessons, by number, as a student reads them in a report.
LESSONS: dict[int, str] = {
    1: "lesson 1 (radians and units)",
    2: "lesson 2 (SDH vs MDH)",
    3: "lesson 3 (FK vs PyBullet)",
    4: "lesson 4 (closed-form IK)",
    5: "lesson 5 (numeric IK)",
    6: "lesson 6 (singularities)",
    7: "lesson 7 (PyBullet IK)",
    8: "lesson 8 (choosing solutions)",
    9: "lesson 9 (trajectories)",
    10: "lesson 10 (precision)",
    11: "lesson 11 (speed)",
}


@dataclass(frozen=True)
class Case:
    """One call of the student function.

    Parameters
    ----------
    label : str
        What the case exercises, for the report ("alpha = +pi/2, a != d").
    args : tuple
        Positional arguments, JSON-serializable (floats, lists, strings).
    """

    label: str
    args: tuple[Any, ...]


@dataclass(frozen=True)
class Mistake:
    """A classic wrong solution and how to explain it.

    Parameters
    ----------
    code : str
        Diagnosis code (``docs/contract.md``), e.g. ``"degrees-for-radians"``.
        Several mistakes may share a code (alpha in degrees, theta in
        degrees): they are variants of the same misunderstanding.
    sentence : str
        Completes "Your function equals the reference ..." for the report,
        e.g. ``"with alpha and theta read as degrees"``.
    fix : str
        One sentence on what to change.
    lesson : int
        Number of the lesson that explains it (see :data:`LESSONS`).
    variant : callable
        Takes the same arguments as the student function and returns what the
        mistaken solution returns.
    """

    code: str
    sentence: str
    fix: str
    lesson: int
    variant: Callable[..., Any]


@dataclass(frozen=True)
class ExerciseSpec:
    """A graded exercise.

    Parameters
    ----------
    name : str
        Exercise name on the command line (``"link-sdh"``).
    number : int
        Position in the course; the template is
        ``lessons/exercises/ex{number:02d}_*.py``.
    title : str
        One line for ``sandbox grade --list``.
    function : str
        Name of the function the student writes.
    signature : str
        Its signature as the template spells it.
    template : str
        File name of the template in ``lessons/exercises/``.
    reference : callable
        The sandbox's own solution, same arguments as the student function.
    cases : callable
        ``cases(rng) -> sequence of Case``; fixed cases first, then seeded
        random ones drawn from ``rng``.
    atol : float
        Absolute tolerance of the comparison, per element, in the unit of the
        output.
    mistakes : tuple of Mistake
        Known wrong solutions, tried in order.
    homogeneous : bool
        Outputs are 4x4 homogeneous transforms: a wrong last row is diagnosed
        as ``not-homogeneous`` and the rest compared on the top three rows.
    lesson : int
        The lesson behind the exercise as a whole.
    fmt_args : callable, optional
        ``fmt_args(args) -> str``: a case's inputs as the report shows them.
    element_names : tuple of str, optional
        Names of the elements of a vector output (``("q", "qd", "qdd")``),
        used in the report instead of indices.
    loose_atol : float or None
        An output within this tolerance of the reference on every case, but
        not within ``atol``, is the right formula computed imprecisely
        (float32, rounded constants): diagnosed ``low-precision``.  None
        turns the check off (integer outputs).
    """

    name: str
    number: int
    title: str
    function: str
    signature: str
    template: str
    reference: Callable[..., Any]
    cases: Callable[[np.random.Generator], Sequence[Case]]
    atol: float
    lesson: int
    mistakes: tuple[Mistake, ...] = field(default_factory=tuple)
    homogeneous: bool = False
    fmt_args: Callable[[tuple[Any, ...]], str] | None = None
    element_names: tuple[str, ...] | None = None
    loose_atol: float | None = 1e-4

    @property
    def codes(self) -> tuple[str, ...]:
        """Diagnosis codes this exercise can report, without repeats."""
        codes = [m.code for m in self.mistakes]
        if self.homogeneous:
            codes.append("not-homogeneous")
        if self.loose_atol is not None:
            codes.append("low-precision")
        return tuple(dict.fromkeys(codes))
