"""YAML documents read with libyaml's parser when PyYAML has it: ``yaml.safe_load``'s values.

:func:`safe_load` parses with PyYAML's C parser (``yaml.CSafeLoader``: the same safe
constructor and resolver as ``yaml.SafeLoader``, several times faster) where the installed
PyYAML was built with libyaml, and with the pure-Python ``yaml.SafeLoader`` otherwise. A
document the C parser does not accept is parsed again by ``yaml.safe_load``, so an invalid
file raises exactly the error, and the message, it always did.
"""

from __future__ import annotations

from typing import Any, Union

import yaml

try:
    from yaml import CSafeLoader as _FAST_LOADER
except ImportError:                       # PyYAML without libyaml: the pure loader only
    _FAST_LOADER = None


def safe_load(text: Union[str, bytes]) -> Any:
    """Return the document in ``text`` as ``yaml.safe_load(text)`` does.

    Parameters
    ----------
    text : str or bytes
        The YAML text (not a stream: a rejected document is read twice).

    Raises
    ------
    yaml.YAMLError
        As ``yaml.safe_load`` raises it, for a document that is not valid YAML.
    """
    if _FAST_LOADER is not None:
        try:
            return yaml.load(text, Loader=_FAST_LOADER)
        except Exception:  # noqa: BLE001 - the pure loader decides, and raises its own error
            pass
    return yaml.safe_load(text)
