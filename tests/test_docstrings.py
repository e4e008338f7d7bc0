"""Public functions document what they take (numpy style), so the docs stay honest."""

import importlib
import inspect
import pkgutil

import fowt_tune

SKIP_MODULES = ("fowt_tune.cli.main", "fowt_tune.__main__")


def public_functions():
    for info in pkgutil.walk_packages(fowt_tune.__path__, "fowt_tune."):
        if info.name.startswith(SKIP_MODULES):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or not inspect.isfunction(obj):
                continue
            if obj.__module__ != module.__name__:
                continue
            yield f"{module.__name__}.{name}", obj


def test_every_public_function_has_a_docstring_naming_its_parameters():
    problems = []
    for qualname, func in public_functions():
        doc = inspect.getdoc(func) or ""
        if not doc:
            problems.append(f"{qualname}: no docstring")
            continue
        params = [p for p in inspect.signature(func).parameters
                  if p not in ("self", "cls") and not p.startswith("_")]
        if len(params) > 1 and "Parameters" not in doc:
            problems.append(f"{qualname}: no Parameters section")
            continue
        if "Parameters" in doc:
            missing = [p for p in params if p not in doc]
            if missing:
                problems.append(f"{qualname}: parameters not documented: {missing}")
    assert not problems, "\n".join(problems)
