"""skinlab.core.validation: TypeError for a wrong type, ValueError for a wrong value, the argument named."""

import fractions

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from skinlab.core.validation import (
    MAX_FPS,
    as_float_array,
    check_choice,
    check_fps,
    check_instance,
    check_int,
    check_real,
    frozen_copy,
)


@pytest.mark.parametrize("value", [3, np.int8(3), np.int64(3), np.uint16(3)])
def test_check_int_accepts_python_and_numpy_integers(value):
    result = check_int(value, "n")
    assert result == 3 and type(result) is int


@pytest.mark.parametrize("value", [True, False, np.bool_(True), 3.0, np.float64(3.0), "3", None, [3], np.array([3])])
def test_check_int_refuses_other_types(value):
    with pytest.raises(TypeError, match=r"^n: expected an integer, got "):
        check_int(value, "n")


@given(low=st.integers(-50, 50), span=st.integers(0, 20), offset=st.integers(-30, 30))
def test_check_int_bounds_are_inclusive(low, span, offset):
    high = low + span
    value = low + offset
    if low <= value <= high:
        assert check_int(value, "n", low, high) == value
    else:
        with pytest.raises(ValueError, match=r"^n: expected at (least|most) "):
            check_int(value, "n", low, high)


@pytest.mark.parametrize("value", [2, 2.5, np.float32(2.5), np.float64(-1e300), np.int32(-4), fractions.Fraction(1, 3)])
def test_check_real_accepts_real_numbers_as_float(value):
    result = check_real(value, "x")
    assert type(result) is float and result == float(value)


@pytest.mark.parametrize("value", [True, np.bool_(False), "1.5", None, 1j, [1.0], np.array(1.0)])
def test_check_real_refuses_other_types(value):
    with pytest.raises(TypeError, match=r"^x: expected a number, got "):
        check_real(value, "x")


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf"), np.float64("nan"), np.float32("inf")])
def test_check_real_refuses_nan_and_infinity(value):
    with pytest.raises(ValueError, match=r"^x: expected a finite number"):
        check_real(value, "x")


@pytest.mark.parametrize(
    ("value", "ok"), [(0.0, True), (1.0, True), (0.5, True), (-1e-12, False), (1.0 + 1e-12, False)]
)
def test_check_real_bounds_are_inclusive(value, ok):
    if ok:
        assert check_real(value, "x", low=0.0, high=1.0) == value
    else:
        with pytest.raises(ValueError, match=r"^x: expected at (least 0.0|most 1.0), got "):
            check_real(value, "x", low=0.0, high=1.0)


@pytest.mark.parametrize("value", [0, 0.0, -0.0, -1e-300, -3])
def test_positive_means_strictly_positive(value):
    with pytest.raises(ValueError, match=r"^x: expected a positive number"):
        check_real(value, "x", positive=True)
    assert check_real(1e-300, "x", positive=True) == 1e-300


def test_check_choice():
    assert check_choice("b", "mode", ("a", "b")) == "b"
    with pytest.raises(ValueError, match=r"^mode: expected one of 'a', 'b', got 'c'$"):
        check_choice("c", "mode", ["a", "b"])
    with pytest.raises(ValueError, match=r"^mode: expected one of 'a', 'b', got 'A'$"):
        check_choice("A", "mode", iter(["a", "b"]))
    for value in (None, 1, b"a", ["a"]):
        with pytest.raises(TypeError, match=r"^mode: expected one of 'a', 'b', got "):
            check_choice(value, "mode", ("a", "b"))


def test_check_instance():
    value = [1]
    assert check_instance(value, "items", list) is value
    assert check_instance(True, "flag", (int, str)) is True
    with pytest.raises(TypeError, match=r"^items: expected list, got tuple$"):
        check_instance((1,), "items", list)
    with pytest.raises(TypeError, match=r"^items: expected list or dict, got int$"):
        check_instance(1, "items", (list, dict))
    with pytest.raises(TypeError, match=r"^pose: expected list \(from somewhere\), got NoneType$"):
        check_instance(None, "pose", list, hint="from somewhere")


@pytest.mark.parametrize(("fps", "ok"), [(MAX_FPS, True), (0.5, True), (24, True), (MAX_FPS + 0.01, False), (0, False)])
def test_check_fps_is_in_zero_to_max(fps, ok):
    if ok:
        assert check_fps(fps) == fps
    else:
        with pytest.raises(ValueError, match=r"^fps: "):
            check_fps(fps)
    with pytest.raises(TypeError, match=r"^rate: "):
        check_fps(True, "rate")


def test_as_float_array():
    given_array = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(as_float_array([[0, 1, 2], [3, 4, 5]], "p", last_dim=3, ndim=2), given_array)
    assert as_float_array(np.arange(3, dtype=np.int32), "p").dtype == np.float64
    with pytest.raises(TypeError, match=r"^p: expected an array of numbers, got "):
        as_float_array(["a", "b"], "p")
    with pytest.raises(ValueError, match=r"^p: expected 2 axes, got shape \(3,\)$"):
        as_float_array([1, 2, 3], "p", ndim=2)
    with pytest.raises(ValueError, match=r"^p: expected shape \(\.\.\., 4\), got shape \(2, 3\)$"):
        as_float_array(given_array, "p", last_dim=4)
    with pytest.raises(ValueError, match=r"^p: expected shape \(\.\.\., 3\), got shape \(\)$"):
        as_float_array(1.0, "p", last_dim=3)
    with pytest.raises(ValueError, match=r"^p: contains NaN or infinite values \(first at index \(1, 0\)\)$"):
        as_float_array([[0, 0], [np.nan, 0]], "p")


def test_frozen_copy_is_a_read_only_copy():
    original = np.arange(4)
    frozen = frozen_copy(original, np.float64)
    assert original.flags.writeable and not frozen.flags.writeable
    assert frozen.dtype == np.float64 and not np.shares_memory(original, frozen)
    original[0] = 9
    np.testing.assert_array_equal(frozen, [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="read-only"):
        frozen[0] = 1.0
    assert frozen_copy([1, 2]).dtype.kind == "i"
