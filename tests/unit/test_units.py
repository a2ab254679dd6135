"""Units at the boundary: pi expressions, degrees, encoder counts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox import units


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("pi/2", math.pi / 2),
        ("-3*pi/4", -3 * math.pi / 4),
        ("pi", math.pi),
        ("2*pi", 2 * math.pi),
        ("0.089159", 0.089159),
        ("-(pi/2)", -math.pi / 2),
        ("170*pi/180", 170 * math.pi / 180),
        (" 1e-3 ", 1e-3),
        ("2**3", 8.0),
    ],
)
def test_parse_pi(text, want):
    assert units.parse_pi(text) == want


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("__import__('os')", "expected a number or a pi expression"),
        ("pi/", "expected a number or a pi expression"),
        ("e", "expected a number or a pi expression"),
        ("sin(pi)", "expected a number or a pi expression"),
        ("pi/0", "division by zero"),
        ("2**100000", "exponent too large"),
        ("1e308*10", "not a finite real number"),
        ("'pi'", "expected a number or a pi expression"),
        ("True", "expected a number or a pi expression"),
    ],
)
def test_parse_pi_refuses_everything_else(text, match):
    with pytest.raises(ValueError, match=match):
        units.parse_pi(text)


@given(st.floats(-1e6, 1e6))
def test_degree_round_trip(x):
    assert float(units.deg_from_rad(units.rad_from_deg(x))) == pytest.approx(
        x, rel=1e-15, abs=1e-12
    )


def test_mm_division_is_exact_for_decimal_input():
    assert units.m_from_length(150.05, "mm") == 0.15005


def test_encoder_rounds_to_nearest_count_and_back():
    enc = units.EncoderConverter(counts_per_rev=[4096, 1000], gear_ratio=[100, 50])
    q = np.array([[0.5, -0.25], [-1.0, 2.0]])
    counts = enc.counts_from_q(q)
    assert counts.dtype == np.int64
    # One count is 2*pi/(cpr*gear) rad; the round trip is within half a count.
    half_count = np.pi / (np.array([4096, 1000]) * np.array([100, 50]))
    assert np.all(np.abs(enc.q_from_counts(counts) - q) <= half_count * (1 + 1e-12))


def test_int_truncation_is_biased_and_rounding_is_not():
    enc = units.EncoderConverter(counts_per_rev=4096, gear_ratio=1)
    q = np.random.default_rng(0).uniform(-math.pi, math.pi, 100_000)
    count_rad = 2 * math.pi / 4096
    err_round = enc.q_from_counts(enc.counts_from_q(q)) - q
    err_trunc = enc.q_from_counts((q * enc.counts_per_unit).astype(np.int64)) - q
    # truncation always moves toward zero: mean |error| half a count, sign opposite to q
    assert abs(np.mean(err_round)) < 0.01 * count_rad
    assert np.mean(err_trunc[q < 0]) > 0.45 * count_rad
    assert np.mean(err_trunc[q > 0]) < -0.45 * count_rad


def test_prismatic_lead():
    enc = units.EncoderConverter(counts_per_rev=2000, gear_ratio=1, lead=0.005)
    assert int(enc.counts_from_q(0.01)) == 4000


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"counts_per_rev": 0}, "counts_per_rev must be positive"),
        (
            {"counts_per_rev": 10, "gear_ratio": 0},
            "gear_ratio must be finite and nonzero",
        ),
        ({"counts_per_rev": 10, "lead": -1.0}, "lead must be positive"),
    ],
)
def test_encoder_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        units.EncoderConverter(**kwargs)


def test_looks_like_degrees():
    assert units.looks_like_degrees([0, 90, 0], [True, True, True])
    assert not units.looks_like_degrees([0, 1.5, -3.0], [True, True, True])
    assert not units.looks_like_degrees(
        [0, 0, 10.0], [True, True, False]
    )  # prismatic 10 m
