"""An orbit camera for skinlab's renderer: azimuth and elevation around a target point.

Conventions (``docs/conventions.md``): right-handed, Y-up, column vectors. At azimuth 0 and
elevation 0 the camera sits on the +Z side of the target and looks towards -Z; a positive
azimuth turns it counter-clockwise seen from above (towards +X), a positive elevation lifts
it. Matrices are numpy ``(4, 4)`` float64 arrays for column vectors (``clip = P @ V @ p``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from skinlab.core.validation import as_float_array

__all__ = ["Camera"]


def _finite(value, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    return number


def _positive(value, name: str) -> float:
    number = _finite(value, name)
    if number <= 0:
        raise ValueError(f"{name}: must be > 0, got {number}")
    return number


def _optional_positive(value, name: str) -> float | None:
    return None if value is None else _positive(value, name)


def _fov(value, name: str) -> float:
    number = _finite(value, name)
    if not 0 < number < 180:
        raise ValueError(f"{name}: must be between 0 and 180 degrees, got {number}")
    return number


def _target(value, name: str) -> np.ndarray:
    target = as_float_array(value, name, last_dim=3, ndim=1).copy()
    target.flags.writeable = False
    return target


_CHECKS = {
    "azimuth": _finite,
    "elevation": _finite,
    "distance": _positive,
    "target": _target,
    "fov": _fov,
    "near": _optional_positive,
    "far": _optional_positive,
}
"""Each field's check, run whenever it is set (on construction and on every later assignment)."""


