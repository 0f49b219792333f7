"""A pythreejs (three.js) view of the skinned mesh and its skeleton, orbitable with the mouse.

The mesh is a pythreejs ``SkinnedMesh`` that three.js skins on the GPU, so a slider step sends
one position and quaternion per moved bone (:mod:`skinlab.ui._skinned_mesh`; 5.7 KiB a step for
the 12,000-vertex humanoid); a rig whose bind pose has a linear part is skinned in numpy
(:func:`skinlab.skin`) and its vertex positions and normals sent (179 KiB a step). Every bone is a
small octahedron placed at its head and turned
by its world orientation. Orientations go to three.js through ``Object3D.quaternion``,
converted to three.js's ``(x, y, z, w)`` order with :func:`skinlab.quaternion.to_xyzw` at this
edge only. (pythreejs also has an Euler ``rotation`` property, but three.js r97 in the
browser ignores it once the quaternion is set; skinlab never uses it.)
"""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path

import ipywidgets as w
import numpy as np
import pythreejs as p3

from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding
from skinlab.core.skeleton import Pose
from skinlab.core.skinning import skin
from skinlab.core.validation import check_real
from skinlab.render.camera import Camera
from skinlab.render.colors import bone_colors
from skinlab.render.images import save_png
from skinlab.render.pool import shared_renderer
from skinlab.ui import _skinned_mesh
from skinlab.ui._base import Panel, export_path
from skinlab.ui._worker import busy_factor
from skinlab.ui.controls import PoseControls
from skinlab.ui.panels import PosePanel

__all__ = ["ThreeView", "bone_transform", "apply_xyzw", "influence_colors", "camera_from_eye"]

_BONE_WIDTH = 0.1


def bone_transform(pose: Pose, index: int):
    """The three.js transform of one bone: position, quaternion (x, y, z, w), scale.

    Parameters
    ----------
    pose : Pose
    index : int
        Bone index.

    Returns
    -------
    position : tuple of 3 float
        The bone's head.
    quaternion : tuple of 4 float
        Its world orientation in three.js order ``(x, y, z, w)``.
    scale : tuple of 3 float
        ``(length, length, length)``: the unit bone shape along +Y becomes the bone.
    """
    length = float(np.linalg.norm(pose.tails[index] - pose.heads[index]))
    size = max(length, 1e-6)
    return (
        tuple(float(v) for v in pose.heads[index]),
        tuple(float(v) for v in quat.to_xyzw(quat.normalize(pose.orientations[index]))),
        (size, size, size),
    )


def apply_xyzw(v, q_xyzw) -> np.ndarray:
    """Rotate vectors by an ``(x, y, z, w)`` quaternion the way three.js does.

    ``Vector3.applyQuaternion`` of three.js r97, written out, to check what the browser will do
    with the quaternions this module sends.

    Parameters
    ----------
    v : array_like, shape (..., 3)
    q_xyzw : array_like, shape (..., 4)
        three.js order, unit length.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
    """
    v = np.asarray(v, dtype=np.float64)
    q = np.asarray(q_xyzw, dtype=np.float64)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    qx, qy, qz, qw = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    ix = qw * x + qy * z - qz * y
    iy = qw * y + qz * x - qx * z
    iz = qw * z + qx * y - qy * x
    iw = -qx * x - qy * y - qz * z
    return np.stack(
        [
            ix * qw + iw * -qx + iy * -qz - iz * -qy,
            iy * qw + iw * -qy + iz * -qx - ix * -qz,
            iz * qw + iw * -qz + ix * -qy - iy * -qx,
        ],
        axis=-1,
    )


def influence_colors(binding: Binding) -> np.ndarray:
    """Per-vertex colours of the influence view: bone colours blended by the weights.

    Parameters
    ----------
    binding : Binding

    Returns
    -------
    numpy.ndarray, shape (n, 3), float32
        sRGB in 0..1, the same palette as the offscreen renderer
        (:func:`skinlab.render.colors.bone_colors`).
    """
    palette = bone_colors(binding.n_bones)
    return np.einsum("nk,nkc->nc", binding.weights, palette[binding.bone_indices]).astype(np.float32)


