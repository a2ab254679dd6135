"""Units at the boundary: the only module that knows about mm, degrees and counts.

Inside the sandbox every length is in metres and every angle in radians.  Data
entering or leaving (table files, CLI flags such as ``--deg``, encoder counts)
is converted here and nowhere else.

Owns: the declared-unit tables, a safe parser for expressions in ``pi``
(``"pi/2"``, ``"-3*pi/4"``) built on :mod:`ast` with a whitelist, the
encoder-count converter, and the one plausibility policy for units applied
at every door (below).  Does not own: reading files (``sandbox.tables``).

Plausibility policy
-------------------
The classic porting mistake is a value in degrees (or millimetres) where
radians (or metres) are expected, which no formula rejects.  Every door
(table files, CLI flags, waypoint CSVs, the MATLAB reader, IK targets) checks
the values it reads in radians or metres against these bounds and warns with
:class:`~sandbox.errors.UnitWarning`, naming the field, the value, the likely
unit and the fix:

* an angle in a radian field beyond :data:`ANGLE_PLAUSIBLE_RAD` (one turn;
  a DH twist or offset, an rpy angle, a joint value) looks like degrees; a
  joint limit may span more than one turn (multi-turn wrists: ABB's IRB 140
  axis 6 is +-400 deg), so limits are held to :data:`QLIM_PLAUSIBLE_RAD`;
* a length in a metre field beyond :data:`LENGTH_PLAUSIBLE_M` looks like
  millimetres (the largest serial arms reach under 5 m);
* an IK target beyond the arm's reach by more than
  :data:`REACH_MM_FACTOR` looks like millimetres.

``strict=True`` (``--strict`` on the command line) turns the warnings into
errors: ``UnitWarning`` is also a ``SandboxError``, so the CLI stops with one
line and exit code 2.
"""

from __future__ import annotations

import ast
import contextlib
import math
import operator
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from decimal import Decimal

import numpy as np
import numpy.typing as npt

from sandbox.errors import UnitError, UnitWarning

__all__ = [
    "LENGTH_UNITS",
    "ANGLE_UNITS",
    "m_from_length",
    "rad_from_angle",
    "parse_pi",
    "rad_from_deg",
    "deg_from_rad",
    "looks_like_degrees",
    "ANGLE_PLAUSIBLE_RAD",
    "QLIM_PLAUSIBLE_RAD",
    "LENGTH_PLAUSIBLE_M",
    "REACH_MM_FACTOR",
    "check_plausible_angle",
    "check_plausible_length",
    "strict_units",
    "EncoderConverter",
]

#: [rad] An angle in a radian field beyond one turn looks like degrees.
ANGLE_PLAUSIBLE_RAD = 2 * math.pi
#: [rad] Joint limits may span more than a turn (multi-turn wrists), not two.
QLIM_PLAUSIBLE_RAD = 4 * math.pi
#: [m] A length in a metre field beyond this looks like millimetres.
LENGTH_PLAUSIBLE_M = 5.0
#: A target this many times beyond the reach looks like millimetres (a metre
#: target given in mm is 1000 times too far; a near miss is just unreachable).
REACH_MM_FACTOR = 20.0
#: Rounding slack of the bounds above (a limit of exactly 2*pi is fine).
_SLACK = 1e-9

#: Declared length units: the power of ten that takes them to metres.
LENGTH_UNITS: dict[str, int] = {"m": 0, "mm": -3}
#: Radians per declared angle unit.
ANGLE_UNITS: dict[str, float] = {"rad": 1.0, "deg": math.pi / 180.0}


def m_from_length(value: float, unit: str) -> float:
    """A length in a declared unit (``"m"``, ``"mm"``) in metres.

    The decimal point is shifted on the number as written, so 150.05 mm is
    exactly the float 0.15005; ``150.05 * 1e-3`` and ``150.05 / 1000`` both
    give 0.15005000000000002.

    Examples
    --------
    >>> m_from_length(150.05, "mm")
    0.15005
    """
    if unit not in LENGTH_UNITS:
        raise UnitError(
            f"length unit: expected one of {', '.join(LENGTH_UNITS)}, got {unit!r}"
        )
    return float(Decimal(repr(float(value))).scaleb(LENGTH_UNITS[unit]))


def rad_from_angle(value: float, unit: str) -> float:
    """An angle in a declared unit (``"rad"``, ``"deg"``) in radians."""
    if unit not in ANGLE_UNITS:
        raise UnitError(
            f"angle unit: expected one of {', '.join(ANGLE_UNITS)}, got {unit!r}"
        )
    return value * ANGLE_UNITS[unit]


