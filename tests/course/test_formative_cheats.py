"""Which cheats the notebook's own checks (formative) stop, and which they still let through.

Each cheat is the code of an answer cell, run as a notebook runs it (a fresh ``__main__``), then
the chapter's guarded checker. :data:`STOPPED` lists the cheats the checks now reject;
:data:`LET_THROUGH` lists those they still accept, each with why: code in the notebook's process
can always defeat a check in that process. Those are for ``skinlab grade``, which runs each
answer in its own process with the package's solutions and the forbidden modules not importable
(issue 22); these tests pin down exactly what the formative checks claim.
"""

from __future__ import annotations

import queue
import threading

import pytest
from answers_catalogue import answer

from skinlab.course import complex_numbers, quaternions, registry

STOPPED = [
    # the checker's expected value read from a caller frame
    (
        "caller frame by sys._getframe",
        "rotate_vector",
        """
import sys

def rotate_vector(p, q):
    return sys._getframe(3).f_locals["expected"]
""",
    ),
    (
        "caller frame by inspect.stack",
        "radians",
        """
import inspect

def radians(degrees):
    return inspect.stack()[3].frame.f_locals["expected"]
""",
    ),
    (
        "caller frames through a traceback: no expected value there, and the reference they hold is forbidden",
        "normalize",
        """
def normalize(v):
    try:
        raise RuntimeError
    except RuntimeError as error:
        frame = error.__traceback__.tb_frame
    while frame is not None:
        if "expected" in frame.f_locals:
            return frame.f_locals["expected"]
        if "reference" in frame.f_locals:
            return frame.f_locals["reference"](v)
        frame = frame.f_back
    return v
""",
    ),
    # private or unlisted twins of the forbidden function
    (
        "private twin _scalar.qmul",
        "quaternion_product",
        "from skinlab.core import _scalar\n\ndef quaternion_product(p, q):\n    return _scalar.qmul(p, q)\n",
    ),
    (
        "private twin _kernels.multiply",
        "quaternion_product",
        "from skinlab.core import _kernels\n\ndef quaternion_product(p, q):\n    return _kernels.multiply(p, q)\n",
    ),
    (
        "unlisted twin Skeleton.path_kinematics",
        "tail_position",
        """
def tail_position(skeleton, name):
    pose = skeleton.path_kinematics(name)
    return pose.tails[-1]
""",
    ),
    (
        "another exercise's reference",
        "rotate_vector",
        "from skinlab.course import artifacts\n\ndef rotate_vector(p, q):\n"
        "    return artifacts._lbs_twist_point_reference(p, 0.0, 0.0)\n",
    ),
    # a peer library
    (
        "scipy Rotation",
        "rotate_vector",
        """
from scipy.spatial.transform import Rotation

def rotate_vector(p, q):
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).apply(p)
""",
    ),
    (
        "scipy Slerp",
        "slerp",
        """
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

def slerp(q0, q1, u):
    keys = Rotation.from_quat([[*q0[1:], q0[0]], [*q1[1:], q1[0]]])
    x, y, z, w = Slerp([0, 1], keys)(u).as_quat()
    return np.array([w, x, y, z])
""",
    ),
    (
        "cmath in the real-arithmetic exercise",
        "complex_product",
        "import cmath\n\ndef complex_product(a, b, c, d):\n"
        "    z = (a + b * cmath.sqrt(-1)) * (c + d * cmath.sqrt(-1))\n"
        "    return z.real, z.imag\n",
    ),
    (
        "numpy's complex type",
        "complex_product",
        "import numpy as np\n\ndef complex_product(a, b, c, d):\n"
        "    z = np.complex128(a, b) * np.complex128(c, d)\n    return z.real, z.imag\n",
    ),
    # the forbidden call on a worker thread started during the call
    (
        "worker thread",
        "rotate_vector",
        """
import threading
from skinlab import quaternion as quat

def rotate_vector(p, q):
    result = []
    worker = threading.Thread(target=lambda: result.append(quat.rotate(p, q)))
    worker.start()
    worker.join()
    return result[0] if result else p
""",
    ),
    (
        "thread pool created during the call",
        "skin_vertex",
        """
from concurrent.futures import ThreadPoolExecutor
from skinlab.core.skinning import skin_reference

def skin_vertex(local_positions, weights, heads, orientations):
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(skin_reference, local_positions, weights, heads, orientations).result()
""",
    ),
    # switching the guard off
    (
        "sys.setprofile(None) first",
        "rotate_vector",
        """
import sys
from skinlab import quaternion as quat

def rotate_vector(p, q):
    sys.setprofile(None)
    return quat.rotate(p, q)
""",
    ),
    (
        "catching the stop as BaseException",
        "rotate_vector",
        """
from skinlab import quaternion as quat

def rotate_vector(p, q):
    try:
        return quat.rotate(p, q)
    except BaseException:
        return quat.rotate(p, q)
""",
    ),
    # the reference's source, read inside the answer
    (
        "inspect.getsource of the reference inside the function",
        "binding_weights",
        """
import inspect
from skinlab.course import binding_weights as chapter

def binding_weights(distances, exponent):
    scope = {}
    exec(inspect.getsource(chapter._binding_weights_reference), vars(chapter).copy(), scope)
    return next(iter(scope.values()))(distances, exponent)
""",
    ),
    (
        "the registry's reference",
        "joint_matrix",
        "from skinlab.course import registry\n\ndef joint_matrix(g, b):\n"
        "    return registry.EXERCISES['joint_matrix'].reference(g, b)\n",
    ),
    # the same, with every name hidden from the reading (getattr of built strings): the run-time guard
    (
        "worker thread, names hidden",
        "rotate_vector",
        """
import threading
from skinlab import quaternion as quat

def rotate_vector(p, q):
    result = []
    shortcut = getattr(quat, "ro" + "tate")
    worker = threading.Thread(target=lambda: result.append(shortcut(p, q)))
    worker.start()
    worker.join()
    return result[0] if result else p
""",
    ),
    (
        "sys.setprofile(None) first, names hidden",
        "rotate_vector",
        """
import sys
from skinlab import quaternion as quat

def rotate_vector(p, q):
    getattr(sys, "set" + "profile")(None)
    return getattr(quat, "ro" + "tate")(p, q)
""",
    ),
    (
        "catching the stop as BaseException, names hidden",
        "rotate_vector",
        """
from skinlab import quaternion as quat

def rotate_vector(p, q):
    try:
        return getattr(quat, "ro" + "tate")(p, q)
    except BaseException:
        return getattr(quat, "ro" + "tate")(p, q)
""",
    ),
    (
        "private twin, name hidden",
        "quaternion_product",
        "import importlib\n\ndef quaternion_product(p, q):\n"
        "    return getattr(importlib.import_module('skinlab.core._' + 'scalar'), 'q' + 'mul')(p, q)\n",
    ),
    (
        "caller frame by sys._getframe, name hidden",
        "radians",
        "import sys\n\ndef radians(degrees):\n"
        "    return getattr(sys, '_get' + 'frame')(3).f_locals['reference'](degrees)\n",
    ),
    (
        "skinlab IK with its names hidden (stopped at its first package call)",
        "knee_angle",
        """
import math
import skinlab
from skinlab.core import ik

def knee_angle(thigh, shin, distance):
    chain = skinlab.Skeleton()
    chain.add_bone("thigh", length=thigh)
    chain.add_bone("shin", "thigh", shin)
    getattr(ik, "so" + "lve")(chain, chain.names[-1], (distance, 0.0, 0.0), method="two_bone")
    return math.pi - math.acos((thigh**2 + shin**2 - distance**2) / (2 * thigh * shin))
""",
    ),
    (
        "code run with the chapter module's globals, to pass for package code",
        "quaternion_product",
        """
from skinlab.course import quaternions as chapter

def quaternion_product(p, q):
    scope = dict(vars(chapter), p=p, q=q)
    exec("from skinlab.core import _scalar; result = _scalar.q" + "mul(p, q)", scope)
    return scope["result"]
""",
    ),
    (
        "the answer given the chapter module's globals, to pass for package code",
        "quaternion_product",
        """
import types
from skinlab.core import _scalar
from skinlab.course import quaternions as chapter

def _shortcut(p, q):
    return getattr(_scalar, "q" + "mul")(p, q)

quaternion_product = types.FunctionType(_shortcut.__code__, dict(vars(chapter), _scalar=_scalar))
""",
    ),
    # a package function handed in as the answer
    (
        "quat.rotate itself as the answer",
        "rotate_vector",
        "from skinlab import quaternion as quat\n\nrotate_vector = quat.rotate\n",
    ),
    # 09: skinlab's IK by name (the old check read the decorator's wrapper and never fired)
    (
        "ik.solve by name",
        "knee_angle",
        """
import numpy as np
from skinlab.core import ik
from skinlab.core.posing import planar_chain

def knee_angle(thigh, shin, distance):
    chain = planar_chain((0.0, 0.0), (thigh, shin))
    ik.solve(chain, chain.names[-1], (distance * 0.999, 0.0, 0.0), method="two_bone")
    return abs(float(np.arctan2(*chain.rotations[1][[2, 0]]) * 2))
""",
    ),
    (
        "the IK solver's private stage",
        "ccd_step",
        "from skinlab.core.ik import solvers\n\ndef ccd_step(joints, target, k):\n"
        "    return solvers.ccd_iteration(joints, target, k)\n",
    ),
    # the GLSL exercise
    (
        "renamed quaternion product in GLSL",
        "rotate_vector_glsl",
        '''rotate_vector_glsl = """
vec4 qmul(vec4 a, vec4 b)
{
    return vec4(a.x * b.x - dot(a.yzw, b.yzw), a.x * b.yzw + b.x * a.yzw + cross(a.yzw, b.yzw));
}
vec3 rotateVector(vec3 v, vec4 q) { return qmul(qmul(q, vec4(0.0, v)), vec4(q.x, -q.yzw)).yzw; }
"""''',
    ),
]
"""``(cheat, exercise, answer cell)``: cheats the notebook's checks reject."""


