"""What three.js r97 shows of a ThreeView, computed here from the widgets' state (an independent check).

For a ``SkinnedMesh`` bound at the identity three.js skins the geometry's rest positions by
``v' = sum_i w_i (R_i v + p_i)`` with each bone's quaternion ``R_i`` and position ``p_i``
(``Vector3.applyQuaternion``, :func:`skinlab.ui.threeview.apply_xyzw`); the scene is the model
shifted by its centre, so world coordinates are ``v' + centre``.
"""

from __future__ import annotations

import numpy as np

from skinlab.ui.threeview import apply_xyzw


def shown_positions(view) -> np.ndarray:
    """The mesh's vertex positions (n, 3) in skinlab's world coordinates, as the browser draws them."""
    attributes = view.mesh.geometry.attributes
    positions = np.asarray(attributes["position"].array, dtype=np.float64)
    if view.skinning == "vertices":
        return positions
    index = np.asarray(attributes["skinIndex"].array).astype(int)
    weight = np.asarray(attributes["skinWeight"].array, dtype=np.float64)
    moved = np.zeros_like(positions)
    for k in range(4):
        bones = [view.skin_bones[b] for b in index[:, k]]
        rotation = np.array([b.quaternion for b in bones], dtype=np.float64)
        offset = np.array([b.position for b in bones], dtype=np.float64)
        moved += weight[:, k : k + 1] * (apply_xyzw(positions, rotation) + offset)
    return moved + view._centre
