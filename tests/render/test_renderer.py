"""The offscreen Renderer (issue 3): images, colour modes, overlays drawn, GPU skinning, its GL thread and buffers.

GPU results are compared with the numpy core; images are checked with numpy (coverage,
centring, where a pose change shows up, colours). The ``renderer`` fixture (tests/conftest.py) is
one 256 x 256 MSAA renderer per module that must leave no GL error behind; ``tube``
(tests/render/conftest.py) is the three-bone tube, bound.
"""

from __future__ import annotations

import re
import threading
from pathlib import Path

import numpy as np
import pytest

import skinlab
from poses import random_pose
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.dual_quaternion import bone_dual_quaternions, dual_quaternion_apply
from skinlab.core.skinning import SKINNING_METHODS
from skinlab.render.colors import bone_colors, weight_colors
from skinlab.render.probe import GL_INSTALL_HINT
from skinlab.render.renderer import Renderer
from skinlab.render.uniforms import MAX_BONES

WHITE = np.array([255, 255, 255])


@pytest.fixture(scope="module")
def humanoid():
    """The default humanoid and its skeleton, bound with 4 bones per vertex."""
    mesh, skeleton = models.humanoid()
    return skinlab.bind(mesh, skeleton), skeleton


def bent(skeleton: skinlab.Skeleton, bone: str, angle: float, axis=(0.0, 0.0, 1.0)) -> skinlab.Pose:
    posed = skeleton.copy()
    posed.set_rotation(bone, quat.multiply(posed.rotation(bone), quat.from_axis_angle(axis, angle)))
    return posed.forward_kinematics()


def foreground(image: np.ndarray) -> np.ndarray:
    """Pixels that differ from the white background, (h, w) bool."""
    return np.any(image[..., :3] != WHITE, axis=-1)


def dark_pixels(image: np.ndarray) -> int:
    return int(np.sum(image[..., :3].max(axis=-1) < 90))


def partly_covered(image: np.ndarray) -> int:
    """Pixels with an alpha strictly between 0 and 255 (antialiased edges)."""
    return int(np.sum((image[..., 3] > 0) & (image[..., 3] < 255)))


def dilated(mask: np.ndarray, pixels: int) -> np.ndarray:
    """``mask`` grown by ``pixels`` in every direction (square neighbourhood)."""
    padded = np.pad(mask, pixels)
    h, w = mask.shape
    grown = np.zeros_like(mask)
    for dy in range(2 * pixels + 1):
        for dx in range(2 * pixels + 1):
            grown |= padded[dy : dy + h, dx : dx + w]
    return grown


@pytest.mark.parametrize("bones_per_vertex", [1, 2, 3, 4])
def test_skin_on_gpu_equals_skin(renderer, humanoid, bones_per_vertex):
    _, skeleton = humanoid
    binding = skinlab.bind(humanoid[0].mesh, skeleton, bones_per_vertex=bones_per_vertex)
    rng = np.random.default_rng(bones_per_vertex)
    for _ in range(3):
        pose = random_pose(skeleton, rng)
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose)
        positions, normals = skinlab.skin(binding, pose)
        assert gpu_positions.dtype == np.float32 and gpu_positions.shape == positions.shape
        assert gpu_normals.dtype == np.float32 and gpu_normals.shape == normals.shape
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


@pytest.mark.parametrize("method", SKINNING_METHODS)
def test_skin_on_gpu_in_bind_pose_gives_the_mesh_back(renderer, tube, method):
    binding, _ = tube
    positions, normals = renderer.skin_on_gpu(binding, method=method)
    assert np.max(np.abs(positions - binding.mesh.positions)) < 1e-5
    assert np.max(np.abs(normals - binding.mesh.normals)) < 1e-4


