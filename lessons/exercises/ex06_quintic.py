"""Exercise 6 (quintic): one joint-space quintic segment.

Write ``quintic(q0, q1, T, t)`` returning ``(q, qd, qdd)`` at time t of the
rest-to-rest quintic that moves a joint from q0 to q1 in T seconds, with zero
velocity and zero acceleration at both ends (what MATLAB's ``jtraj`` does for
each joint)::

    u = t / T,   s(u) = 10 u^3 - 15 u^4 + 6 u^5,   q = q0 + (q1 - q0) s(u)

Lesson 9 (trajectories) compares this baseline with toppra.

Grade it::

    sandbox grade quintic ex06_quintic.py
"""


def quintic(q0, q1, T, t):
    """Position, velocity and acceleration of a quintic segment at time t.

    Parameters
    ----------
    q0, q1 : float
        Start and end joint values [rad].
    T : float
        Duration [s], positive.
    t : float
        Time [s], 0 <= t <= T.

    Returns
    -------
    q, qd, qdd : float
        Joint value [rad], velocity [rad/s] and acceleration [rad/s^2].
    """
    raise NotImplementedError("ex06: write the quintic segment")
