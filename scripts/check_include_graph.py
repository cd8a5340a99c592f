#!/usr/bin/env python3
"""The include graph of the library areas against the layering CMake declares.

Each area (libsrc/<area>, solvers/) is a static library whose DEPS in the top-level CMakeLists.txt
(`snaprom_area(<name> DIR <dir> DEPS ...)`) say which areas it may use. This script parses every
`#include "<area>/<file>.h"` in the areas' sources and fails when
  * a file includes a header of an area that is not among its area's (transitive) DEPS, i.e. an
    include from a lower area to a higher one or a sideways one CMake does not link;
  * the file-level include graph has a cycle;
  * an include names a header that does not exist;
  * an area includes a third-party header (Spectra, nlohmann-json, HDF5, matio, Ceres, OpenMP)
    without naming its CMake target in its own DEPS (getting it only through another area).
  * a public header (installed) includes a header of a detail/ folder (not installed).
DEPS on areas that no file of the area includes are listed as notes (not failures).
tools/ and python/ sit above every area and are only checked for missing headers and cycles.
Usage: check_include_graph.py [SOURCE_DIR] [--print] (--print lists the area graph).
"""
import os
import re
import sys


def cmake_areas(root):
    text = open(os.path.join(root, "CMakeLists.txt")).read()
    areas = {}
    for m in re.finditer(r"snaprom_area\(\s*(\w+)\s+DIR\s+(\S+)\s+DEPS([^)]*)\)", text):
        name, folder, deps = m.group(1), m.group(2), m.group(3).split()
        areas[name] = (folder, [d[len("snaprom_"):] for d in deps if d.startswith("snaprom_")])
        areas[name] += ([d for d in deps if not d.startswith("snaprom_")],)
    return areas


def closure(areas):
    out = {}

    def visit(a, seen):
        for d in areas[a][1]:
            if d not in seen:
                seen.add(d)
                visit(d, seen)
        return seen

    for a in areas:
        out[a] = visit(a, set())
    return out


INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
SYSTEM_INCLUDE = re.compile(r'^\s*#\s*include\s+<([^>]+)>', re.M)
# Third-party header prefix -> the CMake target (or variable) an area must name to include it.
PACKAGES = [("Spectra/", "Spectra::Spectra"), ("nlohmann/", "nlohmann_json::nlohmann_json"),
            ("hdf5.h", "${SNAPROM_HDF5_TARGET}"), ("matio.h", "${SNAPROM_MATIO_TARGET}"),
            ("ceres/", "Ceres::ceres"), ("omp.h", "OpenMP::OpenMP_CXX")]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    root = os.path.abspath(args[0] if args else os.path.join(os.path.dirname(__file__), ".."))
    areas = cmake_areas(root)
    if not areas:
        print("no snaprom_area(...) in CMakeLists.txt")
        return 2
    allowed = closure(areas)
    folder_area = {v[0]: name for name, v in areas.items()}
    # Include roots: libsrc/ ("core/x.h"), the repository root ("solvers/x.h"), the file's folder.
    def resolve(path, inc):
        for base in (os.path.dirname(path), os.path.join(root, "libsrc"), root):
            p = os.path.normpath(os.path.join(base, inc))
            if os.path.isfile(p):
                return p
        return None

    def area_of(path):
        rel = os.path.relpath(path, root)
        for folder, name in folder_area.items():
            if rel.startswith(folder + os.sep):
                return name
        top = rel.split(os.sep)[0]
        return top if top in ("tools", "python") else None

    files = []
    for top in [v[0] for v in areas.values()] + ["tools", "python/src"]:
        d = os.path.join(root, top)
        if not os.path.isdir(d):
            continue
        for dirpath, _, names in os.walk(d):
            files += [os.path.join(dirpath, n) for n in names if n.endswith((".h", ".cc", ".hpp"))]
    errors = []
    graph = {}
    area_edges = set()
    for f in sorted(files):
        src = open(f, encoding="utf-8", errors="replace").read()
        a = area_of(f)
        graph[f] = []
        if a in areas:
            for inc in SYSTEM_INCLUDE.findall(src):
                for prefix, target in PACKAGES:
                    if inc.startswith(prefix) and target not in areas[a][2]:
                        errors.append(f"{os.path.relpath(f, root)}: #include <{inc}>: {target} is not in "
                                      f"the DEPS of {a} (it comes only through another area)")
        for inc in INCLUDE.findall(src):
            target = resolve(f, inc)
            if target is None:
                errors.append(f"{os.path.relpath(f, root)}: #include \"{inc}\" names no file")
                continue
            graph[f].append(target)
            if (f.endswith(".h") and a in areas and os.sep + "detail" + os.sep in target
                    and os.sep + "detail" + os.sep not in f):
                errors.append(f"{os.path.relpath(f, root)}: #include \"{inc}\": a public (installed) header "
                              "includes a detail/ header, which is not installed")
            b = area_of(target)
            if b is None or a is None or a == b:
                continue
            area_edges.add((a, b))
            if a in areas and b not in allowed[a]:
                if b in ("tools", "python"):
                    why = "the library includes a front end"
                elif a in allowed.get(b, set()):
                    why = f"{b} is above {a} ({b} depends on {a}): a lower area includes a higher one"
                else:
                    why = f"{b} is not among {a}'s CMake DEPS"
                errors.append(f"{os.path.relpath(f, root)}: #include \"{inc}\": {why}")
    # Cycles in the file graph (iterative DFS).
    state = {}
    for start in graph:
        if state.get(start):
            continue
        stack = [(start, iter(graph[start]))]
        state[start] = 1
        path = [start]
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
                continue
            s = state.get(nxt, 0)
            if s == 1:
                cyc = path[path.index(nxt):] + [nxt]
                errors.append("include cycle: " + " -> ".join(os.path.relpath(c, root) for c in cyc))
            elif s == 0:
                state[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(graph.get(nxt, []))))
    notes = [f"note: {a} DEPS on {d} but includes none of its headers" for a in sorted(areas)
             for d in areas[a][1] if (a, d) not in area_edges]
    if "--print" in sys.argv:
        for a in sorted({x for e in area_edges for x in e}):
            print(f"{a:8s} -> " + ", ".join(sorted(b for (x, b) in area_edges if x == a)))
    for e in notes + errors:
        print(e)
    print(f"include graph: {len(files)} files, {len(area_edges)} area edges, {len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
