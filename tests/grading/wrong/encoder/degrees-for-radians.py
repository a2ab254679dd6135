"""Counts per degree."""


def counts_from_angle(q, counts_per_rev, gear_ratio):
    return round(q * counts_per_rev * gear_ratio / 360)
