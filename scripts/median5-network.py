#!/usr/bin/env python3
"""Generates the 5x5 median selection networks in crates/core/src/median/network5.rs.

The 5x5 window at column x is five sorted columns x..x+4. Two neighbouring
windows (x and x+1) share columns x+1..x+4; of their 20 values only the ranks
7..=12 can be either median (7 values of the 20 are always below it and 7
above), so those six are selected once for both windows and each median is
then rank 5 of those six and the window's own fifth column. The four shared
columns are two merged pairs, and a merged pair (x+3, x+4) serves the windows
at x and x+2 as well, so each pair is merged once.

    pair(a, b)   merge of two sorted columns           (odd-even merge, full)
    shared(p, q) ranks 7..=12 of two merged pairs     (odd-even merge, pruned)
    select(s, c) rank 5 of the six and a column       (odd-even merge, pruned)

They are emitted as two loops over whole rows: `pair`, and `medians` (shared
and both selects), each taking one argument per row so that the compiler
knows the rows do not overlap and vectorises the loop.

Each network is Batcher's odd-even merge with every comparator output that no
wanted rank depends on removed. The composition is checked against a sort on
every 0-1 input whose columns are sorted (the 0-1 principle: a min/max network
that is right for those is right for all values).

    python3 scripts/median5-network.py > crates/core/src/median/network5.rs
    cargo fmt
"""

import itertools
import sys


class Net:
    """A straight-line min/max program over named inputs."""

    def __init__(self, inputs):
        self.ops = []  # (name, 'min'|'max', a, b)
        self.inputs = inputs

    def minmax(self, a, b):
        lo, hi = f"t{len(self.ops)}", f"t{len(self.ops) + 1}"
        self.ops.append((lo, "min", a, b))
        self.ops.append((hi, "max", a, b))
        return lo, hi

    def merge(self, a, b):
        """Batcher's odd-even merge of sorted lists a and b (any lengths)."""
        if not a:
            return list(b)
        if not b:
            return list(a)
        if len(a) == 1 and len(b) == 1:
            return list(self.minmax(a[0], b[0]))
        v = self.merge(a[0::2], b[0::2])
        w = self.merge(a[1::2], b[1::2])
        out = [v[0]]
        i = 0
        while i < len(w) and i + 1 < len(v):
            out.extend(self.minmax(w[i], v[i + 1]))
            i += 1
        out.extend(w[i:])
        out.extend(v[i + 1 :])
        return out

    def pruned(self, outputs):
        """The ops the outputs depend on, in order."""
        need = set(outputs)
        kept = []
        for op in reversed(self.ops):
            if op[0] in need:
                kept.append(op)
                need.update(op[2:])
        return kept[::-1]


def evaluate(ops, env):
    env = dict(env)
    for name, kind, a, b in ops:
        env[name] = min(env[a], env[b]) if kind == "min" else max(env[a], env[b])
    return env


def pair():
    a, b = [f"a[{i}]" for i in range(5)], [f"b[{i}]" for i in range(5)]
    net = Net(a + b)
    out = net.merge(a, b)
    return net.pruned(out), out


def shared():
    p, q = [f"p[{i}]" for i in range(10)], [f"q[{i}]" for i in range(10)]
    net = Net(p + q)
    out = net.merge(p, q)[7:13]
    return net.pruned(out), out


def select():
    s, c = [f"s[{i}]" for i in range(6)], [f"c[{i}]" for i in range(5)]
    net = Net(s + c)
    out = [net.merge(s, c)[5]]
    return net.pruned(out), out


def check(nets):
    """Both medians of every 0-1 input of six sorted columns."""
    (pair_ops, pair_out), (shared_ops, shared_out), (select_ops, select_out) = nets
    sorted_columns = [[0] * (5 - ones) + [1] * ones for ones in range(6)]

    def run(ops, out, env):
        got = evaluate(ops, env)
        return [got[o] for o in out]

    def merged(a, b):
        env = {f"a[{i}]": a[i] for i in range(5)} | {f"b[{i}]": b[i] for i in range(5)}
        return run(pair_ops, pair_out, env)

    def middle(p, q):
        env = {f"p[{i}]": p[i] for i in range(10)} | {f"q[{i}]": q[i] for i in range(10)}
        return run(shared_ops, shared_out, env)

    def median(s, c):
        env = {f"s[{i}]": s[i] for i in range(6)} | {f"c[{i}]": c[i] for i in range(5)}
        return run(select_ops, select_out, env)[0]

    cases = 0
    for cols in itertools.product(sorted_columns, repeat=6):
        s = middle(merged(cols[1], cols[2]), merged(cols[3], cols[4]))
        for window, own in ((cols[0:5], cols[0]), (cols[1:6], cols[5])):
            want = sorted(v for col in window for v in col)[12]
            assert median(s, own) == want, (cols, s, own)
        cases += 1
    return cases