@dataclass
class Camera:
    """A perspective camera orbiting a target point.

    Parameters
    ----------
    azimuth : float
        Degrees around the world Y axis; 0 looks at the target from +Z, 90 from +X.
    elevation : float
        Degrees above the target's horizontal plane (-90 .. 90 look from below/above).
    distance : float
        Distance from the target to the eye, > 0.
    target : array_like, shape (3,)
        The point looked at; it lands in the centre of the image.
    fov : float
        Vertical field of view in degrees, in (0, 180).
    near, far : float or None
        Clipping distances; None derives them from ``distance`` (``distance / 50`` and
        ``distance * 20``).

    Every field is checked whenever it is set, on construction and on any later assignment
    (``camera.distance = float("nan")`` raises ``ValueError`` and leaves the camera as it
    was); ``target`` is a read-only copy, so it changes only by assignment.

    Examples
    --------
    >>> cam = Camera(azimuth=0, elevation=0, distance=2)
    >>> cam.eye
    array([0., 0., 2.])
    """

    azimuth: float = 20.0
    elevation: float = 10.0
    distance: float = 4.0
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    fov: float = 35.0
    near: float | None = None
    far: float | None = None

    def __setattr__(self, name: str, value) -> None:
        check = _CHECKS.get(name)
        if check is not None:
            value = check(value, name)
            if name in ("near", "far"):
                near = value if name == "near" else self.__dict__.get("near")
                far = value if name == "far" else self.__dict__.get("far")
                if near is not None and far is not None and far <= near:
                    raise ValueError(f"{name}: far must be larger than near, got near {near} and far {far}")
        object.__setattr__(self, name, value)

    # ------------------------------------------------------------------ geometry
    @property
    def basis(self):
        """The camera's unit axes in world space.

        Returns
        -------
        right, up, back : numpy.ndarray, shape (3,)
            ``back`` points from the target to the eye (the camera looks along ``-back``);
            ``right x up = back``.
        """
        az = math.radians(self.azimuth)
        el = math.radians(self.elevation)
        back = np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])
        right = np.array([math.cos(az), 0.0, -math.sin(az)])
        return right, np.cross(back, right), back

    @property
    def eye(self) -> np.ndarray:
        """Eye position, shape (3,)."""
        return self.target + self.distance * self.basis[2]

    @property
    def clip_range(self):
        """``(near, far)`` actually used, derived from ``distance`` where not set."""
        near = self.near if self.near is not None else self.distance / 50.0
        far = self.far if self.far is not None else self.distance * 20.0
        return near, max(far, near * 1.001)

    def view_matrix(self) -> np.ndarray:
        """World to camera space, shape (4, 4)."""
        right, up, back = self.basis
        eye = self.eye
        view = np.eye(4)
        view[0, :3], view[1, :3], view[2, :3] = right, up, back
        view[:3, 3] = -view[:3, :3] @ eye
        return view

    def projection_matrix(self, aspect: float = 1.0) -> np.ndarray:
        """OpenGL perspective projection, shape (4, 4).

        Parameters
        ----------
        aspect : float
            Image width / height.
        """
        aspect = _finite(aspect, "aspect")
        if aspect <= 0:
            raise ValueError(f"aspect: must be > 0, got {aspect}")
        near, far = self.clip_range
        f = 1.0 / math.tan(math.radians(self.fov) / 2.0)
        proj = np.zeros((4, 4))
        proj[0, 0] = f / aspect
        proj[1, 1] = f
        proj[2, 2] = (far + near) / (near - far)
        proj[2, 3] = 2.0 * far * near / (near - far)
        proj[3, 2] = -1.0
        return proj

    def project(self, points, width: int, height: int) -> np.ndarray:
        """Pixel coordinates of world points in a ``width x height`` image.

        Parameters
        ----------
        points : array_like, shape (n, 3)
        width, height : int
            Image size in pixels.

        Returns
        -------
        numpy.ndarray, shape (n, 2)
            ``(column, row)`` with row 0 at the top, as in the images :meth:`Renderer.render`
            returns; pixel ``(c, r)`` covers ``c .. c+1`` and ``r .. r+1``.
        """
        points = as_float_array(points, "points", last_dim=3, ndim=2)
        homogeneous = np.concatenate([points, np.ones((points.shape[0], 1))], axis=1)
        clip = homogeneous @ (self.projection_matrix(width / height) @ self.view_matrix()).T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.stack([(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height], axis=1)

    def orbit(self, azimuth: float = 0.0, elevation: float = 0.0) -> Camera:
        """A copy turned by ``azimuth`` and ``elevation`` degrees (elevation kept in -89..89)."""
        return replace(
            self,
            azimuth=(self.azimuth + _finite(azimuth, "azimuth") + 180.0) % 360.0 - 180.0,
            elevation=float(np.clip(self.elevation + _finite(elevation, "elevation"), -89.0, 89.0)),
        )

    # ---------------------------------------------------------------- framing
    @classmethod
    def frame(
        cls,
        bounds_min,
        bounds_max,
        azimuth: float = 20.0,
        elevation: float = 10.0,
        fov: float = 35.0,
        aspect: float = 1.0,
        margin: float = 1.1,
        fit: str = "box",
    ) -> Camera:
        """A camera that looks at the centre of a box and fits the whole box in view.

        Parameters
        ----------
        bounds_min, bounds_max : array_like, shape (3,)
            Opposite corners of an axis-aligned box (e.g. from :meth:`Mesh.bounds`).
        azimuth, elevation, fov : float
            Viewing direction and vertical field of view, in degrees.
        aspect : float
            Image width / height.
        margin : float
            >= 1; the box fills ``1 / margin`` of the image's height or width.
        fit : {"box", "sphere"}
            ``"box"``: the 8 corners project inside the image (tight); ``"sphere"``: the box's
            bounding sphere does, so the view also holds the object turned any way about the
            centre (e.g. a posed character framed by its rest pose).

        Returns
        -------
        Camera
            Target at the box centre, near and far planes around the box.
        """
        lower = as_float_array(bounds_min, "bounds_min", last_dim=3, ndim=1)
        upper = as_float_array(bounds_max, "bounds_max", last_dim=3, ndim=1)
        if np.any(upper < lower):
            raise ValueError(f"bounds_max: {upper.tolist()} is below bounds_min {lower.tolist()}")
        margin = _finite(margin, "margin")
        if margin < 1:
            raise ValueError(f"margin: must be >= 1, got {margin}")
        aspect = _finite(aspect, "aspect")
        if aspect <= 0:
            raise ValueError(f"aspect: must be > 0, got {aspect}")
        if fit not in ("box", "sphere"):
            raise ValueError(f"fit: expected 'box' or 'sphere', got {fit!r}")
        centre = 0.5 * (lower + upper)
        radius = 0.5 * float(np.linalg.norm(upper - lower))
        if radius < 1e-9:
            lower, upper, radius = centre - 0.5, centre + 0.5, math.sqrt(0.75)
        camera = cls(azimuth=azimuth, elevation=elevation, distance=1.0, target=centre, fov=fov)
        right, up, back = camera.basis
        corners = (
            np.array(
                [[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1]) for z in (lower[2], upper[2])]
            )
            - centre
        )
        if fit == "sphere":
            return cls.frame_sphere(
                centre, radius, azimuth=azimuth, elevation=elevation, fov=fov, aspect=aspect, margin=margin
            )
        tan_v = math.tan(math.radians(camera.fov) / 2.0) / margin
        tan_h = tan_v * aspect
        depth = corners @ back
        needed = np.maximum(np.abs(corners @ right) / tan_h, np.abs(corners @ up) / tan_v) + depth
        distance = max(float(needed.max()), float(depth.max()) + 1e-3 * radius)
        return replace(
            camera, distance=distance, near=max(distance - 2.0 * radius, distance / 50.0), far=distance + 3.0 * radius
        )

    @classmethod
    def frame_sphere(
        cls,
        center,
        radius: float,
        azimuth: float = 20.0,
        elevation: float = 10.0,
        fov: float = 35.0,
        aspect: float = 1.0,
        margin: float = 1.1,
    ) -> Camera:
        """A camera that looks at the centre of a sphere and fits the sphere in view.

        Parameters
        ----------
        center : array_like, shape (3,)
        radius : float
            > 0.
        azimuth, elevation, fov, aspect, margin : float
            As in :meth:`frame`.

        Returns
        -------
        Camera
        """
        radius = _finite(radius, "radius")
        if radius <= 0:
            raise ValueError(f"radius: must be > 0, got {radius}")
        margin = _finite(margin, "margin")
        if margin < 1:
            raise ValueError(f"margin: must be >= 1, got {margin}")
        camera = cls(azimuth=azimuth, elevation=elevation, distance=1.0, target=center, fov=fov)
        tan_half = math.tan(math.radians(camera.fov) / 2.0) * min(1.0, _finite(aspect, "aspect"))
        distance = margin * radius / math.sin(math.atan(tan_half))
        return replace(
            camera, distance=distance, near=max(distance - 2.0 * radius, distance / 50.0), far=distance + 3.0 * radius
        )
