"""Linear blend and dual quaternion skinning of one joint side by side (thesis section 4.2, figure 11).

:class:`ArtifactPanel` bends and twists one joint with two sliders and renders the mesh with
both methods of :data:`skinlab.core.artifacts.SWEEP_METHODS`; under the sliders it shows each
method's cross-section area at the joint relative to the rest pose
(:func:`skinlab.core.artifacts.joint_plane`, :func:`~skinlab.core.artifacts.cross_section_area`).
LBS collapses at a twist of 180 degrees (the candy wrapper) and flattens a bend; DQS keeps the
limb's width.
"""

from __future__ import annotations

import ipywidgets as w

from skinlab.core.artifacts import SWEEP_METHODS, cross_section_area, joint_plane
from skinlab.core.binding import Binding
from skinlab.core.posing import joint_rotation
from skinlab.core.skeleton import Pose, Skeleton, check_rigid_skeleton
from skinlab.core.skinning import skin
from skinlab.core.validation import check_instance, check_real
from skinlab.ui._base import ImagePanel

__all__ = ["ArtifactPanel"]

_BEND_RANGE = (0.0, 150.0)
_TWIST_RANGE = (-180.0, 180.0)


class ArtifactPanel(ImagePanel):
    """Bend and twist sliders on one joint, the mesh skinned with LBS (left) and DQS (right).

    Parameters
    ----------
    binding : Binding
        The mesh bound to ``skeleton``.
    skeleton : Skeleton
        The bound skeleton in its bind pose (copied); rigid (no linear maps: DQS cannot follow
        a shear).
    bone : str
        A bone with a parent: the joint at its head is bent about the bone's Z axis and
        twisted about its own axis (:func:`skinlab.core.posing.joint_rotation`).
    bend_z : float
        Initial bend in degrees, 0 to 150.
    twist : float
        Initial twist in degrees, -180 to 180.
    azimuth, elevation : float
        The camera's angles in degrees (:meth:`Renderer.camera_for` the binding); both
        images share the camera.
    renderer : Renderer, optional
        Default :func:`skinlab.render.pool.shared_renderer` of size ``width x height`` for
        the sharp frames at rest and one without MSAA for frames on the move, as in
        :class:`~skinlab.ui.PosePanel`.
    width, height : int
        Size of each of the two images (taken from ``renderer`` when given).
    export_dir, name, idle_delay
        As for :class:`~skinlab.ui.PosePanel`; the export is the two images side by side.

    Attributes
    ----------
    sliders : dict
        ``"bend_z"``, ``"twist"`` -> ``ipywidgets.FloatSlider`` (degrees).
    numbers : ipywidgets.HTML
        Each method's cross-section area at the joint relative to the rest pose.
    images : list of ipywidgets.Image
        LBS, then DQS.
    bone : str
    renderer, quick_renderer : Renderer
    status : ipywidgets.HTML
    export_button : ipywidgets.Button
    widget : ipywidgets.VBox
        The whole panel; the panel displays as this widget.
    """

    METHODS = SWEEP_METHODS

    def __init__(
        self,
        binding: Binding,
        skeleton: Skeleton,
        bone: str,
        *,
        bend_z: float = 90.0,
        twist: float = 0.0,
        azimuth: float = 15.0,
        elevation: float = 12.0,
        renderer=None,
        width: int = 300,
        height: int = 340,
        export_dir="figures",
        name: str = "lbs_dqs",
        idle_delay: float = 0.25,
    ):
        check_instance(binding, "binding", Binding)
        check_instance(skeleton, "skeleton", Skeleton)
        if skeleton.names != binding.names:
            raise ValueError("skeleton: its bones differ from the binding's; pass the skeleton that was bound")
        check_rigid_skeleton(skeleton, "the panel's right image, dual quaternion skinning, blends rigid joints only")
        bend_z = check_real(bend_z, "bend_z", *_BEND_RANGE)
        twist = check_real(twist, "twist", *_TWIST_RANGE)
        azimuth = check_real(azimuth, "azimuth")
        elevation = check_real(elevation, "elevation")
        self._binding = binding
        self._skeleton = skeleton.copy()
        rest_pose = self._skeleton.forward_kinematics()
        self._rest_area = self._joint_area(rest_pose, joint_plane(rest_pose, bone), "lbs")
        self.bone = bone
        super().__init__(
            len(self.METHODS), renderer, width, height, name=name, export_dir=export_dir, idle_delay=idle_delay
        )
        self._camera = self.renderer.camera_for(binding, azimuth=azimuth, elevation=elevation)
        self.sliders = {
            "bend_z": w.FloatSlider(bend_z, min=_BEND_RANGE[0], max=_BEND_RANGE[1], step=5.0, description="bend Z (°)"),
            "twist": w.FloatSlider(twist, min=_TWIST_RANGE[0], max=_TWIST_RANGE[1], step=5.0, description="twist (°)"),
        }
        self.numbers = w.HTML()
        for image in self.images[1:]:
            image.layout.margin = "0 0 0 8px"
        self.widget = w.VBox(
            [
                w.HBox(list(self.sliders.values())),
                self.numbers,
                w.HBox(self.images),
                w.HBox([self.export_button, self.status]),
            ]
        )
        self.widget.add_class("skinlab-artifact-panel")
        self._show(self.render(), "png")
        self.numbers.value = self._numbers_html(self.area_ratios())
        for slider in self.sliders.values():
            slider.observe(self.update, names="value")

    def camera(self):
        """The camera both images share (:class:`skinlab.render.camera.Camera`)."""
        return self._camera

    def _state(self) -> dict:
        return {key: float(slider.value) for key, slider in self.sliders.items()}

    def pose(self, state: dict | None = None) -> Pose:
        """The skeleton with the joint bent and twisted.

        Parameters
        ----------
        state : dict, optional
            ``{"bend_z": degrees, "twist": degrees}``; default the sliders' values.

        Returns
        -------
        Pose
        """
        state = self._state() if state is None else state
        posed = self._skeleton.copy()
        posed.set_rotation(self.bone, joint_rotation(self._skeleton.rotation(self.bone), **state))
        return posed.forward_kinematics()

    def _joint_area(self, pose: Pose, plane: tuple, method: str) -> float:
        return cross_section_area(skin(self._binding, pose, method=method)[0], self._binding.mesh.triangles, *plane)

    def area_ratios(self, state: dict | None = None) -> dict:
        """Each method's cross-section area at the joint, relative to the rest pose's.

        Parameters
        ----------
        state : dict, optional
            As for :meth:`pose`; default the sliders' values.

        Returns
        -------
        dict
            ``{"lbs": ratio, "dqs": ratio}``, skinned on the CPU (:func:`skinlab.core.skinning.skin`).
        """
        pose = self.pose(state)
        plane = joint_plane(pose, self.bone)
        return {method: self._joint_area(pose, plane, method) / self._rest_area for method in self.METHODS}

    @staticmethod
    def _numbers_html(ratios: dict) -> str:
        text = " &nbsp; | &nbsp; ".join(
            f"{method.upper()}: area {ratio:.2f} × rest" for method, ratio in ratios.items()
        )
        return text + " &nbsp; (left LBS, right DQS)"

    def _render_frames(self, state: dict, renderer) -> list:
        pose = self.pose(state)
        return [
            renderer.render(self._binding, pose, self.camera(), color="plain", wireframe=True, method=method)
            for method in self.METHODS
        ]

    def _draw(self, state: dict) -> None:
        super()._draw(state)
        self.numbers.value = self._numbers_html(self.area_ratios(state))
