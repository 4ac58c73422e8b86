#!/usr/bin/env python3
"""Lists the C++ function definitions longer than a limit (default 80 lines, issue 11's "no
function over about 80 lines"), longest first, as `LINES FILE:LINE NAME`.

Usage: scripts/function_lengths.py [--max N] PATH...   (files or folders of .cpp/.hpp)
Exit status 1 when some function is longer than N lines, 0 otherwise, 2 on bad arguments.

A length counts the lines from the opening to the closing brace of the body, both included
(clang-tidy's readability-function-size counts one fewer). Lambdas and local classes count
toward the function holding them. The scan is textual (comments and literals blanked, braces
matched), not a compiler's: a constructor whose member initialisers use braces is not seen;
clang-tidy -checks='-*,readability-function-size' is the exact check where it can run.
"""
import argparse
import os
import re
import sys

KEYWORDS = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof", "static_assert"}


def blank_comments_and_literals(src):
    """The source with comments, string and character literals replaced by spaces (newlines
    kept), so that braces in them are not counted and line numbers stay right."""
    out, i, n = [], 0, len(src)
    while i < n:
        if src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
        elif src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif src.startswith('R"', i) and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', src[i:])
            if not m:
                out.append(src[i])
                i += 1
                continue
            j = src.find(")" + m.group(1) + '"', i)
            j = n if j < 0 else j + len(m.group(1)) + 2
        elif src[i] in "\"'" and not (src[i] == "'" and i > 0 and src[i - 1].isalnum()):  # 1'000: a digit separator
            j = i + 1
            while j < n and src[j] != src[i] and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            j += 1
        else:
            out.append(src[i])
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", src[i:j]))
        i = j
    return "".join(out)


def function_name(head):
    """The function a block head (the text between the previous ; { } and this {) defines, or
    None when the block is no function body (namespace, class, initialiser, lambda)."""
    head = re.sub(r"^\s*#.*$", "", head, flags=re.M).strip()  # preprocessor lines before it
    if not head.endswith(")") and not re.search(r"\)\s*(const|noexcept|override|final|->[^=]*)(\s+\w+)*\s*$", head):
        if not re.search(r"\)\s*:\s*[\w:]+\s*\(", head):  # a constructor's initialiser list
            return None
    if re.search(r"\]\s*(\(|\{|$)", head) or re.search(r"=\s*$", head):
        return None  # a lambda or an initialiser
    m = re.search(r"(operator\s*\(\s*\)|operator\s*[^\s(]+|[~\w:]+(?:<[^()]*>)?)\s*\(", head)
    if not m:
        return None
    name = m.group(1)
    if name.split("::")[-1] in KEYWORDS:
        return None
    return re.sub(r"\s+", "", name)


def functions(path):
    """(lines, first line, name) of every function body in the file."""
    text = blank_comments_and_literals(open(path, encoding="utf-8", errors="replace").read())
    found, stack = [], []  # stack: (offset of '{', name or None) of the open blocks
    last_boundary = 0
    for m in re.finditer(r"[{};]", text):
        p, ch = m.start(), m.group()
        if ch == "{":
            in_function = any(name for _, name in stack)
            stack.append((p, None if in_function else function_name(text[last_boundary:p])))
        elif ch == "}" and stack:
            start, name = stack.pop()
            if name:
                first = text.count("\n", 0, start) + 1
                found.append((text.count("\n", 0, p) + 1 - first + 1, first, name))
        last_boundary = p + 1
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--max", type=int, default=80, help="longest allowed function, in lines (default 80)")
    parser.add_argument("paths", nargs="+")
    args = parser.parse_args()
    if args.max < 1:
        print("function_lengths.py: --max must be >= 1", file=sys.stderr)
        return 2
    files = []
    for p in args.paths:
        if os.path.isfile(p):
            files.append(p)
        elif os.path.isdir(p):
            for d, _, names in sorted(os.walk(p)):
                files += [os.path.join(d, f) for f in sorted(names) if f.endswith((".cpp", ".hpp", ".h", ".cc"))]
        else:
            print(f"function_lengths.py: no such file or folder: {p}", file=sys.stderr)
            return 2
    long = sorted(((n, f"{f}:{line}", name) for f in files for n, line, name in functions(f) if n > args.max), reverse=True)
    for n, where, name in long:
        print(f"{n:5d} {where} {name}")
    return 1 if long else 0


if __name__ == "__main__":
    sys.exit(main())
