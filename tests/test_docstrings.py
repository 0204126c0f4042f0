"""Every public function and class of `reut` carries a numpydoc docstring (checked by numpydoc)."""

from __future__ import annotations

import dataclasses
import inspect

import pytest
from numpydoc.validate import validate

import reut

PUBLIC = sorted(n for n in dir(reut) if not n.startswith("_"))
FUNCTIONS = [n for n in PUBLIC if inspect.isfunction(getattr(reut, n))]
CLASSES = [n for n in PUBLIC if inspect.isclass(getattr(reut, n))]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_function_docstring(name):
    obj = getattr(reut, name)
    result = validate(f"{obj.__module__}.{obj.__qualname__}")
    codes = {code for code, _ in result["errors"]}
    wanted = {"GL08", "PR01", "PR02", "SS01"}
    if inspect.signature(obj).return_annotation not in (None, "None"):
        wanted.add("RT01")
    bad = [(c, m) for c, m in result["errors"] if c in wanted]
    assert not bad, (name, bad, codes)


@pytest.mark.parametrize("name", CLASSES)
def test_class_docstring_documents_every_field(name):
    cls = getattr(reut, name)
    assert inspect.getdoc(cls), name
    if dataclasses.is_dataclass(cls):
        text = " ".join(inspect.getdoc(k) or "" for k in cls.__mro__)
        missing = [
            f.name for f in dataclasses.fields(cls)
            if f.repr and f.name not in text
        ]  # fmt: skip
        assert not missing, (name, missing)
