"""An independent, plain reading of the glTF 2.0 specification's skinning, for the tests.

Nothing here uses skinlab: accessors are decoded element by element, node transforms are built
from TRS or matrices with the animation sampled at time t, and each vertex is skinned as the
specification writes it: ``jointMatrix = global(joint) @ inverseBind`` and
``v' = sum_k w_k jointMatrix[j_k] @ v`` (every influence of JOINTS_n/WEIGHTS_n).
"""

import base64
import json
import math
import struct
from pathlib import Path

import numpy as np

DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
NORMALIZERS = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read(path):
    """``(document, buffers)`` of a .gltf or .glb file."""
    path = Path(path)
    raw = path.read_bytes()
    binary = None
    if raw[:4] == b"glTF":
        json_length = struct.unpack_from("<I", raw, 12)[0]
        doc = json.loads(raw[20 : 20 + json_length])
        rest = 20 + json_length
        if rest < len(raw):
            binary = raw[rest + 8 : rest + 8 + struct.unpack_from("<I", raw, rest)[0]]
    else:
        doc = json.loads(raw)
    buffers = []
    for buffer in doc["buffers"]:
        uri = buffer.get("uri")
        if uri is None:
            buffers.append(binary)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            buffers.append((path.parent / uri).read_bytes())
    return doc, buffers


def accessor(doc, buffers, index):
    a = doc["accessors"][index]
    dtype = np.dtype(DTYPES[a["componentType"]])
    width = WIDTHS[a["type"]]
    out = np.zeros((a["count"], width))
    if "bufferView" in a:
        view = doc["bufferViews"][a["bufferView"]]
        data = buffers[view["buffer"]]
        stride = view.get("byteStride", dtype.itemsize * width)
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        for row in range(a["count"]):
            out[row] = np.frombuffer(data, dtype, width, start + row * stride)
    if "sparse" in a:
        s = a["sparse"]
        iv = doc["bufferViews"][s["indices"]["bufferView"]]
        vv = doc["bufferViews"][s["values"]["bufferView"]]
        indices = np.frombuffer(
            buffers[iv["buffer"]],
            DTYPES[s["indices"]["componentType"]],
            s["count"],
            iv.get("byteOffset", 0) + s["indices"].get("byteOffset", 0),
        )
        values = np.frombuffer(
            buffers[vv["buffer"]], dtype, s["count"] * width, vv.get("byteOffset", 0) + s["values"].get("byteOffset", 0)
        )
        out[indices.astype(int)] = values.reshape(-1, width)
    if a.get("normalized"):
        out = np.maximum(out / NORMALIZERS[a["componentType"]], -1.0)
    return out


def matrix_of_quaternion(x, y, z, w):
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def slerp(a, b, u):
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    dot = float(a @ b)
    if dot < 0:
        b, dot = -b, -dot
    if dot > 0.9995:
        q = a + u * (b - a)
        return q / np.linalg.norm(q)
    angle = math.acos(dot)
    return (math.sin((1 - u) * angle) * a + math.sin(u * angle) * b) / math.sin(angle)


def sample(doc, buffers, sampler, path, t):
    times = accessor(doc, buffers, sampler["input"])[:, 0]
    values = accessor(doc, buffers, sampler["output"])
    return sample_keys(times, values, sampler.get("interpolation", "LINEAR"), path, t)


def sample_keys(times, values, mode, path, t):
    """The specification's sampler at time ``t``: ``values`` as the file stores them (rotations
    x, y, z, w; CUBICSPLINE as in-tangent, value, out-tangent per key), clamped outside the keys."""
    if mode == "CUBICSPLINE":
        tangents_in, points, tangents_out = values[0::3], values[1::3], values[2::3]
    else:
        points = values
    if t <= times[0] or t >= times[-1]:  # clamped; a rotation is a unit quaternion
        point = points[0] if t <= times[0] else points[-1]
        return point / np.linalg.norm(point) if path == "rotation" else point
    k = int(np.searchsorted(times, t, side="right")) - 1
    dt = times[k + 1] - times[k]
    u = (t - times[k]) / dt
    if mode == "STEP":
        return points[k] / np.linalg.norm(points[k]) if path == "rotation" else points[k]
    if mode == "LINEAR":
        if path == "rotation":
            return slerp(points[k], points[k + 1], u)
        return (1 - u) * points[k] + u * points[k + 1]
    value = (
        (2 * u**3 - 3 * u**2 + 1) * points[k]
        + (u**3 - 2 * u**2 + u) * dt * tangents_out[k]
        + (-2 * u**3 + 3 * u**2) * points[k + 1]
        + (u**3 - u**2) * dt * tangents_in[k + 1]
    )
    return value / np.linalg.norm(value) if path == "rotation" else value