def body(ops, rename, prefix):
    """Rust lines computing `ops` for index `l`, inputs renamed by `rename`."""
    names = {}

    def ref(v):
        return names.get(v) or rename(v)

    lines = []
    for dst, kind, a, b in ops:
        names[dst] = f"{prefix}{dst[1:]}"
        lines.append(f"        let {names[dst]} = {ref(a)}.{kind}({ref(b)});")
    return lines, ref


def indexed(v):
    """`a[3]` (input 3 of list a) as the Rust slice element `a3[l]`."""
    name, i = v[:-1].split("[")
    return f"{name}{i}[l]"


def wrapper(name, doc, groups, inner):
    """A function taking arrays of rows that calls `inner` with one argument per
    row: separate `&mut` arguments are what tells the compiler the rows do not
    overlap, so it vectorises without run-time overlap checks."""
    params = ", ".join(f"{g}: [{'&mut [u8]' if mut else '&[u8]'}; {count}]" for g, count, mut in groups)
    print(f"/// {doc}")
    print(f"pub(super) fn {name}({params}) {{")
    args = []
    for g, count, mut in groups:
        names = [f"{g}{i}" for i in range(count)]
        print(f"    let [{', '.join(names)}] = {g};")
        args += names
    print(f"    {inner}({', '.join(args)});")
    print("}")
    print()


def inner_header(name, groups, n_from):
    params = []
    for g, count, mut in groups:
        params += [f"{g}{i}: {'&mut [u8]' if mut else '&[u8]'}" for i in range(count)]
    print("#[inline(never)]")
    print("#[allow(clippy::too_many_arguments)]")
    print(f"fn {name}({', '.join(params)}) {{")
    print(f"    let n = {n_from}.len();")
    for g, count, mut in groups:
        for i in range(count):
            print(f"    let {g}{i} = &{'mut ' if mut else ''}{g}{i}[..n];")


def emit_pair(ops, out):
    lines, ref = body(ops, indexed, "t")
    groups = [("a", 5, False), ("b", 5, False), ("m", 10, True)]
    wrapper("pair", f"Merges sorted columns `a` and `b` at every index into `m` ({len(ops)} ops each).", groups, "pair_rows")
    inner_header("pair_rows", groups, "m0")
    print("    for l in 0..n {")
    print("\n".join(lines))
    for i, o in enumerate(out):
        print(f"        m{i}[l] = {ref(o)};")
    print("    }")
    print("}")


def emit_medians(shared_ops, shared_out, select_ops, select_out):
    shared_lines, shared_ref = body(shared_ops, indexed, "s")
    six = [shared_ref(o) for o in shared_out]

    def select(own, prefix):
        def rename(v):
            name, i = v[:-1].split("[")
            return six[int(i)] if name == "s" else f"{own}{i}[l]"

        lines, ref = body(select_ops, rename, prefix)
        return lines, ref(select_out[0])

    left, left_out = select("e", "x")
    right, right_out = select("o", "y")
    count = len(shared_ops) + 2 * len(select_ops)
    groups = [("p", 10, False), ("q", 10, False), ("e", 5, False), ("o", 5, False), ("out", 2, True)]
    wrapper(
        "medians",
        "Two neighbouring medians at every index: `out[0]` from merged pairs `p`, `q`\n"
        f"/// and column `e`, `out[1]` from the same pairs and column `o` ({count} ops each).",
        groups,
        "medians_rows",
    )
    inner_header("medians_rows", groups, "out0")
    print("    for l in 0..n {")
    print("\n".join(shared_lines + left + right))
    print(f"        out0[l] = {left_out};")
    print(f"        out1[l] = {right_out};")
    print("    }")
    print("}")


def main():
    nets = [pair(), shared(), select()]
    cases = check(nets)
    (pair_ops, pair_out), (shared_ops, shared_out), (select_ops, select_out) = nets
    count = len(pair_ops) + len(shared_ops) + 2 * len(select_ops)
    print("//! Min/max networks for the 5×5 median, generated by")
    print("//! `scripts/median5-network.py` (do not edit; see that script for the method).")
    print(f"//! Two neighbouring medians cost {count} min/max ops on sorted columns; the")
    print(f"//! composition was checked on all {cases} 0–1 inputs with sorted columns.")
    print("//! Each function is one loop over whole rows, which the compiler vectorises.")
    print()
    emit_pair(pair_ops, pair_out)
    print()
    emit_medians(shared_ops, shared_out, select_ops, select_out)
    print(f"checked {cases} cases, {count} ops per two medians", file=sys.stderr)


if __name__ == "__main__":
    main()
