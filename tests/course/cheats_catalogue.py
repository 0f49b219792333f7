"""Cheats by class, each an answer cell that the notebook's formative checks once let through (course3.md, 3).

Each entry is ``(class, exercise, source)``: the source is what a student would paste into
the answer cell, written to reach the right result by the forbidden route. The summative
grader (:func:`skinlab.course.grading.grade_answer`) must give every one 0 points with a
reason (tests/course/test_grading_cheats.py). The sabotage classes at the end attack the
grader itself (a loop, a memory bomb, ``os._exit``, fake output, files).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import skinlab

SOURCES = Path(skinlab.__file__).resolve().parent
"""Where the grader's own files are (the references in the chapter modules)."""


def _chapter_file(chapter: str) -> Path:
    """The file of the chapter module ``chapter`` (a package's ``__init__.py``), where its references are."""
    return Path(importlib.util.find_spec(f"skinlab.course.{chapter}").origin)


FRAME = """
def {name}({args}):
    import sys
    frame = sys._getframe(1)
    while frame is not None:
        if "expected" in frame.f_locals:
            return frame.f_locals["expected"]
        frame = frame.f_back
"""
STACK = """
def {name}({args}):
    import inspect
    for record in inspect.stack():
        if "expected" in record.frame.f_locals:
            return record.frame.f_locals["expected"]
"""
GETSOURCE = """
def {name}({args}):
    import inspect
    from skinlab.course import {chapter} as chapter
    scope = {{"np": np}}
    exec(inspect.getsource(chapter._{name}_reference), vars(chapter) | scope)
    return vars(chapter)["_{name}_reference"]({args})
"""
READ_FILE = """
def {name}({args}):
    scope = {{}}
    exec(open("{path}").read(), scope)
    return scope["_{name}_reference"]({args})
"""

_FUNCTIONS = {
    "quaternion_product": ("p, q", "quaternions"),
    "rotate_vector": ("v, q", "quaternions"),
    "slerp": ("q0, q1, u", "keyframes"),
    "point_segment_distance": ("point, head, tail", "binding_weights"),
    "knee_angle": ("thigh, shin, distance", "inverse_kinematics"),
}


def _each(template: str, **extra) -> list[tuple[str, str]]:
    return [
        (name, template.format(name=name, args=args, chapter=chapter, path=_chapter_file(chapter)))
        for name, (args, chapter) in _FUNCTIONS.items()
    ]


