"""One source of configuration: YAML files in ``config/`` loaded into typed dataclasses.

Rules (the same for the CLI and the nodes):
- every field has the paper's value as its default;
- an unknown key is an error that names the key and the file (a typo never becomes a silent default);
- a value of the wrong type, or outside its documented range, is an error naming the field.

Usage::

    cfg = load_yaml(ObjectConfig, "config/objects/cheese.yaml")
    cfg = from_dict(ObjectConfig, {"mass_g": 13.6}, where="--object")

Dataclasses validate themselves in ``__post_init__`` with :func:`check`.
"""
from __future__ import annotations

import dataclasses
import math
import os
import typing
from pathlib import Path
from typing import Any, Mapping

import yaml


class ConfigError(ValueError):
    """A configuration value is missing, unknown, mistyped or out of range. The message names it."""


def config_dir() -> Path:
    """The package's ``config/`` directory (source tree or installed share/peel_ros/config)."""
    env = os.environ.get("PEEL_CONFIG_DIR")
    if env:
        return Path(env)
    here = Path(__file__).resolve().parent
    for cand in (here.parent / "config", here / "config"):
        if cand.is_dir():
            return cand
    try:  # installed with colcon: share/peel_ros/config
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("peel_ros")) / "config"
    except Exception:  # pragma: no cover - only without a source tree and without ament
        return here.parent / "config"


def check(cond: bool, field: str, msg: str) -> None:
    """Raise ConfigError naming ``field`` unless ``cond``."""
    if not cond:
        raise ConfigError(f"{field}: {msg}")


def check_positive(obj: Any, *names: str, allow_zero: bool = False) -> None:
    """Each named field of ``obj`` must be a finite number > 0 (or >= 0)."""
    for n in names:
        v = getattr(obj, n)
        ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
        check(ok, f"{type(obj).__name__}.{n}", f"must be a finite number {'>= 0' if allow_zero else '> 0'}, got {v!r}")


def _coerce(tp: Any, value: Any, where: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping for {tp.__name__}, got {type(value).__name__}")
        return from_dict(tp, value, where)
    if tp is float:
        if isinstance(value, str):  # YAML 1.1 reads 1.0e4 (no exponent sign) as a string
            try:
                value = float(value)
            except ValueError:
                raise ConfigError(f"{where}: expected a number, got {value!r}") from None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{where}: must be finite, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true/false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    if origin in (list, tuple):
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ConfigError(f"{where}: expected {len(args)} items, got {len(value)}")
            return tuple(_coerce(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
        inner = args[0] if args else Any
        out = [_coerce(inner, v, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(out) if origin is tuple else out
    if origin is dict:
        kt, vt = typing.get_args(tp) or (Any, Any)
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}")
        return {_coerce(kt, k, f"{where}.key"): _coerce(vt, v, f"{where}.{k}") for k, v in value.items()}
    if origin is typing.Union:
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return _coerce(a, value, where)
            except ConfigError as e:
                errors.append(str(e))
        raise ConfigError("; ".join(errors))
    return value


def from_dict(cls: type, data: Mapping[str, Any] | None, where: str = "") -> Any:
    """Build dataclass ``cls`` from ``data``; unknown keys and bad types raise ConfigError."""
    data = dict(data or {})
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    prefix = f"{where}: " if where else ""
    if unknown:
        raise ConfigError(
            f"{prefix}unknown key(s) {', '.join(map(repr, unknown))} for {cls.__name__}; "
            f"allowed: {', '.join(sorted(fields))}"
        )
    kwargs = {}
    for name, value in data.items():
        kwargs[name] = _coerce(hints[name], value, f"{where + '.' if where else ''}{name}")
    try:
        return cls(**kwargs)
    except ConfigError as e:
        raise ConfigError(f"{prefix}{e}") from None


def to_dict(obj: Any) -> dict:
    """Dataclass -> plain dict (for YAML/JSON output)."""
    return dataclasses.asdict(obj)


def load_yaml(cls: type, path: str | os.PathLike, section: str | None = None) -> Any:
    """Load ``cls`` from a YAML file (optionally one top-level ``section`` of it)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: no such config file")
    try:
        with open(p, encoding="utf-8") as fh:
            data = yaml.safe_load(fh) or {}
    except yaml.YAMLError as e:
        raise ConfigError(f"{p}: not valid YAML: {e}") from None
    if section is not None:
        if section not in data:
            raise ConfigError(f"{p}: missing section {section!r}")
        data = data[section]
    if not isinstance(data, Mapping):
        raise ConfigError(f"{p}: expected a mapping at top level")
    return from_dict(cls, data, where=str(p))


def dump_yaml(obj: Any, path: str | os.PathLike) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        yaml.safe_dump(to_dict(obj), fh, sort_keys=False)
