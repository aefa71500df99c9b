"""Docstrings: every public name of lumen_cpp (its __all__), of the compiled module _core and of
the subcommand modules has a docstring of its own that names each of its parameters, as
"name: ..." or in a list "a, b, name: ..."."""
from __future__ import annotations

import importlib
import inspect
import re
from typing import Any

import pytest

import lumen_cpp
from lumen_cpp import _core
from pybind_signature import parameter_names, pybind_signature

# lumen_cpp.bench and lumen_cpp.peer, the benchmark's, are documented by the benchmarking work.
SUBCOMMAND_MODULES = ["lumen_cpp.__main__", "lumen_cpp.chart", "lumen_cpp.plot_brdf", "lumen_cpp.docs_images"]


def parameters(obj: Any) -> list[str]:
    """The parameters a caller passes: a function's, a class's constructor's (without self/cls)."""
    if isinstance(obj, type):
        name = "__new__" if "__new__" in vars(obj) else "__init__"
        constructor = vars(obj).get(name)
        if not inspect.isfunction(getattr(constructor, "__func__", constructor)):
            return []  # none of its own, or pybind11's placeholder: a Scene is made by the loader
        return list(inspect.signature(getattr(obj, name)).parameters)[1:]
    if inspect.isbuiltin(obj):
        return parameter_names(pybind_signature(obj))
    return list(inspect.signature(obj).parameters)


def names_parameter(doc: str, name: str) -> bool:
    return re.search(rf"(?<![\w.]){re.escape(name)}(?:, \w+)*:", doc) is not None


def assert_documented(qualified: str, obj: Any) -> None:
    doc = obj.__doc__  # not inspect.getdoc: a class must not pass on its base's docstring
    assert doc and doc.strip(), f"{qualified} has no docstring"
    missing = [p for p in parameters(obj) if not names_parameter(doc, p)]
    assert not missing, f"{qualified}'s docstring does not name its parameters {missing}"


def public_api() -> list[tuple[str, Any]]:
    return [(f"lumen_cpp.{n}", getattr(lumen_cpp, n)) for n in lumen_cpp.__all__ if n != "__version__"]


def core_api() -> list[tuple[str, Any]]:
    return [(f"_core.{n}", getattr(_core, n)) for n in dir(_core)
            if not n.startswith("_") and callable(getattr(_core, n))]


def subcommand_api() -> list[tuple[str, Any]]:
    found = []
    for module_name in SUBCOMMAND_MODULES:
        module = importlib.import_module(module_name)
        found.append((module_name, module))
        found += [(f"{module_name}.{n}", obj) for n, obj in vars(module).items()
                  if not n.startswith("_") and (inspect.isfunction(obj) or inspect.isclass(obj))
                  and obj.__module__ == module_name]
    return found


@pytest.mark.parametrize("qualified, obj", public_api(), ids=[q for q, _ in public_api()])
def test_every_public_name_documents_its_parameters(qualified, obj):
    assert_documented(qualified, obj)


@pytest.mark.parametrize("qualified, obj", core_api(), ids=[q for q, _ in core_api()])
def test_every_binding_documents_its_parameters(qualified, obj):
    assert_documented(qualified, obj)


def test_every_scene_property_has_a_docstring():
    for name, prop in vars(_core.Scene).items():
        if isinstance(prop, property):
            assert prop.__doc__ and prop.__doc__.strip(), f"Scene.{name}"


@pytest.mark.parametrize("qualified, obj", subcommand_api(), ids=[q for q, _ in subcommand_api()])
def test_every_public_function_of_the_subcommands_documents_its_parameters(qualified, obj):
    if inspect.ismodule(obj):
        assert obj.__doc__ and obj.__doc__.strip(), f"{qualified} has no module docstring"
    else:
        assert_documented(qualified, obj)


def test_the_check_finds_an_undocumented_parameter():
    def f(scene, width):
        """scene: the scene; the width is in pixels."""

    with pytest.raises(AssertionError, match="width"):
        assert_documented("f", f)
