"""Copies of functions that the exercise guard does not recognise, to build wrong answers from.

The guard stops any call of a forbidden function (an exercise's reference, ``quat.multiply``,
...), so a test's deliberate mistake that is *built from* one would be rejected as a shortcut
before its mistake is seen. :func:`twin` gives the same function under a new code object; :func:`negated` wraps one
to give the same rotations with their quaternions' signs flipped.
"""

from __future__ import annotations

import types

import numpy as np


def twin(function):
    """``function`` with its own code object (renamed ``<name>_twin``), same globals and defaults."""
    code = function.__code__.replace(co_name=f"{function.__name__}_twin")
    return types.FunctionType(code, function.__globals__, code.co_name, function.__defaults__, function.__closure__)


def negated(function, rows=slice(None)):
    """``function``'s quaternions with the given rows negated (the same rotations)."""

    def negated_rows(*args):
        result = np.array(function(*args), dtype=np.float64)
        result[rows] *= -1.0
        return result

    return negated_rows
