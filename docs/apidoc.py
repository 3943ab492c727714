"""Build the API reference from the docstrings with pdoc: ``python docs/apidoc.py OUT_DIR`` (``make docs``).

Every pdoc warning (a name in ``__all__`` that does not resolve, a module that cannot be imported, a broken
docstring) is an error, so the reference cannot silently lose a page.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
import warnings
from pathlib import Path

# The one known warning, and why it is not a defect: a NamedTuple's generated __new__ keeps the string
# annotations of its fields (``from __future__ import annotations``) without the namespace of the module that
# defines them, so pdoc cannot evaluate them there; the fields and their types are documented all the same.
UNRESOLVED = re.compile(r"Error parsing type annotation ForwardRef\('[^']*'\) for (ark(?:\.\w+)+)\.__init__\. "
                        r"Import of \w+ failed")


def _namedtuple(dotted: str) -> bool:
    module_name, _, attr = dotted.rpartition(".")
    cls = getattr(importlib.import_module(module_name), attr, None)
    return isinstance(cls, type) and issubclass(cls, tuple) and hasattr(cls, "_fields")


def _known(message: str) -> bool:
    match = UNRESOLVED.match(message)
    return match is not None and _namedtuple(match.group(1))


def main(out: Path) -> int:
    """Write the HTML reference for ``ark`` and its submodules into ``out``; 1 on any warning."""
    import pdoc
    import pdoc.render

    import ark

    packages = [ark, *(importlib.import_module(m.name) for m in pkgutil.walk_packages(ark.__path__, "ark.") if m.ispkg)]
    for package in packages:  # packages import their public names lazily: bind them so pdoc sees them
        for name in getattr(package, "__all__", ()):
            setattr(package, name, getattr(package, name))
    pdoc.render.configure(docformat="restructuredtext", footer_text=f"ark {ark.__version__}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # the top-level modules by name (the package's __all__ lists its public names, not its submodules);
        # pdoc walks each subpackage itself. __main__ is left out: importing it would start the CLI.
        modules = ["ark", *(m.name for m in pkgutil.iter_modules(ark.__path__, "ark.") if m.name != "ark.__main__")]
        pdoc.pdoc(*modules, output_directory=out)
    problems = [w for w in caught if not _known(str(w.message))]
    for w in problems:
        print(f"apidoc: error: {w.message}", file=sys.stderr)
    if problems:
        return 1
    print(f"wrote {out / 'index.html'} ({sum(1 for _ in out.rglob('*.html'))} pages)")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/api")))
