"""Imports made cheap: public names imported when first used, and deferred modules.

``fcgrasp`` and ``executor`` both export names whose modules pull in trimesh,
shapely, Pinocchio or PyBullet; each package's ``__init__`` gets its module-level
``__getattr__`` and ``__dir__`` from :func:`lazy_exports` (PEP 562).

:func:`defer_imports` is for modules that libraries import at module level but a
command never uses (issue 17): SciPy's array-API layer copies NumPy's whole
namespace and so imports ``numpy.f2py`` and ``numpy.testing``, trimesh imports
``scipy.ndimage`` for its voxels. A deferred module's ``import`` statement
succeeds at once; its code runs when one of its names is first used, so nothing
changes for code that does use it, and nothing is run for code that does not.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib import import_module
from importlib.machinery import ModuleSpec, SourceFileLoader, SourcelessFileLoader
from types import ModuleType


def lazy_exports(
    package: str, modules: dict[str, str]
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``: each name of ``modules`` (name →
    module) is imported from its module on first use and then kept in the package."""
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str):
        module = modules.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted({*namespace, *namespace["__all__"]})

    return __getattr__, __dir__


def defer_imports(names: tuple[str, ...]) -> None:
    """Defer the modules ``names`` (those not imported yet) for the rest of the process.

    An ``import`` of one gives a module object whose code has not run; the first look-up
    of a name it lacks (an attribute, ``from m import x``, ``__path__`` for a submodule)
    runs its code in that same object, which then is the module as usual. A module
    imported with ``from package import module`` is deferred too; ``from module import
    name`` uses a name at once and so runs it. Only Python modules are deferred, not
    compiled extension modules.
    """
    pending = {name for name in names if name not in sys.modules}
    if pending:
        sys.meta_path.insert(0, _DeferringFinder(pending))


class _DeferringFinder:
    """Finds each module of ``names`` once, as a :class:`_Deferred` one; leaves when done.

    A meta path finder and a loader need no base class (importlib.abc would import
    importlib.resources and tempfile, 10 ms of every command's start)."""

    def __init__(self, names: set[str]) -> None:
        self.names = names

    def find_spec(self, name: str, path=None, target=None) -> ModuleSpec | None:
        if name not in self.names:
            return None
        self.names.discard(name)
        if not self.names:
            sys.meta_path.remove(self)
        real = _real_spec(name, path, target)
        if real is None or not isinstance(real.loader, (SourceFileLoader, SourcelessFileLoader)):
            return real  # an extension module's object can only be made by its own loader
        return ModuleSpec(name, _DeferredLoader(real), origin=real.origin)


def _real_spec(name: str, path, target) -> ModuleSpec | None:
    """The spec the other finders give ``name``."""
    for finder in sys.meta_path:
        find = getattr(finder, "find_spec", None)
        spec = None if find is None else find(name, path, target)
        if spec is not None:
            return spec
    return None


class _DeferredLoader:
    """Makes the import system's module a :class:`_Deferred` of ``real`` (its true spec)."""

    def __init__(self, real: ModuleSpec) -> None:
        self.real = real

    def create_module(self, spec: ModuleSpec) -> ModuleType:
        return _Deferred(spec.name)

    def exec_module(self, module: ModuleType) -> None:
        if self.real.origin is not None:
            module.__file__ = self.real.origin
        # Set last: the import system's own look-ups on the new module must not run it.
        module._deferred_spec = self.real


class _Deferred(ModuleType):
    """A module imported but not run: it runs at the first look-up of a name it lacks."""

    def __getattr__(self, name: str):
        real = self.__dict__.pop("_deferred_spec", None)
        if real is None:  # not armed yet, or already run: a name it really lacks
            raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")
        self.__class__ = ModuleType
        self.__spec__, self.__loader__, self.__package__ = real, real.loader, real.parent
        if real.submodule_search_locations is not None:
            self.__path__ = list(real.submodule_search_locations)
        real.loader.exec_module(self)
        return getattr(self, name)
