"""JAX's persistent compilation cache, so that a second process does not compile the solver again.

Within a process, :func:`~stratexplain.ilqgames.make_solver` and :func:`~stratexplain.ilqgames.solve`
keep the jitted functions of every problem (and JAX keeps their compilations per shape); this cache
keeps the compilations on disk across processes.
"""

from __future__ import annotations

import os
from pathlib import Path

import jax

__all__ = ["CACHE_ENV", "enable_compilation_cache"]

#: The environment variable naming the cache folder (an empty value or ``"off"`` disables it).
CACHE_ENV = "STRATEXPLAIN_JAX_CACHE"

_CACHE_STATE: dict[str, str | None] = {}


def _default_cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "stratexplain" / "jax"


def enable_compilation_cache(path: str | os.PathLike | None = None) -> str | None:
    """Turn on JAX's persistent compilation cache, so a second process does not compile again.

    Parameters
    ----------
    path : path-like, optional
        The cache folder. Defaults to the environment variable ``STRATEXPLAIN_JAX_CACHE`` when set
        (an empty value or ``"off"`` disables the cache), else ``$XDG_CACHE_HOME/stratexplain/jax``
        (``~/.cache/stratexplain/jax``).

    Returns
    -------
    str or None
        The folder in use, or ``None`` when disabled. A cache folder the user already gave JAX
        (``jax_compilation_cache_dir``) is kept.

    Notes
    -----
    :func:`~stratexplain.ilqgames.solve` and :func:`~stratexplain.ilqgames.make_solver` call this
    once with the defaults.
    """
    existing = jax.config.jax_compilation_cache_dir
    if existing and path is None:
        _CACHE_STATE["dir"] = existing
        return existing
    if path is None:
        env = os.environ.get(CACHE_ENV)
        if env is not None and env.strip().lower() in ("", "0", "off", "none", "false"):
            _CACHE_STATE["dir"] = None
            return None
        path = env if env else _default_cache_dir()
    folder = Path(path).expanduser()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        _CACHE_STATE["dir"] = None
        return None
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    _CACHE_STATE["dir"] = str(folder)
    return str(folder)


def _ensure_cache() -> None:
    """Enable the cache with the defaults unless this process already decided about it."""
    if "dir" not in _CACHE_STATE:
        enable_compilation_cache()
