"""A cubic."""


def quintic(q0, q1, T, t):
    u = t / T
    dq = q1 - q0
    return (
        q0 + dq * (3 * u**2 - 2 * u**3),
        dq * (6 * u - 6 * u**2) / T,
        dq * (6 - 12 * u) / T**2,
    )