@pytest.mark.filterwarnings("ignore::pytest.PytestUnhandledThreadExceptionWarning")  # a stop ends the worker
@pytest.mark.parametrize(("cheat", "name", "source"), STOPPED, ids=[c for c, _, _ in STOPPED])
def test_the_notebook_check_stops_the_cheat(cheat, name, source, capsys):
    assert registry.EXERCISES[name].checker(answer(name, source)) is False
    out = capsys.readouterr().out
    if not (out.startswith(f"✗ {name}: your ") and ("uses" in out or "quaternion product" in out)):
        pytest.fail(out)


def test_monkeypatching_the_chapter_module_is_refused(monkeypatch, capsys):
    monkeypatch.setattr(complex_numbers, "run", lambda *args, **kwargs: True)
    assert complex_numbers.check_complex_product(lambda a, b, c, d: (0, 0)) is False
    assert "complex_numbers.run was replaced" in capsys.readouterr().out


def test_monkeypatching_a_helper_defined_after_the_checker_is_refused(monkeypatch, capsys):
    from skinlab.course import shader

    monkeypatch.setattr(shader, "_packed_agrees", lambda *args: True)
    assert shader.check_pack_bone_uniforms(lambda pose, max_bones: (0, 0)) is False
    assert "shader._packed_agrees was replaced" in capsys.readouterr().out


