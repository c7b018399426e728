"""ROS 2 parameter files resolved without ROS: which values a node would be started with.

A mission's parameter files (``--params-file``) and the launcher's generated per-robot file are
read here the way ``rcl`` applies them to a node: the files in order, and in each file every
entry whose key matches the node's fully qualified name, later values overriding earlier ones.
Keys are node names with the wildcards of ``rcl_yaml_param_parser``: ``/**`` (any namespace
and node), ``*`` (one name token), e.g. ``/**/odour_driver`` or ``/k1/tracer``; a key without
a leading slash is a node in the root namespace. The headless runner uses these values, so a
headless robot is configured exactly as its nodes in the graph are.
"""

from __future__ import annotations

import pathlib
import re
from typing import Any, Dict, Iterable, Mapping, Union

import yaml
from plume_common import yaml_io

Document = Mapping[str, Any]
Source = Union[str, pathlib.Path, Document]


def read_document(source: Source) -> Dict[str, Any]:
    """Return a parameter document: a file path is read, a mapping is returned as is.

    Raises
    ------
    ValueError
        If the file cannot be read or is not ``{node: {ros__parameters: {...}}}``.
    """
    if isinstance(source, Mapping):
        document = dict(source)
        where = 'parameter document'
    else:
        where = str(source)
        try:
            document = yaml_io.safe_load(pathlib.Path(source).read_text()) or {}
        except (OSError, yaml.YAMLError) as error:
            raise ValueError(f'{where}: cannot read parameter file ({error})') from None
    if not isinstance(document, Mapping):
        raise ValueError(f'{where}: expected a mapping of node names')
    for key, section in document.items():
        if not isinstance(section, Mapping) or not isinstance(
                section.get('ros__parameters', {}) or {}, Mapping):
            raise ValueError(f'{where}: {key}.ros__parameters must be a mapping')
    return dict(document)


def _key_pattern(key: str) -> re.Pattern:
    """Regular expression of a parameter-file node key (rcl wildcards ``/**`` and ``*``)."""
    key = key if key.startswith('/') else '/' + key
    out = ''
    i = 0
    while i < len(key):
        if key.startswith('/**', i):
            out += '(/[^/]+)*'
            i += 3
        elif key[i] == '*':
            out += '[^/]*'
            i += 1
        else:
            out += re.escape(key[i])
            i += 1
    return re.compile(out)


def key_matches(key: str, namespace: str, node: str) -> bool:
    """Return True if parameter-file key ``key`` applies to node ``node`` in ``namespace``."""
    namespace = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return bool(_key_pattern(key).fullmatch(f'{namespace}/{node}'))


def node_parameters(sources: Iterable[Source], namespace: str, node: str) -> Dict[str, Any]:
    """Return the parameter values the files give node ``node`` in ``namespace``.

    Parameters
    ----------
    sources : iterable of path or mapping
        Parameter files (or already-read documents), in ``--params-file`` order.
    namespace : str
        The robot's namespace, e.g. ``/k1`` (the launcher pushes ``/<robot>``).
    node : str
        The node's name, e.g. ``tracer`` or ``odour_driver``.

    Returns
    -------
    dict
        Parameter name -> value; only what the files set (no declared defaults).
    """
    values: Dict[str, Any] = {}
    for source in sources:
        for key, section in read_document(source).items():
            if key_matches(str(key), namespace, node):
                values.update(section.get('ros__parameters', {}) or {})
    return values
