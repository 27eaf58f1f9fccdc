"""glTF 2.0 in and out for `swaygen paint`, through pygltflib.

pygltflib (a kept, pure-Python library: GLB and .gltf, extensions and extras kept on every
object) holds the document; this module adds what it leaves out: reading an accessor into a
NumPy array (byte stride, normalized integers, sparse substitution) and appending a new
accessor. New data is appended after the existing bytes of buffer 0, so every accessor the
paint does not replace keeps its bytes, offsets and buffer views exactly.

Why pygltflib rather than trimesh or gltflib: trimesh imports a scene into its own mesh model
and exports a new file (materials, extensions, animations and accessor layout are rebuilt);
gltflib is unmaintained since 2021. pygltflib reads the document as it is and writes it back
with the same objects; it spells out some defaults the source left implicit (`byteOffset: 0`,
`mode: 4`, `normalized: false`), which mean the same in glTF 2.0.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

COMPONENT = {  # componentType -> (dtype, the divisor of a normalized integer)
    5120: (np.int8, 127.0),
    5121: (np.uint8, 255.0),
    5122: (np.int16, 32767.0),
    5123: (np.uint16, 65535.0),
    5125: (np.uint32, None),
    5126: (np.float32, None),
}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
FLOAT = 5126
ARRAY_BUFFER = 34962


class GltfError(ValueError):
    """A file paint cannot read or write, with what is wrong in words."""


@dataclass
class Document:
    """A loaded glTF: pygltflib's object and buffer 0's bytes (GLB's BIN chunk, or the .gltf's
    first buffer, external or a data URI)."""

    gltf: object  # pygltflib.GLTF2
    blob: bytearray
    path: Path
    binary: bool  # GLB


def load(path: Path) -> Document:
    import pygltflib

    try:
        gltf = pygltflib.GLTF2().load(str(path))
    except Exception as exc:  # pygltflib raises whatever json / struct raise
        raise GltfError(f"{path} is not a glTF 2.0 file pygltflib can read: {exc}") from exc
    if gltf is None:
        raise GltfError(f"{path} is not a glTF 2.0 file (neither GLB nor JSON glTF)")
    version = getattr(gltf.asset, "version", None)
    if version is None or not str(version).startswith("2."):
        raise GltfError(f"{path} is glTF {version}: paint reads glTF 2.0 only")
    for name in gltf.extensionsRequired or []:
        if name in ("KHR_draco_mesh_compression", "EXT_meshopt_compression"):
            raise GltfError(
                f"{path} requires {name}: its vertices are compressed; decompress it first "
                "(e.g. `gltf-transform copy`), paint, and compress again"
            )
    binary = path.suffix.lower() == ".glb"
    if not gltf.buffers:
        blob = bytearray()
    elif binary:
        blob = bytearray(gltf.binary_blob() or b"")
    else:
        blob = bytearray(_buffer_bytes(gltf, 0, path))
    if len(gltf.buffers) > 1:
        raise GltfError(
            f"{path} has {len(gltf.buffers)} buffers: paint reads files with one "
            "(merge them first, e.g. `gltf-transform merge`)"
        )
    return Document(gltf, blob, path, binary)


def _buffer_bytes(gltf, index: int, path: Path) -> bytes:
    import base64

    uri = gltf.buffers[index].uri
    if uri is None:
        raise GltfError(f"{path}: buffer {index} has no uri")
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    from urllib.parse import unquote

    source = path.parent / unquote(uri)
    try:
        return source.read_bytes()
    except OSError as exc:
        raise GltfError(f"{path}: cannot read its buffer {uri}: {exc.strerror}") from exc


def read_accessor(doc: Document, index: int) -> np.ndarray:
    """Accessor `index` as float64 (count, width), normalized integers mapped to [0, 1] or
    [-1, 1] as glTF says, sparse values substituted."""
    acc = doc.gltf.accessors[index]
    width = WIDTH[acc.type]
    dtype, divisor = COMPONENT[acc.componentType]
    if acc.bufferView is None:
        out = np.zeros((acc.count, width))
    else:
        out = _strided(doc, acc.bufferView, acc.byteOffset or 0, acc.count, width, dtype)
    if acc.sparse is not None:
        s = acc.sparse
        idx_dtype = COMPONENT[s.indices.componentType][0]
        rows = _strided(doc, s.indices.bufferView, s.indices.byteOffset or 0, s.count, 1, idx_dtype)
        values = _strided(doc, s.values.bufferView, s.values.byteOffset or 0, s.count, width, dtype)
        out = out.copy()
        out[rows[:, 0].astype(np.int64)] = values
    if acc.normalized and divisor is not None:
        out = np.maximum(out / divisor, -1.0)
    return out


def _strided(doc, view_index: int, offset: int, count: int, width: int, dtype) -> np.ndarray:
    view = doc.gltf.bufferViews[view_index]
    item = np.dtype(dtype).itemsize * width
    stride = view.byteStride or item
    start = (view.byteOffset or 0) + offset
    end = start + stride * (count - 1) + item if count else start
    if end > (view.byteOffset or 0) + view.byteLength or end > len(doc.blob):
        raise GltfError(f"{doc.path}: an accessor reads past the end of buffer view {view_index}")
    raw = np.frombuffer(bytes(doc.blob[start:end]), dtype=np.uint8)
    if stride == item:
        return raw.view(dtype).reshape(count, width).astype(np.float64)
    rows = np.lib.stride_tricks.as_strided(raw, (count, item), (stride, 1))
    return np.ascontiguousarray(rows).view(dtype).reshape(count, width).astype(np.float64)


def indices(doc: Document, primitive) -> np.ndarray:
    """A triangle primitive's triangles as (n, 3) vertex numbers (mode 4, 5 or 6; none for
    points and lines)."""
    count = doc.gltf.accessors[primitive.attributes.POSITION].count
    if primitive.indices is None:
        flat = np.arange(count, dtype=np.int64)
    else:
        flat = read_accessor(doc, primitive.indices)[:, 0].astype(np.int64)
    mode = 4 if primitive.mode is None else primitive.mode
    if mode == 4:
        return flat[: len(flat) // 3 * 3].reshape(-1, 3)
    if mode == 5:  # strip: every other triangle flipped
        tri = np.stack([flat[:-2], flat[1:-1], flat[2:]], axis=1)
        tri[1::2] = tri[1::2][:, [1, 0, 2]]
        return tri
    if mode == 6:  # fan
        return np.stack([np.full(len(flat) - 2, flat[0]), flat[1:-1], flat[2:]], axis=1)
    return np.zeros((0, 3), dtype=np.int64)


def append_accessor(doc: Document, values: np.ndarray, type_name: str) -> int:
    """Append float32 `values` (count, width) as a new buffer view and accessor at the end of
    buffer 0; returns the accessor's index."""
    import pygltflib

    data = np.ascontiguousarray(values, dtype=np.float32)
    pad = (-len(doc.blob)) % 4  # accessor offsets are multiples of the component size
    doc.blob.extend(b"\0" * pad)
    offset = len(doc.blob)
    doc.blob.extend(data.tobytes())
    if not doc.gltf.buffers:
        doc.gltf.buffers.append(pygltflib.Buffer(byteLength=0))
    doc.gltf.buffers[0].byteLength = len(doc.blob)
    doc.gltf.bufferViews.append(
        pygltflib.BufferView(buffer=0, byteOffset=offset, byteLength=data.nbytes,
                             target=ARRAY_BUFFER)
    )  # fmt: skip
    doc.gltf.accessors.append(
        pygltflib.Accessor(
            bufferView=len(doc.gltf.bufferViews) - 1,
            componentType=FLOAT,
            count=len(data),
            type=type_name,
            min=[float(v) for v in data.min(axis=0)] if len(data) else None,
            max=[float(v) for v in data.max(axis=0)] if len(data) else None,
        )
    )
    return len(doc.gltf.accessors) - 1


