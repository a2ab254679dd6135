"""Guided lessons: every pitfall of moving DH code from MATLAB, measured and pictured.

One runnable module per lesson, ``lessons/lNN_topic.py``, in teaching order::

    python -m lessons.l01_units [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 1            # the same main(), output under out/l01_units/
    sandbox lesson all          # every lesson, a summary table and out/index.html

A lesson imports only ``sandbox`` (never another lesson).  Its module
docstring holds the title, three learning goals, the MATLAB habit being
unlearned and both run commands; its step functions ``step_K_<idea>(nr)``
each explain one idea through a :class:`sandbox.lesson.Narrator`, and every
claim they make is checked with ``nr.check``, so ``main()`` returns 1 when
the library changes under a lesson.  ``sandbox lesson`` finds new lessons by
their file name; nothing needs registering.
"""
