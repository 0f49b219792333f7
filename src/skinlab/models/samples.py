"""Small, freely licensed rigs and motion capture shipped in ``skinlab/models/data``.

:func:`sample` loads one by name (``skinlab.models.sample``, also ``skinlab.sample``);
:data:`SAMPLES` lists them with their files (``skinlab render --model fox`` takes
these names too). The map of the CMU clips' joints onto the humanoid, :data:`CMU_TO_HUMANOID`,
is :mod:`skinlab.models.bone_maps`'s. Licences and attribution:
``skinlab/models/data/LICENSES.md`` (CC0, CC-BY 4.0, MIT, the CMU database's free licence).
They sit in the models layer, beside the procedural models, above the file readers of
:mod:`skinlab.formats` that load them.
"""

from __future__ import annotations

from pathlib import Path

from skinlab.core.rig import Rig
from skinlab.core.validation import check_choice
from skinlab.formats import load
from skinlab.models.bone_maps import CMU_TO_HUMANOID

__all__ = ["SAMPLES", "DATA", "CMU_TO_HUMANOID", "CMU_FEET", "FOX_FEET", "sample", "sample_path"]

DATA = Path(__file__).parent / "data"
"""The folder holding the sample files."""

SAMPLES = {
    "fox": "Fox.glb",
    "fox_gltf": "Fox.gltf",
    "rigged_simple": "RiggedSimple.gltf",
    "simple_skin": "SimpleSkin.gltf",
    "cmu_01_02": "cmu_01_02_first16.bvh",
    "cmu_walk": "cmu_35_01_walk.bvh",
    "bvh_example": "example.bvh",
}
"""Sample name -> file: the Khronos Fox (24 joints, Survey/Walk/Run) as GLB and embedded glTF,
RiggedSimple (2 joints, a node matrix, unnamed joints), SimpleSkin (2 joints, the smallest
skin), the first 16 frames of CMU subject 01 trial 02 (31 joints, 120 fps), three seconds of
CMU subject 35 walking (trial 01: its T-pose frame, then every fourth captured frame, 30 fps)
and the classic 18-joint Biovision sample."""


CMU_FEET = ("LeftToeBase", "RightToeBase")
"""The CMU skeleton's foot bones whose tails (the toes) touch the ground, left first (foot contacts, foot skate)."""

FOX_FEET = ("b_LeftFoot02_018", "b_RightFoot02_022", "b_LeftHand_011", "b_RightHand_08")
"""The Fox's four feet (hind left, hind right, fore left, fore right), whose tails touch the ground."""


def sample_path(name: str) -> Path:
    """The file of sample ``name`` (one of :data:`SAMPLES`)."""
    return DATA / SAMPLES[check_choice(name, "name", SAMPLES)]


def sample(name: str, scale: float = 1.0) -> Rig:
    """Load a shipped sample, through :func:`skinlab.load`.

    Parameters
    ----------
    name : str
        One of :data:`SAMPLES`.
    scale : float
        For the BVH samples, multiplies offsets and positions (the CMU file is in inches / 0.45;
        ``scale=0.056444`` gives metres). The glTF samples are in metres and take no scale
        (another value than 1 is refused).

    Returns
    -------
    Rig
        The glTF samples' skinned rigs; the BVH samples' clips are rigs without a mesh
        (:attr:`Rig.skeleton` and :attr:`Rig.animation`). For one release a clip also unpacks as
        the ``(skeleton, animation)`` pair ``sample`` returned before, with a ``DeprecationWarning``.
    """
    path = sample_path(name)
    return load(path) if scale == 1.0 else load(path, scale=scale)
