"""The on/off switches railfmu reads from the environment (``RAILFMU_JIT``, ``RAILFMU_NATIVE_STEP``,
``RAILFMU_FULL_CACHE_LOAD``), read one way; a module of its own, importing nothing heavy."""
from __future__ import annotations

import os


def env_switch(name: str, default: bool) -> bool:
    """The on/off switch ``name`` in the environment: 0, off, false, no turn it off; 1, on, true, yes on; unset
    or anything else leaves ``default``."""
    v = os.environ.get(name, "").strip().lower()
    if v in ("0", "off", "false", "no"):
        return False
    if v in ("1", "on", "true", "yes"):
        return True
    return default


__all__ = ["env_switch"]
