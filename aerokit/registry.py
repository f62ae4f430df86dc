"""The method registry: pluggy plugins in, methods indexed by (component, regime) out.

``get_registry()`` returns the process-wide registry built from the ``aerokit`` entry-point group (the
built-ins come in that way too).  Tests build isolated ones with ``MethodRegistry.build(plugins=[...],
entry_points=False)`` -- which plugins load is always explicit.
"""

from __future__ import annotations

import itertools
import os
import sys
from dataclasses import dataclass
from types import MappingProxyType
from typing import Iterable, Mapping

import pluggy

from aerokit import hookspecs
from aerokit.cache import bounded_cache
from aerokit.errors import RegistryError
from aerokit.method import Component, ComponentMethod, Regime

ENTRY_POINT_GROUP = "aerokit"

#: selections of every regime of a component, by (registry state, component, vehicle, choices): the same on
#: every call of a build with the same vehicle (``MethodRegistry.selections``)
_SELECTIONS = bounded_cache("aerokit.registry selections", maxsize=512)
#: registry states: a new number for every registry and every change of one (``add``, ``prefer``), never
#: reused (unlike ``id``), so that a selection cached for one state is never found for another
_STATES = itertools.count()


@dataclass(frozen=True)
class Selection:
    """The method chosen for one (component, regime), and why."""

    component: Component
    regime: Regime
    method: ComponentMethod | None
    reason: str


def _parse_key(key: str) -> tuple[Component, Regime | None]:
    parts = key.split(".")
    try:
        comp = Component(parts[0])
    except ValueError:
        raise RegistryError(
            f"method choice '{key}': unknown component '{parts[0]}'; components: "
            f"{', '.join(c.value for c in Component.order())}"
        ) from None
    if len(parts) == 1:
        return comp, None
    if len(parts) != 2:
        raise RegistryError(f"method choice '{key}': expected 'component' or 'component.regime'")
    try:
        return comp, Regime(parts[1])
    except ValueError:
        raise RegistryError(
            f"method choice '{key}': unknown regime '{parts[1]}'; regimes: "
            f"{', '.join(r.value for r in Regime.order())}"
        ) from None


