"""YAML configuration files that mirror the frozen config dataclasses, field for field.

Only the command line reads them (docs/design.md rule 6). A file holds a mapping whose keys are the
dataclass's field names; nested dataclasses are nested mappings; omitted fields keep their
defaults; enums are written as their values. Unknown keys and wrong kinds of value are errors
naming the full key path (``method.agent.decision_hz``), and the dataclasses' own checks run as
usual. ``override`` changes fields of a config by dotted path, for the command line's flags.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import yaml

from finder.errors import ConfigError, FinderError, read_bounded, short_repr
from finder.numbers import finite_number

if TYPE_CHECKING:
    from twin.episode.config import EpisodeConfig

T = TypeVar("T")


MAX_CONFIG_BYTES = 1024 * 1024  # a config file is a few hundred lines; beyond 1 MB it is not one
MAX_CONFIG_VALUES = 100_000  # values of a file counted as a tree (YAML aliases repeat a value: "billion laughs")
MAX_INT = 2**63 - 1  # an int field holds a 64-bit integer
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's safe loader when installed: faster, bounded nesting


def load_config(path: Path, cls: type[T]) -> T:
    """The ``cls`` instance a YAML file describes (see the module docstring)."""
    return from_mapping(cls, _file_data(path), "")


def config_from_yaml(raw: bytes | str, cls: type[T], source: str = "the config") -> T:
    """The ``cls`` instance YAML text describes; any fault is a ConfigError naming the field (or the place)."""
    return from_mapping(cls, _yaml_data(raw, source), "")


def _file_data(path: Path) -> Any:
    return _yaml_data(read_bounded(path, MAX_CONFIG_BYTES, ConfigError, "config file"), f"config file {path}")


def _yaml_data(raw: bytes | str, source: str) -> Any:
    """The parsed YAML ({} for an empty file), bounded in bytes and values."""
    if len(raw) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{source} holds {len(raw)} bytes, more than the {MAX_CONFIG_BYTES} a config may")
    try:
        text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
    except UnicodeDecodeError as error:
        raise ConfigError(f"{source} is not UTF-8 text (byte {error.start} cannot be decoded)") from error
    try:
        data = yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as error:
        raise ConfigError(f"{source} is not valid YAML: {_one_line(error)}") from error
    except Exception as error:  # the YAML constructors raise ValueError, KeyError, RecursionError, ... on odd input
        raise ConfigError(f"{source} is not valid YAML: {type(error).__name__}: {_one_line(error)}") from error
    _check_size(data, source)
    return {} if data is None else data


def _one_line(error: Exception, limit: int = 300) -> str:
    return " ".join(str(error).split())[:limit]


def _check_size(data: Any, source: str) -> None:
    """Refuse data of more than ``MAX_CONFIG_VALUES`` values counted as a tree (YAML aliases make a small file
    stand for an exponentially large, or endless, one)."""
    stack, count = [data], 0
    while stack:
        item = stack.pop()
        count += 1
        if count > MAX_CONFIG_VALUES:
            raise ConfigError(f"{source} holds more than {MAX_CONFIG_VALUES} values (aliases repeating aliases?)")
        if isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)


@functools.cache
def _hints(cls: Any) -> dict[str, Any]:
    """The resolved field types of a dataclass (the classes are fixed: computed once)."""
    return typing.get_type_hints(cls)


def from_mapping(cls: type[T], data: Any, where: str) -> T:
    if not isinstance(data, dict):
        raise ConfigError(f"{where or 'the config'} must be a mapping of {cls.__name__} fields, "
                          f"got {short_repr(data)}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    hints = _hints(cls)  # type: ignore[arg-type]
    values = {}
    for key, value in data.items():
        path = f"{where}.{key}" if where else str(key)
        if not isinstance(key, str) or key not in fields:
            raise ConfigError(f"unknown config key {short_repr(path)}; {cls.__name__} has: {', '.join(fields)}")
        values[key] = _convert(hints[key], value, path)
    try:
        return cls(**values)
    except FinderError as error:  # the dataclass's own checks (ConfigError, UnknownMethodError, ...)
        raise ConfigError(f"{where or cls.__name__}: {error}") from error
    except (TypeError, ValueError, ArithmeticError, LookupError, AttributeError) as error:  # a check meeting odd values
        raise ConfigError(f"{where or cls.__name__}: {_one_line(error)}") from error


def _convert(hint: Any, value: Any, path: str) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        return from_mapping(hint, value, path)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        options = [a for a in args if a is not type(None)]
        if len(options) != 1:
            raise ConfigError(f"{path}: cannot read a value of type {hint} from a file")
        return _convert(options[0], value, path)
    if origin is tuple:
        return _convert_tuple(args, value, path)
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        try:
            return hint(value)
        except (ValueError, TypeError):
            known = ", ".join(repr(m.value) for m in hint)
            raise ConfigError(f"{path} must be one of {known}, got {short_repr(value)}") from None
    if origin is typing.Literal:
        if not any(type(value) is type(a) and value == a for a in args):
            raise ConfigError(f"{path} must be one of {', '.join(map(repr, args))}, got {short_repr(value)}")
        return value
    return _convert_scalar(hint, value, path)


def _convert_tuple(args: tuple[Any, ...], value: Any, path: str) -> tuple[Any, ...]:
    if not isinstance(value, list | tuple):
        raise ConfigError(f"{path} must be a list, got {short_repr(value)}")
    if len(args) == 2 and args[1] is Ellipsis:
        return tuple(_convert(args[0], v, f"{path}[{i}]") for i, v in enumerate(value))
    if len(value) != len(args):
        raise ConfigError(f"{path} must be a list of {len(args)} values, got {short_repr(value)}")
    return tuple(_convert(a, v, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=True)))


def _convert_scalar(hint: Any, value: Any, path: str) -> Any:
    if hint is float:
        number = finite_number(value)
        if number is None:
            raise ConfigError(f"{path} must be a finite number, got {short_repr(value)}")
        return number
    if hint is int and (not isinstance(value, int) or isinstance(value, bool) or abs(value) > MAX_INT):
        raise ConfigError(f"{path} must be an int (of at most 64 bits), got {short_repr(value)}")
    if hint in (str, bool) and not isinstance(value, hint):
        raise ConfigError(f"{path} must be a {hint.__name__}, got {short_repr(value)}")
    if hint is Path:
        if not isinstance(value, str) or not value or "\0" in value:
            raise ConfigError(f"{path} must be a path (a non-empty string), got {short_repr(value)}")
        return Path(value)
    if hint not in (int, str, bool):
        raise ConfigError(f"{path}: cannot read a value of type {hint} from a file")
    return value


def to_mapping(config: Any) -> Any:
    """The plain-data form of a config dataclass (for writing a template file)."""
    if dataclasses.is_dataclass(config) and not isinstance(config, type):
        return {f.name: to_mapping(getattr(config, f.name)) for f in dataclasses.fields(config)}
    if isinstance(config, tuple | list):
        return [to_mapping(v) for v in config]
    if isinstance(config, Path):
        return str(config)
    if isinstance(config, enum.Enum):
        return config.value
    return config


def dump_config(config: Any) -> str:
    return yaml.safe_dump(to_mapping(config), sort_keys=False)


def override(config: T, changes: Mapping[str, Any]) -> T:
    """``config`` with the fields named by dotted paths (``"task.seed"``, ``"robot.sim.control_hz"``) replaced;
    an unknown path is a ConfigError naming it, and the changed configs' own checks run."""
    nested: dict[str, dict[str, Any]] = {}
    direct: dict[str, Any] = {}
    for path, value in changes.items():
        head, _, rest = path.partition(".")
        (nested.setdefault(head, {}).__setitem__(rest, value) if rest else direct.__setitem__(head, value))
    names = {f.name for f in dataclasses.fields(config)}  # type: ignore[arg-type]
    unknown = sorted((set(nested) | set(direct)) - names)
    if unknown:
        raise ConfigError(f"unknown config key {unknown[0]!r}; {type(config).__name__} has: {', '.join(sorted(names))}")
    for head, sub in nested.items():
        inner = direct.get(head, getattr(config, head))
        if not dataclasses.is_dataclass(inner):
            raise ConfigError(f"config key {head!r} holds no fields to set ({', '.join(sub)})")
        direct[head] = override(inner, sub)
    try:
        return dataclasses.replace(config, **direct)  # type: ignore[type-var]
    except (TypeError, ValueError) as error:
        raise ConfigError(str(error)) from error


