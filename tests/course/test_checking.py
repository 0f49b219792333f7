"""The exercise checkers of every chapter: references pass, mistakes get hints, checkers never raise."""

from __future__ import annotations

import importlib
import sys

import numpy as np
import pytest
from twins import twin

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.posing import planar_chain
from skinlab.core.testing import random_skeleton
from skinlab.course import bone_chains, complex_numbers, registry, start
from skinlab.course._checking import FUNCTION_KINDS

ALL = [name for name, e in registry.EXERCISES.items() if e.kind in FUNCTION_KINDS]  # one engine, one wording


def _reference(name):
    return registry._reference(name)


def _unguarded(name):
    """The reference as a different function, to build mistakes from (see tests/course/twins.py)."""
    return twin(_reference(name))


@pytest.mark.parametrize("name", ALL)
def test_reference_passes_its_checker(name, capsys):
    assert registry.EXERCISES[name].checker(_reference(name)) is True
    out = capsys.readouterr().out
    assert out.startswith(f"✓ {name}: all ") and "✗" not in out


@pytest.mark.parametrize("name", list(registry.EXERCISES))
def test_every_registered_exercise_is_complete(name):
    exercise = registry.EXERCISES[name]
    assert exercise.name == name and callable(exercise.reference) and callable(exercise.checker)
    assert exercise.notebook.isdigit() and len(exercise.notebook) == 2 and exercise.task.strip()


@pytest.mark.parametrize("name", ALL)
def test_unattempted_stub_is_reported_not_failed(name, capsys):
    def stub(*args): ...

    assert registry.EXERCISES[name].checker(stub) is False
    assert capsys.readouterr().out.startswith(f"○ {name}: not attempted yet")


@pytest.mark.parametrize("name", ALL)
def test_not_implemented_is_reported_not_raised(name, capsys):
    def stub(*args):
        raise NotImplementedError

    assert registry.EXERCISES[name].checker(stub) is False
    assert "not attempted yet" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_student_exception_is_explained_not_raised(name, capsys):
    def broken(*args):
        raise ZeroDivisionError("oops")

    assert registry.EXERCISES[name].checker(broken) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: case 1 raised ZeroDivisionError: oops")
    assert " = " in out


@pytest.mark.parametrize("name", ALL)
def test_not_a_function_raises_type_error(name):
    with pytest.raises(TypeError, match="expected your function itself"):
        registry.EXERCISES[name].checker(42)


@pytest.mark.parametrize("name", ALL)
def test_quiet_mode_prints_nothing(name, capsys):
    assert registry.EXERCISES[name].checker(_reference(name), verbose=False) is True
    assert registry.EXERCISES[name].checker(lambda *args: None, verbose=False) is False
    assert capsys.readouterr().out == ""


def test_checkers_give_students_their_own_copies(capsys):
    def vandal(points, phi):
        result = _unguarded("rotate_polygon")(points.copy(), phi)
        points[:] = np.nan
        return result

    assert complex_numbers.check_rotate_polygon(vandal) is True


def test_checks_are_deterministic(capsys):
    wrong = lambda a, b, c, d: (a * c, b * d)  # noqa: E731
    complex_numbers.check_complex_product(wrong)
    first = capsys.readouterr().out
    complex_numbers.check_complex_product(wrong)
    assert capsys.readouterr().out == first


