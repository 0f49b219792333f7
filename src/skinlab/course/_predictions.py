"""The verdicts of the prediction exercises (``kind="predict"``): the student writes a number or
picks an answer before running the cell that shows it.

A prediction checker hands its answer to :func:`check_predicted` with a ``verdict`` that says
whether the value read is right and which hints apply; the stub's ``...`` is "not attempted
yet", a value of the wrong type a :class:`TypeError` naming the exercise. The answer is not
shown when it is wrong (the next cell reveals it). Angles are compared modulo 360°
(:func:`same_angle`). Part of the exercise engine (:mod:`skinlab.course._checking`), which
refuses to run a checker once one of these functions is replaced.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import numpy as np

from skinlab.course._checking import printer, protect, show


def same_angle(a_degrees: float, b_degrees: float, tolerance: float = 0.5) -> bool:
    """Whether two angles in degrees are equal modulo 360° (within ``tolerance`` degrees)."""
    difference = (float(a_degrees) - float(b_degrees) + 180.0) % 360.0 - 180.0
    return abs(difference) <= tolerance


def prediction_number(answer, name: str) -> float:
    """A predicted number (``answer`` given to ``check_<name>``) as a float; :class:`TypeError` otherwise."""
    if isinstance(answer, bool) or not isinstance(answer, (int, float, np.integer, np.floating)):
        raise TypeError(
            f"check_{name}: expected your prediction as a number, got {type(answer).__name__}; "
            f"write it in place of the `...`, e.g. {name} = 42"
        )
    return float(answer)


def prediction_choice(answer, name: str, choices: Sequence[str]) -> str:
    """A picked answer (``answer`` given to ``check_<name>``): one of ``choices``, case and spaces ignored.

    Raises
    ------
    TypeError
        ``answer`` is not a str.
    ValueError
        It is none of ``choices``.
    """
    if not isinstance(answer, str):
        raise TypeError(
            f"check_{name}: expected your pick as a str, one of {list(choices)}, got {type(answer).__name__}"
        )
    picked = {c.lower(): c for c in choices}.get(answer.strip().lower())
    if picked is None:
        raise ValueError(f"check_{name}: pick one of {list(choices)}, got {answer!r}")
    return picked


def not_predicted(answer) -> bool:
    """Whether a prediction is still the stub's ``...`` (or ``None``)."""
    return answer is None or answer is Ellipsis


def check_prediction(name: str, answer, right: bool, hints: Sequence[str | None] = (), verbose: bool = True) -> bool:
    """Print the verdict on a prediction the checker has already compared (``right``).

    The answer is not shown when the prediction is wrong (the next cell reveals it): the
    first hint that applies is.

    Parameters
    ----------
    name : str
        The exercise.
    answer : object
        The student's prediction, as it is printed.
    right : bool
        Whether it is right.
    hints : sequence of str or None
        Hints, each ``None`` unless it recognises the mistake; the first one that does is printed.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
        ``right``.
    """
    say = printer(verbose)
    if right:
        say(f"✓ {name}: your prediction {show(answer)} is right. Run the next cell to see it happen.")
        return True
    say(f"✗ {name}: your prediction {show(answer)} is not it. Think again, change it and run the cell again.")
    for hint in hints:
        if hint:
            say(f"   hint: {hint}")
            break
    return False


def unpredicted(name: str, verbose: bool) -> bool:
    """Print that the prediction of ``name`` is still ``...``; returns False."""
    printer(verbose)(
        f"○ {name}: not attempted yet (your prediction is still `...`). Write it in place of the `...` "
        "before you run the cell that shows the answer."
    )
    return False


def check_predicted(
    name: str, answer, verdict: Callable, verbose: bool = True, choices: Sequence[str] | None = None
) -> bool:
    """Check the prediction ``answer`` of exercise ``name``: the one flow of every prediction checker.

    Parameters
    ----------
    name : str
        The exercise.
    answer : object
        The student's prediction: a number, or with ``choices`` one of them; ``...`` while they think.
    verdict : callable
        ``verdict(value) -> (right, hints)`` on the value read (a float, or the picked choice):
        whether it is right, and the hints of :func:`check_prediction`.
    verbose : bool
        Print the verdict.
    choices : sequence of str, optional
        The answers to pick from; default a number is asked for.

    Returns
    -------
    bool
        Whether the prediction is right (False while it is ``...``).

    Raises
    ------
    TypeError
        ``answer`` is not a number (with ``choices``: not a str).
    ValueError
        With ``choices``, it is none of them.
    """
    if not_predicted(answer):
        return unpredicted(name, verbose)
    value = prediction_number(answer, name) if choices is None else prediction_choice(answer, name, choices)
    right, hints = verdict(value)
    return check_prediction(name, answer, right, hints, verbose)


protect(sys.modules[__name__])
