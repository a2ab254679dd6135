"""Exercise 2, ``link-mdh``: the modified (Craig) DH link transform."""

from sandbox.grading.exercises._link import make_link_spec

SPEC = make_link_spec("modified", 2, "ex02_link_mdh.py")
