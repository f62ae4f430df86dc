"""Caches of what does not depend on the flow: bounded, keyed by value, cleared together.

Much of a build-up depends on the vehicle alone: which method serves each (component, regime), the
derived planform quantities, chart look-ups at geometry-only arguments, the end values of the transonic
bridges, quadrature nodes.  Computed once per vehicle instead of once per call, they take a single-point
``coefficients`` call from tens of milliseconds to a few (issue 17).

Rules every cache here follows:

* **Keys are values, never identities**: a vehicle's ``hash`` (SHA-256 of its validated fields), frozen
  dataclasses of derived geometry (``aerokit.geometry.BodyGeometry``, ``WingGeometry``, compared field by
  field), numbers and strings.  A vehicle that differs in any field has another hash, a wing that differs
  in any field is another key: a stale value cannot be found.  (The pydantic vehicle models are frozen,
  ``aerokit.vehicle._Model``; ``id()`` is never a key, since ids are reused after garbage collection.)
* **Bounded**: each cache is an LRU of ``maxsize`` entries (``BoundedCache``); a loop over a thousand
  vehicles keeps at most ``maxsize`` of them.
* **Values are read-only**: numpy arrays are returned with ``writeable = False`` (``frozen``), so a caller
  that modified a cached array in place would fail loudly instead of corrupting later calls.
* **Registered**: ``cache_stats()`` lists every cache with its size and bound, ``clear_caches()`` empties
  them all, and inside ``with caching_disabled():`` every look-up computes afresh (what the tests compare
  the cached results against).

Methods (``aerokit_plugins``) create their caches through ``bounded_cache`` / ``memoize`` so that they are
listed and cleared with the engine's.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Iterator

import numpy as np

_MISSING = object()
_DISABLED = threading.local()


def _enabled() -> bool:
    return not getattr(_DISABLED, "depth", 0)


def frozen(value: Any) -> Any:
    """``value`` with every numpy array in it (also inside tuples, lists and dicts) made read-only."""
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, (tuple, list)):
        for v in value:
            frozen(v)
    elif isinstance(value, dict):
        for v in value.values():
            frozen(v)
    return value


@dataclass(frozen=True)
class CacheStats:
    """One cache's state: entries held, its bound, look-ups answered from it and computed."""

    size: int
    maxsize: int
    hits: int
    misses: int


class BoundedCache:
    """A thread-safe least-recently-used map of at most ``maxsize`` entries, filled by ``get``."""

    def __init__(self, name: str, maxsize: int):
        if maxsize < 1:
            raise ValueError(f"cache '{name}': maxsize = {maxsize} must be at least 1")
        self.name, self.maxsize = name, int(maxsize)
        self._data: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = threading.Lock()
        self.hits = self.misses = 0

    def get(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """The value stored under ``key``, else ``compute()`` (read-only, ``frozen``) stored and returned.

        An exception from ``compute`` propagates and nothing is stored.  With caching disabled
        (``caching_disabled``) the value is computed every time and the cache is left as it is."""
        if not _enabled():
            return frozen(compute())
        with self._lock:
            value = self._data.get(key, _MISSING)
            if value is not _MISSING:
                self._data.move_to_end(key)
                self.hits += 1
                return value
        value = frozen(compute())  # outside the lock: compute may use other caches
        with self._lock:
            self.misses += 1
            self._data[key] = value
            self._data.move_to_end(key)
            while len(self._data) > self.maxsize:
                self._data.popitem(last=False)
        return value

    def clear(self) -> None:
        with self._lock:
            self._data.clear()
            self.hits = self.misses = 0

    def __len__(self) -> int:
        return len(self._data)

    def stats(self) -> CacheStats:
        return CacheStats(len(self._data), self.maxsize, self.hits, self.misses)

    def __repr__(self) -> str:
        return f"<BoundedCache '{self.name}' {len(self._data)}/{self.maxsize}>"


_CACHES: dict[str, BoundedCache] = {}


def bounded_cache(name: str, maxsize: int) -> BoundedCache:
    """A new registered cache (listed by ``cache_stats``, emptied by ``clear_caches``); a second cache
    under the same name (a module reloaded) replaces the first."""
    cache = BoundedCache(name, maxsize)
    _CACHES[name] = cache
    return cache


def _cached(maxsize: int, name: str | None, key: Callable[..., Hashable]) -> Callable[[Callable], Callable]:
    """Decorator: ``fn`` cached in a registered ``BoundedCache`` under ``key(*args, **kwargs)``."""

    def decorate(fn: Callable) -> Callable:
        cache = bounded_cache(name or f"{fn.__module__}.{fn.__qualname__}", maxsize)

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            return cache.get(key(*args, **kwargs), lambda: fn(*args, **kwargs))

        wrapper.cache = cache  # type: ignore[attr-defined]
        return wrapper

    return decorate


def memoize(maxsize: int, name: str | None = None) -> Callable[[Callable], Callable]:
    """Decorator: a pure function of hashable arguments cached in a registered ``BoundedCache`` (like
    ``functools.lru_cache``, with read-only array results and the rules of this module)."""
    return _cached(maxsize, name, lambda *args, **kwargs: (args, tuple(sorted(kwargs.items()))) if kwargs else args)


def per_vehicle(maxsize: int, name: str | None = None) -> Callable[[Callable], Callable]:
    """Decorator: ``fn(vehicle, *args)`` cached by the vehicle's ``hash`` and the other (hashable) arguments,
    for what depends on the whole vehicle (the hash covers every field but ``allow_unusual``, which changes
    what is accepted, not the aerodynamics)."""
    return _cached(maxsize, name, lambda vehicle, *args: (vehicle.hash, args))


def cache_stats() -> dict[str, CacheStats]:
    """Every registered cache by name."""
    return {name: c.stats() for name, c in sorted(_CACHES.items())}


def clear_caches() -> None:
    """Empty every registered cache (the next calls compute everything again)."""
    for c in list(_CACHES.values()):
        c.clear()


@contextmanager
def caching_disabled() -> Iterator[None]:
    """Within the block (in this thread) every cached quantity is computed afresh and nothing is stored."""
    _DISABLED.depth = getattr(_DISABLED, "depth", 0) + 1
    try:
        yield
    finally:
        _DISABLED.depth -= 1
