"""``skinlab convert``: a BVH clip retargeted onto a model, or a glTF model with one more motion, written as glTF."""

from __future__ import annotations

import argparse
from pathlib import Path

from skinlab.cli._shared import built_in_model, is_file_name, rig_file

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``convert`` and its arguments with ``subparsers``; return its parser."""
    convert = subparsers.add_parser(
        "convert",
        help="write a glTF from a BVH clip and a model, or a glTF with another animation",
        description="Convert to glTF 2.0 (.gltf or .glb): a BVH clip retargeted onto a model, or a glTF model "
        "with a motion from another file added.",
    )
    convert.add_argument("input", type=Path, metavar="IN", help="a .bvh clip or a .gltf/.glb model")
    convert.add_argument("output", type=Path, metavar="OUT", help="the .gltf or .glb to write")
    convert.add_argument("--model", metavar="humanoid|tube|helix|FILE.gltf|FILE.glb", help="for a BVH input")
    convert.add_argument("--motion", type=Path, metavar="FILE.bvh|FILE.gltf", help="for a glTF input")
    convert.add_argument("--names", type=Path, metavar="MAP.json", help="source bone -> target bone (JSON)")
    return convert


def _names_map(args, parser, source, target) -> dict:
    import json

    from skinlab.models.samples import CMU_TO_HUMANOID

    if args.names is not None:
        try:
            names = json.loads(args.names.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            parser.error(f"--names: cannot read {str(args.names)!r}: {exc}")
        if not isinstance(names, dict) or not all(isinstance(v, str) for v in names.values()):
            parser.error("--names: expected a JSON object of source bone name -> target bone name")
        return names
    names = {n: n for n in source.names if n in target.names}
    if not names and set(CMU_TO_HUMANOID) <= set(source.names) and set(CMU_TO_HUMANOID.values()) <= set(target.names):
        return dict(CMU_TO_HUMANOID)
    if not names:
        parser.error("--names: the two skeletons share no bone names; give --names MAP.json")
    return names


def _at_first_frame(clip):
    """A clip (a rig without a mesh) with its skeleton posed at its first frame, the clip's reference pose."""
    from skinlab.core.rig import Rig

    start = clip.skeleton.copy()
    clip.animation.apply(start, float(clip.animation.times[0]), loop=False)
    return Rig(skeleton=start, animations=clip.animations)


def _convert_target(args, parser, clip):
    """The model a clip is retargeted onto: (mesh, skeleton, binding) of ``--model``."""
    from skinlab.core.binding import bind

    if args.motion is not None:
        parser.error("--motion applies to a glTF input; a BVH input is the motion")
    if args.model is None:
        parser.error("--model is required for a BVH input (humanoid, tube, helix or a glTF file)")
    if is_file_name(args.model):
        rig = rig_file(args.model, parser, needs=("mesh", "skeleton", "binding"))
        return rig.mesh, rig.skeleton, rig.binding
    args.vertices = None
    mesh, skeleton = built_in_model(args, parser)
    return mesh, skeleton, bind(mesh, skeleton)


def run(args) -> int:
    """Write the rig ``args`` describe with :func:`skinlab.save` and print its path."""
    from skinlab.core.retarget import retarget
    from skinlab.core.rig import Rig
    from skinlab.formats import SAVERS, save, suffix

    parser = args.command_parser
    try:
        suffix(args.output, SAVERS)
    except ValueError as exc:
        parser.error(f"OUT: {exc}")
    loaded = rig_file(args.input, parser, "IN")
    if loaded.mesh is not None:  # a model, with --motion added
        if args.model is not None:
            parser.error("--model applies to a BVH input; a glTF input is its own model")
        mesh, skeleton, binding, animations = loaded.mesh, loaded.skeleton, loaded.binding, dict(loaded.animations)
        motions = []
        if args.motion is not None:
            motion = rig_file(args.motion, parser, "--motion")
            motions.append(motion if motion.mesh is not None else _at_first_frame(motion))
    else:  # a clip, retargeted onto --model
        (mesh, skeleton, binding), animations = _convert_target(args, parser, loaded), {}
        motions = [_at_first_frame(loaded)]
    for motion in motions:
        names = _names_map(args, parser, motion.skeleton, skeleton)
        for animation_name, animation in motion.animations.items():
            try:
                animations[animation_name] = retarget(animation, motion.skeleton, skeleton, names)
            except (KeyError, ValueError) as exc:
                parser.error(f"--names: {exc}")
    try:
        print(save(args.output, Rig(mesh, skeleton, binding, animations)))
    except ValueError as exc:
        parser.error(f"OUT: {exc}")
    return 0