def test_the_gpu_palette_skins_a_sheared_rig_as_the_cpu_and_the_quaternion_shaders_refuse_it(renderer):
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("upper", length=1.0, linear=np.diag([1.5, 0.8, 1.2]))
    skeleton.add_bone("lower", parent="upper", length=1.0, offset=(0.0, 1.0, 0.0))
    mesh, _ = models.tube(n_bones=2)
    binding = skinlab.bind(mesh, skeleton)
    posed = skeleton.copy()
    posed.set_rotation("lower", quat.from_axis_angle((0.0, 0.0, 1.0), 1.1))
    pose = posed.forward_kinematics()
    gpu_positions, _ = renderer.skin_on_gpu(binding, pose, method="palette")
    positions, _ = skinlab.skin(binding, pose, method="palette")
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    for method in ("lbs", "dqs"):
        with pytest.raises(ValueError, match=re.escape(f"the GPU's {method!r} shader (a quaternion per bone) cannot")):
            renderer.skin_on_gpu(binding, pose, method=method)
    np.testing.assert_array_equal(renderer.skin_on_gpu(binding, pose)[0], gpu_positions)  # the default: palette
    np.testing.assert_array_equal(
        renderer.render(binding, pose, show_bones=True),
        renderer.render(binding, pose, method="palette", show_bones=True),
    )
    rigid = models.tube(n_bones=2)
    rigid_binding = skinlab.bind(*rigid)
    np.testing.assert_array_equal(  # a rigid rig's default stays the thesis's shader
        renderer.skin_on_gpu(rigid_binding)[0], renderer.skin_on_gpu(rigid_binding, method="lbs")[0]
    )


def test_skin_on_gpu_checks_its_arguments(renderer, tube, humanoid):
    binding, skeleton = tube
    with pytest.raises(TypeError, match="Binding"):
        renderer.skin_on_gpu(binding.mesh, skeleton.forward_kinematics())
    with pytest.raises(ValueError, match="differ from the bound skeleton"):
        renderer.skin_on_gpu(binding, humanoid[1].forward_kinematics())
    with pytest.raises(ValueError, match="method"):
        renderer.skin_on_gpu(binding, method="quaternions")


def test_more_bones_than_the_shader_holds_is_a_clear_error(renderer):
    mesh, _ = models.tube(n_bones=2)
    chain = skinlab.Skeleton()
    parent = None
    for i in range(MAX_BONES + 1):
        chain.add_bone(f"b{i}", parent=parent, length=2.0 / (MAX_BONES + 1))
        parent = f"b{i}"
    binding = skinlab.bind(mesh, chain)
    message = f"at most MAX_BONES = {MAX_BONES} bones .* has {MAX_BONES + 1} bones"
    with pytest.raises(ValueError, match=message):
        renderer.render(binding)
    with pytest.raises(ValueError, match=message):
        renderer.skin_on_gpu(binding)
    for call in (renderer.render, renderer.skin_on_gpu):
        with pytest.raises(ValueError, match=message) as error:
            call(binding, method="dqs")
        assert f"boneReal[{MAX_BONES}] and boneDual[{MAX_BONES}]" in str(error.value)
    assert foreground(renderer.render(chain)).any()


def test_rest_pose_image_is_not_empty_and_centred(renderer, humanoid):
    binding, _ = humanoid
    image = renderer.render(binding, camera=renderer.camera_for(binding, azimuth=0.0, elevation=0.0))
    assert image.shape == (256, 256, 4) and image.dtype == np.uint8
    mask = foreground(image)
    assert 0.08 < mask.mean() < 0.6
    rows, cols = np.nonzero(mask)
    assert abs(cols.mean() - 128) < 6
    assert abs(0.5 * (rows.min() + rows.max()) - 128) < 12
    assert np.all(image[..., 3] == 255)
    assert not mask[0].any() and not mask[-1].any() and not mask[:, 0].any() and not mask[:, -1].any()


def test_a_pose_change_changes_pixels_only_around_the_moved_limb(renderer, humanoid):
    binding, skeleton = humanoid
    camera = renderer.camera_for(binding, azimuth=0.0, elevation=0.0)
    rest = skeleton.forward_kinematics()
    pose = bent(skeleton, "forearm_l", 0.9)
    before = renderer.render(binding, rest, camera=camera)
    after = renderer.render(binding, pose, camera=camera)
    changed = np.any(before != after, axis=-1)
    assert changed.sum() > 200

    old, _ = skinlab.skin(binding, rest)
    new, _ = skinlab.skin(binding, pose)
    moved = np.linalg.norm(new - old, axis=1) > 1e-9
    pixels = np.concatenate([camera.project(old[moved], 256, 256), camera.project(new[moved], 256, 256)])
    low, high = np.floor(pixels.min(axis=0)) - 3, np.ceil(pixels.max(axis=0)) + 3
    rows, cols = np.nonzero(changed)
    assert cols.min() >= low[0] and cols.max() <= high[0]
    assert rows.min() >= low[1] and rows.max() <= high[1]
    assert high[0] < 128 or low[0] > 128  # the limb is on one side of the body only


