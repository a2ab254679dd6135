"""Divides by the gear ratio."""

import math


def counts_from_angle(q, counts_per_rev, gear_ratio):
    return round(q * counts_per_rev / gear_ratio / (2 * math.pi))