def episode_config(path: Path | None, changes: Mapping[str, Any] | None = None,
                   default_detector: str | None = None) -> EpisodeConfig:
    """The ``EpisodeConfig`` of a YAML file (or the defaults), with the command line's values that were given
    (``None`` values are left out). ``default_detector``: the detector where neither ``changes`` nor the file
    names one, brought in as a command line's ``--detector`` would be: with real furniture and EGL for a
    real detector (:func:`twin.episode.config.perception_settings`), over the file's values of those fields."""
    from twin.episode.config import EpisodeConfig, perception_settings

    data = {} if path is None else _file_data(path)
    given = {k: v for k, v in (changes or {}).items() if v is not None}
    file_names_one = isinstance(data.get("perception"), dict) and "detector" in data["perception"]
    if default_detector is not None and "perception.detector" not in given and not file_names_one:
        given = {**perception_settings(default_detector), "perception.detector": default_detector, **given}
    config = override(from_mapping(EpisodeConfig, data, ""), given)
    if config.perception.yolo_weights is None:
        return config
    weights = Path(config.perception.yolo_weights).expanduser().absolute()
    if not weights.is_file():
        raise ConfigError(f"perception.yolo_weights {weights}: no such file (a local COCO YOLO ONNX export; "
                          "nothing is downloaded)")
    config = override(config, {"perception.yolo_weights": str(weights)})  # workers may start elsewhere
    from twin.episode.perception import yolo_detector

    yolo_detector(config.perception)  # loads it: a file onnxruntime cannot read fails here, not in every episode
    return config


def add_config_argument(parser: Any) -> None:
    parser.add_argument("--config", type=Path, default=None, metavar="FILE.yaml",
                        help="episode configuration (fields of EpisodeConfig; `finder config` prints a template)")
