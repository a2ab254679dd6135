"""Forgets u = t / T."""


def quintic(q0, q1, T, t):
    u = t
    dq = q1 - q0
    q = q0 + dq * (10 * u**3 - 15 * u**4 + 6 * u**5)
    qd = dq * (30 * u**2 - 60 * u**3 + 30 * u**4)
    qdd = dq * (60 * u - 180 * u**2 + 120 * u**3)
    return q, qd, qdd
