"""Correct but unusual answers to every exercise, as a student would write them in a notebook cell.

:data:`CORRECT_ANSWERS` maps an exercise's name to ``(label, source)`` pairs. Each ``source`` is
the code of one answer cell: its own imports (those of the notebook's import cell it needs),
then a definition of the exercise's name (a function, a prediction's value or a GLSL string).
It is data, so that both kinds of checking can use it: the notebook's checkers
(``tests/course/test_correct_answers.py``, through :func:`answer`) and the summative grader,
which runs each source in its own process. Every answer must pass both.

The classes: float32 results (compared at float32 precision), lists and tuples where arrays
are asked for, ``-q`` for a rotation, equivalent angles, and each exercise text's recommended
functions (``quat.multiply`` in 2.2, ``np.polyfit`` in 8.1, ``quat.rotate`` in 5.2, ...).
"""

from __future__ import annotations

CORRECT_ANSWERS: dict[str, list[tuple[str, str]]] = {
    "radians": [
        (
            "float32",
            """
import numpy as np

def radians(degrees):
    return np.float32(degrees) * np.float32(np.pi) / np.float32(180.0)
""",
        ),
        ("math.pi", "import math\n\ndef radians(degrees):\n    return degrees / 180 * math.pi\n"),
    ],
    "normalize": [
        (
            "float32",
            """
import numpy as np

def normalize(v):
    v = np.asarray(v, dtype=np.float32)
    return v / np.sqrt(v @ v)
""",
        ),
        (
            "a list",
            """
import math

def normalize(v):
    length = math.sqrt(sum(x * x for x in v))
    return [x / length for x in v]
""",
        ),
    ],
    "complex_product": [
        (
            "np.multiply on real numbers",
            """
import numpy as np

def complex_product(a, b, c, d):
    return np.multiply(a, c) - np.multiply(b, d), np.multiply(a, d) + np.multiply(b, c)
""",
        ),
        (
            "a list of float32",
            """
import numpy as np

def complex_product(a, b, c, d):
    a, b, c, d = (np.float32(x) for x in (a, b, c, d))
    return [a * c - b * d, a * d + b * c]
""",
        ),
    ],
    "rotate_polygon": [
        (
            "a list of lists",
            """
import numpy as np

def rotate_polygon(points, phi):
    z = points[:, 0] + 1j * points[:, 1]
    w = z * np.exp(1j * phi)
    return [[p.real, p.imag] for p in w]
""",
        ),
        (
            "complex64 (float32)",
            """
import numpy as np

def rotate_polygon(points, phi):
    z = (points[:, 0] + 1j * points[:, 1]).astype(np.complex64)
    w = z * np.complex64(np.cos(phi) + 1j * np.sin(phi))
    return np.stack([w.real, w.imag], axis=1)
""",
        ),
    ],
    "product_angle": [("-90, the same direction", "product_angle = -90"), ("630", "product_angle = 630.0")],
    "quaternion_product": [
        (
            "the component form, eq. 2, as a list",
            """
def quaternion_product(p, q):
    a0, a1, a2, a3 = p
    b0, b1, b2, b3 = q
    return [
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 + a2 * b0 + a3 * b1 - a1 * b3,
        a0 * b3 + a3 * b0 + a1 * b2 - a2 * b1,
    ]
""",
        ),
        (
            "float32",
            """
import numpy as np

def quaternion_product(p, q):
    p, q = np.asarray(p, dtype=np.float32), np.asarray(q, dtype=np.float32)
    return np.concatenate([[p[0] * q[0] - p[1:] @ q[1:]], p[0] * q[1:] + q[0] * p[1:] + np.cross(p[1:], q[1:])])
""",
        ),
    ],
    "rotate_vector": [
        (
            "quat.multiply and quat.conjugate, as the text allows",
            """
import numpy as np
from skinlab import quaternion as quat

def rotate_vector(p, q):
    return quat.multiply(quat.multiply(q, np.concatenate([[0.0], p])), quat.conjugate(q))[1:]
""",
        ),
        (
            "float32, the expanded formula",
            """
import numpy as np

def rotate_vector(p, q):
    p, q = np.asarray(p, dtype=np.float32), np.asarray(q, dtype=np.float32)
    uv = np.cross(q[1:], p)
    return p + 2 * q[0] * uv + 2 * np.cross(q[1:], uv)
""",
        ),
    ],
    "rotation_angle": [
        (
            "2 acos |s|, clipped",
            """
import numpy as np

def rotation_angle(q):
    return 2 * np.arccos(min(1.0, abs(q[0]) / np.linalg.norm(q)))
""",
        ),
        (
            "float32",
            """
import numpy as np

def rotation_angle(q):
    q = np.asarray(q, dtype=np.float32)
    return np.float32(2) * np.arctan2(np.sqrt(q[1:] @ q[1:]), abs(q[0]))
""",
        ),
    ],
    "animation_bandwidth": [
        (
            "a list of ints",
            "def animation_bandwidth(n_vertices, n_bones, fps):\n"
            "    return [12 * n_vertices * fps, 4 * (4 * n_bones + 3) * fps]\n",
        ),
        (
            "a float32 array",
            """
import numpy as np

def animation_bandwidth(n_vertices, n_bones, fps):
    return np.array([n_vertices * 3, n_bones * 4 + 3], dtype=np.float32) * 4 * fps
""",
        ),
    ],
    "chain_points_2d": [
        (
            "cos and sin instead of complex numbers, as a list",
            """
import math

def chain_points_2d(angles, lengths):
    x, y, turn, points = 0.0, 0.0, 0.0, [[0.0, 0.0]]
    for angle, length in zip(angles, lengths):
        turn += angle
        x, y = x - length * math.sin(turn), y + length * math.cos(turn)
        points.append([x, y])
    return points
""",
        ),
        (
            "float32",
            """
import numpy as np

def chain_points_2d(angles, lengths):
    turns = np.cumsum(angles).astype(np.float32)
    steps = np.stack([-np.sin(turns), np.cos(turns)], axis=1) * np.asarray(lengths, dtype=np.float32)[:, None]
    return np.concatenate([np.zeros((1, 2), dtype=np.float32), np.cumsum(steps, axis=0)])
""",
        ),
    ],
    "tail_position": [
        (
            "the text's recipe with skeleton.ancestors (indices, root first)",
            """
from skinlab import quaternion as quat

def tail_position(skeleton, name):
    position, orientation = skeleton.root_position, quat.identity()
    for bone in (skeleton.names[i] for i in skeleton.ancestors(name)):
        orientation = quat.multiply(orientation, skeleton.rotation(bone))
        position = position + quat.rotate([0, 1, 0], orientation) * skeleton.length(bone)
    return position
""",
        ),
        (
            "float32, a tuple",
            """
import numpy as np
from skinlab import quaternion as quat

def tail_position(skeleton, name):
    chain = [name]
    while skeleton.parent(chain[-1]) is not None:
        chain.append(skeleton.parent(chain[-1]))
    position, orientation = np.asarray(skeleton.root_position, dtype=np.float32), quat.identity()
    for bone in reversed(chain):
        orientation = quat.multiply(orientation, skeleton.rotation(bone))
        position = position + (quat.rotate([0, 1, 0], orientation) * skeleton.length(bone)).astype(np.float32)
    return tuple(position)
""",
        ),
    ],
    "tree_tails": [
        (
            "the text's recipe, a list of arrays",
            """
from skinlab import quaternion as quat

def tree_tails(skeleton):
    orientations, tails = [], []
    for k, parent in enumerate(skeleton.parents):
        above = quat.identity() if parent < 0 else orientations[parent]
        head = skeleton.root_position if parent < 0 else tails[parent]
        orientations.append(quat.multiply(above, skeleton.rotations[k]))
        tails.append(head + quat.rotate([0.0, 1.0, 0.0], orientations[k]) * skeleton.lengths[k])
    return tails
""",
        ),
        (
            "-q orientations on the way, float32",
            """
import numpy as np
from skinlab import quaternion as quat

def tree_tails(skeleton):
    orientations, tails = [], []
    for k, parent in enumerate(skeleton.parents):
        above = quat.identity() if parent < 0 else orientations[parent]
        head = skeleton.root_position if parent < 0 else tails[parent]
        orientations.append(-quat.multiply(above, skeleton.rotations[k]))
        tails.append(head + quat.rotate([0.0, 1.0, 0.0], orientations[k]) * skeleton.lengths[k])
    return np.array(tails, dtype=np.float32)
""",
        ),
    ],
    "point_segment_distance": [
        (
            "float32",
            """
import numpy as np

def point_segment_distance(point, head, tail):
    point, head, tail = (np.asarray(x, dtype=np.float32) for x in (point, head, tail))
    axis = tail - head
    s = np.clip((point - head) @ axis / (axis @ axis), 0, 1)
    return np.linalg.norm(point - head - s * axis)
""",
        ),
        (
            "three cases by hand, math only",
            """
import math

def point_segment_distance(point, head, tail):
    axis = [t - h for h, t in zip(head, tail)]
    to_point = [p - h for h, p in zip(head, point)]
    s = sum(a * b for a, b in zip(axis, to_point)) / sum(a * a for a in axis)
    s = 0.0 if s < 0 else 1.0 if s > 1 else s
    return math.dist(point, [h + s * a for h, a in zip(head, axis)])
""",
        ),
    ],
    "binding_weights": [
        (
            "float32",
            """
import numpy as np

def binding_weights(distances, exponent):
    w = np.float32(1) / np.asarray(distances, dtype=np.float32) ** np.float32(exponent)
    return w / w.sum()
""",
        ),
        (
            "a list",
            "def binding_weights(distances, exponent):\n"
            "    w = [d ** -exponent for d in distances]\n"
            "    return [x / sum(w) for x in w]\n",
        ),
    ],
    "nearest_bones": [
        (
            "a list from sorted()",
            "def nearest_bones(distances, k):\n"
            "    return sorted(range(len(distances)), key=lambda i: distances[i])[:k]\n",
        ),
        (
            "argsort as a tuple",
            "import numpy as np\n\ndef nearest_bones(distances, k):\n    return tuple(np.argsort(distances)[:k])\n",
        ),
    ],
    "cotangent_weight": [
        (
            "from the angles, 1 / tan",
            """
import numpy as np

def cotangent_weight(p, q, a, b):
    def angle(apex, u, v):
        e1, e2 = u - apex, v - apex
        return np.arccos(e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2))

    return 0.5 * (1 / np.tan(angle(a, p, q)) + 1 / np.tan(angle(b, q, p)))
""",
        ),
        (
            "float32",
            """
import numpy as np

def cotangent_weight(p, q, a, b):
    p, q, a, b = (np.asarray(x, dtype=np.float32) for x in (p, q, a, b))

    def cot(apex, u, v):
        e1, e2 = u - apex, v - apex
        return (e1 @ e2) / np.linalg.norm(np.cross(e1, e2))

    return np.float32(0.5) * (cot(a, p, q) + cot(b, p, q))
""",
        ),
    ],
    "heat_jacobi_step": [
        (
            "a loop over the rows, a list",
            """
def heat_jacobi_step(cot, mass, heat, source, w):
    new = []
    for i in range(len(w)):
        pull = mass[i] * heat[i]
        total = sum(cot[i][j] * w[j] for j in range(len(w)))
        new.append((pull * source[i] + total) / (sum(cot[i]) + pull))
    return new
""",
        ),
        (
            "float32",
            """
import numpy as np

def heat_jacobi_step(cot, mass, heat, source, w):
    cot, mass, heat, source, w = (np.asarray(x, dtype=np.float32) for x in (cot, mass, heat, source, w))
    pull = mass * heat
    return (pull * source + cot @ w) / (cot.sum(axis=1) + pull)
""",
        ),
    ],
    "winning_bone": [("capitals and spaces", 'winning_bone = " Arm "')],
    "pack_bone_uniforms": [
        (
            "-q orientations",
            """
import numpy as np

def pack_bone_uniforms(pose, max_bones):
    rotations = np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (max_bones, 1))
    positions = np.zeros((max_bones, 3), dtype=np.float32)
    rotations[: pose.n_bones] = -pose.orientations
    positions[: pose.n_bones] = pose.heads
    return [rotations, positions]
""",
        ),
    ],
    "skin_vertex": [
        (
            "quat.rotate, as the text recommends, in a loop",
            """
from skinlab import quaternion as quat

def skin_vertex(local_positions, weights, heads, orientations):
    return sum(w * (quat.rotate(p, q) + t) for p, w, t, q in zip(local_positions, weights, heads, orientations))
""",
        ),
        (
            "float32, the expanded rotation",
            """
import numpy as np

def skin_vertex(local_positions, weights, heads, orientations):
    p, w, t, q = (np.asarray(x, dtype=np.float32) for x in (local_positions, weights, heads, orientations))
    uv = np.cross(q[:, 1:], p)
    moved = p + 2 * q[:, :1] * uv + 2 * np.cross(q[:, 1:], uv) + t
    return w @ moved
""",
        ),
    ],
    "rotate_vector_glsl": [
        (
            "a comment that names multiplyQuaternions",
            '''rotate_vector_glsl = """
// the expanded q (0, v) q*, so no multiplyQuaternions(q, ...) is needed
vec3 rotateVector(vec3 v, vec4 q)
{
    /* s = q.x, u = q.yzw */
    vec3 uv = cross(q.yzw, v);
    return v + 2.0 * q.x * uv + 2.0 * cross(q.yzw, uv);
}
"""''',
        ),
        (
            "the matrix of the rotation",
            '''rotate_vector_glsl = """
vec3 rotateVector(vec3 v, vec4 q)
{
    float s = q.x; vec3 u = q.yzw;
    return (s * s - dot(u, u)) * v + 2.0 * dot(u, v) * u + 2.0 * s * cross(u, v);
}
"""''',
        ),
    ],
    "key_segment": [
        (
            "a list, float32 u",
            """
import numpy as np

def key_segment(times, t):
    i = min(max(int(np.searchsorted(times, t, side="right")) - 1, 0), len(times) - 2)
    u = np.float32((t - times[i]) / (times[i + 1] - times[i]))
    return [i, min(max(u, np.float32(0)), np.float32(1))]
""",
        ),
        (
            "a loop over the keys",
            """
def key_segment(times, t):
    i = 0
    while i < len(times) - 2 and times[i + 1] <= t:
        i += 1
    u = (t - times[i]) / (times[i + 1] - times[i])
    return i, min(max(u, 0.0), 1.0)
""",
        ),
    ],
    "slerp": [
        (
            "-q, the other sign of the same rotation",
            """
import math
import numpy as np

def slerp(q0, q1, u):
    if q0 @ q1 < 0:
        q1 = -q1
    omega = math.acos(min(q0 @ q1, 1.0))
    if math.sin(omega) < 1e-6:
        return -((1 - u) * q0 + u * q1) / np.linalg.norm((1 - u) * q0 + u * q1)
    return -(math.sin((1 - u) * omega) * q0 + math.sin(u * omega) * q1) / math.sin(omega)
""",
        ),
        (
            "float32 with quat.normalize for the nlerp fallback",
            """
import numpy as np
from skinlab import quaternion as quat

def slerp(q0, q1, u):
    q0, q1 = np.asarray(q0, dtype=np.float32), np.asarray(q1, dtype=np.float32)
    if q0 @ q1 < 0:
        q1 = -q1
    omega = np.arccos(np.clip(q0 @ q1, -1, 1))
    if np.sin(omega) < 1e-6:
        return quat.normalize((1 - u) * q0 + u * q1).astype(np.float32)
    return ((np.sin((1 - u) * omega) * q0 + np.sin(u * omega) * q1) / np.sin(omega)).astype(np.float32)
""",
        ),
    ],
    "slerp_midpoint": [
        ("330, the same turn as -30", "slerp_midpoint = 330"),
        ("-30.2, within half a degree", "slerp_midpoint = -30.2"),
    ],
    "lbs_twist_point": [
        (
            "quat.from_axis_angle and quat.rotate, as the text recommends, float32",
            """
import numpy as np
from skinlab import quaternion as quat

def lbs_twist_point(v, angle, w):
    twisted = quat.rotate(v, quat.from_axis_angle([0.0, 1.0, 0.0], angle))
    return ((1 - w) * v + w * twisted).astype(np.float32)
""",
        ),
        (
            "a rotation matrix, as a list",
            """
import math

def lbs_twist_point(v, angle, w):
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = v
    twisted = [c * x + s * z, y, -s * x + c * z]
    return [(1 - w) * a + w * b for a, b in zip(v, twisted)]
""",
        ),
    ],
    "split_twist": [
        (
            "-q rows, from_axis_angle as the hint says",
            """
import numpy as np
from skinlab import quaternion as quat

def split_twist(angle, n):
    return np.array([-quat.from_axis_angle([0, 1, 0], angle / n) for _ in range(n)])
""",
        ),
        (
            "float32 lists, by the half angle",
            """
import math
import numpy as np

def split_twist(angle, n):
    half = angle / n / 2
    return [np.array([math.cos(half), 0.0, math.sin(half), 0.0], dtype=np.float32) for _ in range(n)]
""",
        ),
    ],
    "align_hemisphere": [
        (
            "a list",
            "def align_hemisphere(reference, q):\n    return list(q) if reference @ q >= 0 else [-x for x in q]\n",
        ),
        (
            "float32, np.sign",
            """
import numpy as np

def align_hemisphere(reference, q):
    return ((np.sign(reference @ q) or 1.0) * np.asarray(q)).astype(np.float32)
""",
        ),
    ],
    "dqs_blend": [
        (
            "the text's functions, float32",
            """
import numpy as np
from skinlab import quaternion as quat

def dqs_blend(dq_a, dq_b, w, p):
    if dq_a[:4] @ dq_b[:4] < 0:
        dq_b = -dq_b
    blend = (1 - w) * dq_a + w * dq_b
    blend = blend / np.linalg.norm(blend[:4])
    real, dual = blend[:4], blend[4:]
    return (quat.rotate(p, real) + 2 * quat.multiply(dual, quat.conjugate(real))[1:]).astype(np.float32)
""",
        ),
    ],
    "fit_line": [
        (
            "np.polyfit, as the text says (slope first)",
            """
import numpy as np

def fit_line(vertices, ms):
    slope, intercept = np.polyfit(vertices, ms, 1)
    return intercept, slope
""",
        ),
        (
            "np.linalg.lstsq, a list",
            """
import numpy as np

def fit_line(vertices, ms):
    design = np.stack([np.ones(len(vertices)), vertices], axis=1)
    return list(np.linalg.lstsq(design, ms, rcond=None)[0])
""",
        ),
    ],
    "max_vertices": [
        (
            "math.floor",
            "import math\n\ndef max_vertices(fixed_ms, per_vertex_ms, fps):\n"
            "    return max(0, math.floor((1000 / fps - fixed_ms) / per_vertex_ms))\n",
        ),
    ],
    "larger_frame_ms": [("rounded to 112", "larger_frame_ms = 112")],
    "work_groups": [
        (
            "integer arithmetic",
            "def work_groups(n_vertices, local_size):\n    return (n_vertices + local_size - 1) // local_size\n",
        ),
        (
            "numpy, an int64",
            """
import numpy as np

def work_groups(n_vertices, local_size):
    return np.int64(np.ceil(n_vertices / local_size))
""",
        ),
    ],
    "crowd_row": [
        ("a float", "def crowd_row(instance, bone, n_bones):\n    return float(instance * n_bones + bone)\n")
    ],
    "morph_texel": [
        (
            "a tuple from divmod",
            """
def morph_texel(target, vertex, width, rows):
    row, column = divmod(vertex, width)
    return column, target * rows + row
""",
        ),
    ],
    "knee_angle": [
        (
            "float32, clamped",
            """
import numpy as np

def knee_angle(thigh, shin, distance):
    a, b, d = np.float32(thigh), np.float32(shin), np.float32(distance)
    cos_bend = np.clip((d * d - a * a - b * b) / (2 * a * b), -1, 1)
    return np.arccos(cos_bend)
""",
        ),
        (
            "the exterior angle by atan2",
            """
import math

def knee_angle(thigh, shin, distance):
    cos_c = max(-1.0, min(1.0, (thigh**2 + shin**2 - distance**2) / (2 * thigh * shin)))
    return math.atan2(math.sqrt(1 - cos_c * cos_c), -cos_c)
""",
        ),
    ],
    "ccd_step": [
        (
            "complex numbers, a list",
            """
import numpy as np

def ccd_step(joints, target, k):
    z = joints[:, 0] + 1j * joints[:, 1]
    aim = (target[0] + 1j * target[1] - z[k]) / (z[-1] - z[k])
    turned = np.concatenate([z[: k + 1], z[k] + (z[k + 1 :] - z[k]) * aim / abs(aim)])
    return [[w.real, w.imag] for w in turned]
""",
        ),
        (
            "float32",
            """
import math
import numpy as np

def ccd_step(joints, target, k):
    joints = np.asarray(joints, dtype=np.float32)
    e, t = joints[-1] - joints[k], np.asarray(target, dtype=np.float32) - joints[k]
    phi = math.atan2(e[0] * t[1] - e[1] * t[0], e @ t)
    rotation = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]], dtype=np.float32)
    turned = joints.copy()
    turned[k + 1 :] = joints[k] + (joints[k + 1 :] - joints[k]) @ rotation.T
    return turned
""",
        ),
    ],
    "joint_matrix": [
        (
            "np.matmul, float32",
            "import numpy as np\n\ndef joint_matrix(global_matrix, inverse_bind):\n"
            "    return np.matmul(global_matrix, inverse_bind).astype(np.float32)\n",
        ),
        (
            "a list of lists",
            "def joint_matrix(global_matrix, inverse_bind):\n"
            "    row = lambda i, j: sum(global_matrix[i][k] * inverse_bind[k][j] for k in range(4))\n"
            "    return [[row(i, j) for j in range(4)] for i in range(4)]\n",
        ),
    ],
    "squad_control": [
        (
            "float32, -q, the conjugate by hand",
            """
import numpy as np
from skinlab import quaternion as quat

def squad_control(q_before, q, q_after):
    def log(p):
        length = np.linalg.norm(p[1:])
        return p[1:] * (np.arctan2(length, p[0]) / length if length > 1e-12 else 1.0)

    def exp(v):
        angle = np.linalg.norm(v)
        return np.concatenate([[np.cos(angle)], v * (np.sin(angle) / angle if angle > 1e-12 else 1.0)])

    q_before = q_before if q_before @ q >= 0 else -q_before
    q_after = q_after if q_after @ q >= 0 else -q_after
    inverse = q * np.array([1.0, -1.0, -1.0, -1.0])
    tangent = log(quat.multiply(inverse, q_after)) + log(quat.multiply(inverse, q_before))
    return -quat.multiply(q, exp(-tangent / 4)).astype(np.float32)
""",
        ),
    ],
    "crossfade_weights": [
        (
            "a list, float32",
            """
import numpy as np

def crossfade_weights(t, start, duration, weights, to):
    u = min(max((t - start) / duration, 0.0), 1.0)
    s = np.float32(u * u * (3 - 2 * u))
    mixed = [(1 - s) * np.float32(w) + (s if i == to else 0) for i, w in enumerate(weights)]
    return [m / sum(mixed) for m in mixed]
""",
        ),
    ],
    "additive_pose": [
        (
            "-q rows, a loop with quat.multiply and quat.conjugate as the text allows",
            """
import math
import numpy as np
from skinlab import quaternion as quat

def additive_pose(base, clip_pose, reference, weight):
    out = []
    for b, c, r in zip(base, clip_pose, reference):
        delta = quat.multiply(quat.conjugate(r), c)
        delta = delta if delta[0] >= 0 else -delta
        length = float(np.linalg.norm(delta[1:]))
        half = math.atan2(length, float(delta[0]))
        axis = delta[1:] / length if length > 1e-12 else np.zeros(3)
        out.append(-quat.multiply(b, np.concatenate([[math.cos(weight * half)], math.sin(weight * half) * axis])))
    return out
""",
        ),
    ],
    "phase_time": [
        (
            "math.fmod, float32",
            """
import math
import numpy as np

def phase_time(t_a, a, b):
    (start_a, length_a, cycles_a), (start_b, length_b, cycles_b) = a, b
    phase = (((t_a - start_a) / length_a) % 1.0) * cycles_a
    return np.float32(start_b + math.fmod(phase, 1.0) / cycles_b * length_b)
""",
        ),
    ],
    "rbf_weights": [
        (
            "float32, by the inverse",
            """
import numpy as np

def rbf_weights(example_angles, width, angle):
    x = np.asarray(example_angles, dtype=np.float32)
    phi = np.exp(-((x[:, None] - x[None, :]) / np.float32(width)) ** 2)
    return np.linalg.inv(phi) @ np.exp(-((np.float32(angle) - x) / np.float32(width)) ** 2)
""",
        ),
    ],
    "smooth_step": [
        (
            "a list of lists, loops",
            """
def smooth_step(positions, neighbours, step):
    out = []
    for v, near in enumerate(neighbours):
        mean = [sum(positions[u][k] for u in near) / len(near) for k in range(3)]
        out.append([positions[v][k] + step * (mean[k] - positions[v][k]) for k in range(3)])
    return out
""",
        ),
    ],
    "skinned_normal": [
        (
            "the cofactor matrix, no inverse",
            """
import numpy as np

def skinned_normal(blended, normal):
    a = np.asarray(blended)
    cofactor = np.array([np.cross(a[1], a[2]), np.cross(a[2], a[0]), np.cross(a[0], a[1])])
    moved = np.sign(np.linalg.det(a)) * cofactor @ normal
    return moved / np.linalg.norm(moved)
""",
        ),
    ],
    "decode_accessor": [
        (
            "struct, a list of lists",
            """
import struct

def decode_accessor(data, byte_offset, count, component_type, width, byte_stride):
    formats = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4), 5126: ("f", 4)}
    code, size = formats[component_type]
    stride = byte_stride or size * width
    return [list(struct.unpack_from("<" + code * width, data, byte_offset + i * stride)) for i in range(count)]
""",
        ),
        (
            "float32 out, np.ndarray with strides",
            """
import numpy as np

def decode_accessor(data, byte_offset, count, component_type, width, byte_stride):
    dtype = np.dtype({5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}[component_type])
    stride = byte_stride or dtype.itemsize * width
    view = np.ndarray((count, width), dtype, buffer=data, offset=byte_offset, strides=(stride, dtype.itemsize))
    return view.astype(np.float32)
""",
        ),
    ],
}
"""Exercise name -> ``(label, source)``: correct answers that every checker must accept."""


def answer(name: str, source: str):
    """Run one answer cell's ``source`` as a notebook would (a fresh ``__main__``) and return ``name`` from it.

    Parameters
    ----------
    name : str
        The exercise; the cell must define it.
    source : str
        The cell's code.

    Returns
    -------
    object
        The function, value or GLSL text the cell defines.
    """
    namespace = {"__name__": "__main__"}
    exec(compile(source, f"<answer {name}>", "exec"), namespace)  # noqa: S102 - the catalogue's own code
    return namespace[name]
