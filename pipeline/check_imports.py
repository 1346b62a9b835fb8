#!/usr/bin/env python3
"""Fails if a module of the hysph crate imports one that imports it back (docs/architecture.md).

Reads every .rs file under src/ (main.rs, the binary, aside), resolves each `crate::` and `super::` path
in it (in `use` declarations, braces expanded, and inline in code) to the module file it names, and then,
for every folder of the crate (src/ itself, src/sph, src/sph/forces, ...), builds the graph of its
immediate children: a child is a file (its mod.rs aside) or a sub-folder, and child A depends on child B
when a file under A names an item under B. A folder's mod.rs is a child of its own (`mod.rs`) too, so a
submodule that uses what its parent defines, while the parent uses the submodule, is a cycle. Declaring
`mod x;` or re-exporting with `pub use` is not a dependency of the parent on x (re-exports only rename).
The crate's top-level modules also have an order, LAYERS (docs/architecture.md, "Layers"): a module may
import only modules below it. Every cycle and every upward import found is printed with the file and line of one use per edge; the exit code is 1 if there are
any, 2 if the script cannot read the tree.

Usage: python3 pipeline/check_imports.py [SRC]     (SRC defaults to the src/ beside this script's folder)
"""

import itertools
import re
import sys
from pathlib import Path

# Comments, strings (raw ones too) and char literals, in one pass so that neither hides in the other.
LEXEME = re.compile(r"""//[^\n]*|/\*.*?\*/|r(#*)".*?"\1|b?"(?:\\.|[^"\\])*"|'(?:\\.|[^'\\])'""", re.S)
USE = re.compile(r"\b(pub(?:\([^)]*\))?\s+)?use\s+([^;]+);")
INLINE = re.compile(r"(?<![\w:])((?:crate|super|self|[a-z_][a-z0-9_]*)(?:::\w+)+)")


def code_of(text: str) -> str:
    """The text with comments blanked (their line breaks kept) and strings and chars emptied."""

    def blank(m):
        t = m.group(0)
        # Same length, line breaks kept, so offsets and line numbers stay those of the file.
        return re.sub(r"[^\n]", " ", t) if t.startswith("/") else '"' + " " * (len(t) - 2) + '"'

    return LEXEME.sub(blank, text)


def module_of(src: Path, file: Path) -> list:
    """The module path of a file: src/sph/fields/mod.rs -> ['sph', 'fields']."""
    parts = list(file.relative_to(src).with_suffix("").parts)
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return parts


def expand(tree: str) -> list:
    """`a::{b, c::{d, e}}` -> ['a::b', 'a::c::d', 'a::c::e'] (aliases and globs dropped)."""
    tree = re.sub(r"\s+", "", tree)

    def split_top(s):
        depth, cur, out = 0, "", []
        for ch in s:
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            if ch == "," and depth == 0:
                out.append(cur)
                cur = ""
            else:
                cur += ch
        if cur:
            out.append(cur)
        return out

    def walk(prefix, s):
        if "{" in s:
            head, _, rest = s.partition("{")
            inner = rest[: rest.rfind("}")]
            paths = []
            for part in split_top(inner):
                paths += walk(prefix + head, part)
            return paths
        s = s.split("as")[0] if re.search(r"\bas\b", s) else s
        s = re.sub(r"::\*$|::self$", "", s)
        return [prefix + s] if s != "self" else [prefix.rstrip(":")]

    return walk("", tree)


def is_module(src: Path, module: list) -> bool:
    d = src.joinpath(*module) if module else src
    return bool(module) and (d.with_suffix(".rs").is_file() or (d / "mod.rs").is_file())


def inline_spans(text: str) -> list:
    """(start, end) of every inline `mod name { ... }` block (e.g. `mod tests`) in a file's text."""
    spans = []
    for m in re.finditer(r"\bmod\s+\w+\s*\{", text):
        depth, i = 0, m.end() - 1
        while i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            if depth == 0:
                break
            i += 1
        spans.append((m.start(), i))
    return spans


