"""Small glTF files built in the tests: a document, its one embedded buffer, accessors from arrays.

Nothing here uses skinlab. A :class:`Gltf` collects buffer views and accessors in one buffer and
writes a ``.gltf`` with the buffer as a base64 data URI. :func:`two_joint_model` builds the
skinned model the feature tests share: a strip along y bound to a root joint and a tip joint
(weights blending across the middle), optionally a second mesh node for "eyes" on the tip.
"""

import base64
import json

import numpy as np

DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
KINDS = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


class Gltf:
    """A glTF document under construction, with one buffer."""

    def __init__(self):
        self.doc = {
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [],
            "meshes": [],
            "accessors": [],
            "bufferViews": [],
            "buffers": [],
        }
        self.data = bytearray()

    def view(self, raw: bytes) -> int:
        """A buffer view of ``raw`` bytes (4-byte aligned); its index."""
        while len(self.data) % 4:
            self.data.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)})
        self.data.extend(raw)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, array, component=5126, bounds=False, view=True, **extra) -> int:
        """An accessor of ``array`` (count, width) as ``component`` values; its index.

        ``bounds`` adds min/max; ``view=False`` leaves out the buffer view (count and type only).
        """
        array = np.asarray(array)
        array = array.reshape(len(array), -1)
        accessor = {"componentType": component, "count": len(array), "type": KINDS[array.shape[1]], **extra}
        if view:
            raw = array.astype(DTYPES[component])
            if raw.shape[1] > 1 and raw.dtype.itemsize * raw.shape[1] % 4:  # vertex attributes: 4-byte elements
                stride = -(-raw.dtype.itemsize * raw.shape[1] // 4) * 4
                padded = np.zeros((len(raw), stride), np.uint8)
                padded[:, : raw.dtype.itemsize * raw.shape[1]] = raw.view(np.uint8).reshape(len(raw), -1)
                accessor["bufferView"] = self.view(padded.tobytes())
                self.doc["bufferViews"][-1]["byteStride"] = stride
            else:
                accessor["bufferView"] = self.view(raw.tobytes())
        if bounds:
            accessor["min"] = [float(x) for x in array.min(axis=0)]
            accessor["max"] = [float(x) for x in array.max(axis=0)]
        self.doc["accessors"].append(accessor)
        return len(self.doc["accessors"]) - 1

    def node(self, **fields) -> int:
        self.doc["nodes"].append(fields)
        return len(self.doc["nodes"]) - 1

    def mesh(self, primitives, **fields) -> int:
        self.doc["meshes"].append({"primitives": primitives, **fields})
        return len(self.doc["meshes"]) - 1

    def write(self, path):
        """Write the document, the buffer embedded; ``path``."""
        while len(self.data) % 4:
            self.data.append(0)
        uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.data)).decode()
        self.doc["buffers"] = [{"byteLength": len(self.data), "uri": uri}]
        path.write_text(json.dumps(self.doc))
        return path


def strip(rows=4, y0=0.0, y1=2.0, width=0.3):
    """A strip of quads along y: positions (2 rows, 3), triangles (m, 3) counter-clockwise seen from +z."""
    ys = np.linspace(y0, y1, rows)
    positions = np.array([[x, y, 0.0] for y in ys for x in (-width, width)])
    triangles = []
    for r in range(rows - 1):
        a, b, c, d = 2 * r, 2 * r + 1, 2 * r + 2, 2 * r + 3
        triangles += [[a, b, d], [a, d, c]]
    return positions, np.array(triangles)


def skinned_primitive(g: Gltf, positions, triangles, joints, weights, **extra) -> dict:
    """A triangle primitive with POSITION, NORMAL (+z), JOINTS_0 and WEIGHTS_0."""
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    return {
        "attributes": {
            "POSITION": g.accessor(positions, bounds=True),
            "NORMAL": g.accessor(normals),
            "JOINTS_0": g.accessor(joints, 5121),
            "WEIGHTS_0": g.accessor(weights),
        },
        "indices": g.accessor(np.asarray(triangles).reshape(-1, 1), 5123),
        **extra,
    }


def two_joint_model(eyes=False, targets=None, tip=None):
    """The shared skinned model: ``(gltf, info)``.

    Joints: node 0 ``root`` at the origin, node 1 ``tip`` at (0, 1, 0) (its TRS ``tip``, default
    none), inverse bind matrices the inverses of their rest world matrices without ``tip``'s
    scale. The body strip (node 2, mesh 0) blends root to tip; ``targets`` (a list of dicts of
    arrays, ``POSITION``/``NORMAL`` offsets) become its morph targets. With ``eyes``, node 3
    (mesh 1) is a triangle on the tip joint alone. ``info`` holds the arrays written.
    """
    g = Gltf()
    tip = dict(tip or {})
    root = g.node(name="root", children=[1])
    g.node(name="tip", translation=[0.0, 1.0, 0.0], **tip)
    positions, triangles = strip()
    joints = np.tile([0, 1, 0, 0], (len(positions), 1))
    along = np.clip(positions[:, 1] / 2.0, 0.0, 1.0)
    weights = np.stack([1.0 - along, along, 0 * along, 0 * along], axis=1)
    primitive = skinned_primitive(g, positions, triangles, joints, weights)
    if targets:
        primitive["targets"] = [
            {key: g.accessor(value, bounds=key == "POSITION") for key, value in t.items()} for t in targets
        ]
    g.mesh([primitive], name="body")
    g.node(name="body", mesh=0, skin=0)
    info = {"positions": [positions], "joints": [joints], "weights": [weights], "triangles": [triangles]}
    if eyes:
        eye = np.array([[-0.1, 1.5, 0.1], [0.1, 1.5, 0.1], [0.0, 1.6, 0.1]])
        eye_joints = np.tile([1, 0, 0, 0], (3, 1))
        eye_weights = np.tile([1.0, 0.0, 0.0, 0.0], (3, 1))
        g.mesh([skinned_primitive(g, eye, [[0, 1, 2]], eye_joints, eye_weights)], name="eyes")
        g.node(name="eyes", mesh=1, skin=0)
        for key, value in (("positions", eye), ("joints", eye_joints), ("weights", eye_weights)):
            info[key].append(value)
        info["triangles"].append(np.array([[0, 1, 2]]))
    unscaled = [np.eye(4), np.eye(4)]
    unscaled[1][:3, 3] = [0.0, 1.0, 0.0]
    inverse_binds = np.linalg.inv(unscaled)
    flat = inverse_binds.transpose(0, 2, 1).reshape(2, 16)
    g.doc["skins"] = [{"joints": [0, 1], "inverseBindMatrices": g.accessor(flat)}]
    g.doc["scenes"][0]["nodes"] = [root] + [i for i, n in enumerate(g.doc["nodes"]) if "mesh" in n]
    info["inverse_binds"] = inverse_binds
    return g, info
