"""Loops forever inside the function."""


def link_transform(a, alpha, d, theta):
    while True:
        pass
