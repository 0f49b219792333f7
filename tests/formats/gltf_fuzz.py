"""Mutations of glTF documents for the fuzz tests, and what a mutated file must do.

:func:`mutate` changes a few places of a JSON document (drawn from :func:`paths` by hypothesis);
:func:`load_or_value_error` loads the written file: a ``ValueError`` naming it, or a rig that
skins and animates to finite numbers. ``tests/formats/test_fuzz_hostile.py`` mutates further,
from seeds, every format.
"""

import copy
import warnings

import numpy as np
from hypothesis import strategies as st

import skinlab
from skinlab.formats.gltf import load_gltf

VALUES = st.one_of(
    st.integers(-3, 300),
    st.sampled_from([None, "", "x", 1e308, -1.5, True, [], {}, [0, 0, 0], "data:;base64,AAAA", "LINEAR", "STEP"]),
)
"""What a mutated place may become."""


def paths(value, prefix=()):
    """Every place of the JSON tree ``value`` as a path of keys and indices, but ``uri`` keys."""
    if isinstance(value, dict):
        for key, item in value.items():
            if key != "uri":
                yield prefix + (key,)
            yield from paths(item, prefix + (key,))
    elif isinstance(value, list):
        for k, item in enumerate(value):
            yield prefix + (k,)
            yield from paths(item, prefix + (k,))


def mutate(doc, data, places: list, values=VALUES, most: int = 3) -> None:
    """Change 1 to ``most`` of ``places`` in ``doc``, in place, as hypothesis's ``data`` draws.

    Each change drops the place (where it is a dict's key) or sets it to a copy of a drawn
    ``values`` example; a place an earlier change took away is passed over.
    """
    for _ in range(data.draw(st.integers(1, most))):
        path = data.draw(st.sampled_from(places))
        target = doc
        try:
            for key in path[:-1]:
                target = target[key]
            if data.draw(st.booleans()) and isinstance(target, dict):
                target.pop(path[-1], None)
            else:
                target[path[-1]] = copy.deepcopy(data.draw(values))  # sampled_from hands out one [] and one {}
        except (KeyError, IndexError, TypeError):
            continue


def load_or_value_error(path):
    """A mutated file raises a ValueError naming it, or loads into a rig that skins and animates
    to finite numbers (its bone-local copies, derived on first use, finite too)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            rig = load_gltf(path)
        except ValueError as exc:
            assert path.name in str(exc)
            return
    if rig.skeleton is None:  # a file without skins: a static mesh
        assert np.isfinite(rig.mesh.positions).all() and np.isfinite(rig.mesh.normals).all()
        return
    posed = rig.skeleton.copy()
    for animation in rig.animations.values():
        animation.apply(posed, 0.5 * animation.duration, loop=False)
    morph = rig.morph_targets
    weights = [None] if morph is None else [morph.weights(name, 0.5) for name in morph.animations] + [None]
    for pose in (rig.skeleton.forward_kinematics(), posed.forward_kinematics()):
        for method in ("lbs", "palette"):
            for w in weights:
                positions, normals = skinlab.skin(
                    rig.binding, pose, method=method, morph_targets=morph, morph_weights=w
                )
                assert np.isfinite(positions).all() and np.isfinite(normals).all()
    assert np.isfinite(rig.binding.local_positions).all() and np.isfinite(rig.binding.local_normals).all()
