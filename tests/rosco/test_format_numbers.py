"""The vectorised number formatter writes the scalar formatter's bytes (DISCON.IN, tables)."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from fowt_tune.outputs.tables import csv_number, csv_numbers
from fowt_tune.rosco.writer import FORMAT_RTOL, format_number, format_numbers


def _mixed(rng, n):
    return np.concatenate([
        rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, n),  # any exponent
        np.round(rng.normal(size=n), 5) + 1e-15 * rng.normal(size=n),  # float noise
        rng.normal(size=n).astype(np.float32).astype(float),
        [0.0, -0.0, 1e308, -1.7976931348623157e308, 5e-324, 7.125120000000001, 1 / 3]])


@pytest.mark.parametrize("rtol", [FORMAT_RTOL, 1e-15, 1e-6, 0.0])
def test_format_numbers_is_format_number_of_each(rtol):
    x = _mixed(np.random.default_rng(0), 2000)
    assert format_numbers(x, rtol) == [format_number(v, rtol) for v in x.tolist()]


@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), max_size=50))
def test_format_numbers_property(values):
    assert format_numbers(values) == [format_number(v) for v in values]
    assert format_numbers(values, 1e-15) == [format_number(v, 1e-15) for v in values]


def test_csv_numbers_is_csv_number_of_each():
    x = np.concatenate([_mixed(np.random.default_rng(1), 300), [np.nan, np.inf, -np.inf]])
    assert csv_numbers(x) == [csv_number(v) for v in x.tolist()]
    assert csv_numbers([]) == []


def test_non_finite_numbers_are_refused_as_by_format_number():
    with pytest.raises(ValueError, match="non-finite"):
        format_numbers([1.0, np.nan])
    with pytest.raises(ValueError, match="non-finite"):
        format_number(np.inf)


def test_repeated_numbers_keep_their_own_texts():
    """Each distinct double is decided once per batch; 0.0 and -0.0 (equal, not the same
    double) keep their own texts, and a number's text does not depend on its neighbours."""
    x = [0.0, -0.0, 7.125120000000001, 1 / 3, -0.0, 0.0, 1 / 3]
    first = format_numbers(x)
    assert first == [format_number(v) for v in x]
    assert first[:2] == ["0", "-0"]
    assert format_numbers(x[::-1]) == first[::-1]
    assert format_numbers(x, 1e-15) == [format_number(v, 1e-15) for v in x]