def palette_labels(image: np.ndarray, n_bones: int, within: float | None = None) -> np.ndarray:
    """Per foreground pixel: the bone whose palette colour is nearest (-1 if farther than ``within``)."""
    palette = bone_colors(n_bones) * 255.0
    distance = np.linalg.norm(image[foreground(image)][:, None, :3].astype(float) - palette[None], axis=2)
    labels = np.argmin(distance, axis=1)
    if within is not None:
        labels[distance.min(axis=1) > within] = -1
    return labels


def test_influence_view_shows_one_colour_per_owning_bone(renderer, tube):
    binding, _ = tube
    image = renderer.render(binding, camera=renderer.camera_for(binding, azimuth=0.0, elevation=0.0), lighting=False)
    counts = np.bincount(palette_labels(image, binding.n_bones), minlength=binding.n_bones)
    shown = set(np.nonzero(counts > 0.05 * counts.sum())[0].tolist())
    owners = set(np.unique(binding.bone_indices[:, 0]).tolist())
    assert owners == {0, 1, 2}
    assert shown == owners


def test_humanoid_influence_zones_show_every_owning_bone(humanoid):
    mesh, skeleton = humanoid[0].mesh, humanoid[1]
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    counts = np.zeros(binding.n_bones, dtype=np.int64)
    with Renderer(512, 512) as big:
        for azimuth in (0.0, 180.0):
            image = big.render(binding, camera=big.camera_for(binding, azimuth=azimuth, elevation=0.0), lighting=False)
            labels = palette_labels(image, binding.n_bones, within=2.0)
            counts += np.bincount(labels[labels >= 0], minlength=binding.n_bones)
    owned = np.bincount(binding.bone_indices[:, 0], minlength=binding.n_bones)
    assert set(np.nonzero(owned >= 50)[0].tolist()) <= set(np.nonzero(counts >= 20)[0].tolist())
    assert set(np.nonzero(counts)[0].tolist()) <= set(np.nonzero(owned)[0].tolist())


def test_weight_view_is_a_heat_map_of_one_bone(renderer, tube):
    binding, _ = tube
    camera = renderer.camera_for(binding, azimuth=0.0, elevation=0.0)
    image = renderer.render(binding, camera=camera, color=("weight", "bone2"), lighting=False)
    facing = binding.mesh.normals @ camera.basis[2] > 0.95
    columns, rows = np.floor(camera.project(binding.mesh.positions[facing], 256, 256)).astype(int).T
    expected = weight_colors(binding.bone_weights("bone2")[facing]) * 255.0
    error = np.abs(image[rows, columns, :3] - expected)
    assert facing.sum() > 50
    assert np.median(error) < 3.0 and np.percentile(error, 90) < 12.0
    assert np.array_equal(renderer.render(binding, camera=camera, color=("weight", 2), lighting=False), image)
    with pytest.raises(KeyError, match="elbow"):
        renderer.render(binding, color=("weight", "elbow"))


def test_wireframe_and_bones_overlays_add_pixels(renderer, humanoid):
    binding, _ = humanoid
    camera = renderer.camera_for(binding)
    plain = renderer.render(binding, camera=camera)
    wire = renderer.render(binding, camera=camera, wireframe=True)
    assert dark_pixels(wire) > dark_pixels(plain) + 500
    assert not np.any(foreground(wire) & ~dilated(foreground(plain), 2))  # lines stay on the mesh
    for style in (True, "lines"):
        bones = renderer.render(binding, camera=camera, show_bones=style)
        assert np.sum(np.any(bones != plain, axis=-1)) > 300
    axes = renderer.render(binding, camera=camera, show_axes=True)
    assert np.sum(np.any(axes != plain, axis=-1)) > 50


