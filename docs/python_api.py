#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the Python module's page of the API reference from its docstrings.

    python_api.py OUT.md      (with the built module importable: PYTHONPATH=<build>/python)

Every public name (`batdeck.__all__`, their public methods and properties, and the `sim`
submodule's) must have a docstring of its own, not only pybind11's signature line: the script
lists the ones without and exits 1, as Doxygen's WARN_AS_ERROR does for the C++ headers.
"""

import importlib
import inspect
import re
import sys


def own_doc(obj):
    """The docstring without pybind11's signature lines ("name(arg: type) -> type")."""
    doc = inspect.getdoc(obj) or ""
    lines = []
    for line in doc.splitlines():
        s = line.strip()
        if re.match(r"^(\d+\. )?[A-Za-z_][A-Za-z_0-9]*\(.*\)( -> .*)?$", s):
            continue
        if s == "Overloaded function.":
            continue
        lines.append(line)
    return "\n".join(lines).strip()


def signatures(obj):
    doc = inspect.getdoc(obj) or ""
    return [re.sub(r"^\d+\. ", "", s.strip()) for s in doc.splitlines()
            if re.match(r"^(\d+\. )?[A-Za-z_][A-Za-z_0-9]*\(.*\)( -> .*)?$", s.strip())]


def public_members(cls):
    """The class's own public members (not those inherited from pybind11's base classes)."""
    is_enum = hasattr(cls, "__members__")
    for name, member in sorted(vars(cls).items()):
        if name.startswith("_"):
            continue
        if is_enum and name in ("name", "value"):
            continue  # pybind11's enum properties
        yield name, member


def main():
    out_path = sys.argv[1]
    mod = importlib.import_module("batdeck")
    missing = []
    md = ["# Python module {#api_python}", "",
          f"`import batdeck` (version {getattr(mod, '__version__', '?')}): "
          "the same C++ code, the same bits. Generated from the module's docstrings.", ""]
    doc = own_doc(mod)
    if doc:
        md += [doc, ""]

    def describe(qualname, obj, level):
        text = own_doc(obj)
        if not text:
            missing.append(qualname)
        md.append(f"{'#' * level} {qualname}")
        md.append("")
        for s in signatures(obj):
            md.append(f"    {s}")
        if signatures(obj):
            md.append("")
        md.append(text or "(undocumented)")
        md.append("")

    namespaces = [("batdeck", mod, list(getattr(mod, "__all__", [])))]
    sim = getattr(mod, "sim", None)
    if sim is not None and inspect.ismodule(sim):
        namespaces.append(("batdeck.sim", sim,
                           [n for n in dir(sim) if not n.startswith("_")]))
    for prefix, ns, names in namespaces:
        for name in names:
            obj = getattr(ns, name)
            if inspect.ismodule(obj):
                continue
            describe(f"{prefix}.{name}", obj, 2)
            if inspect.isclass(obj):
                for mname, member in public_members(obj):
                    if isinstance(member, (int, float, str)) or type(member) is type(obj):
                        continue  # enum values and constants: named by their class's doc
                    describe(f"{prefix}.{name}.{mname}", member, 3)
    with open(out_path, "w", encoding="utf-8") as f:
        f.write("\n".join(md) + "\n")
    if missing:
        for q in missing:
            print(f"{out_path}: warning: {q} has no docstring", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
