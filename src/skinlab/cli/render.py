"""``skinlab render``: one offscreen image of a built-in model or of a rig file, in a pose."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from skinlab.cli._shared import add_model_arguments, check_output, finite, is_file_name, model_binding, model_rig
from skinlab.core.skinning import SKINNING_METHODS

__all__ = ["add_parser", "run"]

BUILT_IN_ANIMATIONS = ("walk", "wave", "twist")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".pdf", ".svg")
MAX_SAMPLES = 64
"""The largest ``--samples`` the command takes; the OpenGL driver may allow fewer (llvmpipe: 8)."""


def _size(text: str):
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, e.g. 800x600, got {text!r}")
    width, height = int(match[1]), int(match[2])
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"width and height must be 16..8192 pixels, got {width}x{height}")
    return width, height


EXAMPLES = """\
examples:
  skinlab render --model tube --animation twist --time 0.5 --method dqs --out twist.png
  skinlab render --model fox --animation Walk --time 0.4 --bones --out fox.png
  skinlab render --model fox --weights heat --color weight:b_Head_05 --out heat.png
  skinlab render --model body.obj --skeleton walk.bvh --time 1.2 --out body.png
  skinlab render --model cmu_walk --time 1.0 --out skeleton.png
"""


def _samples(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 0 <= value <= MAX_SAMPLES:
        raise argparse.ArgumentTypeError(f"must be 0..{MAX_SAMPLES}, got {value}")
    return value


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``render`` and its options with ``subparsers``; return its parser."""
    render = subparsers.add_parser(
        "render",
        help="render one image of a model",
        description="Render a model, bound to its skeleton, in a pose, offscreen.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_model_arguments(render, default="humanoid")
    posing = render.add_mutually_exclusive_group()
    posing.add_argument(
        "--pose",
        type=Path,
        metavar="SKELETON.json",
        help="a skeleton file (skinlab.save) whose rotations pose the model",
    )
    posing.add_argument(
        "--animation",
        metavar="walk|wave|twist|FILE.json|NAME",
        help="a built-in animation (walk, wave: humanoid; twist: any), an animation file, or a glTF model's animation",
    )
    render.add_argument(
        "--time", type=finite, help="seconds into the animation (default 0); a clip (.bvh) plays its own motion"
    )
    render.add_argument(
        "--color",
        default="influence",
        metavar="influence|plain|weight:BONE",
        help="influence zones (default), plain clay, or one bone's weight",
    )
    render.add_argument(
        "--method",
        choices=SKINNING_METHODS,
        default=None,
        help="linear blend (default), dual quaternion or matrix palette skinning (default for a glTF rig "
        "with an uneven scale above a turning joint, which only the palette shader can follow)",
    )
    render.add_argument("--size", type=_size, default=(800, 600), metavar="WxH", help="image size (default 800x600)")
    render.add_argument("--azimuth", type=finite, default=20.0, help="view direction about Y in degrees")
    render.add_argument("--elevation", type=finite, default=10.0, help="view elevation in degrees")
    render.add_argument(
        "--samples", type=_samples, default=4, help=f"MSAA samples, 0..{MAX_SAMPLES} (default 4; 0 for none)"
    )
    render.add_argument("--wireframe", action="store_true", help="draw the triangle edges")
    render.add_argument("--bones", action="store_true", help="draw the skeleton through the mesh")
    render.add_argument(
        "--out", type=Path, required=True, metavar="FILE.png", help="output image: .png (or .jpg, .pdf, .svg)"
    )
    return render


# ------------------------------------------------------------------------ posing
def _pose_file(args, parser, skeleton):
    """A copy of ``skeleton`` with the rotations of the skeleton in file ``--pose``."""
    from skinlab.formats import load

    try:
        loaded = load(args.pose).skeleton
    except (OSError, ValueError) as exc:
        parser.error(f"--pose: cannot read {str(args.pose)!r}: {exc}")
    if loaded is None:
        parser.error(f"--pose: {str(args.pose)!r} holds no skeleton")
    if sorted(loaded.names) != sorted(skeleton.names):
        parser.error(
            f"--pose: the skeleton in {str(args.pose)!r} has other bones than the {args.model}'s "
            f"({loaded.n_bones} vs {skeleton.n_bones}); save a pose of this model's skeleton"
        )
    posed = skeleton.copy()
    for name in skeleton.names:
        posed.set_rotation(name, loaded.rotation(name))
    return posed


def _animation(args, parser, skeleton):
    """The animation ``--animation`` of ``skeleton``: a built-in one or one read from a file."""
    from skinlab.core.animation import helix_twist
    from skinlab.formats import load
    from skinlab.models.clips import walk_cycle, wave

    if args.animation in BUILT_IN_ANIMATIONS:
        if args.animation != "twist" and args.model != "humanoid":
            parser.error(f"--animation {args.animation} is made for the humanoid; use --model humanoid or twist")
        make = {"walk": walk_cycle, "wave": wave, "twist": helix_twist}[args.animation]
        return make(skeleton)
    try:
        animation = load(args.animation).animation
    except (OSError, ValueError) as exc:
        parser.error(
            f"--animation: {args.animation!r} is neither one of {', '.join(BUILT_IN_ANIMATIONS)} "
            f"nor a readable animation file: {exc}"
        )
    if sorted(animation.names) != sorted(skeleton.names):
        parser.error(f"--animation: {args.animation!r} animates other bones than the {args.model}'s")
    if animation.n_keys == 0:
        parser.error(f"--animation: {args.animation!r} has no keys")
    return animation


def _own_motion(args, parser, rig, skeleton) -> bool:
    """Pose ``skeleton`` by the rig's own animation ``--animation`` (or a clip's one motion); whether it did."""
    own, clip = rig.animations, rig.binding is None and len(rig.animations) == 1
    time_ = 0.0 if args.time is None else args.time
    if clip and args.animation is None:  # a BVH clip, or a mesh with a --skeleton clip: its one motion
        rig.animation.apply(skeleton, time_, loop=False)
        return True
    if clip:
        parser.error(f"--animation: {args.model!r} plays the one motion of its BVH file; give --time only")
    if args.animation in own:
        own[args.animation].apply(skeleton, time_, loop=False)
        return True
    if own and args.animation is None and args.time is not None:
        parser.error(f"--time needs --animation NAME; {args.model!r} has {', '.join(own)}")
    if (
        own
        and args.animation is not None
        and not (args.animation in BUILT_IN_ANIMATIONS or is_file_name(args.animation))
    ):
        parser.error(f"--animation: {args.model!r} has no animation {args.animation!r}; it has {', '.join(own)}")
    return False


def _posed(args, parser, rig):
    """A copy of the rig's skeleton posed by ``--pose``, by ``--animation`` at ``--time`` or by its own clip."""
    skeleton = rig.skeleton.copy()
    if args.pose is not None:
        if args.time is not None:
            parser.error("--time needs --animation")
        return _pose_file(args, parser, skeleton)
    if _own_motion(args, parser, rig, skeleton):
        return skeleton
    if args.animation is None:
        if args.time is not None:
            parser.error("--time needs --animation")
        return skeleton
    animation = _animation(args, parser, skeleton)
    animation.apply(skeleton, 0.0 if args.time is None else args.time)
    return skeleton


def _color(args, parser, skeleton):
    if args.color in ("influence", "plain"):
        return args.color
    if args.color.startswith("weight:"):
        bone = args.color.split(":", 1)[1]
        if bone not in skeleton.names:
            parser.error(f"--color: no bone called {bone!r}; the {args.model}'s bones are {', '.join(skeleton.names)}")
        return ("weight", bone)
    parser.error(f"--color: expected influence, plain or weight:BONE, got {args.color!r}")


# ----------------------------------------------------------------------- drawing
def _renderer(args, parser):
    """An offscreen Renderer of ``--size``, or None (the reason printed) where OpenGL is missing."""
    from skinlab.render.renderer import Renderer

    width, height = args.size
    try:
        return Renderer(width, height, samples=args.samples)
    except ValueError as exc:  # more samples than this driver has
        parser.error(f"--samples: {exc}")
    except RuntimeError as exc:
        print(f"skinlab render: error: {exc}", file=sys.stderr)
        return None


def _draw(args, parser, renderer, binding, skeleton, color):
    """The image of ``binding`` in the pose of ``skeleton``, framed on the posed mesh."""
    from skinlab.core.mesh import Mesh
    from skinlab.core.skinning import skin

    pose = skeleton.forward_kinematics()
    skinned = Mesh(skin(binding, pose, normals=False), binding.mesh.triangles)
    camera = renderer.camera_for(skinned, azimuth=args.azimuth, elevation=args.elevation)
    try:
        return renderer.render(
            binding,
            pose,
            camera=camera,
            color=color,
            method=args.method,
            wireframe=args.wireframe,
            show_bones=args.bones,
        )
    except ValueError as exc:  # a method that cannot follow the rig's shear
        parser.error(f"--method {args.method}: {exc}")


def run(args) -> int:
    """Render the image ``args`` describe and print its path; exit status 1 if OpenGL is missing."""
    from skinlab.render.renderer import save_figure_image

    parser = args.command_parser
    check_output(args.out, parser, "--out", IMAGE_SUFFIXES)
    rig, built_in = model_rig(args, parser, args.model)
    if not built_in:
        args.model = Path(args.model).name
    if rig.mesh is None and args.weights is not None:
        parser.error(f"--weights: {args.model!r} is a skeleton without a mesh; there is nothing to bind")
    skeleton = _posed(args, parser, rig)
    color = _color(args, parser, skeleton)
    renderer = _renderer(args, parser)
    if renderer is None:
        return 1
    with renderer:
        if rig.mesh is None:
            pose = skeleton.forward_kinematics()
            image = renderer.render(
                pose, camera=renderer.camera_for(pose, azimuth=args.azimuth, elevation=args.elevation)
            )
        else:
            image = _draw(args, parser, renderer, model_binding(args, parser, rig), skeleton, color)
    print(save_figure_image(image, args.out, dpi=100))
    return 0