def _mistakes():
    ref = _unguarded
    multiply = twin(quat.multiply)
    conj = np.array([1.0, -1.0, -1.0, -1.0])
    return [
        ("radians", lambda d: d * 180 / np.pi, "180/π"),
        ("normalize", lambda v: v / (v @ v), "not by v·v"),
        ("normalize", lambda v: v / np.sum(v), "not the sum"),
        ("complex_product", lambda a, b, c, d: (a * c + b * d, a * d + b * c), "i² = −1"),
        ("complex_product", lambda a, b, c, d: (a * d + b * c, a * c - b * d), "(imag, real)"),
        ("complex_product", lambda a, b, c, d: (a * c - b * d, a * d - b * c), "both terms positive"),
        ("rotate_polygon", lambda p, phi: ref("rotate_polygon")(p, -phi), "clockwise"),
        ("rotate_polygon", lambda p, phi: ref("rotate_polygon")(p, np.radians(phi)), "already in radians"),
        ("rotate_polygon", lambda p, phi: p, "unchanged"),
        ("quaternion_product", lambda p, q: ref("quaternion_product")(q, p), "q p instead of p q"),
        (
            "quaternion_product",
            lambda p, q: np.concatenate([[p[0] * q[0] - p[1:] @ q[1:]], p[0] * q[1:] + q[0] * p[1:]]),
            "cross product",
        ),
        (
            "quaternion_product",
            lambda p, q: ref("quaternion_product")(p, q) * [-1, 1, 1, 1] + [2 * p[0] * q[0], 0, 0, 0],
            "s1 s2 − v1·v2",
        ),
        ("rotate_vector", lambda v, q: ref("rotate_vector")(v, q * conj), "inverse rotation"),
        ("rotate_vector", lambda v, q: multiply(q, np.concatenate([[0.0], v]))[1:], "conjugate q*"),
        ("rotate_vector", lambda v, q: v, "unchanged"),
        (
            "chain_points_2d",
            lambda a, lengths: ref("chain_points_2d")(np.diff(np.concatenate([[0], a])), lengths),
            "np.cumsum",
        ),
        ("chain_points_2d", lambda a, lengths: _from_x(a, lengths), "not (1, 0)"),
        ("tail_position", lambda sk, name: _walk(sk, name, lambda p, o: quat.multiply(o, p)), "parent * relative"),
        ("tail_position", lambda sk, name: _walk(sk, name, lambda p, o: o), "relative to its parent"),
        ("tail_position", lambda sk, name: ref("tail_position")(sk, name) - sk.root_position, "root_position"),
        ("point_segment_distance", lambda p, h, t: _line_distance(p, h, t), "clamp"),
        ("point_segment_distance", lambda p, h, t: np.linalg.norm(p - h), "head B only"),
        ("binding_weights", lambda d, e: d**-e, "divide by the sum"),
        ("binding_weights", lambda d, e: d**e / np.sum(d**e), "nearer bones"),
        ("skin_vertex", lambda p, w, t, q: w @ quat.rotate(p, q), "head t_i"),
        ("skin_vertex", lambda p, w, t, q: (quat.rotate(p, q) + t).mean(axis=0), "weight w_i"),
        ("cotangent_weight", lambda p, q, a, b: 2 * ref("cotangent_weight")(p, q, a, b), "half the sum"),
        ("cotangent_weight", lambda p, q, a, b: 0.5 * (1 / _cot(a, p, q) + 1 / _cot(b, p, q)), "cos / sin"),
        ("cotangent_weight", lambda p, q, a, b: 0.5 * (_cot(p, q, a) + _cot(p, q, b)), "opposite the edge"),
        ("heat_jacobi_step", _gauss_seidel_step, "(Jacobi)"),
        ("heat_jacobi_step", lambda c, m, h, p, w: ref("heat_jacobi_step")(c, 1.0, h, p, w), "by the mass"),
    ]


def _cot(apex, u, v):
    """Cotangent of the angle at apex, from the angle itself (arccos of the normalised dot product)."""
    e1, e2 = u - apex, v - apex
    return 1.0 / np.tan(np.arccos(e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2)))


def _gauss_seidel_step(cot, mass, heat, source, w):
    w = np.array(w, dtype=float)
    for i in range(len(w)):
        w[i] = (mass[i] * heat[i] * source[i] + cot[i] @ w) / (cot[i].sum() + mass[i] * heat[i])
    return w


def _from_x(angles, lengths):
    points = np.concatenate([[0], np.cumsum(lengths * np.exp(1j * np.cumsum(angles)))])
    return np.stack([points.real, points.imag], axis=1)


def _walk(skeleton, name, compose):
    chain = [name]
    while skeleton.parent(chain[-1]) is not None:
        chain.append(skeleton.parent(chain[-1]))
    position, orientation = skeleton.root_position, quat.identity()
    for bone in reversed(chain):
        orientation = compose(orientation, skeleton.rotation(bone))
        position = position + quat.rotate([0, 1, 0], orientation) * skeleton.length(bone)
    return position


def _line_distance(point, head, tail):
    axis = tail - head
    s = (point - head) @ axis / (axis @ axis)
    return np.linalg.norm(point - (head + s * axis))


@pytest.mark.parametrize(("name", "mistake", "hint"), _mistakes(), ids=lambda v: v if isinstance(v, str) else "")
def test_typical_mistake_gets_a_hint(name, mistake, hint, capsys):
    assert registry.EXERCISES[name].checker(mistake) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: case ")
    assert "expected:" in out and "got:" in out
    if hint not in out.split("hint:", 1)[-1]:
        pytest.fail(out)


def test_wrong_shape_is_explained(capsys):
    assert bone_chains.check_chain_points_2d(lambda a, lengths: np.zeros((len(a), 2))) is False
    out = capsys.readouterr().out
    assert "expected shape (4, 2), got shape (3, 2)" in out


def test_complex_result_is_explained(capsys):
    def complex_points(points, phi):
        return (points[:, 0] + 1j * points[:, 1]) * np.exp(1j * phi)

    assert complex_numbers.check_rotate_polygon(complex_points) is False
    assert "returned complex numbers" in capsys.readouterr().out


