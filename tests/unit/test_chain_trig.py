"""The cosines and sines of the fast FK chain: one half-angle tangent per joint.

sandbox.dh._chain.cos_sin replaces ``np.cos`` and ``np.sin`` by the Weierstrass
substitution because numpy vectorises ``tan`` and not ``sin``/``cos``.  The
oracle is the C library's cos and sin (``math``), correctly rounded to within
an ulp; the batch-equals-loop guarantee of sandbox.dh rests on the second
property here (numpy's tan gives the same bits whatever the array).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sandbox.dh._chain import cos_sin

#: [unitless] cos/sin values are at most 1, so a few ulps of 1 (2.2e-16 each):
#: measured 2.2e-16 over 2e6 angles in each of |theta| <= 1, pi, 10, 1e3, 1e6.
TRIG_ATOL = 4.5e-16

angles = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@given(arrays(np.float64, st.integers(1, 40), elements=angles))
def test_cos_sin_matches_the_c_library(theta):
    c, s = cos_sin(theta)
    want_c = np.array([math.cos(v) for v in theta.tolist()])
    want_s = np.array([math.sin(v) for v in theta.tolist()])
    np.testing.assert_allclose(c, want_c, rtol=0, atol=TRIG_ATOL)
    np.testing.assert_allclose(s, want_s, rtol=0, atol=TRIG_ATOL)
    np.testing.assert_allclose(c * c + s * s, 1.0, rtol=0, atol=2 * TRIG_ATOL)


@given(arrays(np.float64, st.integers(1, 70), elements=angles), st.data())
def test_cos_sin_gives_the_same_bits_for_any_slice_or_stride(theta, data):
    c, s = cos_sin(theta)
    start = data.draw(st.integers(0, theta.size - 1))
    step = data.draw(st.integers(1, 5))
    part = theta[start::step]
    for got, want in zip(cos_sin(part), (c[start::step], s[start::step]), strict=True):
        np.testing.assert_array_equal(got, want)
    for i in (start, theta.size - 1):  # and one element, as a 1-array
        got_c, got_s = cos_sin(theta[i : i + 1])
        assert (got_c[0], got_s[0]) == (c[i], s[i])


def test_cos_sin_at_the_exact_angles():
    theta = np.array([0.0, math.pi, -math.pi, 2 * math.pi, math.pi / 2, -math.pi / 2])
    c, s = cos_sin(theta)
    # 1 and -1 come out exact; at pi, tan(pi/2) is 1.6e16, not infinite
    np.testing.assert_array_equal(c[:4], [1.0, -1.0, -1.0, 1.0])
    np.testing.assert_array_equal(s[:1], [0.0])
    np.testing.assert_allclose(s[1:4], np.sin(theta[1:4]), rtol=1e-15, atol=0)
    np.testing.assert_array_equal(s[4:], [1.0, -1.0])
    assert abs(c[4]) < 2e-16 and abs(c[5]) < 2e-16
