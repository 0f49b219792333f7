"""ArtifactPanel: one joint bent and twisted, LBS and DQS side by side (notebook 07)."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from pixels import decode
from skinlab import models
from skinlab.ui import ArtifactPanel
from strategies import sheared_fox


def row_widths(image: np.ndarray) -> np.ndarray:
    """Per row, the pixels from the first to the last one that is not the white background."""
    drawn = np.any(image[..., :3].astype(int) < 245, axis=-1)
    columns = np.arange(image.shape[1])
    first = np.where(drawn, columns, image.shape[1]).min(axis=1)
    last = np.where(drawn, columns, -1).max(axis=1)
    return np.maximum(last - first + 1, 0)


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube()
    return skinlab.bind(mesh, skeleton), skeleton


@pytest.fixture
def panel(tube, renderer, tmp_path):
    binding, skeleton = tube
    panel = ArtifactPanel(binding, skeleton, "bone1", renderer=renderer, export_dir=tmp_path, idle_delay=0.05)
    yield panel
    panel.close()


def joint_rows(panel) -> slice:
    """Image rows within 4 pixels of the joint (bone1's head)."""
    head = panel.pose().heads[1]
    row = int(panel.camera().project([head], panel.renderer.width, panel.renderer.height)[0, 1])
    return slice(row - 4, row + 5)


def test_the_sliders_and_numbers_are_the_notebooks(panel):
    bend, twist = panel.sliders["bend_z"], panel.sliders["twist"]
    assert (bend.value, bend.min, bend.max, bend.step) == (90.0, 0.0, 150.0, 5.0)
    assert (twist.value, twist.min, twist.max, twist.step) == (0.0, -180.0, 180.0, 5.0)
    # A 90° bend blends the joint ring half and half: cos 45° of the rest area with LBS.
    assert panel.numbers.value.startswith("LBS: area 0.71 × rest &nbsp; | &nbsp; DQS: area 1.00 × rest")
    assert [image.format for image in panel.images] == ["png", "png"]


def test_twisting_pinches_lbs_at_the_joint_and_dqs_keeps_the_width(panel):
    panel.sliders["bend_z"].value = 0.0
    assert panel.wait(20)
    rows = joint_rows(panel)
    lbs_rest, dqs_rest = (decode(image.value) for image in panel.images)
    panel.sliders["twist"].value = 180.0
    assert panel.wait(20)
    assert panel.last_error is None
    lbs, dqs = (decode(image.value) for image in panel.images)
    changed = np.any(np.abs(lbs[rows, :, :3].astype(int) - lbs_rest[rows, :, :3].astype(int)) > 24, axis=-1)
    assert changed.sum() > 100
    assert row_widths(lbs[rows]).min() < 0.3 * row_widths(lbs_rest[rows]).min()
    np.testing.assert_allclose(row_widths(dqs[rows]), row_widths(dqs_rest[rows]), atol=3)
    ratios = panel.area_ratios()
    assert ratios["lbs"] < 0.05
    assert ratios["dqs"] == pytest.approx(1.0, abs=0.02)
    assert panel.numbers.value.startswith("LBS: area 0.00 × rest")
    for shown, direct in zip(panel.images, panel.render()):
        assert np.array_equal(decode(shown.value), direct)


def test_export_writes_both_images_and_says_where(panel, tmp_path):
    panel.sliders["twist"].value = 90.0
    assert panel.wait(20)
    panel.export_button.click()
    path = tmp_path / "lbs_dqs-001.png"
    assert path.is_file()
    assert str(path) in panel.status.value
    shown = np.concatenate([decode(image.value) for image in panel.images], axis=1)
    assert np.array_equal(decode(path.read_bytes()), shown)


@pytest.mark.parametrize(
    ("argument", "value"),
    [
        ("binding", "tube"),
        ("skeleton", None),
        ("bone", 1),
        ("bend_z", "90"),
        ("twist", None),
        ("azimuth", "15"),
        ("elevation", True),
        ("width", 300.5),
    ],
)
def test_wrong_argument_types_raise_type_error_naming_the_argument(tube, argument, value):
    binding, skeleton = tube
    arguments = {"binding": binding, "skeleton": skeleton, "bone": "bone1", argument: value}
    with pytest.raises(TypeError, match=f"^{argument}: "):
        ArtifactPanel(**arguments)


def test_wrong_values_raise_value_error(tube):
    binding, skeleton = tube
    with pytest.raises(ValueError, match="bone: 'bone0' is the root"):
        ArtifactPanel(binding, skeleton, "bone0")
    with pytest.raises(ValueError, match="bend_z: "):
        ArtifactPanel(binding, skeleton, "bone1", bend_z=170.0)
    _, three = models.tube(n_bones=3)
    with pytest.raises(ValueError, match="skeleton: its bones differ"):
        ArtifactPanel(binding, three, "bone1")


def test_a_sheared_rig_is_refused_naming_the_dqs_image(tmp_path):
    rig = skinlab.load_gltf(sheared_fox(tmp_path))
    with pytest.raises(ValueError, match="skeleton: has linear maps .* dual quaternion skinning, blends rigid"):
        ArtifactPanel(rig.binding, rig.skeleton, "b_LeftForeArm_010")