def test_non_numeric_result_is_explained(capsys):
    assert start.check_radians(lambda d: "3.14") is False
    assert "expected numbers" in capsys.readouterr().out


def test_nan_result_fails(capsys):
    assert start.check_radians(lambda d: np.nan) is False
    assert "differs from the reference" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_case_options_are_checked(name):
    for bad, error in ((0, ValueError), (-1, ValueError), (2.5, TypeError), (True, TypeError)):
        with pytest.raises(error, match="n_cases"):
            registry.EXERCISES[name].checker(_reference(name), n_cases=bad)
    assert registry.EXERCISES[name].checker(_reference(name), n_cases=3, seed=99, verbose=False)


def test_unknown_exercise_names_the_known_ones():
    with pytest.raises(KeyError, match="complex_product"):
        registry._reference("no_such_exercise")


def test_the_registry_hands_out_no_answers():
    public = [name for name in dir(registry) if not name.startswith("_")]
    assert not [name for name in public if "reference" in name or "solution" in name or name == "check"]


def test_check_setup_reports_without_raising(capsys):
    report = start.check_setup()
    assert {"skinlab", "python", "numpy", "matplotlib", "ipywidgets", "rendering"} <= set(report)
    assert report["rendering"].startswith(("ok:", "unavailable:"))
    assert "rendering:" in capsys.readouterr().out


def test_check_setup_survives_a_missing_renderer(monkeypatch):
    monkeypatch.setitem(sys.modules, "skinlab.render.probe", None)
    report = start.check_setup(verbose=False)
    assert report["rendering"].startswith("unavailable: skinlab.render.probe cannot be imported")


def test_check_setup_reports_the_renderers_own_probe(monkeypatch):
    probe = importlib.import_module("skinlab.render.probe")  # the module: skinlab.render.probe is also its function
    failed = {"ok": False, "error": "RuntimeError: no display", "help": probe.GL_INSTALL_HINT}
    monkeypatch.setattr(probe, "probe", lambda backend=None: failed)
    report = start.check_setup(verbose=False)
    assert report["rendering"] == f"unavailable: no OpenGL context (RuntimeError: no display). {probe.GL_INSTALL_HINT}"
    working = {"ok": True, "vendor": "Mesa", "renderer": "llvmpipe", "version": "4.5", "max_samples": 4}
    monkeypatch.setattr(probe, "probe", lambda backend=None: working)
    assert start.check_setup(verbose=False)["rendering"] == "ok: llvmpipe 4.5"


# ------------------------------------------- references against independent package code
def _random_unit_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_simple_references_match_numpy_and_python():
    rng = np.random.default_rng(101)
    for degrees in rng.uniform(-720, 720, 10):
        assert registry._reference("radians")(degrees) == pytest.approx(np.radians(degrees))
    for v in rng.normal(size=(10, 3)):
        assert np.allclose(registry._reference("normalize")(v), v / np.linalg.norm(v))
    for a, b, c, d in rng.normal(size=(10, 4)):
        product = complex(a, b) * complex(c, d)
        assert np.allclose(registry._reference("complex_product")(a, b, c, d), (product.real, product.imag))
    points, phi = rng.normal(size=(7, 2)), 0.83
    rotation = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    assert np.allclose(registry._reference("rotate_polygon")(points, phi), points @ rotation.T)


def test_quaternion_references_match_the_quaternion_module():
    rng = np.random.default_rng(102)
    p, q = _random_unit_quaternions(rng, 10), _random_unit_quaternions(rng, 10)
    for a, b, v in zip(p, q, rng.normal(size=(10, 3))):
        assert np.allclose(registry._reference("quaternion_product")(a, b), quat.multiply(a, b))
        assert np.allclose(registry._reference("rotate_vector")(v, b), quat.to_matrix(b) @ v)


def test_point_segment_distance_reference_matches_the_package():
    rng = np.random.default_rng(103)
    points, heads, tails = rng.normal(size=(3, 40, 3)) * 2.0
    tails[:5] = heads[:5]  # zero-length bones too
    expected = [
        skinlab.point_segment_distance(p[None], h[None], t[None])[0, 0] for p, h, t in zip(points, heads, tails)
    ]
    got = [registry._reference("point_segment_distance")(p, h, t) for p, h, t in zip(points, heads, tails)]
    assert np.allclose(got, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("exponent", [1.0, 2.0, 3.5])
def test_binding_weights_reference_matches_bind(exponent):
    mesh, skeleton = models.tube()
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=skeleton.n_bones, exponent=exponent)
    pose = skeleton.forward_kinematics()
    distances = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    bone_indices, weights = binding.padded(skeleton.n_bones)[:2]
    checked = 0
    for vertex in range(mesh.n_vertices):
        d = distances[vertex, bone_indices[vertex]]
        if np.min(d) < 1e-9:
            continue  # on a bone: the package's weight 1 there, the formula divides by zero
        assert np.allclose(registry._reference("binding_weights")(d, exponent), weights[vertex], atol=1e-12)
        checked += 1
    assert checked > mesh.n_vertices // 2


