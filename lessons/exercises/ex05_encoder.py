"""Exercise 5 (encoder): a joint angle in encoder counts.

Write ``counts_from_angle(q, counts_per_rev, gear_ratio)`` returning the
count an incremental encoder on the *motor* reads when the joint is at angle
q (counted from zero at q = 0).  The motor turns ``gear_ratio`` times per
joint turn and the encoder gives ``counts_per_rev`` counts per motor turn.
Return the *nearest* whole count.  Lesson 1 (radians and units) and lesson
10 (precision) explain why the rounding matters.

Grade it::

    sandbox grade encoder ex05_encoder.py
"""


def counts_from_angle(q, counts_per_rev, gear_ratio):
    """Encoder counts at joint angle q.

    Parameters
    ----------
    q : float
        Joint angle [rad], negative or positive.
    counts_per_rev : int
        Encoder counts per motor revolution.
    gear_ratio : float
        Motor revolutions per joint revolution.

    Returns
    -------
    counts : int
        The nearest integer count.
    """
    raise NotImplementedError("ex05: convert the angle to encoder counts")