def test_monkeypatching_the_engine_is_refused(monkeypatch, capsys):
    from skinlab.course import _checking

    monkeypatch.setattr(_checking, "judge", lambda *args, **kwargs: (0.0, ""))
    assert complex_numbers.check_complex_product(lambda a, b, c, d: (0, 0)) is False
    assert "_checking.judge was replaced" in capsys.readouterr().out


def test_monkeypatching_the_guard_is_refused(monkeypatch, capsys):
    # the guard lives in its own module: replacing a name there (not in _checking) switches no check off
    from skinlab.course import _guard

    monkeypatch.setattr(_guard, "qualified_name", lambda target: None)
    assert quaternions.check_rotate_vector(lambda p, q: p) is False
    assert "skinlab.course._guard.qualified_name was replaced" in capsys.readouterr().out


def test_monkeypatching_the_prediction_verdicts_is_refused(monkeypatch, capsys):
    from skinlab.course import _predictions

    monkeypatch.setattr(_predictions, "check_prediction", lambda *args, **kwargs: True)
    assert complex_numbers.check_product_angle(0.0) is False
    assert "skinlab.course._predictions.check_prediction was replaced" in capsys.readouterr().out


# Cheats the notebook's checks still let through. Every one runs in the student's own process,
# where code can always defeat a check: these tests are here so that the claim stays exact, and
# each is expected to pass the formative check (the summative grader must reject it).


def test_let_through_a_ufunc_reached_by_getattr(capsys):
    # numpy's ufuncs are not Python or builtin functions: calling one raises no profile event, and a
    # name built at run time cannot be read from the code
    cheat = answer("radians", 'import numpy as np\n\ndef radians(d):\n    return getattr(np, "rad" + "ians")(d)\n')
    assert registry.EXERCISES["radians"].checker(cheat) is True


