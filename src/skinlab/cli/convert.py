"""``skinlab convert``: a BVH clip retargeted onto a model, or a glTF model with one more motion, written as glTF."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from skinlab.cli._shared import add_model_arguments, check_output, model_binding, model_rig, rig_file

__all__ = ["add_parser", "run"]

RIG_SUFFIXES = (".gltf", ".glb")
"""The suffixes of :data:`skinlab.formats.SAVERS` whose format holds a whole rig (mesh, skeleton,
binding, animations), the only output ``convert`` has."""

EXAMPLES = """\
examples:
  skinlab convert cmu_walk walk.glb --model humanoid
  skinlab convert cmu_walk body_walk.glb --model body.obj --skeleton body.json --weights heat
  skinlab convert mixamo_walk.bvh walk.glb --model humanoid --names mixamo
  skinlab convert fox fox_walk.glb --motion my_walk.bvh --names map.json
"""


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``convert`` and its arguments with ``subparsers``; return its parser."""
    convert = subparsers.add_parser(
        "convert",
        help="write a glTF from a BVH clip and a model, or a glTF with another animation",
        description="Convert to glTF 2.0 (.gltf or .glb): a BVH clip retargeted onto a model, or a glTF model "
        "with a motion from another file added. Bones are paired by name, loosely (case, prefixes such as "
        "mixamorig:, the spelling of left and right do not count), or by a shipped map (cmu, mixamo: onto the "
        "humanoid) when it pairs more, or by --names.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    convert.add_argument("input", metavar="IN", help="a .bvh clip or a .gltf/.glb model, or a sample name")
    convert.add_argument("output", type=Path, metavar="OUT", help="the .gltf or .glb to write")
    add_model_arguments(convert)
    convert.add_argument("--motion", metavar="FILE.bvh|FILE.gltf", help="for a glTF input: the motion to add")
    convert.add_argument(
        "--names",
        metavar="MAP.json|cmu|mixamo",
        help="source bone -> target bone: a JSON object, or a shipped map onto the humanoid",
    )
    return convert


def _bone_list(label: str, skeleton) -> str:
    return f"{label} has {skeleton.n_bones} bones: {', '.join(skeleton.names)}"


def _names_file(args, parser, source, target) -> dict:
    """The map of ``--names MAP.json``, its bones found in the two skeletons (loosely)."""
    import json

    from skinlab.core.retarget import resolve_names

    try:
        names = json.loads(Path(args.names).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        parser.error(f"--names: cannot read {args.names!r}: {exc}")
    if not isinstance(names, dict) or not all(isinstance(v, str) for v in names.values()):
        parser.error("--names: expected a JSON object of source bone name -> target bone name")
    found = resolve_names(names, source.names, target.names)
    missing = [s for s, t in names.items() if resolve_names({s: t}, source.names, target.names) == {}]
    if missing or len(found) != len(names):
        parser.error(
            f"--names: bones of {', '.join(map(repr, missing)) or 'two entries'} not found, or not one to one; "
            f"{_bone_list('the motion', source)}; {_bone_list('the model', target)}"
        )
    return found


def _names_map(args, parser, source, target) -> dict:
    """Source bone -> target bone: ``--names``, else the loose name match or a shipped map, whichever pairs more."""
    from skinlab.core.retarget import match_bone_names
    from skinlab.models.bone_maps import BONE_MAPS, bone_map_for

    if args.names in BONE_MAPS:
        names, how = BONE_MAPS[args.names].resolve(source.names, target.names), f"the {args.names} map"
    elif args.names is not None:
        names, how = _names_file(args, parser, source, target), str(args.names)
    else:
        names, how = match_bone_names(source.names, target.names), "name"
        preset = bone_map_for(source.names, target.names)
        if preset is not None and len(preset[1]) > len(names):
            names, how = preset[1], f"the {preset[0]} map"
    if not names:
        parser.error(
            f"--names: no bones of the two skeletons pair up by {how} (case, prefixes such as mixamorig: and "
            f"left/right spellings aside); give --names MAP.json or one of {', '.join(BONE_MAPS)}; "
            f"{_bone_list('the motion', source)}; {_bone_list('the model', target)}"
        )
    print(f"skinlab convert: {len(names)} of {source.n_bones} bones paired by {how}", file=sys.stderr)
    return names


def _at_first_frame(clip):
    """A clip (a rig without a mesh) with its skeleton posed at its first frame, the clip's reference pose."""
    from skinlab.core.rig import Rig

    start = clip.skeleton.copy()
    clip.animation.apply(start, float(clip.animation.times[0]), loop=False)
    return Rig(skeleton=start, animations=clip.animations)


def _convert_target(args, parser):
    """The model a clip is retargeted onto: (mesh, skeleton, binding) of ``--model``."""
    if args.motion is not None:
        parser.error("--motion applies to a glTF input; a BVH input is the motion")
    if args.model is None:
        parser.error("--model is required for a BVH input (humanoid, tube, helix, a sample or a model file)")
    rig, _ = model_rig(args, parser, args.model)
    if rig.mesh is None:
        parser.error(f"--model: {args.model!r} has no mesh")
    binding = model_binding(args, parser, rig)
    return binding.mesh, rig.skeleton, binding


def _check_arguments(args, parser) -> None:
    """parser.error for an output that cannot be written, before any work."""
    from skinlab.formats import SAVERS, suffix

    try:
        suffix(args.output, SAVERS)
    except ValueError as exc:
        parser.error(f"OUT: {exc}")
    if args.output.suffix.lower() not in RIG_SUFFIXES:
        parser.error(f"OUT: a converted rig is written as glTF ({', '.join(RIG_SUFFIXES)}), got {str(args.output)!r}")
    check_output(args.output, parser, "OUT", RIG_SUFFIXES)


def run(args) -> int:
    """Write the rig ``args`` describe with :func:`skinlab.save` and print its path."""
    from skinlab.core.retarget import retarget
    from skinlab.core.rig import Rig
    from skinlab.formats import save

    parser = args.command_parser
    _check_arguments(args, parser)
    loaded = rig_file(args.input, parser, "IN")
    if loaded.mesh is not None:  # a model, with --motion added
        if args.model is not None or args.skeleton is not None or args.vertices is not None:
            parser.error("--model, --skeleton and --vertices apply to a BVH input; a glTF input is its own model")
        mesh, skeleton, animations = loaded.mesh, loaded.skeleton, dict(loaded.animations)
        morph_targets = loaded.morph_targets
        binding = model_binding(args, parser, loaded)
        mesh = binding.mesh
        motions = []
        if args.motion is not None:
            motion = rig_file(args.motion, parser, "--motion")
            motions.append(motion if motion.mesh is not None else _at_first_frame(motion))
    else:  # a clip, retargeted onto --model
        (mesh, skeleton, binding), animations, morph_targets = _convert_target(args, parser), {}, None
        motions = [_at_first_frame(loaded)]
    for motion in motions:
        names = _names_map(args, parser, motion.skeleton, skeleton)
        for animation_name, animation in motion.animations.items():
            try:
                animations[animation_name] = retarget(animation, motion.skeleton, skeleton, names)
            except (KeyError, ValueError) as exc:
                parser.error(f"--names: {exc}")
    try:
        print(save(args.output, Rig(mesh, skeleton, binding, animations, morph_targets=morph_targets)))
    except ValueError as exc:
        parser.error(f"OUT: {exc}")
    return 0
