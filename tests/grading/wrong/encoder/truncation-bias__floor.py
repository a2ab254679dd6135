"""floor rounds down."""

import math


def counts_from_angle(q, counts_per_rev, gear_ratio):
    return math.floor(q * counts_per_rev * gear_ratio / (2 * math.pi))