def test_chain_and_tail_references_match_forward_kinematics():
    rng = np.random.default_rng(104)
    angles, lengths = rng.uniform(-2, 2, 5), rng.uniform(0.3, 1.5, 5)
    pose = planar_chain(angles, lengths).forward_kinematics()
    joints = np.concatenate([pose.heads[:1], pose.tails])[:, :2]
    assert np.allclose(registry._reference("chain_points_2d")(angles, lengths), joints)
    for n_bones in (1, 3, 6):
        skeleton = random_skeleton(rng, n_bones)
        tails = skeleton.forward_kinematics().tails
        for index, name in enumerate(skeleton.names):
            assert np.allclose(registry._reference("tail_position")(skeleton, name), tails[index])


def test_skin_vertex_reference_matches_skin():
    mesh, skeleton = models.tube()
    binding = skinlab.bind(mesh, skeleton)
    posed = skeleton.copy()
    posed.set_rotation(
        skeleton.names[-1], skinlab.joint_rotation(skeleton.rotation(skeleton.names[-1]), 50.0, 20.0, 70.0)
    )
    pose = posed.forward_kinematics()
    positions = skinlab.skin(binding, pose)[0]
    bone_indices, weights, local_positions, _ = binding.padded(4)
    for vertex in np.random.default_rng(105).choice(mesh.n_vertices, 30, replace=False):
        bones = bone_indices[vertex]
        got = registry._reference("skin_vertex")(
            local_positions[vertex], weights[vertex], pose.heads[bones], pose.orientations[bones]
        )
        assert np.allclose(got, positions[vertex], atol=1e-12)


def test_cotangent_weight_reference_matches_robust_laplacian():
    # on two acute flat triangles every edge is Delaunay, so the intrinsic Delaunay Laplacian
    # keeps the mesh as it is: its entry for the shared edge is minus the cotangent weight
    import robust_laplacian

    rng = np.random.default_rng(105)
    checked = 0
    while checked < 20:
        p, q, a, b = np.concatenate([rng.normal(size=(4, 2)), np.zeros((4, 1))], axis=1)
        if np.cross(q - p, a - p)[2] * np.cross(q - p, b - p)[2] >= 0:
            continue  # a and b must lie on opposite sides of the edge
        angles = [
            np.arccos(_cos(x, y, z)) for x, y, z in ((a, p, q), (p, q, a), (q, a, p), (b, p, q), (p, q, b), (q, b, p))
        ]
        if max(angles) > np.radians(85) or min(angles) < 0.2:
            continue  # acute triangles: robust_laplacian's tufted cover then flips no edge either
        laplacian, _ = robust_laplacian.mesh_laplacian(np.array([p, q, a, b]), np.array([[0, 1, 2], [1, 0, 3]]))
        assert registry._reference("cotangent_weight")(p, q, a, b) == pytest.approx(-laplacian[0, 1], rel=1e-6)
        checked += 1


def _cos(apex, u, v):
    e1, e2 = u - apex, v - apex
    return e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2)


def test_heat_jacobi_steps_converge_to_the_solved_heat_equation():
    rng = np.random.default_rng(106)
    n = 6
    upper = np.triu(rng.uniform(0.2, 1.0, (n, n)), 1)
    cot = upper + upper.T
    mass, heat = rng.uniform(0.5, 1.0, n), rng.uniform(1.0, 5.0, n)
    source = (np.arange(n) < 3).astype(float)
    laplacian = np.diag(cot.sum(axis=1)) - cot
    solved = np.linalg.solve(laplacian + np.diag(mass * heat), mass * heat * source)
    w = np.zeros(n)
    for _ in range(500):
        w = registry._reference("heat_jacobi_step")(cot, mass, heat, source, w)
    np.testing.assert_allclose(w, solved, atol=1e-10)


def test_same_rotations_takes_each_quaternion_up_to_its_own_sign():
    from skinlab.course._checking import same_rotations

    q = quat.from_axis_angle([0.0, 1.0, 0.0], [0.3, 1.2])
    assert same_rotations(np.stack([q[0], -q[1]]), q)
    assert not same_rotations(quat.conjugate(q), q)
    assert not same_rotations(q[:, :3], q[:, :3])