def resolve(src: Path, here: list, path: str, inline: int = 0):
    """The module (list of names) of the deepest existing module file that `path` names, from module
    `here` (from inside `inline` nested inline modules of its file); None if it leaves the crate or
    names nothing in it."""
    segs = path.split("::")
    if inline and segs[0] != "crate":
        # Inside `mod tests { .. }` (depth `inline`), `self` and the first `inline` supers name items of
        # the file itself; a relative path names the inline module's own items or an outside crate.
        supers = len(segs) - len(list(itertools.dropwhile(lambda x: x == "super", segs)))
        if supers < inline:
            return list(here) if supers or segs[0] == "self" else None
        segs = segs[inline:]
        if not segs:
            return list(here)
        if segs[0] != "super":
            segs = ["self"] + segs
    if segs[0] == "crate":
        base, segs = [], segs[1:]
    elif segs[0] == "super":
        base = list(here)
        while segs and segs[0] == "super":
            if not base:
                return None
            base.pop()
            segs = segs[1:]
    elif segs[0] == "self":
        base, segs = list(here), segs[1:]
    elif is_module(src, here + [segs[0]]):
        # A path from a child module of this one, as in `use sampling::x` or `sampling::prepare(..)`.
        base = list(here)
    else:
        return None
    mod = list(base)
    for s in segs:
        cand = mod + [s]
        if is_module(src, cand):
            mod = cand
        else:
            # An item a module re-exports (`pub use child::Item`) belongs to the module it comes from.
            return REEXPORTS.get(tuple(mod), {}).get(s, mod)
    return mod


REEXPORTS = {}

# The crate's top-level modules, top first (docs/architecture.md, "Layers").
LAYERS = ["cli", "lab", "pipeline", "scene", "preview", "io", "whitewater", "surface", "ocean", "rigid", "sph", "geometry"]


def collect_reexports(src: Path):
    """Fills REEXPORTS: module -> {name: module it comes from} for every `pub use` of a crate path."""
    for file in sorted(src.rglob("*.rs")):
        here = module_of(src, file)
        text = code_of(file.read_text())
        for m in USE.finditer(text):
            if not m.group(1):
                continue
            for p in expand(m.group(2)):
                name = re.split(r"\bas\b", p)[-1].split("::")[-1]
                to = resolve(src, here, p)
                if to is not None and to != here:
                    REEXPORTS.setdefault(tuple(here), {})[name] = to


def scan(src: Path):
    """(from module, to module, file, line) for every crate-internal path in the library's files."""
    edges = []
    for file in sorted(src.rglob("*.rs")):
        if file.relative_to(src).as_posix() == "main.rs":
            continue
        here = module_of(src, file)
        # A file's own module is `here` for super:: and self:: (a mod.rs's super is its parent folder).
        text = code_of(file.read_text())
        reexports = set()
        spans = inline_spans(text)

        def depth(pos):
            return sum(1 for a, b in spans if a < pos < b)

        for m in USE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            for p in expand(m.group(2)):
                to = resolve(src, here, p, depth(m.start()))
                if to is None:
                    continue
                if m.group(1):
                    # `pub use child::Item` in a parent only renames; it is not a dependency.
                    reexports.add((tuple(to), line))
                    continue
                edges.append((here, to, file, line))
        for m in INLINE.finditer(USE.sub(lambda u: re.sub(r"[^\n]", " ", u.group(0)), text)):
            line = text.count("\n", 0, m.start()) + 1
            to = resolve(src, here, m.group(1), depth(m.start()))
            if to is not None:
                edges.append((here, to, file, line))
    return edges


def child_of(folder: list, module: list, is_mod_rs_of: bool):
    """The child of `folder` that `module` lies under, '' for the folder's own mod.rs, None if outside."""
    if module[: len(folder)] != folder:
        return None
    rest = module[len(folder):]
    if not rest:
        return "mod.rs" if is_mod_rs_of else None
    return rest[0]


def cycles(graph: dict) -> list:
    """Every elementary cycle's nodes, found once each by a depth-first search from each node."""
    found, seen = [], set()
    for start in sorted(graph):
        stack = [(start, [start])]
        while stack:
            node, path = stack.pop()
            for nxt in sorted(graph.get(node, {})):
                if nxt == start:
                    key = frozenset(path)
                    if key not in seen:
                        seen.add(key)
                        found.append(path + [start])
                elif nxt not in path and nxt > start:
                    stack.append((nxt, path + [nxt]))
    return found


