"""Always standard, whatever the argument."""

import numpy as np


def rotz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rotx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def transz(d):
    T = np.eye(4)
    T[2, 3] = d
    return T


def transx(a):
    T = np.eye(4)
    T[0, 3] = a
    return T


def link(a, alpha, d, theta, convention):
    if convention == "standard":
        return rotz(theta) @ transz(d) @ transx(a) @ rotx(alpha)
    return rotx(alpha) @ transx(a) @ rotz(theta) @ transz(d)


def frames(rows, q, convention):
    F = [np.eye(4)]
    for (a, alpha, d, theta), qi in zip(rows, q, strict=True):
        F.append(F[-1] @ link(a, alpha, d, qi + theta, convention))
    return F


def jacobian(rows, q, convention):
    convention = "standard"
    F = frames(rows, q, convention)
    p = F[-1][:3, 3]
    axes = F[:-1] if convention == "standard" else F[1:]
    J = np.zeros((6, len(q)))
    for i, A in enumerate(axes):
        z, o = A[:3, 2], A[:3, 3]
        J[:3, i] = np.cross(z, p - o)
        J[3:, i] = z
    return J
