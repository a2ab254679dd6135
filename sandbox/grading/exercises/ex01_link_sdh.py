"""Exercise 1, ``link-sdh``: the standard DH link transform."""

from sandbox.grading.exercises._link import make_link_spec

SPEC = make_link_spec("standard", 1, "ex01_link_sdh.py")
