"""The hand-written stub __init__.pyi names exactly what the module exports, with the
same methods and properties per class (so editors and mypy see the real signatures)."""

import ast
import inspect
import pathlib

import ladybug_coverage as lc

STUB = pathlib.Path(lc.__file__).with_name("__init__.pyi")
ALIASES = {"Density", "Rule"}  # type aliases of the stub only


def stub_tree():
    return ast.parse(STUB.read_text())


def test_stub_and_py_typed_ship_with_the_package():
    assert STUB.exists()
    assert STUB.with_name("py.typed").exists()


def test_top_level_names_match():
    names = set()
    for node in stub_tree().body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if not t.id.startswith("_"))
    assert names - ALIASES == set(lc.__all__)


def test_class_members_match():
    for node in stub_tree().body:
        if not isinstance(node, ast.ClassDef) or node.name == "LadybugError":
            continue
        cls = getattr(lc, node.name)
        stubbed = {f.name for f in node.body if isinstance(f, ast.FunctionDef)} - {"__init__"}
        real = {
            n
            for n, _ in inspect.getmembers(cls)
            if not n.startswith("_") or n in ("__call__", "__len__")
        }
        assert stubbed == real, node.name
