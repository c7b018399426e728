"""ROS-free loading of tracer parameters and formations from YAML, naming the bad field.

Parameter files are ROS 2 parameter YAML (``/**: ros__parameters:`` and/or ``<node>:
ros__parameters:``), so the same file feeds ``--params-file`` and the headless runner.
Formation files are plain YAML with a top-level ``formation:`` mapping.
"""

from __future__ import annotations

import dataclasses
import os
import pathlib
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import yaml
from plume_common import yaml_io

from formation_control.core.formation import Formation
from formation_control.core.parameters import TracerParams

#: Node-level parameters that are not core gains: name -> (default, unit/description).
NODE_PARAMETERS: Dict[str, Tuple[Any, str]] = {
    'robot_id': ('', 'id of this robot in the formation (default: the namespace)'),
    'formation_file': ('rectangle5_tunnel', 'formation name or YAML path'),
    'finding_formation_file': ('', 'diagonal formation for plume finding (19.1), or empty'),
    'control_period': (0.1, 's, control cycle'),
    'odour_input': ('odour', "'odour' (OdourReading) or 'salinity' (marine, 24.1)"),
    'gps_origin_latitude': (38.7, 'deg, latitude of the map origin (gps/fix -> map)'),
    'gps_origin_longitude': (-9.3, 'deg, longitude of the map origin (gps/fix -> map)'),
}

PathLike = Union[str, os.PathLike]


def _field_types() -> Dict[str, type]:
    return {f.name: type(f.default) for f in dataclasses.fields(TracerParams)}


def coerce_parameter(name: str, value: Any, where: str = 'parameters') -> Any:
    """Check and convert one parameter value to the type of its default.

    Raises
    ------
    ValueError
        Naming ``where.name`` when the value has the wrong type or the name is unknown.
    """
    types = _field_types()
    if name in types:
        kind = types[name]
    elif name in NODE_PARAMETERS:
        kind = type(NODE_PARAMETERS[name][0])
    else:
        raise ValueError(f'{where}.{name}: unknown tracer parameter')
    if kind is bool:
        if not isinstance(value, bool):
            raise ValueError(f'{where}.{name}: expected true/false, got {value!r}')
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f'{where}.{name}: expected an integer, got {value!r}')
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{where}.{name}: expected a number, got {value!r}')
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f'{where}.{name}: expected a string, got {value!r}')
    return value


def params_from_mapping(values: Mapping[str, Any], where: str = 'parameters'
                        ) -> Tuple[TracerParams, Dict[str, Any]]:
    """Build validated :class:`TracerParams` plus the node-level extras from a flat mapping.

    Returns
    -------
    tuple
        ``(TracerParams, extras)`` where extras holds the :data:`NODE_PARAMETERS` keys
        (defaults filled in). Core keys absent from ``values`` keep the dataclass default.
    """
    core_names = set(_field_types())
    core, extras = {}, {k: v[0] for k, v in NODE_PARAMETERS.items()}
    for name, value in values.items():
        if name in ('use_sim_time',):
            continue
        coerced = coerce_parameter(name, value, where)
        if name in core_names:
            core[name] = coerced
        else:
            extras[name] = coerced
    params = TracerParams(**core)
    try:
        params.validate()
    except ValueError as exc:
        raise ValueError(f'{where}.{exc}') from None
    return params, extras


def read_parameter_file(path: PathLike, node_name: str = 'tracer') -> Dict[str, Any]:
    """Read a ROS 2 parameter YAML file: ``/**`` values overlaid by ``<node_name>`` values."""
    path = pathlib.Path(path)
    try:
        data = yaml_io.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f'{path}: cannot read parameter file ({exc})') from None
    if not isinstance(data, Mapping):
        raise ValueError(f'{path}: expected a mapping of node names')
    merged: Dict[str, Any] = {}
    for key in ('/**', node_name, '/' + node_name.lstrip('/')):
        section = data.get(key)
        if section is None:
            continue
        if not isinstance(section, Mapping) or not isinstance(
                section.get('ros__parameters', {}), Mapping):
            raise ValueError(f'{path}: {key}.ros__parameters must be a mapping')
        merged.update(section.get('ros__parameters', {}) or {})
    return merged


def load_params(path: PathLike, node_name: str = 'tracer',
                overrides: Optional[Mapping[str, Any]] = None
                ) -> Tuple[TracerParams, Dict[str, Any]]:
    """Load and validate a tracer parameter file (optionally with overrides)."""
    values = read_parameter_file(resolve_config(path, 'params'), node_name)
    values.update(overrides or {})
    return params_from_mapping(values, where=str(path))


def config_root() -> Optional[pathlib.Path]:
    """Locate the workspace ``config/`` directory.

    Search order: ``$PLUME_CONFIG_DIR``; the first parent of this file holding
    ``config/formations`` (source tree or symlink install); the package share directory.
    """
    env = os.environ.get('PLUME_CONFIG_DIR')
    if env and pathlib.Path(env).is_dir():
        return pathlib.Path(env)
    for parent in pathlib.Path(__file__).resolve().parents:
        candidate = parent / 'config' / 'formations'
        if candidate.is_dir():
            return parent / 'config'
    try:
        from ament_index_python.packages import get_package_share_directory
        share = pathlib.Path(get_package_share_directory('formation_control')) / 'config'
        if share.is_dir():
            return share
    except Exception:  # noqa: BLE001 - ament index absent outside a ROS environment
        pass
    return None


def resolve_config(name: PathLike, kind: str) -> pathlib.Path:
    """Resolve a config file: an existing path, or a bare name under ``config/<kind>/``."""
    path = pathlib.Path(name)
    if path.is_file():
        return path
    root = config_root()
    if root is not None:
        for candidate in (root / kind / path, root / kind / f'{path}.yaml'):
            if candidate.is_file():
                return candidate
    raise ValueError(f'{kind} file {str(name)!r} not found (searched the path and '
                     f'{root / kind if root else "config/" + kind})')


def load_formation(name: PathLike) -> Formation:
    """Load a formation YAML (``formation:`` mapping) by path or by name."""
    path = resolve_config(name, 'formations')
    try:
        data = yaml_io.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f'{path}: cannot read formation ({exc})') from None
    if not isinstance(data, Mapping) or 'formation' not in data:
        raise ValueError(f'{path}: missing top-level "formation" mapping')
    formation = Formation.from_dict(data['formation'], where=f'{path.name}:formation')
    if not formation.is_connected():
        raise ValueError(f'{path.name}:formation.edges: static graph is not connected')
    return formation