def self_test() -> int:
    """The check finds a planted cycle (a -> b -> a, and a child using its parent's item) and passes the
    same tree with the cycle broken."""
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        (src / "a").mkdir(parents=True)
        (src / "lib.rs").write_text("pub mod a;\npub mod b;\n")
        (src / "a" / "mod.rs").write_text("pub mod x;\npub use x::X;\npub struct Top;\n")
        (src / "a" / "x.rs").write_text("use crate::b::B;\npub struct X(B);\n")
        # The use of a after a string that looks like a comment opener must still count.
        (src / "b.rs").write_text('pub struct B;\nconst G: &str = "src/*.rs";\nfn f() -> crate::a::X { todo!() }\n')

        def run():
            return subprocess.run([sys.executable, __file__, str(src)], capture_output=True, text=True)

        planted = run()
        cyc = planted.returncode == 1 and "import cycle in src: a -> b -> a" in planted.stdout
        (src / "b.rs").write_text("pub struct B;\n")
        (src / "a" / "x.rs").write_text("use super::Top;\npub struct X(Top);\n")
        (src / "a" / "mod.rs").write_text("pub mod x;\npub struct Top;\nfn g(_: x::X) {}\n")
        parent = run()
        child = parent.returncode == 1 and "import cycle in src/a: mod.rs -> x -> mod.rs" in parent.stdout
        (src / "a" / "mod.rs").write_text("pub mod x;\npub struct Top;\n")
        clean = run().returncode == 0
    ok = cyc and child and clean
    print(f"check_imports self-test: planted cycle {'found' if cyc else 'MISSED'}, parent-child cycle "
          f"{'found' if child else 'MISSED'}, acyclic tree {'passes' if clean else 'FAILS'}")
    return 0 if ok else 1


def main() -> int:
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "src"
    if not (src / "lib.rs").is_file():
        print(f"check_imports: {src}/lib.rs not found", file=sys.stderr)
        return 2
    collect_reexports(src)
    edges = scan(src)
    folders = sorted({tuple(module_of(src, f))[: len(module_of(src, f))] for f in src.rglob("mod.rs")})
    folders = [[]] + [list(f) for f in folders]
    bad = 0
    for folder in folders:
        graph = {}
        for here, to, file, line in edges:
            a = child_of(folder, here, file.name in ("mod.rs", "lib.rs") and here == folder)
            b = child_of(folder, to, to == folder)
            if a is None or b is None or a == b:
                continue
            graph.setdefault(a, {}).setdefault(b, (file, line))
        name = "src" if not folder else "src/" + "/".join(folder)
        for cyc in cycles(graph):
            bad += 1
            print(f"import cycle in {name}: {' -> '.join(cyc)}")
            for a, b in zip(cyc, cyc[1:]):
                file, line = graph[a][b]
                print(f"  {a} -> {b}: {file.relative_to(src.parent)}:{line}")
    upward = {}
    for here, to, file, line in edges:
        a, b = child_of([], here, False), child_of([], to, False)
        if a in LAYERS and b in LAYERS and LAYERS.index(a) > LAYERS.index(b):
            upward.setdefault((a, b), (file, line))
    for (a, b), (file, line) in sorted(upward.items()):
        bad += 1
        print(f"upward import: {a} uses {b}, which is above it: {file.relative_to(src.parent)}:{line}")
    missing = sorted(p.stem if p.is_file() else p.name for p in src.iterdir()
                     if p.name not in ("lib.rs", "main.rs") and (p.suffix == ".rs" or p.is_dir())
                     and (p.stem if p.is_file() else p.name) not in LAYERS)
    # (A tree with none of the crate's modules, as the self-test's, has no layers to keep.)
    for m in missing if any((src / m).exists() or (src / f"{m}.rs").exists() for m in LAYERS) else []:
        bad += 1
        print(f"module {m} has no layer: add it to LAYERS here and to docs/architecture.md")
    if bad:
        print(f"check_imports: {bad} import cycle(s), upward import(s) or unplaced module(s); docs/architecture.md gives the layers", file=sys.stderr)
        return 1
    print(f"check_imports: no import cycles among {len(folders)} folders of {src}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
