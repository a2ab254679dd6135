"""Imports a module that does not exist."""

import numpyy  # noqa: F401


def link_transform(a, alpha, d, theta):
    return None
