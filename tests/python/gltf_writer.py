"""A small glTF 2.0 writer for the tests (numpy + struct + json only): .gltf with its buffer as a
base64 data URI, or .glb with the buffer in the BIN chunk (glTF 2.0, §4.4).

    b = GltfBuilder()
    mesh = b.add_mesh(positions, indices, normals=..., uvs=..., material=b.add_material(...))
    b.add_node(mesh=mesh, translation=[0, 1, 0])
    b.write("scene.glb")                  # or "scene.gltf"

`b.doc` is the JSON document: tests edit it freely to make broken files.
"""
from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np

FLOAT, UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5121, 5123, 5125
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}


class GltfBuilder:
    def __init__(self):
        self.doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}], "nodes": [],
                    "meshes": [], "accessors": [], "bufferViews": [], "buffers": []}
        self.bin = bytearray()

    def _list(self, key, item):
        self.doc.setdefault(key, []).append(item)
        return len(self.doc[key]) - 1

    def add_view(self, data: bytes, stride: int | None = None) -> int:
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            view["byteStride"] = stride
        self.bin += data
        return self._list("bufferViews", view)

    def add_accessor(self, array, component_type=FLOAT, normalized=False) -> int:
        dtype = {FLOAT: "<f4", UNSIGNED_BYTE: "u1", UNSIGNED_SHORT: "<u2", UNSIGNED_INT: "<u4"}[component_type]
        a = np.ascontiguousarray(array, dtype=dtype)
        a2 = a.reshape(len(a), -1)
        acc = {"bufferView": self.add_view(a2.tobytes()), "componentType": component_type, "count": len(a2),
               "type": TYPES[1 if a.ndim == 1 else a2.shape[1]]}
        if normalized:
            acc["normalized"] = True
        if component_type == FLOAT and a.ndim == 2:
            acc["min"], acc["max"] = a2.min(0).tolist(), a2.max(0).tolist()
        return self._list("accessors", acc)

    def add_mesh(self, positions, indices=None, normals=None, uvs=None, material=None, index_type=UNSIGNED_SHORT,
                 mode=None) -> int:
        prim = {"attributes": {"POSITION": self.add_accessor(positions)}}
        if normals is not None:
            prim["attributes"]["NORMAL"] = self.add_accessor(normals)
        if uvs is not None:
            prim["attributes"]["TEXCOORD_0"] = self.add_accessor(uvs)
        if indices is not None:
            prim["indices"] = self.add_accessor(np.asarray(indices).reshape(-1), index_type)
        if material is not None:
            prim["material"] = material
        if mode is not None:
            prim["mode"] = mode
        return self._list("meshes", {"primitives": [prim]})

    def add_image(self, png: bytes, how="view", folder: Path | None = None) -> int:
        """A PNG held in a bufferView ("view"), a data URI ("data") or a file beside ("file", in `folder`)."""
        if how == "view":
            return self._list("images", {"bufferView": self.add_view(png), "mimeType": "image/png"})
        if how == "data":
            return self._list("images", {"uri": "data:image/png;base64," + base64.b64encode(png).decode()})
        name = f"image{len(self.doc.get('images', []))}.png"
        (folder / name).write_bytes(png)
        return self._list("images", {"uri": name})

    def add_texture(self, image: int, sampler: dict | None = None) -> int:
        tex = {"source": image}
        if sampler is not None:
            tex["sampler"] = self._list("samplers", sampler)
        return self._list("textures", tex)

    def add_material(self, **material) -> int:
        return self._list("materials", material)

    def add_node(self, root=True, **node) -> int:
        i = self._list("nodes", node)
        if root:
            self.doc["scenes"][0]["nodes"].append(i)
        return i

    def add_light(self, **light) -> int:
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        ext["lights"].append(light)
        used = self.doc.setdefault("extensionsUsed", [])
        if "KHR_lights_punctual" not in used:
            used.append("KHR_lights_punctual")
        return len(ext["lights"]) - 1

    def _document(self, uri: bool) -> dict:
        doc = json.loads(json.dumps(self.doc))
        data = bytes(self.bin)
        doc["buffers"] = [{"byteLength": len(data)}]
        if uri:
            doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
        return doc

    def gltf_bytes(self) -> bytes:
        return json.dumps(self._document(uri=True)).encode()

    def glb_bytes(self) -> bytes:
        """GLB: a 12-byte header, a JSON chunk padded with spaces, a BIN chunk padded with zeros."""
        text = json.dumps(self._document(uri=False)).encode()
        text += b" " * (-len(text) % 4)
        data = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(data), b"BIN\0") + data
        return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body

    def write(self, path) -> Path:
        path = Path(path)
        path.write_bytes(self.glb_bytes() if path.suffix == ".glb" else self.gltf_bytes())
        return path
