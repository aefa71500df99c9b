"""Typing: python/lumen_cpp/_core.pyi describes exactly what the compiled module exposes (names,
the members of its classes, each function's parameters and defaults), checked by parsing the
stub with ast against the module at run time; then mypy's stubtest on the module and mypy
--strict on the package (pyproject.toml's [tool.mypy]), skipped when mypy is not installed."""
from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from lumen_cpp import _core
from package_env import REPO, subprocess_env
from pybind_signature import pybind_signature

STUB = REPO / "python" / "lumen_cpp" / "_core.pyi"
ALLOWLIST = Path(__file__).with_name("stubtest_allowlist.txt")


def public(names):
    return {n for n in names if not n.startswith("_")}


def defined_names(body: list[ast.stmt]) -> dict[str, list[ast.stmt]]:
    """Name → its definitions (several for an @overload) among the statements of a module or class."""
    found: dict[str, list[ast.stmt]] = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            found.setdefault(node.name, []).append(node)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            found.setdefault(node.target.id, []).append(node)
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    found.setdefault(target.id, []).append(node)
    return found


STUB_NAMES = defined_names(ast.parse(STUB.read_text(encoding="utf-8")).body)


def test_every_public_name_of_the_module_is_in_the_stub_and_back():
    runtime = public(dir(_core))
    stub = public(STUB_NAMES)
    assert runtime - stub == set(), "in _core but missing from _core.pyi"
    assert stub - runtime == set(), "in _core.pyi but not in _core"


@pytest.mark.parametrize("name", sorted(n for n in public(STUB_NAMES) if isinstance(STUB_NAMES[n][0], ast.ClassDef)))
def test_every_class_has_its_members_in_the_stub_and_back(name):
    cls = getattr(_core, name)
    assert isinstance(cls, type)
    (node,) = STUB_NAMES[name]
    runtime = public(vars(cls))
    stub = public(defined_names(node.body))
    assert runtime - stub == set(), f"{name}: members missing from _core.pyi"
    assert stub - runtime == set(), f"{name}: members of _core.pyi that _core lacks"
    bases = [ast.unparse(b) for b in node.bases]
    assert [b.__name__ for b in cls.__bases__ if b.__module__ == "builtins"] == bases, f"{name}'s bases"


def signature_of(function: ast.FunctionDef) -> list[tuple[str, str, object]]:
    """(name, kind, default) per parameter; kind is "positional" or "keyword"; default is the
    literal value, or the string "<none>" for a parameter without one."""
    args = function.args
    positional = args.posonlyargs + args.args
    defaults = [None] * (len(positional) - len(args.defaults)) + list(args.defaults)
    out = [(a.arg, "positional", "<none>" if d is None else ast.literal_eval(d)) for a, d in zip(positional, defaults)]
    out += [(a.arg, "keyword", "<none>" if d is None else ast.literal_eval(d))
            for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    return out


@pytest.mark.parametrize("name", sorted(n for n in public(STUB_NAMES) if isinstance(STUB_NAMES[n][0], ast.FunctionDef)))
def test_every_function_has_the_parameters_and_defaults_of_the_stub(name):
    expected = signature_of(pybind_signature(getattr(_core, name)))
    for definition in STUB_NAMES[name]:  # each overload takes every parameter; the defaults may narrow
        got = signature_of(definition)
        assert [(n, k) for n, k, _ in got] == [(n, k) for n, k, _ in expected], f"{name}: parameters"
        for (param, _, default), (_, _, runtime_default) in zip(got, expected):
            assert default in (runtime_default, "<none>"), f"{name}({param}=): default {default!r}, _core has {runtime_default!r}"
    assert signature_of(STUB_NAMES[name][-1]) == expected, f"{name}: the last (widest) definition's defaults"


def test_the_module_constant_has_its_stub_type():
    (node,) = STUB_NAMES["MAX_EXPOSURE_STOPS"]
    assert isinstance(node, ast.AnnAssign) and ast.unparse(node.annotation) == "float"
    assert isinstance(_core.MAX_EXPOSURE_STOPS, float)


def run_mypy_tool(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """python -m ARGS in `folder`, which takes mypy's cache."""
    if importlib.util.find_spec("mypy") is None:
        pytest.skip("mypy is not installed (pip install mypy; scripts/setup.sh --test does)")
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, timeout=300,
                          env={**subprocess_env(), "MYPY_CACHE_DIR": str(folder)}, cwd=folder)


def test_stubtest_finds_the_stub_consistent_with_the_compiled_module(tmp_path):
    r = run_mypy_tool(tmp_path, "mypy.stubtest", "lumen_cpp._core", "--allowlist", str(ALLOWLIST))
    assert r.returncode == 0, r.stdout + r.stderr


def test_mypy_strict_passes_on_the_package(tmp_path):
    r = run_mypy_tool(tmp_path, "mypy", "--config-file", str(REPO / "pyproject.toml"), str(REPO / "python" / "lumen_cpp"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Success" in r.stdout