def save(doc: Document, out: Path) -> None:
    """Write the document to `out` (GLB for .glb, else .gltf with one `<out stem>.bin` beside
    it), through a temporary file in the same folder renamed into place: a failed write never
    leaves half a file."""
    import os

    gltf = doc.gltf
    binary = out.suffix.lower() == ".glb"
    if (
        not binary
        and doc.binary is False
        and _external_uris(gltf)
        and (out.resolve().parent != doc.path.resolve().parent)
    ):
        raise GltfError(
            f"{doc.path} refers to files beside it ({', '.join(_external_uris(gltf))}); "
            f"write the painted .gltf into the same folder, or write a .glb"
        )
    if gltf.buffers:
        gltf.buffers[0].byteLength = len(doc.blob)
    out.parent.mkdir(parents=True, exist_ok=True)
    if binary:
        if gltf.buffers:
            gltf.buffers[0].uri = None
        gltf.set_binary_blob(bytes(doc.blob))
        payload = {out: b"".join(gltf.save_to_bytes())}
    else:
        payload = {}
        if gltf.buffers:
            bin_name = out.stem + ".bin"
            gltf.buffers[0].uri = bin_name
            payload[out.parent / bin_name] = bytes(doc.blob)
        gltf._glb_data = None
        payload[out] = gltf.gltf_to_json().encode("utf-8")
    from swaygen.project.fileio import write_temp

    staged = []  # every file staged before any replaces its destination: all or nothing
    try:
        for path, data in payload.items():
            staged.append((write_temp(path, data), path))
        for tmp, path in staged:
            os.replace(tmp, path)
    finally:
        for tmp, _path in staged:
            tmp.unlink(missing_ok=True)


def _external_uris(gltf) -> list[str]:
    uris = [b.uri for b in gltf.buffers[1:] if b.uri] + [
        i.uri for i in gltf.images or [] if i.uri and not i.uri.startswith("data:")
    ]
    return uris


def world_matrices(gltf) -> dict[int, np.ndarray]:
    """Each node's world matrix (4 x 4) in the default scene (else every scene), first path
    found; nodes no scene reaches are left out."""
    world: dict[int, np.ndarray] = {}

    def local(node) -> np.ndarray:
        if node.matrix:
            return np.array(node.matrix, dtype=float).reshape(4, 4).T
        m = np.eye(4)
        if node.scale:
            m = np.diag([*node.scale, 1.0]) @ m
        if node.rotation:
            x, y, z, w = node.rotation
            r = np.array([
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ])  # fmt: skip
            rot = np.eye(4)
            rot[:3, :3] = r
            m = rot @ m
        if node.translation:
            t = np.eye(4)
            t[:3, 3] = node.translation
            m = t @ m
        return m

    def visit(index: int, parent: np.ndarray, seen: set[int]) -> None:
        if index in seen or index >= len(gltf.nodes):  # a cycle: not valid glTF
            return
        seen.add(index)
        node = gltf.nodes[index]
        m = parent @ local(node)
        world.setdefault(index, m)
        for child in node.children or []:
            visit(child, m, seen)

    scenes = gltf.scenes or []
    if gltf.scene is not None and gltf.scene < len(scenes):
        scenes = [scenes[gltf.scene]]
    for scene in scenes:
        for root in scene.nodes or []:
            visit(root, np.eye(4), set())
    return world
