#!/usr/bin/env python3
"""Takes a Markdown page's fenced code blocks out so that a test can build and run them.

Every fenced block of the page must follow a marker line (an HTML comment, invisible when the
page is rendered), so that no block of code goes unchecked by accident:

  <!-- docsnip: DIR/FILE -->          the block is written to OUT/DIR/FILE (to be compiled or run)
  <!-- docsnip-quote: PATH -->        the block quotes PATH (from the source root): each of its
                                      non-blank lines, stripped, must be a line of PATH, in order
  <!-- docsnip-text: WHY -->          not code (messages, a signature): left alone, WHY says why

Usage: doc_blocks.py PAGE SOURCE_ROOT OUT. Prints each file written; exits 1 naming the page's
line for an unmarked block, a quote that PATH does not hold, or a file written twice.
"""
import os
import re
import sys

MARKER = re.compile(r"^\s*<!--\s*(docsnip|docsnip-quote|docsnip-text):\s*(.*?)\s*-->\s*$")
FENCE = re.compile(r"^(\s*)```")


def blocks(lines):
    """(marker kind, argument, first line number, block lines with the fence's indent removed)."""
    marker = None
    i = 0
    while i < len(lines):
        m = MARKER.match(lines[i])
        f = FENCE.match(lines[i])
        if m:
            marker = (m.group(1), m.group(2), i + 1)
        elif f:
            indent = f.group(1)
            start = i + 1
            body = []
            i += 1
            while i < len(lines) and not FENCE.match(lines[i]):
                line = lines[i]
                body.append(line[len(indent):] if line.startswith(indent) else line.lstrip())
                i += 1
            if i == len(lines):
                raise SystemExit(f"line {start}: a code block that never ends")
            # The marker must be the last non-blank line before the fence.
            if marker is None or any(l.strip() for l in lines[marker[2]:start - 1]):
                yield (None, None, start, body)
            else:
                yield (marker[0], marker[1], start, body)
            marker = None
        i += 1


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    page, root, out = sys.argv[1:]
    with open(page, encoding="utf-8") as f:
        lines = f.read().split("\n")
    errors = []
    written = set()
    for kind, arg, line, body in blocks(lines):
        where = f"{page}:{line}"
        if kind is None:
            errors.append(f"{where}: a code block without a docsnip marker line before it "
                          "(docsnip: FILE, docsnip-quote: PATH or docsnip-text: WHY)")
        elif kind == "docsnip":
            if arg in written or os.path.isabs(arg) or ".." in arg.split("/"):
                errors.append(f"{where}: docsnip file '{arg}' is written twice or leaves OUT")
                continue
            written.add(arg)
            path = os.path.join(out, arg)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write("\n".join(body) + "\n")
            print(path)
        elif kind == "docsnip-quote":
            with open(os.path.join(root, arg), encoding="utf-8") as f:
                source = [l.strip() for l in f.read().split("\n")]
            at = 0
            for k, quoted in enumerate(body):
                q = quoted.strip()
                if not q:
                    continue
                try:
                    at = source.index(q, at) + 1
                except ValueError:
                    errors.append(f"{page}:{line + 1 + k}: quoted line not in {arg} (after its line {at}): {q}")
                    break
    for e in errors:
        print(e, file=sys.stderr)
    sys.exit(1 if errors else 0)


if __name__ == "__main__":
    main()
