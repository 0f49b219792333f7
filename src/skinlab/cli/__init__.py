"""The ``skinlab`` command (also ``python -m skinlab``).

``skinlab figures --out DIR [--format png,svg,pdf] [--dpi 300] [--only NAME,...] [--list]``
    Regenerates every course figure (:data:`skinlab.course.registry.FIGURES`) without a browser,
    with a progress bar on stderr, and prints an index of the files written.
``skinlab render --model humanoid|tube|helix|FILE.gltf|FILE.glb|FILE.bvh [--vertices N]
[--pose SKELETON.json|FILE] [--animation walk|wave|twist|FILE.json|NAME --time T]
[--color influence|plain|weight:BONE] [--method lbs|dqs|palette] [--weights distance|geodesic|heat] [--size 800x600]
[--wireframe] [--bones] --out FILE.png``
    Renders one image offscreen. A glTF model plays its animation ``NAME`` at the file's time
    ``T`` (clamped to its keys); a BVH clip draws its skeleton at time ``T``. Files are read by
    :func:`skinlab.load` (any suffix of :data:`skinlab.formats.LOADERS`).
``skinlab weights [--vertices N] [--methods distance,geodesic,heat]``
    Binds the humanoid with each method and prints the table of
    :func:`skinlab.core.weights.quality.weight_report` (leakage between limbs, knee and elbow
    under LBS and DQS, the largest weight jump, seconds to bind), with a progress bar on
    stderr while a binding takes more than a second.
``skinlab convert IN OUT [--model MODEL] [--motion FILE] [--names MAP.json]``
    Writes a rig with :func:`skinlab.save` (a glTF, ``.gltf`` or ``.glb``, is the format that
    holds one): a BVH clip retargeted onto ``--model``
    (built-in names or a glTF file), or a glTF model again, with ``--motion`` (a BVH or glTF
    file) retargeted onto it as one more animation. ``--names`` maps source to target bones
    (JSON object); without it, bones of the same name are matched (the CMU clips onto the
    humanoid with :data:`skinlab.models.samples.CMU_TO_HUMANOID`).
``skinlab doctor``
    Prints :func:`skinlab.cli.doctor.report`: versions, OpenGL, widget extensions.

Bad arguments, unknown models or bones and unreadable files end with a message and exit
status 2; a figure that fails to draw makes ``figures`` exit with status 1 after the rest
are written.
"""

from __future__ import annotations

import argparse
import re
import sys
import textwrap
import time
from pathlib import Path

from skinlab._version import __version__
from skinlab.core.binding import BIND_METHODS
from skinlab.core.skinning import SKINNING_METHODS

__all__ = ["main", "build_parser", "ProgressBar", "progress_bar"]

_FORMATS = ("png", "svg", "pdf")
_MODELS = ("humanoid", "tube", "helix")
_BUILT_IN_ANIMATIONS = ("walk", "wave", "twist")
_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".pdf", ".svg")


# ----------------------------------------------------------------------- progress
class ProgressBar:
    """A text progress bar on a stream (stderr by default).

    On a terminal it redraws one line (``[#####-----] 5/10 name``); otherwise (a log, a
    pipe) it prints one line per step.

    Parameters
    ----------
    total : int
        Number of steps.
    stream : file-like, optional
        Default ``sys.stderr``.
    width : int
        Characters of the bar.
    """

    def __init__(self, total: int, stream=None, width: int = 28):
        self.total = max(int(total), 1)
        self.stream = sys.stderr if stream is None else stream
        self.width = int(width)
        self.done = 0
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def _bar(self) -> str:
        filled = round(self.width * self.done / self.total)
        return "[" + "#" * filled + "-" * (self.width - filled) + f"] {self.done}/{self.total}"

    def start(self, label: str) -> None:
        """Announce the step about to run."""
        if self._tty:
            self.stream.write(f"\r\033[K{self._bar()} {label} ...")
            self.stream.flush()

    def advance(self, label: str, note: str = "") -> None:
        """Count one step as done."""
        self.done += 1
        line = f"{self._bar()} {label}" + (f" ({note})" if note else "")
        self.stream.write(f"\r\033[K{line}" if self._tty else line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self._tty:
            self.stream.write("\n")
            self.stream.flush()


# ------------------------------------------------------------------------ parsing
def _comma_list(text: str) -> list:
    return [item.strip() for item in text.split(",") if item.strip()]


def _size(text: str):
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, e.g. 800x600, got {text!r}")
    width, height = int(match[1]), int(match[2])
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"width and height must be 16..8192 pixels, got {width}x{height}")
    return width, height


