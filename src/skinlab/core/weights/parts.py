"""A body's parts by their bones: what the weight quality measures compare (:mod:`.quality`).

Its own small module so that a model declaring its parts (:data:`skinlab.models.HUMANOID_PARTS`)
loads none of the measures.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

__all__ = ["BodyParts"]


@dataclass(frozen=True)
class BodyParts(Mapping):
    """A body's parts by their bones, and the leaks and joints :func:`weight_report` measures.

    A read-only mapping ``part name -> tuple of bone names``, so ``parts["leg_l"]`` gives the
    left leg's bones.

    Attributes
    ----------
    bones : dict
        ``part name -> tuple of bone names``. A bone may belong to several parts or to none.
    leaks : tuple of (str, tuple of str)
        ``(part whose vertices, parts whose bones)``: the leaks to measure.
    joints : tuple of (str, str, float)
        ``(name, bone whose head is the joint, bend sign)``: the joints to bend and twist, the
        sign that of a natural bend about the bone's X axis (a knee bends backwards, -1).
    name : str
        What the body is, for the report's title (``"humanoid"``).

    Raises
    ------
    ValueError
        A leak names a part that is not among ``bones``.
    """

    bones: dict
    leaks: tuple = ()
    joints: tuple = ()
    name: str = "body"

    def __post_init__(self):
        object.__setattr__(self, "bones", {part: tuple(names) for part, names in self.bones.items()})
        object.__setattr__(self, "leaks", tuple((part, tuple(others)) for part, others in self.leaks))
        object.__setattr__(self, "joints", tuple((joint, bone, float(sign)) for joint, bone, sign in self.joints))
        for part, others in self.leaks:
            unknown = [p for p in (part, *others) if p not in self.bones]
            if unknown:
                raise ValueError(f"leaks: no parts called {unknown}; the parts are {list(self.bones)}")

    def __getitem__(self, part):
        """The bones of ``part``."""
        return self.bones[part]

    def __iter__(self):
        """The part names."""
        return iter(self.bones)

    def __len__(self) -> int:
        """Number of parts."""
        return len(self.bones)

    __hash__ = None
