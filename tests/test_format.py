"""The number formatting every report and verdict uses: short, but never wrong about a sign."""

import numpy as np
import pytest

from lessonlib._format import cnum, cnums, matrix, num


@pytest.mark.parametrize("x", [-7.45e-9, 7.45e-9, -1e-300, 3e-12, -2.5e-20])
def test_a_tiny_number_keeps_its_sign_and_size(x):
    text = num(x)
    assert text != "0"
    assert float(text) == pytest.approx(x, rel=1e-3)
    assert text.startswith("-") == (x < 0)


def test_zero_and_minus_zero_print_as_zero():
    assert num(0.0) == "0" and num(-0.0) == "0"


def test_ordinary_numbers_keep_four_significant_digits():
    assert num(2.1180339887) == "2.118" and num(-0.1180339887) == "-0.118"
    assert num(float("inf")) == "inf" and num(float("-inf")) == "-inf"


def test_a_complex_number_keeps_the_sign_of_a_tiny_real_part():
    assert cnum(complex(-7.45e-9, 1.5)).startswith("-7.45e-09")
    assert cnums([complex(3e-12, 2.0), complex(3e-12, -2.0)]) == "3e-12 ± 2j"


def test_matrix_display_shows_rounding_noise_relative_to_the_matrix_as_zero():
    M = np.array([[1.0, 1e-17], [-2e-18, 2.0]])
    rows = matrix(M).splitlines()
    assert "e-" not in rows[0] + rows[1]
    # a small entry that is not noise relative to the matrix keeps its value and sign
    assert "-1e-09" in matrix(np.array([[1.0, -1e-9]]))
