"""Public functions document what they take (numpy style), so the docs stay honest.

The docstring's numpydoc sections are parsed (as python-control's docstring test does): the
entries of the ``Parameters`` section must be exactly the signature's parameters, in a
section of their own, not merely words somewhere in the text.
"""

import importlib
import inspect
import pkgutil
import re

import fowt_tune

#: The command line (documented by --help) and ``python -m``.
SKIP_MODULES = ("fowt_tune.cli.", "fowt_tune.__main__")

_HEADER = re.compile(r"^(\S.*)\n-{3,}\s*$", re.M)


def sections(doc: str) -> dict:
    """numpydoc sections of a docstring: title -> body text."""
    heads = list(_HEADER.finditer(doc))
    out = {}
    for i, m in enumerate(heads):
        end = heads[i + 1].start() if i + 1 < len(heads) else len(doc)
        out[m.group(1).strip()] = doc[m.end():end]
    return out


def parameter_entries(body: str) -> list:
    """Names of the entries of a Parameters section (``a, b : type`` gives a and b)."""
    names = []
    for line in body.splitlines():
        if not line.strip() or line[0].isspace():
            continue  # descriptions are indented
        head = line.split(" : ")[0] if " : " in line else line.rstrip(":")
        names += [n.strip().lstrip("*") for n in head.split(",") if n.strip()]
    return names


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


def test_the_parser_reads_sections_and_entries():
    doc = inspect.cleandoc('''Summary.

        Parameters
        ----------
        a, b : float
            Two numbers. [m]
        c
            Untyped.
        **kwargs : dict

        Returns
        -------
        float
        ''')
    parsed = sections(doc)
    assert list(parsed) == ["Parameters", "Returns"]
    assert parameter_entries(parsed["Parameters"]) == ["a", "b", "c", "kwargs"]
    assert parameter_entries(parsed["Returns"]) == ["float"]


def test_every_public_function_has_a_docstring_naming_its_parameters():
    problems = []
    for qualname, func in public_functions():
        doc = inspect.getdoc(func) or ""
        if not doc:
            problems.append(f"{qualname}: no docstring")
            continue
        params = [p for p in inspect.signature(func).parameters
                  if p not in ("self", "cls") and not p.startswith("_")]
        parsed = sections(doc)
        if len(params) > 1 and "Parameters" not in parsed:
            problems.append(f"{qualname}: no Parameters section")
            continue
        if "Parameters" in parsed:
            documented = parameter_entries(parsed["Parameters"])
            missing = [p for p in params if p not in documented]
            stale = [p for p in documented if p not in params]
            if missing:
                problems.append(f"{qualname}: parameters not documented: {missing}")
            if stale:
                problems.append(f"{qualname}: documented but not in the signature: {stale}")
    assert not problems, "\n".join(problems)
