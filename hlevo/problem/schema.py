"""Reading YAML into frozen dataclasses, with one-line errors for every mistake.

The machinery behind every input file of hlevo (experiments, problem files, sweeps): a
dataclass that derives from :class:`FromDict` is built from a mapping by :func:`build`,
which rejects unknown keys (suggesting the closest one), missing keys, wrong types and
values outside a field's range (declared with :func:`num`), then runs the class's own
``_check(err)``. Every mistake raises :class:`ConfigError`, whose message is one line
naming the file, the key and what is allowed (a :class:`UserError`)::

    experiments/x.yaml: pack.n_paralel: unknown key (did you mean 'n_parallel'?); allowed: ...
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from dataclasses import MISSING, field
from pathlib import Path
from typing import Any

import yaml

__all__ = ["ConfigError", "FromDict", "UserError", "build", "load_yaml", "num"]


class UserError(ValueError):
    """A mistake of the user's (an input, an option, a design name), not of hlevo's: the
    command line prints its one-line message and exits 2. Any other exception is a bug.
    A ValueError, so that callers of the Python API may catch either."""


class ConfigError(UserError):
    """A user error in an input file or a run folder (message: ``file: key: reason``)."""

    def __init__(self, file: str | Path, key: str, reason: str):
        self.file, self.key, self.reason = str(file), key, reason
        super().__init__(f"{file}: {key}: {reason}" if key else f"{file}: {reason}")


class FromDict:
    """``Cls.from_dict(mapping)``: build and validate as if read from a file."""

    @classmethod
    def from_dict(cls, data: dict, file: str = "<dict>"):
        return build(cls, data, file)

    def check(self, file: str | Path = "<dict>"):
        """``self``, after its class's own consistency checks (a ConfigError naming ``file``):
        for an object made with :func:`dataclasses.replace`, which skips them."""
        if hasattr(self, "_check"):
            def err(key, reason):
                raise ConfigError(file, key, reason)
            self._check(err)
        return self


def num(lo=None, hi=None, *, lo_open=True, hint="", default=MISSING):
    """A numeric field with an allowed range ``(lo, hi]`` (or ``[lo, hi]`` if not lo_open);
    ``hint`` is added to the message of a value outside it (e.g. "give kg, not g")."""
    return field(default=default, metadata={"range": (lo, hi, lo_open, hint)})


def load_yaml(path: str | Path) -> Any:
    """The YAML document in ``path``; a missing, unreadable or malformed file is a ConfigError."""
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            return yaml.safe_load(fh)
    except FileNotFoundError:
        raise ConfigError(path, "", "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(path, "", f"cannot be read ({exc.__class__.__name__}: {exc})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else "YAML"
        raise ConfigError(path, where, f"not valid YAML ({getattr(exc, 'problem', exc)})") from None


def _type_name(tp) -> str:
    return getattr(tp, "__name__", str(tp))


def _convert(value, tp, file, key):
    """Convert a YAML value to the field type ``tp`` or raise ConfigError."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (tp,) = [a for a in args if a is not type(None)]
        return _convert(value, tp, file, key)
    if dataclasses.is_dataclass(tp):
        return value if isinstance(value, tp) else build(tp, value, file, key)
    if origin is tuple:
        if not isinstance(value, list):
            raise ConfigError(file, key, f"expected a list, got {value!r}")
        return tuple(_convert(v, args[0], file, f"{key}[{i}]") for i, v in enumerate(value))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(file, key, f"expected a mapping, got {value!r}")
        return {str(k): _convert(v, args[1], file, f"{key}.{k}") for k, v in value.items()}
    if tp is float:
        if isinstance(value, str):  # PyYAML reads 1e8 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                raise ConfigError(file, key, f"expected a finite number, got {value!r}") from None
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise ConfigError(file, key, f"expected a finite number, got {value!r}")
        return float(value)
    if tp is int:
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value) or value != int(value)):
            raise ConfigError(file, key, f"expected a whole number, got {value!r}")
        return int(value)
    if tp is bool or tp is str:
        if not isinstance(value, tp):
            raise ConfigError(file, key, f"expected {_type_name(tp)}, got {value!r}")
        return value
    raise TypeError(f"unsupported field type {tp}")  # pragma: no cover - programming error


def _check_range(value, meta, file, key):
    lo, hi, lo_open, hint = meta
    if value is None:
        return
    bad_lo = lo is not None and (value <= lo if lo_open else value < lo)
    bad_hi = hi is not None and value > hi
    if bad_lo or bad_hi:
        allowed = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        raise ConfigError(file, key, f"{value:g} is outside the allowed range {allowed}"
                          + (f" ({hint})" if hint else ""))


def build(cls, data, file, prefix=""):
    """Build dataclass ``cls`` from a mapping: unknown keys, all missing keys, types, ranges."""
    fields = {f.name: f for f in dataclasses.fields(cls) if not f.metadata.get("internal")}
    dot = f"{prefix}." if prefix else ""
    if not isinstance(data, dict):
        raise ConfigError(file, prefix or "top level",
                          f"expected a mapping with keys {', '.join(fields)}; got {data!r}")
    for key in data:
        if key not in fields:
            close = difflib.get_close_matches(str(key), fields, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(file, f"{dot}{key}",
                              f"unknown key{hint}; allowed: {', '.join(fields)}")
    missing = [n for n, f in fields.items()
               if f.default is MISSING and f.default_factory is MISSING and n not in data]
    if missing:
        raise ConfigError(file, prefix or "top level", f"missing keys: {', '.join(missing)}")
    hints = typing.get_type_hints(cls)
    values = {}
    for name, value in data.items():
        key = f"{dot}{name}"
        values[name] = _convert(value, hints[name], file, key)
        if "range" in fields[name].metadata:
            _check_range(values[name], fields[name].metadata["range"], file, key)
    obj = cls(**values)
    if hasattr(obj, "_check"):
        def err(key, reason):
            raise ConfigError(file, f"{dot}{key}", reason)
        obj._check(err)
    return obj
