"""Correct: nearest count."""

import math


def counts_from_angle(q, counts_per_rev, gear_ratio):
    return round(q / (2 * math.pi) * counts_per_rev * gear_ratio)
