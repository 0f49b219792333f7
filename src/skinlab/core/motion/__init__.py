"""Motion beyond one clip at a time: rotation curves, averages, the mixer, root motion, foot skate.

One small module per idea, each readable on its own:

- :mod:`~skinlab.core.motion.curves`: Hermite (glTF CUBICSPLINE with Catmull-Rom tangents)
  and squad rotation curves beside slerp, and the angular-velocity jump at keys they remove;
- :mod:`~skinlab.core.motion.averaging`: weighted averages of several rotations (Markley's
  eigenvector, its power iteration, the geodesic mean it is measured against);
- :mod:`~skinlab.core.motion.clip`: a clip sampled for the mixer, with its gait phase from
  foot contacts and its root motion;
- :mod:`~skinlab.core.motion.mixer`: the :class:`~skinlab.core.motion.mixer.Mixer`: weights,
  cross-fades, additive layers, bone masks, phase sync, root motion, baking;
- :mod:`~skinlab.core.motion.root_motion`: a clip's trajectory taken out and put back;
- :mod:`~skinlab.core.motion.foot_skate`: foot contacts and how far planted feet slide.
"""

from skinlab.core.motion.averaging import average
from skinlab.core.motion.clip import Clip, gait_span, retimed
from skinlab.core.motion.curves import hermite, sample_squad
from skinlab.core.motion.mixer import Mixer, bone_mask, crossfade_weight

__all__ = [
    "Clip",
    "Mixer",
    "average",
    "bone_mask",
    "crossfade_weight",
    "gait_span",
    "hermite",
    "retimed",
    "sample_squad",
]
