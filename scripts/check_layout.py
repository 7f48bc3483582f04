#!/usr/bin/env python3
"""The layout rules of docs/architecture.md, checked on every crate under crates/:

- no Rust source file over MAX_LINES lines;
- no import cycle between the modules of a crate.

A module is a file (`x.rs`, or `x/mod.rs` for a folder). Module A depends on module B when A's
code names a path into B: `crate::b::...`, `super::b::...`, or a child module by its bare name.
`mod x;` declarations and the re-exports of a folder's root (`pub use` / `pub(crate) use` lines
in `lib.rs` or `mod.rs`) are the folder's table of contents, not dependencies. Inline test
modules at the end of a file (`#[cfg(test)] mod tests { ... }`) are left out.

    python3 scripts/check_layout.py            # check crates/
    python3 scripts/check_layout.py --self-test

Exit 0 when the rules hold, 1 with one line per violation otherwise.
"""
import os
import re
import sys
import tempfile

MAX_LINES = 600

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def module_of(src_dir, path):
    """Module path (tuple of names) of a file under a crate's src/."""
    rel = os.path.relpath(path, src_dir).replace(os.sep, "/")
    parts = rel[:-3].split("/")
    if parts[-1] in ("lib", "main", "mod"):
        parts = parts[:-1]
    return tuple(parts)


def strip_code(text):
    """The code without comments, string literals and trailing inline test modules."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r'r(#*)".*?"\1', '""', text, flags=re.S)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text, flags=re.S)
    text = re.sub(r"'(\\.|[^'\\])'", "' '", text)
    text = re.sub(r"//[^\n]*", "", text)
    m = re.search(r"#\[cfg\(test\)\]\s*(pub(\([a-z]+\))?\s+)?mod\s+" + IDENT + r"\s*\{", text)
    if m:
        text = text[: m.start()]
    return text


def expand_use(tree):
    """`a::{b, c::{d}}` into ['a::b', 'a::c::d']."""
    tree = tree.strip()
    m = re.match(r"^(.*?)\{(.*)\}$", tree, flags=re.S)
    if not m:
        return [tree]
    prefix, inner = m.group(1), m.group(2)
    items, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += ch
    items.append(cur)
    out = []
    for it in items:
        if it.strip():
            out.extend(expand_use(prefix + it.strip()))
    return out


def paths_in(code, is_root):
    """Every path a file's code names (as strings `a::b::c`)."""
    paths = []
    uses = list(re.finditer(r"(?m)^\s*(pub(\([a-z]+\))?\s+)?use\s+([^;]+);", code))
    for m in uses:
        if is_root and m.group(1):
            continue  # a re-export of the folder's root: its table of contents
        paths.extend(expand_use(m.group(3)))
    rest = code
    for m in reversed(uses):
        rest = rest[: m.start()] + rest[m.end():]
    rest = re.sub(r"(?m)^\s*(pub(\([a-z]+\))?\s+)?mod\s+" + IDENT + r"\s*;", "", rest)
    for m in re.finditer(r"(?<![A-Za-z0-9_:])((?:" + IDENT + r"::)+" + IDENT + r")", rest):
        paths.append(m.group(1))
    return paths


def resolve(path, here, is_dir_root, modules):
    """The module a path points into, or None (another crate, std, a local item)."""
    segs = [s.strip() for s in path.split("::") if s.strip()]
    if not segs:
        return None
    if segs[0] == "crate":
        base, segs = (), segs[1:]
    elif segs[0] == "super":
        # `super` of a folder root (mod.rs) is the folder's parent; of a file, its folder.
        base = here[:-1]
        segs = segs[1:]
        while segs and segs[0] == "super":
            base, segs = base[:-1], segs[1:]
    elif segs[0] == "self":
        base, segs = here, segs[1:]
    elif is_dir_root and here + (segs[0],) in modules:
        base = here
    else:
        return None
    target = base
    for s in segs:
        if target + (s,) in modules:
            target = target + (s,)
        else:
            break
    return target


