"""The signature of a function of the compiled module: pybind11 writes it as the first line of the
function's docstring ("render(scene: lumen_cpp._core.Scene, *, width: ... = None, ...) -> object"),
and inspect.signature cannot read it."""
from __future__ import annotations

import ast
from typing import Any


def pybind_signature(function: Any) -> ast.FunctionDef:
    first_line = function.__doc__.splitlines()[0]
    (node,) = ast.parse(f"def {first_line}: pass").body
    assert isinstance(node, ast.FunctionDef) and node.name == function.__name__, first_line
    return node


def parameter_names(function: ast.FunctionDef) -> list[str]:
    a = function.args
    return [p.arg for p in [*a.posonlyargs, *a.args, *([a.vararg] if a.vararg else []), *a.kwonlyargs,
                            *([a.kwarg] if a.kwarg else [])]]
