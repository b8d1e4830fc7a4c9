"""Each public object documented once, where users import it, and found by any path.

pdegran re-exports its public names from its packages (``pdegran.GranularPDE`` is
``pdegran.models.granular.model.GranularPDE``). The API reference documents each
object once, at its shortest public path (a name in some module's ``__all__``;
otherwise the module that defines it), and :func:`documented_members` tells each
module's page which members those are. A cross-reference to another path of the same
object (``pdegran.models.GranularPDE``, or a name relative to the module it appears
in) is resolved to that place by :func:`resolve_alias`.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from types import ModuleType

from sphinx.pycode import ModuleAnalyzer


def _modules(package: str) -> list[ModuleType]:
    """The package and its public modules (no name starting with an underscore)."""
    root = importlib.import_module(package)
    names = [package] + [
        info.name
        for info in pkgutil.walk_packages(root.__path__, f"{package}.")
        if not any(part.startswith("_") for part in info.name.split("."))
    ]
    return [importlib.import_module(name) for name in names]


def _defined_here(module: ModuleType, name: str, obj) -> bool:
    """Whether `module` defines `name` (a class or function, or documented data)."""
    if inspect.isclass(obj) or inspect.isfunction(obj):
        return getattr(obj, "__module__", None) == module.__name__
    return False


def _documented_data(module: ModuleType) -> set[str]:
    """Module-level names that carry a docstring (``#:`` or one below them)."""
    try:
        docs = ModuleAnalyzer.for_module(module.__name__).find_attr_docs()
    except Exception:  # no source, no documented data
        return set()
    return {name for (scope, name) in docs if scope == ""}


def build(package: str) -> tuple[dict[str, list[tuple[str, str]]], dict[str, str]]:
    """The members each module's page documents, and every path's documented name.

    Returns:
        tuple: ``{module: [(name, kind)]}`` (kind: the autodoc directive, "class",
        "exception", "function" or "data") and ``{path: documented path}`` for
        every path under which a documented object can be reached
    """
    modules = _modules(package)
    module_names = {module.__name__ for module in modules}
    sites: dict[int, list[tuple[str, str]]] = {}  # object -> (module, name) it is at
    exported: dict[int, list[tuple[str, str]]] = {}
    defined: dict[int, tuple[str, str]] = {}
    objects: dict[int, object] = {}
    for module in modules:
        public = set(getattr(module, "__all__", ()))
        data = _documented_data(module)
        for name, obj in vars(module).items():
            if name.startswith("_") or inspect.ismodule(obj):
                continue
            ours = inspect.isclass(obj) or inspect.isfunction(obj)
            if ours and not getattr(obj, "__module__", "").startswith(package):
                continue
            if not ours and name not in data and name not in public:
                continue
            key = id(obj) if ours else id((module.__name__, name))
            if not ours:  # data: one object per place it is documented or exported
                key = _data_key(modules, name, obj)
            objects[key] = obj
            sites.setdefault(key, []).append((module.__name__, name))
            if name in public:
                exported.setdefault(key, []).append((module.__name__, name))
            if _defined_here(module, name, obj) or (not ours and name in data):
                defined.setdefault(key, (module.__name__, name))
    members: dict[str, list[str]] = {module.__name__: [] for module in modules}
    aliases: dict[str, str] = {}
    for key, places in sites.items():
        obj = objects[key]
        own = [defined[key]] if key in defined else []
        if inspect.isclass(obj) or inspect.isfunction(obj):
            candidates = exported.get(key) or own
        else:  # data: where its docstring is
            candidates = own or exported.get(key, [])
        if not candidates:
            continue
        home_module, home_name = min(candidates, key=lambda p: _rank(p, obj))
        if f"{home_module}.{home_name}" in module_names and own:  # a module's name
            home_module, home_name = own[0]
        members[home_module].append((home_name, _kind(obj)))
        home = f"{home_module}.{home_name}"
        for module_name, name in places:
            aliases[f"{module_name}.{name}"] = home
        canonical = ".".join(
            (getattr(obj, "__module__", ""), getattr(obj, "__qualname__", ""))
        )
        aliases.setdefault(canonical, home)
    for module in modules:  # in the order of the source, as autodoc lists them
        if module.__name__ in shadowed(modules):
            members.setdefault(module.__name__, [])
        order = list(vars(module))
        members[module.__name__].sort(key=lambda member: order.index(member[0]))
    return members, aliases


def _kind(obj) -> str:
    """The autodoc directive that documents `obj`."""
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    return "function" if inspect.isfunction(obj) else "data"


def _rank(place: tuple[str, str], obj) -> tuple:
    """Shorter module paths first, then the object's own name (not an alias)."""
    module, name = place
    return (module.count("."), name != getattr(obj, "__name__", name), place)


def _data_key(modules: list[ModuleType], name: str, obj) -> int:
    """One key for a constant under `name`, wherever it is re-exported."""
    return hash(("data", name, id(obj)))


def shadowed(modules: list[ModuleType]) -> set[str]:
    """Modules whose path is also an attribute of their package (a re-exported
    function of the same name, as ``pdegran.analysis.period``): autosummary would
    document the attribute, so their package's page documents them instead."""
    names = set()
    for module in modules:
        parent, _, last = module.__name__.rpartition(".")
        package = importlib.import_module(parent) if parent else None
        if package is not None and getattr(package, last, module) is not module:
            names.add(module.__name__)
    return names


def resolve_alias(aliases: dict[str, str]):
    """A handler of Sphinx's missing-reference event for other paths of an object."""

    def handler(app, env, node, contnode):
        if node.get("refdomain") != "py":
            return None
        target = node["reftarget"].lstrip(".~")
        module, cls = node.get("py:module"), node.get("py:class")
        candidates = [target]
        if module:
            if cls:
                candidates.append(f"{module}.{cls}.{target}")
            candidates.append(f"{module}.{target}")
        # a docstring is written in the module that defines its object
        described = _import(_documented_object(node, module, cls))
        defining = getattr(described, "__module__", None)
        if defining and defining != module:
            candidates.append(f"{defining}.{target}")
        for candidate in candidates:
            home = _home(aliases, candidate)
            if home is None or home == node["reftarget"]:
                continue
            domain = env.get_domain("py")
            found = domain.resolve_any_xref(
                env, node["refdoc"], app.builder, home, node, contnode
            )
            if found:
                return found[0][1]
        if "." not in target:  # a name imported for type checking only: if unique
            homes = {home for home in aliases.values() if home.endswith(f".{target}")}
            if len(homes) == 1:
                domain = env.get_domain("py")
                found = domain.resolve_any_xref(
                    env, node["refdoc"], app.builder, homes.pop(), node, contnode
                )
                if found:
                    return found[0][1]
        return None

    return handler


def _documented_object(node, module: str | None, cls: str | None) -> str:
    """The path of the object whose description holds `node`."""
    parent = node.parent
    while parent is not None:
        if parent.tagname == "desc":
            for signature in parent.children:
                if signature.tagname == "desc_signature" and signature.get("fullname"):
                    return f"{signature['module']}.{signature['fullname']}"
        parent = parent.parent
    return ".".join(part for part in (module, cls) if part)


def _import(path: str):
    """The object at the dotted `path`, or None."""
    parts = path.split(".")
    if not all(parts):
        return None
    for end in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:end]))
        except ImportError:
            continue
        for part in parts[end:]:
            obj = getattr(obj, part, None)
        return obj
    return None


def _home(aliases: dict[str, str], path: str) -> str | None:
    """The documented path of `path`, also for an attribute of an aliased object or
    one that a documented class inherits from a documented base class."""
    parts = path.split(".")
    for end in range(len(parts), 0, -1):
        home = aliases.get(".".join(parts[:end]))
        if home is None:
            continue
        if end == len(parts) - 1:  # an attribute: where is it defined?
            cls = _import(".".join(parts[:end]))
            for base in getattr(cls, "__mro__", ()):
                if parts[-1] in vars(base):
                    owner = aliases.get(f"{base.__module__}.{base.__qualname__}")
                    if base is not cls and owner is not None:
                        return f"{owner}.{parts[-1]}"
                    break
        return ".".join([home, *parts[end:]])
    return None
