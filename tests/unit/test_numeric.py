"""The one number validator: huge ints, 1e309, nan, inf, -0.0 and bools are refused or normalised."""

import math

import pytest

from game.numeric import NumberError, bounded_int, finite_float, parse_finite

HUGE = int("1" * 400)


@pytest.mark.parametrize("bad", [HUGE, -HUGE, math.inf, -math.inf, math.nan, True, False, "1", None, [1]])
def test_finite_float_refuses(bad):
    with pytest.raises(NumberError):
        finite_float(bad)


def test_huge_int_message_is_short():
    with pytest.raises(NumberError) as err:
        finite_float(HUGE)
    assert len(str(err.value)) < 80 and "400 digits" in str(err.value)


def test_negative_zero_and_range():
    assert math.copysign(1.0, finite_float(-0.0)) == 1.0
    assert finite_float(3, 0, 5) == 3.0
    with pytest.raises(NumberError, match=r"in \[0, 1\]"):
        finite_float(2, 0, 1)
    with pytest.raises(NumberError, match="> 0"):
        finite_float(0, 0, open_lo=True)


@pytest.mark.parametrize("bad", [HUGE, True, 3.0, "3", math.nan])
def test_bounded_int_refuses(bad):
    with pytest.raises(NumberError):
        bounded_int(bad, 0, 10)


def test_bounded_int_range():
    assert bounded_int(7, 0, 10) == 7
    with pytest.raises(NumberError):
        bounded_int(-1, 0)


@pytest.mark.parametrize("bad", ["1e309", "-1e309", "nan", "inf", "x", "1" * 400, ""])
def test_parse_finite_refuses(bad):
    with pytest.raises(NumberError):
        parse_finite(bad)


def test_parse_finite_reads():
    assert parse_finite(" 150.5 ") == 150.5