def _dpi(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 10 <= value <= 1200:
        raise argparse.ArgumentTypeError(f"must be 10..1200, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``skinlab`` command (subcommands figures, render, doctor)."""
    parser = argparse.ArgumentParser(
        prog="skinlab", description="skinlab: skeletal animation and skinning, from the command line."
    )
    parser.add_argument("--version", action="version", version=f"skinlab {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    figures = commands.add_parser(
        "figures",
        help="regenerate every registered figure into a folder",
        description="Draw the registered figures (the thesis's figures and the course's "
        "plots) and save them; no browser needed.",
    )
    figures.add_argument("--out", type=Path, help="output folder (created if missing)")
    figures.add_argument(
        "--format", default="png,svg,pdf", help="comma-separated formats: png, svg, pdf (default all three)"
    )
    figures.add_argument("--dpi", type=_dpi, default=300, help="resolution of PNG files (default 300)")
    figures.add_argument("--only", help="comma-separated figure names (see --list); default all")
    figures.add_argument("--list", action="store_true", help="list the registered figures and exit")
    figures.set_defaults(command_parser=figures)

    render = commands.add_parser(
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
    render.set_defaults(command_parser=render)

    weights = commands.add_parser(
        "weights",
        help="compare the binding methods on the humanoid (leakage, joints, smoothness)",
        description="Bind the humanoid with each method and print leakage between limbs, the knee "
        "and elbow under LBS and DQS, the largest weight jump and the binding time.",
    )
    weights.add_argument("--vertices", type=int, default=12000, help="vertices of the humanoid (default 12000)")
    weights.add_argument(
        "--methods", default=",".join(BIND_METHODS), help="comma-separated binding methods (default all three)"
    )
    weights.set_defaults(command_parser=weights)

    convert = commands.add_parser(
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
    convert.set_defaults(command_parser=convert)

    commands.add_parser(
        "doctor",
        help="check the installation (versions, OpenGL, widget extensions)",
        description="Print versions, the OpenGL renderer and the widget extensions' state.",
    )
    return parser


# ------------------------------------------------------------------------ figures
def _figures_command(args, parser) -> int:
    from skinlab.course._style import export
    from skinlab.course.registry import FIGURES as registry

    if args.list:
        for name, spec in registry.items():
            number = f"fig. {spec.thesis_figure}" if spec.thesis_figure else "-"
            print(f"{name:<24} {number:<8} {spec.caption}")
        return 0
    if args.out is None:
        parser.error("--out DIR is required (the folder to write the figures to)")
    formats = _comma_list(args.format)
    unknown = [f for f in formats if f not in _FORMATS]
    if unknown or not formats:
        parser.error(f"--format: choose from {', '.join(_FORMATS)}; got {args.format!r}")
    names = list(registry) if args.only is None else _comma_list(args.only)
    missing = [n for n in names if n not in registry]
    if missing or not names:
        parser.error(
            f"--only: no figures called {', '.join(missing) or repr(args.only)}; registered are {', '.join(registry)}"
        )
    out = args.out
    if out.exists() and not out.is_dir():
        parser.error(f"--out: {str(out)!r} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        parser.error(f"--out: cannot create {str(out)!r}: {exc}")
    progress = ProgressBar(len(names))
    written, failed = {}, {}
    for name in names:
        progress.start(name)
        started = time.perf_counter()
        try:
            written[name] = export(registry[name].function(), out / name, formats, args.dpi)
        except Exception as exc:  # report and keep going: one broken figure must not cost the others
            failed[name] = f"{type(exc).__name__}: {exc}"
            progress.advance(name, "FAILED")
        else:
            progress.advance(name, f"{time.perf_counter() - started:.1f} s")
    progress.close()
    _print_index(registry, written, out)
    for name, error in failed.items():
        print(f"skinlab figures: error: {name} failed: {error}", file=sys.stderr)
    return 1 if failed else 0


def _print_index(registry, written: dict, out: Path) -> None:
    print(f"Wrote {sum(len(files) for files in written.values())} files for {len(written)} figures to {out}:")
    print(f"{'figure':<24} {'thesis':<7} caption / files")
    for name, files in written.items():
        spec = registry[name]
        number = f"fig. {spec.thesis_figure}" if spec.thesis_figure else "-"
        caption = textwrap.fill(spec.caption, 90, initial_indent=" " * 33, subsequent_indent=" " * 33).lstrip()
        print(f"{name:<24} {number:<7} {caption}")
        print(" " * 33 + ", ".join(Path(f).name for f in files))


# ------------------------------------------------------------------------- render
def _is_file_name(value: str) -> bool:
    """Whether ``value`` names a file skinlab reads (its suffix is in the formats' table), not a built-in."""
    from skinlab.formats import LOADERS

    return Path(value).suffix.lower() in LOADERS


def _rig_file(value, parser, option: str = "--model", needs: tuple = ("skeleton",)):
    """The :class:`~skinlab.Rig` in file ``value`` (:func:`skinlab.load`) with the parts ``needs``, or parser.error."""
    from skinlab.formats import load

    path = Path(value)
    if not path.is_file():
        parser.error(f"{option}: no such file {str(value)!r}")
    try:
        rig = load(path)
    except (OSError, ValueError) as exc:
        parser.error(f"{option}: cannot read {str(value)!r}: {exc}")
    missing = [part for part in needs if part not in rig.parts]
    if missing:
        parser.error(f"{option}: {str(value)!r} has no {' or '.join(missing)}")
    return rig


def _model(args, parser):
    from skinlab.models import shapes as models

    if args.model not in _MODELS:
        parser.error(
            f"--model: expected one of {', '.join(_MODELS)} or a .gltf, .glb, .bvh or skeleton .json file, "
            f"got {args.model!r}"
        )
    if args.vertices is not None and args.model != "humanoid":
        parser.error("--vertices applies to --model humanoid only")
    try:
        if args.model == "humanoid":
            return models.humanoid(12000 if args.vertices is None else args.vertices)
        return models.tube() if args.model == "tube" else models.helix()
    except ValueError as exc:
        parser.error(f"--vertices: {exc}")


def _posed(args, parser, skeleton):
    from skinlab.core.animation import helix_twist
    from skinlab.formats import load
    from skinlab.models.clips import walk_cycle, wave

    if args.time is not None and args.animation is None:
        parser.error("--time needs --animation")
    if args.pose is not None:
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
    if args.animation is None:
        return skeleton
    if args.animation in _BUILT_IN_ANIMATIONS:
        if args.animation != "twist" and args.model != "humanoid":
            parser.error(f"--animation {args.animation} is made for the humanoid; use --model humanoid or twist")
        make = {"walk": walk_cycle, "wave": wave, "twist": helix_twist}[args.animation]
        animation = make(skeleton)
    else:
        try:
            animation = load(args.animation).animation
        except (OSError, ValueError) as exc:
            parser.error(
                f"--animation: {args.animation!r} is neither one of {', '.join(_BUILT_IN_ANIMATIONS)} "
                f"nor a readable animation file: {exc}"
            )
        if sorted(animation.names) != sorted(skeleton.names):
            parser.error(f"--animation: {args.animation!r} animates other bones than the {args.model}'s")
        if animation.n_keys == 0:
            parser.error(f"--animation: {args.animation!r} has no keys")
    posed = skeleton.copy()
    animation.apply(posed, 0.0 if args.time is None else args.time)
    return posed


def _color(args, parser, skeleton):
    if args.color in ("influence", "plain"):
        return args.color
    if args.color.startswith("weight:"):
        bone = args.color.split(":", 1)[1]
        if bone not in skeleton.names:
            parser.error(f"--color: no bone called {bone!r}; the {args.model}'s bones are {', '.join(skeleton.names)}")
        return ("weight", bone)
    parser.error(f"--color: expected influence, plain or weight:BONE, got {args.color!r}")


def _render_command(args, parser) -> int:
    if args.out is None:
        parser.error("--out FILE.png is required")
    if args.out.suffix.lower() not in _IMAGE_SUFFIXES:
        parser.error(f"--out: expected a file ending in {', '.join(_IMAGE_SUFFIXES)}, got {str(args.out)!r}")
    folder = args.out.parent if str(args.out.parent) else Path(".")
    if not folder.is_dir():
        parser.error(f"--out: folder {str(folder)!r} does not exist")
    if args.samples < 0:
        parser.error(f"--samples: must be >= 0, got {args.samples}")
    from skinlab.core.binding import bind
    from skinlab.render import media
    from skinlab.render.renderer import Renderer, save_figure_image

    if _is_file_name(args.model):
        return _render_file(args, parser)
    mesh, skeleton = _model(args, parser)
    posed = _posed(args, parser, skeleton)
    color = _color(args, parser, skeleton)
    with progress_bar(f"binding ({args.weights})") as bar:
        binding = bind(mesh, skeleton, method=args.weights, progress=bar)
    width, height = args.size
    try:
        renderer = Renderer(width, height, samples=args.samples)
    except RuntimeError as exc:
        print(f"skinlab render: error: {exc}", file=sys.stderr)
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
    from skinlab.render.renderer import Renderer, save_figure_image

    if args.vertices is not None or args.pose is not None or args.weights != "distance":
        parser.error("--vertices, --pose and --weights apply to the built-in models only (a file brings its weights)")
    rig = _rig_file(args.model, parser)
    skeleton, binding = _file_pose(args, parser, rig), rig.binding
    args.model = Path(args.model).name
    color = _color(args, parser, skeleton)
    width, height = args.size
    try:
        renderer = Renderer(width, height, samples=args.samples)
    except RuntimeError as exc:
        print(f"skinlab render: error: {exc}", file=sys.stderr)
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


# ------------------------------------------------------------------------ convert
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
    if _is_file_name(args.model):
        rig = _rig_file(args.model, parser, needs=("mesh", "skeleton", "binding"))
        return rig.mesh, rig.skeleton, rig.binding
    args.vertices = None
    mesh, skeleton = _model(args, parser)
    return mesh, skeleton, bind(mesh, skeleton)


def _convert_command(args, parser) -> int:
    from skinlab.core.retarget import retarget
    from skinlab.core.rig import Rig
    from skinlab.formats import SAVERS, save, suffix

    try:
        suffix(args.output, SAVERS)
    except ValueError as exc:
        parser.error(f"OUT: {exc}")
    loaded = _rig_file(args.input, parser, "IN")
    if loaded.mesh is not None:  # a model, with --motion added
        if args.model is not None:
            parser.error("--model applies to a BVH input; a glTF input is its own model")
        mesh, skeleton, binding, animations = loaded.mesh, loaded.skeleton, loaded.binding, dict(loaded.animations)
        motions = []
        if args.motion is not None:
            motion = _rig_file(args.motion, parser, "--motion")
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


# --------------------------------------------------------------------------- main
def progress_bar(description: str):
    """A tqdm bar on stderr that appears only once the work has taken a second.

    Pass it as ``skinlab.bind(..., progress=progress_bar("heat"))``.
    """
    from tqdm import tqdm

    return tqdm(desc=description, delay=1.0, leave=False, file=sys.stderr, unit="step")


def _weights_command(args, parser) -> int:
    from skinlab.core.weights.quality import weight_report
    from skinlab.models import HUMANOID_PARTS, humanoid

    methods = _comma_list(args.methods)
    unknown = [m for m in methods if m not in BIND_METHODS]
    if unknown or not methods:
        parser.error(f"--methods: unknown {unknown}; choose from {', '.join(BIND_METHODS)}")
    try:
        mesh, skeleton = humanoid(args.vertices)
    except (TypeError, ValueError) as exc:
        parser.error(f"--vertices: {exc}")
    with progress_bar("binding") as bar:
        report = weight_report(mesh, skeleton, methods=methods, progress=bar, parts=HUMANOID_PARTS)
    print(report.table())
    return 0


def main(argv=None) -> int:
    """Run the ``skinlab`` command.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 success, 1 a figure or the renderer failed, 2 bad arguments (argparse
        exits with 2 itself, via ``SystemExit``).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    if args.command == "figures":
        return _figures_command(args, args.command_parser)
    if args.command == "render":
        return _render_command(args, args.command_parser)
    if args.command == "weights":
        return _weights_command(args, args.command_parser)
    if args.command == "convert":
        return _convert_command(args, args.command_parser)
    from skinlab.cli import doctor

    print(doctor.report())
    return 0
