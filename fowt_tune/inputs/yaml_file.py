"""The one reader of users' YAML files (cases, studies, schedule lists, ROSCO tuning files)."""

from __future__ import annotations

from .errors import InputError, read_user_text


class DuplicateKey(Exception):
    """A key given twice in one YAML mapping (first and second 1-based line)."""

    def __init__(self, key, first, second):
        self.key, self.first, self.second = key, first, second
        super().__init__(key)


def _yaml_loader():
    """A safe YAML loader that reads 1e8 and 3.1e-2 as floats (YAML 1.2), as engineers write
    them; PyYAML's YAML 1.1 rules would make them strings."""
    import re

    import yaml

    # libyaml's parser when PyYAML was built with it (ten times faster than the pure-Python
    # one on a case file); constructors, resolvers and marks are the same
    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
        def construct_mapping(self, node, deep=False):
            # a repeated key would silently replace the first (a second platform: section,
            # a repeated hub_height): refuse it with both line numbers
            seen = {}
            for key_node, _ in node.value:
                if isinstance(key_node, yaml.ScalarNode):
                    key = self.construct_scalar(key_node)
                    line = key_node.start_mark.line + 1
                    if key in seen:
                        raise DuplicateKey(key, seen[key], line)
                    seen[key] = line
            return super().construct_mapping(node, deep=deep)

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
    import os

    import yaml

    from .limits import MAX_YAML_BYTES, MAX_YAML_NODES, check_count

    try:
        size = os.stat(path).st_size
    except (OSError, ValueError):
        size = 0  # read_user_text says why it cannot be read
    check_count(size, MAX_YAML_BYTES, f"bytes to read the {what}", path=path)
    text = read_user_text(path, what, limit=MAX_YAML_BYTES)
    loader = _yaml_loader()(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        expanded = _expanded_size(node, MAX_YAML_NODES)
        if expanded > MAX_YAML_NODES:
            raise InputError(f"the {what}'s aliases (*name) expand to more than "
                             f"{MAX_YAML_NODES} values (docs/limits.md); write the values "
                             "out or use fewer nested aliases", path=path)
        return loader.construct_document(node)
    except DuplicateKey as exc:
        raise InputError(f"key '{exc.key}' is given twice (lines {exc.first} and "
                         f"{exc.second}); remove one", path=path, line=exc.second) from None
    except _RecursiveAlias as exc:
        raise InputError("invalid YAML: an alias refers to a node that contains it (a value "
                         "that contains itself)", path=path, line=exc.line) from None
    except RecursionError:
        raise InputError("invalid YAML: nested too deeply", path=path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        line = column = None
        if mark is not None:
            line, column = mark.line + 1, mark.column + 1
        elif isinstance(getattr(exc, "position", None), int):  # a character YAML refuses
            before = text[:exc.position]
            line, column = before.count("\n") + 1, exc.position - before.rfind("\n")
            problem = (f"character {exc.character!r} is not allowed in YAML"
                       if hasattr(exc, "character") else problem)
        raise InputError(f"invalid YAML: {problem}", path=path, line=line,
                         column=column) from None
    finally:
        loader.dispose()


class _RecursiveAlias(Exception):
    """An alias inside the node it names (1-based line of that node)."""

    def __init__(self, line):
        self.line = line
        super().__init__(line)


def _expanded_size(root, limit: int) -> int:
    """How many nodes the document has once every alias is expanded (a YAML alias bomb
    nests aliases so that a few kB expand to 10^9 values), counted without expanding:
    the composed graph shares an aliased node, so each node's size is computed once.
    Stops counting beyond ``limit``.

    Raises
    ------
    _RecursiveAlias
        For an alias inside the node it names.
    """
    import yaml

    sizes = {}
    on_path = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            on_path.discard(key)
            if isinstance(node, yaml.SequenceNode):
                children = node.value
            elif isinstance(node, yaml.MappingNode):
                children = [n for pair in node.value for n in pair]
            else:
                children = ()
            sizes[key] = min(limit + 1, 1 + sum(sizes[id(c)] for c in children))
            continue
        if key in sizes:
            continue
        if key in on_path:
            raise _RecursiveAlias(node.start_mark.line + 1)
        on_path.add(key)
        stack.append((node, True))
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        else:
            children = ()
        for child in children:
            if id(child) in on_path:
                raise _RecursiveAlias(child.start_mark.line + 1)
            if id(child) not in sizes:
                stack.append((child, False))
    return sizes[id(root)]
