"""omega_n of an object config, measured once (modal analysis, peel_ros.core.physics.modal) and cached on disk."""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path

from peel_ros.core.physics.params import ObjectConfig

_MEMO: dict = {}


def _cache_file() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "peel_ros"
    return base / "omega_n.json"


def measured_omega_n(obj: ObjectConfig) -> float:
    """The model's first bending natural angular frequency (rad/s) for this object."""
    from peel_ros.core.physics import modal

    fields = asdict(obj)
    fields.pop("name", None)
    fields.pop("mark_tiles", None)
    key = hashlib.sha1(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:16]
    if key in _MEMO:
        return _MEMO[key]
    f = _cache_file()
    data = {}
    try:
        data = json.loads(f.read_text())
    except (OSError, ValueError):
        data = {}
    if key not in data:
        data[key] = modal.modal_omega_n(obj)
        try:
            f.parent.mkdir(parents=True, exist_ok=True)
            tmp = f.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(data))
            tmp.replace(f)
        except OSError:
            pass
    _MEMO[key] = float(data[key])
    return _MEMO[key]
