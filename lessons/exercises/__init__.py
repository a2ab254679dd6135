"""Exercise templates: copy one, fill in the function, grade it.

Each ``exNN_<topic>.py`` holds one function with a fixed signature and a body
that raises ``NotImplementedError``.  Grade your copy with::

    sandbox grade EXERCISE my_copy.py

(``sandbox grade --list`` names the exercises), or run the pytest file next to
the template::

    SANDBOX_SOLUTION=my_copy.py pytest lessons/exercises/test_exNN_<topic>.py
"""
