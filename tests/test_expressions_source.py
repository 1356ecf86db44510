"""Every module of the vffnull.expressions package is free of dynamic code.

``test_expressions.test_source_has_no_dynamic_code`` reads ``inspect.getsource`` of the package,
which is its ``__init__.py`` only; this test reads each of its modules.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil

import pytest

import vffnull.expressions as expressions_package

MODULES = sorted(
    f"{expressions_package.__name__}.{info.name}"
    for info in pkgutil.iter_modules(expressions_package.__path__)
)


def test_the_package_has_its_modules() -> None:
    # guards the parametrized test below against an empty list
    assert {"parser", "nodes", "jets", "expression"} <= {m.rsplit(".", 1)[1] for m in MODULES}


@pytest.mark.parametrize("name", [expressions_package.__name__, *MODULES])
def test_module_has_no_dynamic_code(name: str) -> None:
    tree = ast.parse(inspect.getsource(importlib.import_module(name)))
    names = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}
    attrs = {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
    assert not ({"eval", "exec", "compile", "__import__"} & (names | attrs))