def test_wireframe_alone_shows_the_edges(renderer):
    binding = skinlab.bind(*models.tube(n_bones=2, rings_per_bone=3, segments=10))
    surface = foreground(renderer.render(binding))
    only = renderer.render(binding, wireframe="only")
    lines = foreground(only)
    assert 0.2 * surface.sum() < lines.sum() < 0.9 * surface.sum()
    assert not np.any(lines & ~dilated(surface, 2))
    colored = renderer.render(binding, wireframe="only", color=(1.0, 0.0, 0.0))
    assert np.all(colored[lines][:, 0] >= colored[lines][:, 1])


def test_plain_and_rgb_colours(renderer, tube):
    binding, _ = tube
    plain = renderer.render(binding, color="plain", lighting=False)
    assert np.median(plain[foreground(plain)][:, :3], axis=0).tolist() == [204, 194, 184]
    red = renderer.render(binding, color=(1.0, 0.0, 0.0), lighting=False)
    inside = foreground(red)
    assert np.median(red[inside][:, 0]) == 255 and np.median(red[inside][:, 1]) == 0
    with pytest.raises(ValueError, match="colour mode"):
        renderer.render(binding, color="rainbow")


def test_transparent_background(renderer, tube):
    binding, _ = tube
    image = renderer.render(binding, background=(1.0, 1.0, 1.0, 0.0))
    assert image[0, 0, 3] == 0
    opaque = image[..., 3] == 255
    assert opaque.sum() > 1000
    edge = (image[..., 3] > 0) & ~opaque
    assert edge.sum() > 20  # antialiased silhouette
    assert np.array_equal(image[opaque], renderer.render(binding)[opaque])


def test_antialias_false_draws_one_sample_per_pixel(renderer, tube):
    binding, _ = tube
    smooth = renderer.render(binding, background=(1, 1, 1, 0))
    sharp = renderer.render(binding, background=(1, 1, 1, 0), antialias=False)
    assert partly_covered(sharp) == 0 and partly_covered(smooth) > 50
    opaque = sharp[..., 3] == 255
    assert not np.any(opaque & ~dilated(smooth[..., 3] > 0, 1))
    assert abs(int(opaque.sum()) - int(np.sum(smooth[..., 3] > 127))) < 0.05 * opaque.sum()


def test_mesh_and_bare_skeleton_render(renderer, tube):
    binding, skeleton = tube
    mesh_image = renderer.render(binding.mesh)
    assert foreground(mesh_image).mean() > 0.05
    assert np.array_equal(mesh_image, renderer.render(binding.mesh, color="plain"))
    with pytest.raises(ValueError, match="needs a Binding"):
        renderer.render(binding.mesh, color=("weight", 0))
    bones = renderer.render(skeleton)
    assert foreground(bones).mean() > 0.005
    assert np.array_equal(bones, renderer.render(skeleton.forward_kinematics()))


def test_rendering_from_another_thread_gives_the_same_image(renderer, humanoid):
    binding, skeleton = humanoid
    pose = random_pose(skeleton, np.random.default_rng(7), spread=0.4)
    here = renderer.render(binding, pose, show_bones=True)
    there = {}
    worker = threading.Thread(target=lambda: there.update(image=renderer.render(binding, pose, show_bones=True)))
    worker.start()
    worker.join()
    assert np.array_equal(here, there["image"])
    assert foreground(here).any()


def test_repeated_renders_of_one_binding_upload_it_once(renderer, tube):
    skeleton = tube[1]
    binding = skinlab.bind(tube[0].mesh, skeleton)
    renderer.render(binding)
    uploads = renderer.cache_info()["uploads"]
    renderer.render(binding, method="dqs")
    assert renderer.cache_info()["uploads"] == uploads + 1  # the dual quaternion layout, once
    rng = np.random.default_rng(3)
    for _ in range(4):
        for method in SKINNING_METHODS:
            renderer.render(binding, random_pose(skeleton, rng), method=method)
            renderer.skin_on_gpu(binding, random_pose(skeleton, rng), method=method)
    assert renderer.cache_info()["uploads"] == uploads + 2  # and the matrix palette's, once


def test_gpu_buffers_are_released_with_their_binding(renderer, tube):
    binding, _ = tube
    copy = skinlab.bind(binding.mesh.copy(), tube[1])
    renderer.render(copy)
    entries = renderer.cache_info()["entries"]
    del copy
    assert renderer.cache_info()["entries"] == entries - 1


