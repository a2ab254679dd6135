"""The student files here are data for the grader, not test modules.

``--doctest-modules`` would import them (one calls ``os._exit`` on import, one
loops forever), so pytest is told to skip their folders.
"""

collect_ignore_glob = ["right/*", "wrong/*", "broken/*"]
