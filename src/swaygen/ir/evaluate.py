"""Evaluate a specialised displacement DAG with NumPy: the reference every target is compared to.

Values are arrays shaped (vertices, components) in float64; uniforms are given by name
(arrays as (count, 4)).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from swaygen.ir.builtins import BUILTINS
from swaygen.ir.nodes import COMPARE, Node, walk
from swaygen.ir.sampling import sample


def evaluate(
    root: Node,
    uniforms: dict[str, np.ndarray | float],
    vertex: dict[str, np.ndarray],
    per_row: bool = False,
) -> np.ndarray:
    """Displacement per vertex, shape (n, 3). A texture parameter's uniform is a
    `sampling.TextureData`. `vertex` holds world, position, normal, color, uv,
    and world_normal, object_origin, uv1 and model (shape (n, 16), column-major) where the
    displacement reads them.

    `per_row`: every input given as an (n, size) array is a value per row (a row per frame and
    vertex, say), an array input included: all its slots hold that row's value (one player,
    one shot)."""
    n = len(vertex["world"])
    return _eval(root, uniforms, vertex, n, {}, per_row, None)[0]


# (node, its value, its arguments' values, their error bounds) -> the node's error bound; for a
# sum node the "arguments" are the loop body's value at each index.
ErrorRule = Callable[[Node, np.ndarray, list[np.ndarray], list[np.ndarray]], np.ndarray]


def evaluate_with_error(
    root: Node,
    uniforms: dict[str, np.ndarray | float],
    vertex: dict[str, np.ndarray],
    rule: ErrorRule,
) -> tuple[np.ndarray, np.ndarray]:
    """The displacement (as `evaluate`) and, node by node in the same walk, an error bound
    propagated by `rule` (swaygen.verify.accuracy: how far float32 code may be off)."""
    n = len(vertex["world"])
    return _eval(root, uniforms, vertex, n, {}, False, rule)


def _eval(root: Node, uniforms, vertex, n: int, env: dict[int, int], per_row: bool, rule):
    if root.op == "sum":
        return _sum(root, uniforms, vertex, n, env, per_row, rule)
    vals: dict[int, np.ndarray] = {}
    errs: dict[int, np.ndarray] = {}
    # each sum is a leaf here: its body needs the loop index, bound in _sum
    for node in walk(root, expand=lambda n: n.op != "sum"):
        if node.op == "sum":
            vals[id(node)], errs[id(node)] = _sum(node, uniforms, vertex, n, env, per_row, rule)
            continue
        vals[id(node)] = _node(node, vals, uniforms, vertex, n, env, per_row)
        if rule is not None:
            args = [id(a) for a in node.args]
            errs[id(node)] = rule(
                node, vals[id(node)], [vals[a] for a in args], [errs[a] for a in args]
            )
    return vals[id(root)], errs.get(id(root))


def _sum(node: Node, uniforms, vertex, n: int, env, per_row: bool, rule):
    _axis, loop_id, count = node.value
    total = np.zeros((n, node.type.size))
    terms, errs = [], []
    for k in range(count):
        term, err = _eval(node.args[0], uniforms, vertex, n, {**env, loop_id: k}, per_row, rule)
        total = total + term
        terms.append(term)
        errs.append(err)
    return total, (rule(node, total, terms, errs) if rule is not None else None)


def _node(node: Node, vals, uniforms, vertex, n: int, env, per_row: bool) -> np.ndarray:
    def arg(i: int) -> np.ndarray:
        return vals[id(node.args[i])]

    op = node.op
    size = node.type.size
    if op == "const":
        if node.type.name == "int":
            return np.full((n, 1), int(node.value))
        v = np.broadcast_to(np.asarray(node.value, dtype=np.float64), (size,))
        return np.tile(v, (n, 1))
    if op == "uniform":
        u = np.asarray(uniforms[node.value], dtype=np.float64)
        return np.tile(u.reshape(1, -1)[:, :size], (n, 1)) if u.ndim < 2 else u
    if op == "vertex":
        return np.asarray(vertex[node.value], dtype=np.float64).reshape(n, -1)
    if op == "loopvar":
        return np.full((n, 1), env[node.value])
    if op == "index":
        arr = np.asarray(uniforms[node.args[0].value], dtype=np.float64)
        if per_row and arr.ndim == 2:
            return arr  # every slot holds the row's value
        k = int(arg(1)[0, 0])
        return np.tile(arr[k].reshape(1, -1), (n, 1))
    if op == "binop":
        a, b = arg(0), arg(1)
        return {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}[node.value](a, b)
    if op == "compare":
        return COMPARE[node.value](arg(0), arg(1)).astype(np.float64)  # 1.0 where true
    if op == "select":
        return np.where(arg(0) > 0.5, arg(1), arg(2))
    if op == "neg":
        return -arg(0)
    if op == "swizzle":
        src = arg(0)
        return src[:, ["xyzw".index(c) for c in node.value]]
    if op == "vec":
        return np.concatenate([arg(i) for i in range(len(node.args))], axis=1)
    if op == "splat":
        return np.repeat(arg(0), size, axis=1)
    if op == "matvec":  # (n, column, row) times (n, column)
        return np.einsum("ncr,nc->nr", arg(0).reshape(n, 4, 4), arg(1))
    if op == "sample":  # level 0 (a texture of one level gives it at any level)
        return sample(uniforms[node.value], arg(0))
    if op == "call":
        with np.errstate(all="ignore"):
            out = BUILTINS[node.value].np_fn(*[arg(i) for i in range(len(node.args))])
        return np.broadcast_to(out, (n, size)).copy() if out.shape[-1] != size else out
    raise AssertionError(f"cannot evaluate {op}")