def world_matrices(doc, buffers, animation=None, t=0.0):
    """Every node's global 4x4 matrix at time ``t`` of ``animation`` (an index; ``None``: at rest)."""
    nodes = doc["nodes"]
    trs = []
    for node in nodes:
        trs.append(
            {
                "translation": np.array(node.get("translation", [0, 0, 0]), float),
                "rotation": np.array(node.get("rotation", [0, 0, 0, 1]), float),
                "scale": np.array(node.get("scale", [1, 1, 1]), float),
            }
        )
    if animation is not None:
        anim = doc["animations"][animation]
        for channel in anim["channels"]:
            target = channel["target"]
            if target["path"] in ("translation", "rotation", "scale"):
                trs[target["node"]][target["path"]] = sample(
                    doc, buffers, anim["samplers"][channel["sampler"]], target["path"], t
                )
    local = []
    for node, parts in zip(nodes, trs):
        m = np.eye(4)
        if "matrix" in node:
            m = np.array(node["matrix"], float).reshape(4, 4).T
        else:
            m[:3, :3] = matrix_of_quaternion(*parts["rotation"]) * parts["scale"]
            m[:3, 3] = parts["translation"]
        local.append(m)
    parent = {c: i for i, node in enumerate(nodes) for c in node.get("children", [])}

    def world(i):
        return local[i] if i not in parent else world(parent[i]) @ local[i]

    return [world(i) for i in range(len(nodes))]


def joint_matrices(doc, buffers, skin=0, animation=None, t=0.0):
    """The specification's ``jointMatrix = global(joint) @ inverseBind`` of every joint, in skin order."""
    world = world_matrices(doc, buffers, animation, t)
    skin_info = doc["skins"][skin]
    joints = skin_info["joints"]
    if "inverseBindMatrices" in skin_info:
        inverse_bind = accessor(doc, buffers, skin_info["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    else:
        inverse_bind = np.tile(np.eye(4), (len(joints), 1, 1))
    return [world[j] @ inverse_bind[k] for k, j in enumerate(joints)]


def skinned_positions(path, skin=0, animation=None, t=0.0):
    """World positions of the skinned mesh's vertices at time ``t`` of ``animation`` (an index)."""
    doc, buffers = read(path)
    nodes = doc["nodes"]
    joint_matrices_ = joint_matrices(doc, buffers, skin, animation, t)
    mesh_node = next(n for n in nodes if n.get("skin") == skin and "mesh" in n)
    out = []
    for primitive in doc["meshes"][mesh_node["mesh"]]["primitives"]:
        attributes = primitive["attributes"]
        positions = accessor(doc, buffers, attributes["POSITION"])
        sets = []
        k = 0
        while f"JOINTS_{k}" in attributes:
            sets.append(
                (accessor(doc, buffers, attributes[f"JOINTS_{k}"]), accessor(doc, buffers, attributes[f"WEIGHTS_{k}"]))
            )
            k += 1
        for v, position in enumerate(positions):
            total, blended = 0.0, np.zeros((4, 4))
            for ids, weights in sets:
                for j, w in zip(ids[v], weights[v]):
                    blended += w * joint_matrices_[int(j)]
                    total += w
            out.append((blended / total @ np.append(position, 1.0))[:3])
    return np.array(out)


def rest_world_matrices(doc):
    """Every node's global matrix at rest (no animation): ``global(parent) @ T @ R @ S`` or its matrix."""
    nodes = doc["nodes"]
    parent = {c: i for i, node in enumerate(nodes) for c in node.get("children", [])}
    local = []
    for node in nodes:
        if "matrix" in node:
            local.append(np.array(node["matrix"], float).reshape(4, 4).T)
            continue
        m = np.eye(4)
        m[:3, :3] = matrix_of_quaternion(*node.get("rotation", [0, 0, 0, 1])) * np.array(node.get("scale", [1, 1, 1]))
        m[:3, 3] = node.get("translation", [0, 0, 0])
        local.append(m)

    def world(i):
        return local[i] if i not in parent else world(parent[i]) @ local[i]

    return [world(i) for i in range(len(nodes))]