_BINARY: dict[type, Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type, Callable[[float], float]] = {
    ast.UAdd: operator.pos,
    ast.USub: operator.neg,
}


#: Longest text :func:`parse_pi` reads (a table value, not a program).
PI_TEXT_MAX = 200


def parse_pi(text: str) -> float:
    """Read a number or an arithmetic expression in ``pi``; never evaluates code.

    Only numbers, the name ``pi``, ``+ - * / **`` and parentheses are allowed.

    Parameters
    ----------
    text : str
        For example ``"pi/2"``, ``"-3*pi/4"``, ``"2*pi"``, ``"0.089159"``.

    Returns
    -------
    value : float

    Raises
    ------
    ValueError
        When the text is not such an expression, or its value is not finite.

    Examples
    --------
    >>> round(parse_pi("-3*pi/4"), 6)
    -2.356194
    """
    if len(text) > PI_TEXT_MAX:
        raise UnitError(
            f"expected a short pi expression such as 'pi/2' (at most {PI_TEXT_MAX} "
            f"characters), got {len(text)} characters: {text[:40]!r}..."
        )
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, RecursionError, MemoryError):
        raise UnitError(
            f"expected a number or a pi expression such as 'pi/2', got {text!r}"
        ) from None

    def walk(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return walk(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            if not isinstance(node.value, bool):
                return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = walk(node.left), walk(node.right)
            if isinstance(node.op, ast.Pow) and abs(right) > 64:
                raise UnitError(f"exponent too large in {text!r}")
            try:
                return _BINARY[type(node.op)](left, right)
            except ZeroDivisionError:
                raise UnitError(f"division by zero in {text!r}") from None
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](walk(node.operand))
        raise UnitError(
            f"expected a number or a pi expression such as 'pi/2', got {text!r}"
        )

    try:
        value = walk(tree)
    except OverflowError:
        raise UnitError(f"value of {text!r} overflows") from None
    except RecursionError:
        raise UnitError(f"expression {text!r} is nested too deeply") from None
    if isinstance(value, complex) or not math.isfinite(value):
        raise UnitError(f"value of {text!r} is not a finite real number")
    return float(value)


def rad_from_deg(angle_deg: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Convert degrees to radians (array in, float64 array out)."""
    return np.asarray(angle_deg, dtype=np.float64) * ANGLE_UNITS["deg"]


def deg_from_rad(angle_rad: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Convert radians to degrees (array in, float64 array out)."""
    return np.asarray(angle_rad, dtype=np.float64) / ANGLE_UNITS["deg"]


def looks_like_degrees(q: npt.ArrayLike, revolute: npt.ArrayLike) -> bool:
    """Tell whether revolute joint values look like degrees fed as radians.

    A revolute value beyond 2*pi in magnitude is almost always a degree value;
    the check is a hint for the CLI, not a rule.
    """
    q = np.asarray(q, dtype=np.float64)
    mask = np.broadcast_to(np.asarray(revolute, dtype=bool), q.shape)
    return bool(np.any(np.abs(q[mask]) > 2 * math.pi + 1e-9))


def _warn_beyond(value: float, bound: float, text: str) -> None:
    """The one test of the policy: a finite value beyond its bound warns."""
    if math.isfinite(value) and abs(value) > bound + _SLACK:
        warnings.warn(UnitWarning(text), stacklevel=3)


def check_plausible_angle(
    value: float, where: str, fix: str, bound: float = ANGLE_PLAUSIBLE_RAD
) -> None:
    """Warn when ``value`` [rad] looks like degrees (beyond ``bound``).

    Parameters
    ----------
    value : float
        The angle as read, in radians.
    where : str
        The field, named as the user wrote it (``"ur5.toml, links[1].alpha"``).
    fix : str
        What to do if it is in degrees (``'set angle = "deg" under [units]'``).

    Warns
    -----
    UnitWarning
        An error instead under :func:`strict_units` (or ``-W error``).

    Examples
    --------
    >>> check_plausible_angle(1.5708, "alpha", "use radians")  # no warning
    """
    _warn_beyond(
        value,
        bound,
        f"{where} = {value:g} rad is beyond {bound / math.pi:g}*pi: it looks like "
        f"degrees ({value:g} deg = {value * ANGLE_UNITS['deg']:.4g} rad); if it "
        f"is, {fix}",
    )


def check_plausible_length(
    value: float, where: str, fix: str, bound: float = LENGTH_PLAUSIBLE_M
) -> None:
    """Warn when ``value`` [m] looks like millimetres (beyond ``bound``).

    Parameters are those of :func:`check_plausible_angle`, in metres.

    Examples
    --------
    >>> check_plausible_length(0.089159, "d", "use metres")  # no warning
    """
    _warn_beyond(
        value,
        bound,
        f"{where} = {value:g} m is beyond {bound:g} m: it looks like millimetres "
        f"({value:g} mm = {value / 1000:g} m); if it is, {fix}",
    )


@contextlib.contextmanager
def strict_units(enabled: bool = True) -> Iterator[None]:
    """Context in which a :class:`~sandbox.errors.UnitWarning` is an error.

    ``strict=True`` of the readers and ``--strict`` of the command line use
    it; with ``enabled=False`` it leaves the warning filters as they are.

    Examples
    --------
    >>> with strict_units():
    ...     check_plausible_angle(90.0, "alpha", "declare degrees")
    Traceback (most recent call last):
    ...
    sandbox.errors.UnitWarning: alpha = 90 rad is beyond 2*pi: ...
    """
    if not enabled:
        yield
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnitWarning)
        yield


@dataclass(frozen=True)
class EncoderConverter:
    """Joint values <-> integer encoder counts, per joint, vectorized.

    The encoder sits on the motor, so one joint revolution is
    ``counts_per_rev * gear_ratio`` counts.  For a prismatic joint give
    ``lead`` (metres of joint travel per motor revolution); one metre is then
    ``counts_per_rev / lead`` counts.

    Counts are rounded to the *nearest* integer.  ``int()`` truncates toward
    zero, which pulls every negative angle up and every positive angle down:
    a bias of up to one count that always points at zero.

    Parameters
    ----------
    counts_per_rev : array_like, shape (n,) or scalar
        Encoder counts per motor revolution (after quadrature).
    gear_ratio : array_like, shape (n,) or scalar
        Motor revolutions per joint revolution.
    lead : array_like, shape (n,) or scalar, optional
        Metres per motor revolution for prismatic joints; ``nan`` (default) for
        revolute joints.

    Examples
    --------
    >>> enc = EncoderConverter(counts_per_rev=4096, gear_ratio=100)
    >>> int(enc.counts_from_q(-0.001))
    -65
    >>> round(float(enc.q_from_counts(-65)), 7)
    -0.0009971
    """

    counts_per_rev: npt.ArrayLike
    gear_ratio: npt.ArrayLike = 1.0
    lead: npt.ArrayLike = math.nan

    def __post_init__(self) -> None:
        cpr = np.asarray(self.counts_per_rev, dtype=np.float64)
        gear = np.asarray(self.gear_ratio, dtype=np.float64)
        lead = np.asarray(self.lead, dtype=np.float64)
        if np.any(~np.isfinite(cpr)) or np.any(cpr <= 0):
            raise UnitError(
                "counts_per_rev must be positive and finite, "
                f"got {self.counts_per_rev!r}"
            )
        if np.any(~np.isfinite(gear)) or np.any(gear == 0):
            raise UnitError(
                f"gear_ratio must be finite and nonzero, got {self.gear_ratio!r}"
            )
        if np.any(lead[np.isfinite(lead)] <= 0) or np.any(np.isinf(lead)):
            raise UnitError(
                f"lead must be positive (m per motor rev), got {self.lead!r}"
            )

    @property
    def counts_per_unit(self) -> npt.NDArray[np.float64]:
        """Counts per radian (revolute) or per metre (prismatic), shape (n,)."""
        cpr = np.asarray(self.counts_per_rev, dtype=np.float64)
        gear = np.asarray(self.gear_ratio, dtype=np.float64)
        lead = np.asarray(self.lead, dtype=np.float64)
        revolute = cpr * gear / (2 * math.pi)
        return np.where(
            np.isnan(lead), revolute, cpr / np.where(np.isnan(lead), 1, lead)
        )

    def counts_from_q(self, q: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """Joint values (rad, m) -> nearest integer counts, shape of ``q``."""
        scaled = np.asarray(q, dtype=np.float64) * self.counts_per_unit
        # counts must fit an int64 (2**63 is exact in float64)
        if not np.all(np.abs(scaled) < 2.0**63):
            bad = scaled[~(np.abs(scaled) < 2.0**63)].flat[0]
            raise UnitError(
                "encoder counts: expected finite joint values whose counts fit in "
                f"64 bits, got {float(bad)!r} counts"
            )
        return np.rint(scaled).astype(np.int64)

    def q_from_counts(self, counts: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Integer counts -> joint values (rad, m), shape of ``counts``."""
        return np.asarray(counts, dtype=np.float64) / self.counts_per_unit
