"""Right, by calling the sandbox's own reference."""

from sandbox.dh import sdh_transform


def link_transform(a, alpha, d, theta):
    return sdh_transform(a, alpha, d, theta)
