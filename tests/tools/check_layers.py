#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Checks that each layer of the library includes only itself and the layers below it
(docs/architecture.md), and that a layer's private headers (src/<layer>/*.hpp) are included only
by that layer. Usage: check_layers.py <source dir>. Exits 1 listing every violation."""
import pathlib
import re
import sys

# layer -> the layers whose headers it may include (itself included)
ALLOWED = {
    "core": {"core"},
    "pipeline": {"core", "pipeline"},
    "io": {"core", "io"},
    "sim": {"core", "io", "sim"},
    "eval": {"core", "pipeline", "io", "eval"},
    "bag": {"core", "pipeline", "bag"},
    "report": {"core", "pipeline", "io", "eval", "report"},
    "ros2": {"core", "pipeline", "io", "bag", "ros2"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def layer_of_include(path):
    """The layer an include names: limo/<layer>/x.hpp (public) or <layer>/x.hpp (private)."""
    parts = path.split("/")
    if parts[0] == "limo" and len(parts) > 2:
        return parts[1], False
    if parts[0] == "limo":  # the umbrella limo/limo.hpp: the common path, for users only
        return "umbrella", False
    if parts[0] in ALLOWED and len(parts) > 1:
        return parts[0], True
    return None, False


def main():
    root = pathlib.Path(sys.argv[1])
    problems = []
    files = [(p, p.relative_to(root / "include" / "limo").parts[0])
             for p in (root / "include" / "limo").glob("*/*.hpp")]
    files += [(p, p.relative_to(root / "src").parts[0]) for p in (root / "src").glob("*/*.[ch]pp")]
    for path, layer in files:
        for inc in INCLUDE.findall(path.read_text()):
            target, private = layer_of_include(inc)
            if target is None:
                continue
            if target == "umbrella":
                problems.append(f"{path}: includes the umbrella {inc}")
            elif target not in ALLOWED[layer]:
                problems.append(f"{path}: layer {layer} includes {inc} (layer {target})")
            elif private and target != layer:
                problems.append(f"{path}: includes another layer's private header {inc}")
            elif private and "include" in path.relative_to(root).parts[:1]:
                problems.append(f"{path}: a public header includes the private {inc}")
    for p in problems:
        print(p)
    print(f"check_layers: {len(files)} files, {len(problems)} violations")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