def crate_graph(src_dir):
    files = {}
    for root, _, names in os.walk(src_dir):
        if os.path.relpath(root, src_dir).split(os.sep)[0] == "bin":
            continue
        for n in names:
            if n.endswith(".rs"):
                p = os.path.join(root, n)
                files[module_of(src_dir, p)] = p
    modules = set(files)
    graph = {m: set() for m in modules}
    for mod, path in files.items():
        base = os.path.basename(path)
        is_dir_root = base in ("lib.rs", "main.rs", "mod.rs")
        with open(path, encoding="utf-8") as f:
            code = strip_code(f.read())
        for p in paths_in(code, is_dir_root):
            t = resolve(p, mod, is_dir_root, modules)
            if t is not None and t != mod:
                graph[mod].add(t)
    return files, graph


def cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def name(mod):
    return "::".join(("crate",) + mod)


def check(crates_dir):
    problems = []
    for crate in sorted(os.listdir(crates_dir)):
        cdir = os.path.join(crates_dir, crate)
        if not os.path.isdir(cdir):
            continue
        for root, _, names in os.walk(cdir):
            if "target" in root.split(os.sep):
                continue
            for n in sorted(names):
                if n.endswith(".rs"):
                    p = os.path.join(root, n)
                    with open(p, encoding="utf-8") as f:
                        lines = sum(1 for _ in f)
                    if lines > MAX_LINES:
                        problems.append(f"{p}: {lines} lines (at most {MAX_LINES})")
        src = os.path.join(cdir, "src")
        if os.path.isdir(src):
            _, graph = crate_graph(src)
            for comp in cycles(graph):
                problems.append(
                    f"{crate}: import cycle between " + ", ".join(name(m) for m in comp)
                )
    return problems


def self_test():
    """The check finds a cycle and a long file it is given, and accepts a clean tree."""
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "crates", "demo", "src")
        os.makedirs(os.path.join(src, "folder"))

        def write(rel, text):
            with open(os.path.join(src, rel), "w", encoding="utf-8") as f:
                f.write(text)

        write("lib.rs", "mod a;\nmod b;\nmod folder;\npub use a::A;\n")
        write("a.rs", "use crate::b::B;\n// crate::b::in_a_comment\npub struct A;\n")
        write("b.rs", 'pub struct B;\nconst S: &str = "crate::a::in_a_string";\n')
        write("folder/mod.rs", "mod x;\nmod y;\npub use x::X;\nuse y::Y;\n")
        write("folder/x.rs", "use super::y::Y;\npub struct X;\n#[cfg(test)]\nmod tests {\n    use super::*;\n    use crate::folder::X;\n}\n")
        write("folder/y.rs", "pub struct Y;\n")
        clean = check(os.path.join(d, "crates"))
        assert clean == [], clean
        write("b.rs", "pub struct B(crate::a::A);\n")
        write("folder/y.rs", "pub struct Y(super::Z);\npub struct Z;\n")
        write("folder/mod.rs", "mod x;\nmod y;\nuse y::Y;\npub struct Z;\nfn f(_: super::a::A) {}\n")
        found = check(os.path.join(d, "crates"))
        assert any("crate::a, crate::b" in p for p in found), found
        assert any("crate::folder, crate::folder::y" in p for p in found), found
        write("a.rs", "\n" * (MAX_LINES + 1))
        found = check(os.path.join(d, "crates"))
        assert any("a.rs: 601 lines" in p for p in found), found
    print("check_layout self-test: ok")


def main():
    if "--self-test" in sys.argv:
        self_test()
        return 0
    here = os.path.dirname(os.path.abspath(__file__))
    problems = check(os.path.join(here, "..", "crates"))
    for p in problems:
        print(p)
    if problems:
        return 1
    print("layout: every file within", MAX_LINES, "lines, no import cycle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
