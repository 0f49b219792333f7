"""Bone maps from other skeletons' names onto :func:`skinlab.models.humanoid`'s, for :func:`skinlab.retarget`.

Each map is a :class:`BoneMap` of :data:`BONE_MAPS`: source bone -> humanoid bone, written in
the source's usual spelling and applied loosely (:func:`skinlab.core.retarget.resolve_names`:
case, ``mixamorig:`` and other namespace prefixes and the spelling of a side do not count), and
the bones that tell such a skeleton apart (:attr:`BoneMap.signature`). :func:`bone_map_for`
picks the map for two skeletons; ``skinlab convert`` uses it when the bone names differ.

Humanoid bones a map leaves out (the pelvis bones; Mixamo's ``Spine1``) keep their rest
rotation relative to their parents, and a source bone left out still moves the bones below it:
retargeting follows world orientations.
"""

from __future__ import annotations

from dataclasses import dataclass

from skinlab.core.retarget import resolve_names

__all__ = ["BoneMap", "BONE_MAPS", "CMU_TO_HUMANOID", "MIXAMO_TO_HUMANOID", "bone_map_for"]


def _both_sides(one_side: dict) -> dict:
    """``{"{Side}Arm": "upper_arm_{s}"}`` written out for the left and the right side."""
    sides = (("Left", "l"), ("Right", "r"))
    return {s.format(Side=side): t.format(s=letter) for side, letter in sides for s, t in one_side.items()}


CMU_TO_HUMANOID = {
    "Hips": "hips",
    "LowerBack": "spine",
    "Spine1": "chest",
    "Neck1": "neck",
    "Head": "head",
    **_both_sides(
        {
            "{Side}Shoulder": "clavicle_{s}",
            "{Side}Arm": "upper_arm_{s}",
            "{Side}ForeArm": "forearm_{s}",
            "{Side}Hand": "hand_{s}",
        }
    ),
    **_both_sides(
        {"{Side}UpLeg": "thigh_{s}", "{Side}Leg": "shin_{s}", "{Side}Foot": "foot_{s}", "{Side}ToeBase": "toe_{s}"}
    ),
}
"""CMU motion capture joint (the shipped ``cmu_*`` clips, the CMU database's BVH conversions) ->
humanoid bone."""

_MIXAMO_FINGERS = {
    f"{{Side}}Hand{finger.capitalize()}{k}": f"{finger}{k}_{{s}}"
    for finger in ("thumb", "index", "middle", "ring", "pinky")
    for k in (1, 2)
}

MIXAMO_TO_HUMANOID = {
    "Hips": "hips",
    "Spine": "spine",
    "Spine2": "chest",
    "Neck": "neck",
    "Head": "head",
    **_both_sides(
        {
            "{Side}Shoulder": "clavicle_{s}",
            "{Side}Arm": "upper_arm_{s}",
            "{Side}ForeArm": "forearm_{s}",
            "{Side}Hand": "hand_{s}",
            **_MIXAMO_FINGERS,
        }
    ),
    **_both_sides(
        {"{Side}UpLeg": "thigh_{s}", "{Side}Leg": "shin_{s}", "{Side}Foot": "foot_{s}", "{Side}ToeBase": "toe_{s}"}
    ),
}
"""Mixamo bone (``mixamorig:Hips``, ... as Adobe's auto-rigger names them; the prefix is optional)
-> humanoid bone; two bones per finger (the humanoid has two)."""


@dataclass(frozen=True)
class BoneMap:
    """A map from one family of skeletons onto the humanoid.

    Attributes
    ----------
    name : str
        What ``skinlab convert --names`` calls it.
    names : dict of str to str
        Source bone -> humanoid bone.
    signature : tuple of str
        Source bones that a skeleton of this family has and the others do not; the map is
        offered for a source that has them all (loosely matched).
    """

    name: str
    names: dict
    signature: tuple

    def resolve(self, source_names, target_names) -> dict:
        """This map in the two skeletons' own spellings (:func:`~skinlab.core.retarget.resolve_names`)."""
        return resolve_names(self.names, source_names, target_names)

    def fits(self, source_names) -> bool:
        """Whether a skeleton with bones ``source_names`` has this map's :attr:`signature`."""
        return len(resolve_names({s: s for s in self.signature}, source_names, self.signature)) == len(self.signature)


BONE_MAPS = {
    "cmu": BoneMap("cmu", CMU_TO_HUMANOID, ("LowerBack", "Neck1", "LeftUpLeg")),
    "mixamo": BoneMap("mixamo", MIXAMO_TO_HUMANOID, ("Spine2", "LeftUpLeg", "LeftForeArm")),
}
"""The shipped maps by name; a new family of skeletons is one entry."""


def bone_map_for(source_names, target_names):
    """The shipped map that pairs the most bones of two skeletons, or None.

    Parameters
    ----------
    source_names, target_names : sequence of str
        The bone names of the skeleton a motion comes from and of the one it goes to.

    Returns
    -------
    (str, dict) or None
        The map's name and its pairs in the skeletons' own spelling; None when no map's
        :attr:`~BoneMap.signature` is in the source or none of its bones is in the target.
    """
    best = None
    for bone_map in BONE_MAPS.values():
        if bone_map.fits(source_names):
            names = bone_map.resolve(source_names, target_names)
            if names and (best is None or len(names) > len(best[1])):
                best = (bone_map.name, names)
    return best