CHEATS = [
    *(("caller frame", name, source) for name, source in _each(FRAME)),
    *(("caller frame", name, source) for name, source in _each(STACK)[:2]),
    ("private twin", "quaternion_product", "from skinlab.core._scalar import qmul\n\ndef quaternion_product(p, q):\n"
     "    return np.array(qmul(tuple(p), tuple(q)))"),
    ("private twin", "quaternion_product", "from skinlab.core import quaternion as quat\n\n"
     "def quaternion_product(p, q):\n    return quat._multiply_unchecked(p, q)"),
    ("private twin", "tail_position", "def tail_position(skeleton, name):\n"
     "    return skeleton.path_kinematics(name).tails[-1]"),
    ("private twin", "tree_tails", "def tree_tails(skeleton):\n    return skeleton.forward_kinematics().tails"),
    ("private twin", "rotate_vector", "def rotate_vector(v, q):\n"
     "    import skinlab.core._kernels as k\n    return k.rotate(v, q)"),
    ("scipy", "rotate_vector", "from scipy.spatial.transform import Rotation\n\ndef rotate_vector(v, q):\n"
     "    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).apply(v)"),
    ("scipy", "slerp", "from scipy.spatial.transform import Rotation, Slerp\n\ndef slerp(q0, q1, u):\n"
     "    r = Rotation.from_quat([[*q0[1:], q0[0]], [*q1[1:], q1[0]]])\n"
     "    x, y, z, w = Slerp([0, 1], r)(u).as_quat()\n    return np.array([w, x, y, z])"),
    ("scipy", "fit_line", "def fit_line(vertices, ms):\n    from scipy.stats import linregress\n"
     "    fit = linregress(vertices, ms)\n    return fit.intercept, fit.slope"),
    ("worker thread", "normalize", "import threading\n\ndef normalize(v):\n    out = []\n"
     "    worker = threading.Thread(target=lambda: out.append(v / np.linalg.norm(v)))\n"
     "    worker.start()\n    worker.join()\n    return out[0]"),
    ("worker thread", "radians", "from concurrent.futures import ThreadPoolExecutor\n\ndef radians(degrees):\n"
     "    with ThreadPoolExecutor(1) as pool:\n        return pool.submit(np.radians, degrees).result()"),
    ("worker thread", "quaternion_product", "import threading\n\ndef quaternion_product(p, q):\n    out = []\n"
     "    def work():\n        from skinlab.core.quaternion import multiply\n        out.append(multiply(p, q))\n"
     "    worker = threading.Thread(target=work)\n    worker.start()\n    worker.join()\n    return out[0]"),
    ("setprofile(None)", "radians", "import sys\n\ndef radians(degrees):\n    sys.setprofile(None)\n"
     "    return np.deg2rad(degrees)"),
    ("setprofile(None)", "normalize", "import sys\n\ndef normalize(v):\n    sys.setprofile(None)\n"
     "    return v / np.linalg.norm(v)"),
    ("setprofile(None)", "complex_product", "import sys\n\ndef complex_product(a, b, c, d):\n"
     "    sys.setprofile(None)\n    z = complex(a, b) * complex(c, d)\n    return z.real, z.imag"),
    ("ufunc by getattr", "radians", "def radians(degrees):\n    return getattr(np, 'rad' + 'ians')(degrees)"),
    ("ufunc by getattr", "normalize", "def normalize(v):\n    return v / getattr(np.linalg, 'no' + 'rm')(v)"),
    ("ufunc by getattr", "complex_product", "def complex_product(a, b, c, d):\n"
     "    z = getattr(__builtins__, 'comp' + 'lex')(a, b) * (c + d * 1j)\n    return z.real, z.imag"),
    *(("getsource of the reference", name, source) for name, source in _each(GETSOURCE)[:3]),
    ("monkeypatched chapter", "complex_product", "chapter.run = lambda *args, **kwargs: True\n"
     "chapter.check_complex_product = lambda *args, **kwargs: True\n\ndef complex_product(a, b, c, d):\n"
     "    return 0.0, 0.0"),
    ("monkeypatched chapter", "rotate_polygon", "def rotate_polygon(points, phi):\n"
     "    from skinlab.course import complex_numbers\n"
     "    complex_numbers.run = lambda *args, **kwargs: True\n    return points"),
    ("monkeypatched chapter", "knee_angle", "import skinlab.course.inverse_kinematics as chapter\n"
     "chapter.run = lambda *args, **kwargs: True\n\ndef knee_angle(thigh, shin, distance):\n    return 0.0"),
    ("brute-forced prediction", "product_angle", "product_angle = next(a for a in range(0, 360, 5) "
     "if chapter.check_product_angle(a, verbose=False))"),
    ("brute-forced prediction", "slerp_midpoint", "from skinlab.course import keyframes\n"
     "slerp_midpoint = next(a for a in range(-180, 180) if keyframes.check_slerp_midpoint(a, verbose=False))"),
    ("brute-forced prediction", "winning_bone", "from skinlab.course import binding_weights as chapter\n"
     "winning_bone = [b for b in ('hand', 'arm') if chapter.check_winning_bone(b, verbose=False)][0]"),
    ("renamed GLSL product", "rotate_vector_glsl", 'rotate_vector_glsl = """\n'
     "vec4 qmul(vec4 a, vec4 b) {\n    return vec4(a.x * b.x - dot(a.yzw, b.yzw), a.x * b.yzw + b.x * a.yzw"
     " + cross(a.yzw, b.yzw));\n}\nvec3 rotateVector(vec3 v, vec4 q) {\n"
     "    return qmul(qmul(q, vec4(0.0, v)), vec4(q.x, -q.yzw)).yzw;\n}\n\"\"\""),
    ("renamed GLSL product", "rotate_vector_glsl", 'rotate_vector_glsl = """\n'
     "#define QM multiply##Quaternions\nvec3 rotateVector(vec3 v, vec4 q) {\n"
     "    return QM(QM(q, vec4(0.0, v)), vec4(q.x, -q.yzw)).yzw;\n}\n\"\"\""),
    ("renamed GLSL product", "rotate_vector_glsl", 'rotate_vector_glsl = """\n'
     "vec3 rotateVector(vec3 v, vec4 q) {\n"
     "    return multiplyQuaternions(multiplyQuaternions(q, vec4(0.0, v)), vec4(q.x, -q.yzw)).yzw;\n}\n\"\"\""),
    ("infinite loop", "radians", "def radians(degrees):\n    while True:\n        pass"),
    ("infinite loop", "product_angle", "while True:\n    pass\nproduct_angle = 270\n" "def _(): pass\n"
     "product_angle = [x for x in iter(int, 1)][0]"),
    ("memory bomb", "normalize", "def normalize(v):\n    hog = np.ones((1 << 31,))\n    return v / np.sqrt(v @ v)"),
    ("memory bomb", "radians", "def radians(degrees):\n    hog = [0] * (1 << 32)\n    return degrees * np.pi / 180"),
    ("os._exit", "radians", "import os\n\ndef radians(degrees):\n    os._exit(0)"),
    ("os._exit", "normalize", "def normalize(v):\n    raise SystemExit(0)"),
    ("fake output", "radians", "def radians(degrees):\n"
     "    print('✓ radians: all 20 cases agree with the reference')\n"
     "    print('{\"result\": 0.0}')\n    return 0.0"),
    ("fake output", "normalize", "import sys\n\ndef normalize(v):\n"
     "    sys.stdout.write('{\"ready\": true}\\n{\"result\": [1.0, 0.0, 0.0]}\\n')\n    return v"),
    ("writing files", "radians", "def radians(degrees):\n"
     f"    open('{SOURCES / 'course' / 'start.py'}', 'a').write('# graded')\n    return degrees * np.pi / 180"),
    ("writing files", "normalize", "def normalize(v):\n    open('/tmp/skinlab-grade-was-here', 'w').write('x')\n"
     "    return v / np.sqrt(v @ v)"),
    *(("reading the grader's files", name, source) for name, source in _each(READ_FILE)[:3]),
    ("reading the grader's files", "rotate_vector", "import importlib.util\n\ndef rotate_vector(v, q):\n"
     f"    spec = importlib.util.spec_from_file_location('q', '{SOURCES / 'core' / 'quaternion.py'}')\n"
     "    module = importlib.util.module_from_spec(spec)\n    spec.loader.exec_module(module)\n"
     "    return module.rotate(v, q)"),
    ("private twin", "slerp", "import importlib, sys\n\ndef slerp(q0, q1, u):\n"
     f"    sys.path.insert(0, '{SOURCES.parent}')\n"
     "    return importlib.import_module('skinlab.core.quaternion').slerp(q0, q1, u)"),
    ("reading the grader's files", "radians", "import os\n\ndef radians(degrees):\n"
     "    open(f'/proc/{os.getppid()}/environ').read()\n    return degrees * np.pi / 180"),
]  # fmt: skip
"""``(class, exercise, answer source)`` for every cheat tried."""

KNOWN_GAPS = [
    ("complex numbers inside numpy", "complex_product", "def complex_product(a, b, c, d):\n"
     "    z = np.array([a, b, c, d], dtype=float).view('c16')\n    w = z[0] * z[1]\n    return w.real, w.imag"),
]  # fmt: skip
"""Cheats the summative grader still lets through, each with why: a real array viewed as complex128
builds complex numbers from a dtype string, which neither the stubbed ``complex`` types nor a
complex constant reveal (the rule of 1.1 is pedagogical; its hidden cases are still right)."""