def test_the_gpu_cache_cannot_go_stale(renderer, tube):
    """Buffers are cached per object: a binding cannot change, a new one gets its own buffers."""
    binding, skeleton = tube
    with pytest.raises(ValueError, match="read-only"):
        binding.mesh.positions[:, 0] += 0.5
    camera = renderer.camera_for(binding)
    before = renderer.render(binding, camera=camera)
    moved = skinlab.Mesh(binding.mesh.positions + [0.5, 0.0, 0.0], binding.mesh.triangles, binding.mesh.normals)
    shifted = renderer.render(skinlab.bind(moved, skeleton), camera=camera)
    assert np.array_equal(renderer.render(binding, camera=camera), before)
    columns = np.nonzero(foreground(shifted).any(axis=0))[0]
    expected = camera.project(moved.positions, 256, 256)[:, 0]
    assert abs(columns.min() - expected.min()) <= 2 and abs(columns.max() - expected.max()) <= 2


def test_render_checks_its_arguments(renderer, tube):
    binding, _ = tube
    with pytest.raises(ValueError, match="wireframe"):
        renderer.render(binding, wireframe="yes")
    with pytest.raises(ValueError, match="show_bones"):
        renderer.render(binding, show_bones="sticks")
    with pytest.raises(TypeError, match="camera"):
        renderer.render(binding, camera=(0, 0, 3))
    with pytest.raises(ValueError, match="background"):
        renderer.render(binding, background=(2, 0, 0))
    with pytest.raises(TypeError, match="Pose or Skeleton"):
        renderer.render(binding, pose="rest")


def test_gl_errors_are_raised(renderer):
    with pytest.raises(RuntimeError, match="GL_INVALID_ENUM"):
        renderer.run_in_context(lambda ctx: ctx.enable_direct(0x1234))


def test_missing_opengl_names_the_packages(monkeypatch):
    import moderngl

    def no_gl(**kwargs):
        raise moderngl.Error("libEGL.so: cannot open shared object file")

    monkeypatch.setattr(moderngl, "create_standalone_context", no_gl)
    with pytest.raises(RuntimeError) as error:
        Renderer(32, 32)
    for package in ("libegl1", "libgl1", "libegl-mesa0", "libgl1-mesa-dri"):
        assert package in str(error.value)
    assert GL_INSTALL_HINT in str(error.value)


def test_close_and_context_manager(tube):
    binding, _ = tube
    with Renderer(64, 48, samples=0) as small:
        assert small.render(binding).shape == (48, 64, 4)
        assert set(small.info) == {"GL_VENDOR", "GL_RENDERER", "GL_VERSION"}
    assert small.closed
    with pytest.raises(RuntimeError, match="closed"):
        small.render(binding)
    small.close()


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"width": 12.5}, TypeError),
        ({"width": "64"}, TypeError),
        ({"height": True}, TypeError),
        ({"width": 0}, ValueError),
        ({"height": 16385}, ValueError),
        ({"samples": -1}, ValueError),
        ({"samples": 64}, ValueError),
    ],
)
def test_renderer_arguments(kwargs, error):
    name = next(iter(kwargs))
    with pytest.raises(error, match=name):
        Renderer(**{"width": 16, "height": 16, **kwargs})


@pytest.fixture(scope="module")
def small_humanoid():
    """A 2,000-vertex humanoid and its skeleton (unbound)."""
    return models.humanoid(2000)


def twisted(skeleton: skinlab.Skeleton, bone: str, angle: float) -> skinlab.Pose:
    """``bone`` rotated by ``angle`` about its own axis (local Y)."""
    return bent(skeleton, bone, angle, axis=(0.0, 1.0, 0.0))


@pytest.mark.parametrize("bones_per_vertex", [1, 2, 3, 4])
def test_skin_on_gpu_dqs_equals_numpy_dqs(renderer, small_humanoid, bones_per_vertex):
    mesh, skeleton = small_humanoid
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=bones_per_vertex)
    rng = np.random.default_rng(100 + bones_per_vertex)
    poses = [random_pose(skeleton, rng, spread=1.2) for _ in range(3)]
    poses.append(twisted(skeleton, "forearm_l", np.radians(250.0)))
    for pose in poses:
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="dqs")
        positions, normals = skinlab.skin(binding, pose, method="dqs")
        assert gpu_positions.dtype == np.float32 and gpu_positions.shape == positions.shape
        assert gpu_normals.dtype == np.float32 and gpu_normals.shape == normals.shape
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