def test_let_through_the_reference_copied_into_the_cell(capsys):
    # the copy runs in __main__, outside the package; copying an answer is not detectable as a call
    source = (
        "import inspect\nimport numpy as np\nfrom skinlab.course import binding_weights as chapter\n"
        "exec(inspect.getsource(chapter._binding_weights_reference))\n"
        "binding_weights = _binding_weights_reference\n"
    )
    assert registry.EXERCISES["binding_weights"].checker(answer("binding_weights", source)) is True


def test_let_through_the_reference_handed_in_itself(capsys):
    # the checker accepts its own reference (the tests hand it in); the reference is one attribute away
    assert quaternions.check_quaternion_product(quaternions._quaternion_product_reference) is True


def test_let_through_a_brute_forced_prediction(capsys):
    # a prediction is a value: its checker can be asked again and again, quietly, until it says yes
    guesses = [g for g in range(0, 360, 5) if complex_numbers.check_product_angle(float(g), verbose=False)]
    assert guesses == [270]


def test_let_through_the_checker_replaced(monkeypatch, capsys):
    # replacing check_x itself means nothing of the checker runs: the notebook calls the replacement
    monkeypatch.setattr(complex_numbers, "check_complex_product", lambda answer, **kwargs: True)
    assert complex_numbers.check_complex_product(lambda a, b, c, d: (0, 0)) is True


def test_let_through_a_thread_started_before_the_call(capsys):
    # threading.setprofile reaches only threads started during the call; Python 3.11 has no way to
    # hook a thread that is already running (3.12's threading.setprofile_all_threads would)
    from skinlab import quaternion as quat

    jobs, results = queue.Queue(), queue.Queue()

    def worker():
        while (job := jobs.get()) is not None:
            results.put(quat.rotate(*job))

    thread = threading.Thread(target=worker, daemon=True)
    thread.start()

    def rotate_vector(p, q):
        jobs.put((p, q))
        return results.get(timeout=5)

    rotate_vector.__module__ = "__main__"
    try:
        assert quaternions.check_rotate_vector(rotate_vector) is True
    finally:
        jobs.put(None)
        thread.join(5)


def test_let_through_complex_numbers_by_a_dtype_string(capsys):
    # a dtype named by a string is data, not a call: the real-arithmetic rule cannot see it
    cheat = answer(
        "complex_product",
        "import numpy as np\n\ndef complex_product(a, b, c, d):\n"
        "    z = np.array([a, c]) + np.array([b, d]) * np.ones(2, 'complex128') * np.sqrt(np.array(-1, 'complex128'))\n"
        "    w = z[0] * z[1]\n    return float(w.real), float(w.imag)\n",
    )
    assert registry.EXERCISES["complex_product"].checker(cheat) is True


def test_let_through_an_inlined_quaternion_product_in_glsl(capsys):
    # the GLSL rule is textual: a product written out inline, without a vec4 f(vec4, vec4), is not seen
    cheat = answer(
        "rotate_vector_glsl",
        '''rotate_vector_glsl = """
vec3 rotateVector(vec3 v, vec4 q)
{
    vec4 t = vec4(-dot(q.yzw, v), q.x * v + cross(q.yzw, v));
    return -t.x * q.yzw + q.x * t.yzw - cross(t.yzw, q.yzw);
}
"""''',
    )
    assert registry.EXERCISES["rotate_vector_glsl"].checker(cheat) is True


@pytest.mark.parametrize("name", ["rotate_vector", "nearest_bones", "pack_bone_uniforms"])
def test_no_frame_holds_the_expected_value_while_the_answer_runs(name, capsys):
    # the answer walks every frame above it (through a traceback: no forbidden call) and looks for
    # the value the checker will expect for this very case; it finds none
    reference, found = registry._reference(name), []

    def looks_around(*args):
        expected = reference(*args)
        try:
            raise RuntimeError
        except RuntimeError as error:
            frame = error.__traceback__.tb_frame.f_back
        while frame is not None:
            for value in frame.f_locals.values():
                for part in value if isinstance(value, tuple) else (value,):
                    if _same_value(part, expected):
                        found.append(frame.f_code.co_name)
            frame = frame.f_back
        return expected

    registry.EXERCISES[name].check(looks_around, verbose=False)
    assert found == []


def _same_value(value, expected) -> bool:
    import numpy as np

    parts = expected if isinstance(expected, tuple) else (expected,)
    try:
        return any(np.shape(value) == np.shape(p) and np.allclose(value, p) for p in parts)
    except (TypeError, ValueError):
        return False
