"""The right formula, but the result in float32."""

import numpy as np


def _quintic64(q0, q1, T, t):
    u = t / T
    dq = q1 - q0
    q = q0 + dq * (10 * u**3 - 15 * u**4 + 6 * u**5)
    qd = dq * (30 * u**2 - 60 * u**3 + 30 * u**4) / T
    qdd = dq * (60 * u - 180 * u**2 + 120 * u**3) / T**2
    return q, qd, qdd


def quintic(*args):
    return np.asarray(_quintic64(*args), dtype=np.float32)