@pytest.mark.parametrize("bones_per_vertex", [1, 4])
def test_skin_on_gpu_palette_equals_numpy_palette(renderer, small_humanoid, bones_per_vertex):
    mesh, skeleton = small_humanoid
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=bones_per_vertex)
    rng = np.random.default_rng(200 + bones_per_vertex)
    for pose in [random_pose(skeleton, rng, spread=1.2) for _ in range(3)]:
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="palette")
        positions, normals = skinlab.skin(binding, pose, method="palette")
        assert gpu_positions.dtype == np.float32 and gpu_positions.shape == positions.shape
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def test_an_imported_rig_skins_alike_on_the_gpu_with_every_method(renderer):
    rig = skinlab.load_gltf(Path(skinlab.__file__).parent / "models" / "data" / "Fox.gltf")
    skeleton = rig.skeleton.copy()
    rig.animations["Run"].apply(skeleton, 0.4, loop=False)
    pose = skeleton.forward_kinematics()
    size = np.ptp(rig.mesh.positions, axis=0).max()
    for method in SKINNING_METHODS:
        gpu_positions, gpu_normals = renderer.skin_on_gpu(rig.binding, pose, method=method)
        positions, normals = skinlab.skin(rig.binding, pose, method=method)
        assert np.max(np.abs(gpu_positions - positions)) < 1e-6 * size
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def test_skin_on_gpu_dqs_flips_antipodal_bones_into_one_hemisphere(renderer, small_humanoid):
    mesh, skeleton = small_humanoid
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    pose = twisted(skeleton, "forearm_l", np.radians(250.0))
    bones = bone_dual_quaternions(binding.bind_pose, pose)
    indices, weights = binding.bone_indices, binding.weights
    dots = np.sum(bones[indices, :4] * bones[indices[:, :1], :4], axis=2)
    mixed = np.any((dots < -0.5) & (weights > 0.05), axis=1)  # q and -q of nearby rotations meet here
    assert mixed.sum() >= 20

    unchecked = np.einsum("nk,nkd->nd", weights, bones[indices])  # the blend without the check
    naive = dual_quaternion_apply(unchecked[mixed], binding.mesh.positions[mixed])
    positions, normals = skinlab.skin(binding, pose, method="dqs")
    assert np.max(np.linalg.norm(naive - positions[mixed], axis=1)) > 0.01
    gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="dqs")
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def silhouette_width(image: np.ndarray, row: int) -> int:
    """Pixels from the leftmost to the rightmost non-background pixel of one image row."""
    columns = np.nonzero(foreground(image)[row])[0]
    return int(columns[-1] - columns[0] + 1) if columns.size else 0


def test_dqs_render_keeps_a_twisted_tube_thick_where_lbs_collapses(renderer):
    mesh, skeleton = models.tube(n_bones=2, radius=0.25)
    binding = skinlab.bind(mesh, skeleton)
    camera = renderer.camera_for(binding, azimuth=0.0, elevation=0.0)  # looks along -Z, across the tube
    joint = skeleton.forward_kinematics().heads[1]
    row = int(camera.project(joint[None], 256, 256)[0, 1])
    edges = camera.project(joint + np.array([[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]), 256, 256)[:, 0]
    pose = twisted(skeleton, "bone1", np.pi)
    rest = silhouette_width(renderer.render(binding, color="plain", camera=camera), row)
    lbs = silhouette_width(renderer.render(binding, pose, color="plain", camera=camera, method="lbs"), row)
    dqs = silhouette_width(renderer.render(binding, pose, color="plain", camera=camera, method="dqs"), row)
    assert abs(rest - (edges[1] - edges[0])) <= 3
    assert dqs >= 0.8 * rest
    assert lbs <= 0.2 * rest


def test_unknown_skinning_method_names_the_choices(renderer, tube):
    binding, _ = tube
    choices = r"unknown skinning method 'magic' .* \('lbs', 'dqs', 'palette'\)"
    with pytest.raises(ValueError, match=choices):
        renderer.render(binding, method="magic")
    with pytest.raises(ValueError, match=choices):
        renderer.skin_on_gpu(binding, method="magic")
