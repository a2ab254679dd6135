"""Counters behind the reliability figures (``tests/reliability/figures.py``).

Every fuzz and property example increments a counter here as it runs, so that
the README's numbers are what the suite actually tried, not an estimate.
Counting is the only job of this module; the tests assert, this module counts.
"""

from __future__ import annotations

from collections import Counter

#: kind -> how many cases of that kind ran in this process.
COUNTS: Counter[str] = Counter()


def tally(kind: str, k: int = 1) -> None:
    """Count ``k`` cases of ``kind`` ("fuzz" or "property")."""
    COUNTS[kind] += k
