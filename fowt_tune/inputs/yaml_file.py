"""The one reader of users' YAML files (cases, studies, schedule lists, ROSCO tuning files)."""

from __future__ import annotations

from .errors import InputError, read_user_text


def _yaml_loader():
    """A safe YAML loader that reads 1e8 and 3.1e-2 as floats (YAML 1.2), as engineers write
    them; PyYAML's YAML 1.1 rules would make them strings."""
    import re

    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
        list("-+0123456789."))
    return Loader


def read_yaml(path, what: str):
    """Parse a user's YAML file (numbers like 1e8 read as floats).

    Parameters
    ----------
    path : Path
    what : str
        What the file is, for messages.

    Returns
    -------
    object
        The parsed document (None for an empty file).

    Raises
    ------
    InputError
        For an unreadable file or a YAML syntax error (with its line and column).
    """
    import yaml

    text = read_user_text(path, what)
    try:
        return yaml.load(text, Loader=_yaml_loader())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"invalid YAML: {problem}", path=path,
                         line=mark.line + 1 if mark else None,
                         column=mark.column + 1 if mark else None) from None
