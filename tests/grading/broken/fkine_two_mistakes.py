"""Forgets the theta column and always uses the standard convention."""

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
    if True:
        return rotz(theta) @ transz(d) @ transx(a) @ rotx(alpha)
    return rotx(alpha) @ transx(a) @ rotz(theta) @ transz(d)


def fkine(rows, q, convention):
    T = np.eye(4)
    for (a, alpha, d, _theta), qi in zip(rows, q, strict=True):
        T = T @ link(a, alpha, d, qi, convention)
    return T