def camera_from_eye(eye, target, fov: float = 35.0) -> Camera:
    """The orbit :class:`~skinlab.render.camera.Camera` with this eye point and target.

    Parameters
    ----------
    eye, target : array_like, shape (3,)
    fov : float
        Vertical field of view in degrees.

    Returns
    -------
    Camera
    """
    eye = np.asarray(eye, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    offset = eye - target
    distance = float(np.linalg.norm(offset))
    if distance < 1e-12:
        raise ValueError("eye: coincides with target")
    back = offset / distance
    elevation = math.degrees(math.asin(float(np.clip(back[1], -1.0, 1.0))))
    azimuth = math.degrees(math.atan2(back[0], back[2]))
    return Camera(
        azimuth=azimuth, elevation=float(np.clip(elevation, -89.0, 89.0)), distance=distance, target=target, fov=fov
    )


def _bone_geometry() -> p3.BufferGeometry:
    """A unit octahedral bone along +Y (head at 0, tail at (0, 1, 0)), flat-shaded."""
    ring = np.array(
        [
            [_BONE_WIDTH, _BONE_WIDTH, 0.0],
            [0.0, _BONE_WIDTH, -_BONE_WIDTH],
            [-_BONE_WIDTH, _BONE_WIDTH, 0.0],
            [0.0, _BONE_WIDTH, _BONE_WIDTH],
        ]
    )
    head, tail = np.zeros(3), np.array([0.0, 1.0, 0.0])
    faces = []
    for i in range(4):
        a, b = ring[i], ring[(i + 1) % 4]
        faces += [(head, b, a), (tail, a, b)]
    corners = np.array(faces)
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return p3.BufferGeometry(
        attributes={
            "position": p3.BufferAttribute(corners.reshape(-1, 3).astype(np.float32), normalized=False),
            "normal": p3.BufferAttribute(np.repeat(normals, 3, axis=0).astype(np.float32), normalized=False),
        }
    )


def _packed_normals(normals: np.ndarray) -> np.ndarray:
    """Unit normals (n, 3) as int8 for a normalized attribute: a quarter of the bytes of float32."""
    return np.clip(np.rint(normals * 127.0), -127, 127).astype(np.int8)


def _hex(rgb) -> str:
    return "#" + "".join(f"{int(round(255 * float(np.clip(c, 0.0, 1.0)))):02x}" for c in rgb)


class ThreeView(Panel):
    """The skinned mesh and its skeleton in a pythreejs scene with OrbitControls.

    Parameters
    ----------
    source : Binding or PosePanel
        A binding (then pass ``skeleton`` or ``controls``), or a panel to follow: the view then
        uses the panel's pose sliders and, for a :class:`~skinlab.ui.BindingPanel`, its
        current binding (exponent, bones per vertex).
    skeleton : Skeleton, optional
        The bound skeleton (for a Binding source without ``controls``).
    controls : PoseControls, optional
        Pose sliders to follow; default the panel's, or new sliders for ``bones``.
    bones : sequence of str, optional
        Bones with sliders when new sliders are made.
    width, height : int
        Canvas size in pixels.
    show_bones : bool
        Show the skeleton (drawn through the mesh).
    follow_delay : float
        Seconds the followed panel's slider values must rest, after the panel has sent its
        image, before this view skins and sends its own update, so the browser shows the
        image first: the three.js update (bone transforms or 0.2 MB of vertex data, and a WebGL frame, drawn in
        software in a headless browser) would otherwise hold the image up, by about 70 ms a
        slider step in the browser test. While a slider is dragged the view waits for a pause.
        On a machine with more runnable threads than cores the wait is longer, times
        :func:`~skinlab.ui._worker.busy_factor`.
    skinning : {"auto", "bones", "vertices"}
        How a slider step reaches the browser. ``"bones"``: a pythreejs ``SkinnedMesh`` that three.js
        skins on the GPU, sent one position and quaternion per moved bone
        (:mod:`skinlab.ui._skinned_mesh`); ``"vertices"``: the mesh skinned here and every vertex
        position and normal sent. ``"auto"`` (the default): bones, unless the bind pose has a linear
        part (an affine glTF rig, whose maps three.js's bones cannot hold).
    export_dir, name, idle_delay
        As for the other panels. Export renders the current three.js viewpoint offscreen.

    Attributes
    ----------
    renderer : pythreejs.Renderer
        The canvas widget.
    camera : pythreejs.PerspectiveCamera
    orbit : pythreejs.OrbitControls
        Orbits the scene's origin, which is the model's centre.
    model : pythreejs.Group
        The mesh and the bones, shifted so that the model's centre is the origin; positions
        inside it are skinlab's world coordinates.
    mesh : pythreejs.Mesh or pythreejs.SkinnedMesh
        With ``skinning="vertices"`` its geometry's ``position`` (float32) and ``normal`` (int8,
        normalized: ``normal / 127``) attributes follow the pose; with ``"bones"`` they hold the
        centred rest mesh and :attr:`skin_bones` move it.
    skin_bones : list of pythreejs.Bone
        The SkinnedMesh's bones (empty with ``skinning="vertices"``).
    bone_objects : list of pythreejs.Mesh
        One per bone, in skeleton order; ``quaternion`` is the bone's world orientation
        ``(x, y, z, w)``.
    widget : ipywidgets.VBox
    """

    def __init__(
        self,
        source,
        skeleton=None,
        *,
        controls=None,
        bones=None,
        width: int = 480,
        height: int = 400,
        show_bones: bool = True,
        fov: float = 35.0,
        follow_delay: float = 0.1,
        skinning: str = "auto",
        export_dir="figures",
        name: str = "three",
        idle_delay: float = 0.25,
    ):
        self._panel = source if isinstance(source, PosePanel) else None
        if self._panel is not None:
            controls = self._panel.controls if controls is None else controls
            binding = self._panel.current_binding()
        elif isinstance(source, Binding):
            binding = source
            if controls is None:
                if skeleton is None:
                    raise ValueError("skeleton: pass the bound skeleton (or pose controls) with a Binding")
                controls = PoseControls(skeleton, bones)
        else:
            raise TypeError(f"source: expected a skinlab.Binding or a PosePanel, got {type(source).__name__}")
        if controls.skeleton.names != binding.names:
            raise ValueError("controls: their skeleton's bones differ from the binding's")
        super().__init__(name=name, export_dir=export_dir, idle_delay=idle_delay)
        self.controls = controls
        self._binding = binding
        self._fov = float(fov)
        self._follow_delay = check_real(follow_delay, "follow_delay", low=0.0)
        self._size = (int(width), int(height))
        self._sent_binding = None
        self._sent_bones: dict = {}
        self._lock = threading.Lock()
        if skinning not in ("auto", "bones", "vertices"):
            raise ValueError(f"skinning: expected 'auto', 'bones' or 'vertices', got {skinning!r}")
        if skinning == "bones" and not binding.bind_pose.rigid:
            raise ValueError("skinning: 'bones' needs a rigid bind pose; this rig's has a linear part")
        self.skinning = skinning if skinning != "auto" else ("bones" if binding.bind_pose.rigid else "vertices")
        self._build(binding, controls.pose(), show_bones)
        self.show_bones = w.Checkbox(value=bool(show_bones), description="skeleton", indent=False)
        self.show_bones.observe(self._toggle_bones, names="value")
        self.widget = w.VBox([self.renderer, w.HBox([self.show_bones, self.export_button, self.status])])
        self.widget.add_class("skinlab-three-view")
        controls.observe(self.update)
        if self._panel is not None and hasattr(self._panel, "binding_controls"):
            self._panel.binding_controls.observe(self.update)

    # ------------------------------------------------------------------ scene
    def _build(self, binding: Binding, pose: Pose, show_bones: bool) -> None:
        lower, upper = binding.mesh.bounds()
        centre = 0.5 * (lower + upper)
        self._centre = centre
        self.skin_bones = []
        if self.skinning == "bones":
            self.mesh, self.skin_bones = _skinned_mesh.skinned_mesh(binding, centre, influence_colors(binding))
            self._send_bone_transforms(binding, pose)
        else:
            positions, normals = skin(binding, pose)
            triangles = binding.mesh.triangles.astype(np.uint32).ravel()
            self._position = p3.BufferAttribute(positions.astype(np.float32), normalized=False)
            self._normal = p3.BufferAttribute(_packed_normals(normals), normalized=True)
            self._color = p3.BufferAttribute(influence_colors(binding), normalized=False)
            geometry = p3.BufferGeometry(
                index=p3.BufferAttribute(triangles, normalized=False),
                attributes={"position": self._position, "normal": self._normal, "color": self._color},
            )
            material = p3.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide")
            self.mesh = p3.Mesh(geometry, material)
        self._sent_binding = binding
        self._build_bones(pose, show_bones)
        radius = 0.5 * float(np.linalg.norm(upper - lower))
        distance = radius / math.sin(math.radians(self._fov) / 2.0) * 1.05
        # OrbitControls in the browser orbit the origin whatever their target says, so the model
        # sits in a group shifted by -centre: the origin of the scene is the model's centre (a
        # SkinnedMesh holds centred positions itself and stays at the root, bound at the identity).
        start = Camera(azimuth=20.0, elevation=10.0, distance=distance, target=np.zeros(3), fov=self._fov)
        width, height = self._size
        # The camera looks along its local -Z: its orientation is the basis (right, up, back),
        # set as a quaternion (OrbitControls only aims the camera at the target after a drag).
        looking = quat.from_matrix(np.stack(start.basis, axis=1))
        self.camera = p3.PerspectiveCamera(
            position=tuple(float(v) for v in start.eye),
            up=(0.0, 1.0, 0.0),
            quaternion=tuple(float(v) for v in quat.to_xyzw(looking)),
            fov=self._fov,
            aspect=width / height,
            near=distance / 50.0,
            far=distance * 20.0,
        )
        self.orbit = p3.OrbitControls(controlling=self.camera)
        in_group = [] if self.skinning == "bones" else [self.mesh]
        self.model = p3.Group(children=[*in_group, *self.bone_objects], position=tuple(float(-v) for v in centre))
        # Hemisphere and ambient light only: pythreejs's directional and point lights carry a
        # shadow camera whose first state message fails in the browser ("Error setting state").
        self.scene = p3.Scene(
            children=[
                self.model,
                *([self.mesh] if self.skinning == "bones" else []),
                self.camera,
                p3.HemisphereLight(color="#ffffff", groundColor="#343442", intensity=1.0),
                p3.AmbientLight(color="white", intensity=0.15),
            ],
            background="#ffffff",
        )
        self.renderer = p3.Renderer(
            camera=self.camera, scene=self.scene, controls=[self.orbit], width=width, height=height, antialias=True
        )
        self.renderer.add_class("skinlab-three-canvas")

    def _build_bones(self, pose: Pose, show_bones: bool) -> None:
        """One coloured octahedron per bone, placed by ``pose`` (:attr:`bone_objects`)."""
        shape = _bone_geometry()
        self.bone_objects = []
        for i, rgb in enumerate(bone_colors(pose.n_bones)):
            position, quaternion, scale = bone_transform(pose, i)
            bone_material = p3.MeshLambertMaterial(color=_hex(rgb), depthTest=False, transparent=True, opacity=0.9)
            bone = p3.Mesh(
                shape,
                bone_material,
                position=position,
                quaternion=quaternion,
                scale=scale,
                renderOrder=1,
                visible=bool(show_bones),
            )
            self.bone_objects.append(bone)
            self._sent_bones[i] = (position, quaternion)

    def _toggle_bones(self, change) -> None:
        for bone in self.bone_objects:
            bone.visible = bool(change["new"])

    # ---------------------------------------------------------------- updates
    def current_binding(self) -> Binding:
        """The binding shown: the followed panel's current one, or the fixed binding."""
        return self._panel.current_binding() if self._panel is not None else self._binding

    def _state(self) -> dict:
        options = self._panel.display_options() if self._panel is not None else None
        return {"rotations": self.controls.rotations(), "options": options}

    def _binding_for(self, state: dict) -> Binding:
        return self._panel.binding_for(state["options"]) if self._panel is not None else self._binding

    def _draw(self, state: dict) -> None:
        if self._panel is not None:
            # The followed panel's image goes first, and reaches the screen before this
            # view's skinning and its 0.3 MB of vertex data: wait until the panel has drawn
            # and then had no new values for follow_delay.
            panel = self._panel
            seen = None
            while seen != panel.request_count:
                seen = panel.request_count
                panel.wait_drawn(5.0)
                time.sleep(self._follow_delay * busy_factor())
        binding = self._binding_for(state)
        pose = self.controls.pose_for(state["rotations"])
        with self._lock:
            if self.skinning == "bones":
                self._send_skinned(binding, pose)
            else:
                self._send_vertices(binding, pose)
            for i, bone in enumerate(self.bone_objects):
                position, quaternion, _ = bone_transform(pose, i)
                if self._sent_bones.get(i) != (position, quaternion):
                    with bone.hold_sync():
                        bone.position = position
                        bone.quaternion = quaternion
                    self._sent_bones[i] = (position, quaternion)

    def _send_vertices(self, binding: Binding, pose: Pose) -> None:
        positions, normals = skin(binding, pose)
        self._position.array = positions.astype(np.float32)
        self._normal.array = _packed_normals(normals)
        if binding is not self._sent_binding:
            self._color.array = influence_colors(binding)
            self._sent_binding = binding

    def _send_skinned(self, binding: Binding, pose: Pose) -> None:
        if binding is not self._sent_binding:
            attributes = self.mesh.geometry.attributes
            index, weight = _skinned_mesh.skin_attributes(binding)
            attributes["skinIndex"].array, attributes["skinWeight"].array = index, weight
            attributes["color"].array = influence_colors(binding)
            self._sent_binding = binding
        self._send_bone_transforms(binding, pose)

    def _send_bone_transforms(self, binding: Binding, pose: Pose) -> None:
        for i, (position, quaternion) in enumerate(_skinned_mesh.bone_transforms(binding, pose, self._centre)):
            bone = self.skin_bones[i]
            if (tuple(bone.position), tuple(bone.quaternion)) != (position, quaternion):
                with bone.hold_sync():
                    bone.position, bone.quaternion = position, quaternion

    def vertex_at(self, point) -> int:
        """The vertex of the shown mesh, in the current pose, nearest ``point`` in the scene's coordinates.

        The scene's origin is the model's centre (a pythreejs ``Picker`` reports points so).
        """
        positions = skin(self.current_binding(), self.controls.pose(), normals=False) - self._centre
        return int(np.argmin(np.linalg.norm(positions - np.asarray(point, dtype=np.float64), axis=1)))

    def view_camera(self) -> Camera:
        """The three.js view point (as last synced from the browser) as a skinlab Camera."""
        return camera_from_eye(
            np.asarray(self.camera.position) + self._centre, np.asarray(self.orbit.target) + self._centre, fov=self._fov
        )

    def export(self, path=None) -> Path:
        """Render the current pose from the three.js view point offscreen and save it as PNG.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Default the next free ``<export_dir>/<name>-NNN.png``.

        Returns
        -------
        pathlib.Path
            Absolute path (also shown in the status line).
        """
        binding = self.current_binding()
        renderer = shared_renderer(*self._size)
        image = renderer.render(
            binding, self.controls.pose(), self.view_camera(), color="influence", show_bones=bool(self.show_bones.value)
        )
        path = export_path(path, self.export_dir, self.name, ".png")
        path.parent.mkdir(parents=True, exist_ok=True)
        save_png(image, path)
        self._announce([path])
        return path
