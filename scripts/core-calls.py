#!/usr/bin/env python3
"""core-calls.py NM OBJ... - the core's files may call each other only one way.

Reads each object's defined and undefined symbols (NM, e.g. nm or
aarch64-linux-gnu-nm), draws an edge A -> B where A leaves undefined a
symbol B defines, prints the graph, and fails when it has a cycle (two
files that call each other, directly or round a longer loop).
docs/architecture.md draws the layers this checks.
"""
import os
import subprocess
import sys


def symbols(nm, obj):
    out = subprocess.run([nm, obj], check=True, capture_output=True, text=True).stdout
    defined, undefined = set(), set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "U":
            undefined.add(parts[1])
        elif len(parts) == 3 and parts[1] in "TDRB":
            defined.add(parts[2])
    return defined, undefined


def main():
    if len(sys.argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    nm, objs = sys.argv[1], sys.argv[2:]
    names = [os.path.splitext(os.path.basename(o))[0] for o in objs]
    syms = [symbols(nm, o) for o in objs]
    owner = {}
    for name, (defined, _) in zip(names, syms):
        for s in defined:
            owner[s] = name
    edges = {n: set() for n in names}
    for name, (_, undefined) in zip(names, syms):
        for s in undefined:
            if s in owner and owner[s] != name:
                edges[name].add(owner[s])
    for n in names:
        print(f"  {n:12s} -> {' '.join(sorted(edges[n])) or '(nothing in the core)'}")
    # a cycle: depth-first search with colours
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(edges[n]):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                c = visit(m)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None

    for n in names:
        if n not in state:
            cycle = visit(n)
            if cycle:
                print("core-calls: a circle between core files: " + " -> ".join(cycle))
                return 1
    print(f"core-calls: {len(names)} files, no circle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
