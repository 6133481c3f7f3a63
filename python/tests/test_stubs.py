"""The type stubs (python/anpc/*.pyi) name what the module has, no more and no less."""

import ast
import pathlib

import anpc
from anpc import _anpc

PACKAGE = pathlib.Path(anpc.__file__).parent


def stub_names(path):
    """{name: set of member names (None for a function or a constant)} of a .pyi file, without
    its protocols."""
    names = {}
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ClassDef) and any(getattr(b, "id", "") == "Protocol"
                                                  for b in node.bases):
            continue  # a type of the stubs only: what the module accepts
        if isinstance(node, ast.ClassDef):
            names[node.name] = {n.name if isinstance(n, ast.FunctionDef) else n.target.id
                                for n in node.body if isinstance(n, (ast.FunctionDef, ast.AnnAssign))}
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
        elif isinstance(node, ast.AnnAssign) and node.target.id != "ArrayLike":
            names[node.target.id] = None
    return names


def public(cls):
    own = set()
    for klass in cls.__mro__[:-1]:
        if klass.__module__.startswith("pybind11") or klass.__name__ == "pybind11_object":
            continue
        own |= {n for n in vars(klass)
                if not n.startswith("__") or n in ("__init__", "__int__", "__getattr__")}
    return own


def test_the_compiled_module_stub_matches_the_module():
    stubs = stub_names(PACKAGE / "_anpc.pyi")
    module = {n for n in dir(_anpc) if not n.startswith("_") or n == "__version__"}
    assert set(stubs) == module
    for name, members in stubs.items():
        obj = getattr(_anpc, name)
        if members is None or not isinstance(obj, type):
            continue
        if issubclass(obj, ValueError):
            continue
        actual = public(obj)
        if name == "Status":  # pybind11's enum machinery
            actual = {n for n in actual if n in members or n[:1].isupper()}
        assert members - {"__init__", "__int__", "name"} <= actual, name
        assert actual - {"__init__", "__int__", "name", "value"} <= members, name