class MethodRegistry:
    """Component methods by (component, regime), with selection rules.

    Selection for a (component, regime), in order:
    1. an explicit choice (``choices`` argument of the build, then the vehicle file's ``[aero.methods]``),
       keyed ``"component.regime"`` or ``"component"`` (all regimes where that name exists);
    2. a default set by a plugin through ``aerokit_configure_registry`` (``prefer``);
    3. the highest ``priority``; a tie between different methods is an error that names them.
    Methods whose ``applies_to(vehicle)`` is false are not candidates.
    """

    def __init__(self, pm: pluggy.PluginManager):
        self.pm = pm
        self._methods: dict[tuple[Component, Regime], dict[str, ComponentMethod]] = {}
        self._origin: dict[int, str] = {}
        self._preferred: dict[tuple[Component, Regime], str] = {}
        self._state = next(_STATES)

    # ------------------------------------------------------------------ construction
    @classmethod
    def build(cls, plugins: Iterable[object] = (), entry_points: bool = True) -> "MethodRegistry":
        pm = pluggy.PluginManager(hookspecs.PROJECT)
        pm.add_hookspecs(hookspecs)
        if os.environ.get("AEROKIT_TRACE"):
            pm.trace.root.setwriter(lambda msg: sys.stderr.write(f"[aerokit trace] {msg}"))
            pm.enable_tracing()
        if entry_points:
            pm.load_setuptools_entrypoints(ENTRY_POINT_GROUP)
        for p in plugins:
            if not pm.is_registered(p):
                pm.register(p)
        reg = cls(pm)
        reg._collect()
        pm.hook.aerokit_configure_registry(registry=reg)
        return reg

    def _plugin_name(self, plugin: object) -> str:
        name = self.pm.get_name(plugin)
        if name is None or name == str(id(plugin)):  # registered without a name: say what it is
            name = getattr(plugin, "__name__", None) or f"{type(plugin).__module__}.{type(plugin).__qualname__}"
        for dist_plugin, dist in self.pm.list_plugin_distinfo():
            if dist_plugin is plugin:
                return f"{name} ({dist.project_name} {dist.version})"
        return str(name)

    def _collect(self) -> None:
        """Every plugin's methods, through one call of the ``aerokit_methods`` hook (so that pluggy's
        tracing, ``AEROKIT_TRACE=1``, shows it and hook wrappers apply).

        pluggy returns the implementations' non-None results in the reverse of ``get_hookimpls()`` order
        (LIFO, "Collecting results" in the pluggy docs); reversed, that pairs each result with its plugin
        for ``origin`` and adds the methods in registration order.  A plugin returning None provides nothing.
        """
        hook = self.pm.hook.aerokit_methods
        impls = [i for i in hook.get_hookimpls() if not (i.hookwrapper or i.wrapper)]
        results = hook()[::-1]
        if len(results) != len(impls):  # some returned None: find which, to pair the others
            impls = [i for i in impls if i.function() is not None]
        for impl, methods in zip(impls, results):
            origin = self._plugin_name(impl.plugin)
            if isinstance(methods, (str, bytes)) or not isinstance(methods, Iterable):
                raise RegistryError(f"plugin {origin}: aerokit_methods returned {methods!r}, not a list of methods")
            for m in methods:
                self.add(m, origin)

    def add(self, method: ComponentMethod, origin: str = "<direct>") -> None:
        if not isinstance(method, ComponentMethod):
            raise RegistryError(f"plugin {origin} returned {method!r}, not a ComponentMethod instance")
        if not method.name:
            raise RegistryError(f"plugin {origin}: method {method.__class__.__name__} has no name")
        if not isinstance(getattr(method, "component", None), Component):
            raise RegistryError(f"plugin {origin}: method '{method.name}' has no valid component")
        for regime in method.regimes:
            slot = self._methods.setdefault((method.component, regime), {})
            if method.name in slot and slot[method.name] is not method:
                other = self._origin.get(id(slot[method.name]), "?")
                raise RegistryError(
                    f"two methods claim the name '{method.name}' for {method.component.value}/{regime.value}: "
                    f"{slot[method.name].__class__.__name__} from {other} and "
                    f"{method.__class__.__name__} from {origin}"
                )
            slot[method.name] = method
        self._origin[id(method)] = origin
        self._state = next(_STATES)

    def prefer(self, component: Component, regime: Regime, name: str) -> None:
        if name not in self._methods.get((component, regime), {}):
            raise RegistryError(f"prefer: no method '{name}' for {component.value}/{regime.value}")
        self._preferred[(component, regime)] = name
        self._state = next(_STATES)

    # ------------------------------------------------------------------ queries
    def methods(self, component: Component, regime: Regime) -> dict[str, ComponentMethod]:
        return dict(self._methods.get((component, regime), {}))

    def all_methods(self) -> list[ComponentMethod]:
        seen: dict[int, ComponentMethod] = {}
        for slot in self._methods.values():
            for m in slot.values():
                seen[id(m)] = m
        return list(seen.values())

    def origin(self, method: ComponentMethod) -> str:
        return self._origin.get(id(method), "?")

    def get(self, component: Component, regime: Regime, name: str) -> ComponentMethod:
        slot = self._methods.get((component, regime), {})
        if name not in slot:
            avail = ", ".join(sorted(slot)) or "none"
            raise RegistryError(
                f"unknown method '{name}' for {component.value}/{regime.value}; available: {avail}"
            )
        return slot[name]

    def _explicit(self, component: Component, regime: Regime, choices: Mapping[str, str]) -> tuple[str, str] | None:
        key_full, key_comp = f"{component.value}.{regime.value}", component.value
        for key in (key_full, key_comp):
            if key in choices:
                return choices[key], key
        return None

    def select(
        self, component: Component, regime: Regime, vehicle=None, choices: Mapping[str, str] | None = None
    ) -> Selection:
        """Choose the method for (component, regime); ``method`` is None when there is none."""
        merged: dict[str, str] = {}
        if vehicle is not None:
            merged.update(vehicle.aero.methods)
        if choices:
            merged.update(choices)
        for key in merged:
            _parse_key(key)  # validates the key itself
        slot = self._methods.get((component, regime), {})
        candidates = {n: m for n, m in slot.items() if vehicle is None or m.applies_to(vehicle)}
        explicit = self._explicit(component, regime, merged)
        if explicit is not None:
            name, key = explicit
            if name in candidates:
                return Selection(component, regime, candidates[name], f"chosen explicitly ({key} = '{name}')")
            if name in slot:
                raise RegistryError(f"method '{name}' chosen for {key} does not apply to vehicle '{vehicle.name}'")
            if key == f"{component.value}.{regime.value}" or not any(
                name in self._methods.get((component, r), {}) for r in Regime.order()
            ):
                avail = ", ".join(sorted(slot)) or "none"
                raise RegistryError(
                    f"unknown method '{name}' chosen for {key}; available for "
                    f"{component.value}/{regime.value}: {avail}"
                )
            # a component-wide choice that does not exist in this regime: fall through to defaults
        if not candidates:
            return Selection(component, regime, None, "no method registered")
        pref = self._preferred.get((component, regime))
        if pref in candidates:
            return Selection(component, regime, candidates[pref], "plugin default")
        best = max(m.priority for m in candidates.values())
        top = sorted(n for n, m in candidates.items() if m.priority == best)
        if len(top) > 1:
            raise RegistryError(
                f"{component.value}/{regime.value}: methods {', '.join(repr(t) for t in top)} have the same "
                f"priority {best}; choose one in the vehicle file ([aero.methods] "
                f"\"{component.value}.{regime.value}\" = ...) or the call's methods= argument"
            )
        reason = "only method" if len(candidates) == 1 else f"highest priority ({best})"
        return Selection(component, regime, candidates[top[0]], reason)


    def selections(self, component: Component, vehicle, choices: Mapping[str, str] | None = None
                   ) -> tuple[Mapping[Regime, Selection], tuple[Regime, ...]]:
        """``select`` for every regime of ``component`` (a read-only mapping) and the regimes that have a
        method, in ``Regime.order()``.

        Cached by the registry's state (changed by ``add`` and ``prefer``), the vehicle's ``hash`` and its
        ``[aero.methods]``, and ``choices``: a build evaluates every component on every call, and the answer
        depends on nothing else (``applies_to`` is a function of the vehicle).  An error is raised again
        on every call (nothing is cached for it).
        """

        def compute():
            sels = {r: self.select(component, r, vehicle, choices) for r in Regime.order()}
            return MappingProxyType(sels), tuple(r for r in Regime.order() if sels[r].method is not None)

        try:
            key = (self._state, component, vehicle.hash, tuple(sorted(vehicle.aero.methods.items())),
                   tuple(sorted((choices or {}).items())))
            hash(key)
        except TypeError:  # choices that are not strings: the uncached path names the problem
            return compute()
        return _SELECTIONS.get(key, compute)


_REGISTRY: MethodRegistry | None = None


def get_registry() -> MethodRegistry:
    """The process-wide registry from installed entry points (built on first use)."""
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = MethodRegistry.build()
    return _REGISTRY


def reset_registry() -> None:
    """Forget the process-wide registry (the next ``get_registry`` rescans entry points)."""
    global _REGISTRY
    _REGISTRY = None
