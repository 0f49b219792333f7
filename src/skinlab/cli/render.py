"""``skinlab render``: one offscreen image of a built-in model or of a rig file, in a pose."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from skinlab.cli._shared import built_in_model, is_file_name, progress_bar, rig_file
from skinlab.core.binding import BIND_METHODS
from skinlab.core.skinning import SKINNING_METHODS

__all__ = ["add_parser", "run"]

BUILT_IN_ANIMATIONS = ("walk", "wave", "twist")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".pdf", ".svg")


def _size(text: str):
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, e.g. 800x600, got {text!r}")
    width, height = int(match[1]), int(match[2])
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"width and height must be 16..8192 pixels, got {width}x{height}")
    return width, height


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``render`` and its options with ``subparsers``; return its parser."""
    render = subparsers.add_parser(
        "render",
        help="render one image of a model",
        description="Render a model, bound to its skeleton, in a pose, offscreen.",
    )
    render.add_argument(
        "--model",
        default="humanoid",
        metavar="humanoid|tube|helix|FILE.gltf|FILE.glb|FILE.bvh",
        help="a built-in model (default humanoid) or a glTF model or BVH clip",
    )
    render.add_argument("--vertices", type=int, help="vertices of the humanoid, 500..100000 (default 12000)")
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
    render.add_argument("--time", type=float, help="seconds into the animation (default 0)")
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
    render.add_argument("--azimuth", type=float, default=20.0, help="view direction about Y in degrees")
    render.add_argument("--elevation", type=float, default=10.0, help="view elevation in degrees")
    render.add_argument("--samples", type=int, default=4, help="MSAA samples (default 4; 0 for none)")
    render.add_argument("--wireframe", action="store_true", help="draw the triangle edges")
    render.add_argument("--bones", action="store_true", help="draw the skeleton through the mesh")
    render.add_argument(
        "--weights",
        choices=BIND_METHODS,
        default="distance",
        help="binding method: distance (the thesis's, default), geodesic (along the body) or heat (bone heat)",
    )
    render.add_argument("--out", type=Path, help="output image: .png (or .jpg, .pdf, .svg)")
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


def _posed(args, parser, skeleton):
    """A built-in model's skeleton posed by ``--pose`` or by ``--animation`` at ``--time``."""
    if args.time is not None and args.animation is None:
        parser.error("--time needs --animation")
    if args.pose is not None:
        return _pose_file(args, parser, skeleton)
    if args.animation is None:
        return skeleton
    animation = _animation(args, parser, skeleton)
    posed = skeleton.copy()
    animation.apply(posed, 0.0 if args.time is None else args.time)
    return posed


def _file_pose(args, parser, rig):
    """A copy of ``rig``'s skeleton posed at ``--time`` by its one clip or by its animation ``--animation``."""
    skeleton, time_ = rig.skeleton.copy(), 0.0 if args.time is None else args.time
    if rig.binding is None and len(rig.animations) == 1:  # a clip (BVH): its one motion
        if args.animation is not None:
            parser.error("--animation: a BVH file has one motion; give --time only")
        rig.animation.apply(skeleton, time_, loop=False)
    elif args.animation is not None:
        if args.animation not in rig.animations:
            names = ", ".join(rig.animations) or "none"
            parser.error(f"--animation: {args.model!r} has no animation {args.animation!r}; it has {names}")
        rig.animations[args.animation].apply(skeleton, time_, loop=False)
    elif args.time is not None:
        parser.error("--time needs --animation NAME for a glTF model")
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
def _check_output(args, parser) -> None:
    if args.out is None:
        parser.error("--out FILE.png is required")
    if args.out.suffix.lower() not in IMAGE_SUFFIXES:
        parser.error(f"--out: expected a file ending in {', '.join(IMAGE_SUFFIXES)}, got {str(args.out)!r}")
    folder = args.out.parent if str(args.out.parent) else Path(".")
    if not folder.is_dir():
        parser.error(f"--out: folder {str(folder)!r} does not exist")
    if args.samples < 0:
        parser.error(f"--samples: must be >= 0, got {args.samples}")


def _renderer(args):
    """An offscreen Renderer of ``--size``, or None (the reason printed) where OpenGL is missing."""
    from skinlab.render.renderer import Renderer

    width, height = args.size
    try:
        return Renderer(width, height, samples=args.samples)
    except RuntimeError as exc:
        print(f"skinlab render: error: {exc}", file=sys.stderr)
        return None


def run(args) -> int:
    """Render the image ``args`` describe and print its path; exit status 1 if OpenGL is missing."""
    parser = args.command_parser
    _check_output(args, parser)
    from skinlab.core.binding import bind
    from skinlab.render import media
    from skinlab.render.renderer import save_figure_image

    if is_file_name(args.model):
        return _render_file(args, parser)
    mesh, skeleton = built_in_model(args, parser)
    posed = _posed(args, parser, skeleton)
    color = _color(args, parser, skeleton)
    with progress_bar(f"binding ({args.weights})") as bar:
        binding = bind(mesh, skeleton, method=args.weights, progress=bar)
    renderer = _renderer(args)
    if renderer is None:
        return 1
    with renderer:
        camera = renderer.camera_for(binding, azimuth=args.azimuth, elevation=args.elevation)
        image = media.render_skinned(
            renderer,
            binding,
            posed.forward_kinematics(),
            method=args.method,
            camera=camera,
            color=color,
            wireframe=args.wireframe,
            show_bones=args.bones,
        )
    path = save_figure_image(image, args.out, dpi=100)
    print(path)
    return 0


def _render_file(args, parser) -> int:
    """``render --model FILE``: the file's rig (or skeleton) at ``--time``."""
    from skinlab.core.mesh import Mesh
    from skinlab.core.skinning import skin
    from skinlab.render.renderer import save_figure_image

    if args.vertices is not None or args.pose is not None or args.weights != "distance":
        parser.error("--vertices, --pose and --weights apply to the built-in models only (a file brings its weights)")
    rig = rig_file(args.model, parser)
    skeleton, binding = _file_pose(args, parser, rig), rig.binding
    args.model = Path(args.model).name
    color = _color(args, parser, skeleton)
    renderer = _renderer(args)
    if renderer is None:
        return 1
    with renderer:
        pose = skeleton.forward_kinematics()
        if binding is None:
            camera = renderer.camera_for(pose, azimuth=args.azimuth, elevation=args.elevation)
            image = renderer.render(pose, camera=camera)
        else:
            skinned = Mesh(skin(binding, pose)[0], binding.mesh.triangles)
            camera = renderer.camera_for(skinned, azimuth=args.azimuth, elevation=args.elevation)
            try:
                image = renderer.render(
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
    print(save_figure_image(image, args.out, dpi=100))
    return 0
