"""Forgets to round."""

import math


def counts_from_angle(q, counts_per_rev, gear_ratio):
    return q * counts_per_rev * gear_ratio / (2 * math.pi)
