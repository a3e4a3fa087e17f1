#!/usr/bin/env python3
"""Generates the k x k median networks (k = 5, 7, 9, 11) in crates/core/src/median/networkK.rs.

k = 11 runs only in the median's AVX2 build (crates/core/src/median/mod.rs).

The k x k window at column x is k sorted columns x..x+k-1. Two neighbouring
windows (x and x+1) share the k-1 columns x+1..x+k-1; of their k(k-1) values
only the ranks m-k..=m (m = k*k/2, the median's rank) can be either median
(m-k of them are always below it and as many above), so those k+1 are
selected once for both windows, and each median is then rank k of those and
the window's own last column. The shared columns are (k-1)/2 merged pairs
(x+1, x+2), (x+3, x+4), ...; a merged pair serves (k-1)/2 window pairs, so
each pair is merged once.

    sort(rows)       sorts k rows column by column     (odd-even merge sort)
    pair(a, b)       merges two sorted columns          (odd-even merge, full)
    shared(p, ...)   ranks m-k..=m of the merged pairs  (odd-even merges, pruned)
    select(s, c)     rank k of those and a column       (odd-even merge, pruned)

Each network is built from Batcher's odd-even merge with every comparator
output that no wanted rank depends on removed. Each network is checked on all
its 0-1 inputs (sorted where its inputs are sorted; the 0-1 principle: a
min/max network right for those is right for all values; `shared` bit-parallel,
6.4 million cases at k = 11), and the composition on all 0-1 inputs with
sorted columns for k = 5 and on random ones for k = 7, 9 and 11.

They are emitted as three loops over whole rows: `sort`, `pair`, and
`medians` (shared and both selects), each taking one argument per row so that
the compiler knows the rows do not overlap and vectorises the loop. Their
trait methods take the driver's arrays of rows by reference and a length, so
that the driver hands them over as they are each row (building arrays of
re-sliced rows for them took a sixth of the instructions at k = 5).

    python3 scripts/median-networks.py
    cargo fmt

scripts/check-median-networks (run by CI) checks that the committed files are
what this generates.
"""

import contextlib
import io
import itertools
import sys


class Net:
    """A straight-line min/max program over named inputs."""

    def __init__(self):
        self.ops = []  # (name, 'min'|'max', a, b)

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


def sorter(k):
    rows = [f"r[{i}]" for i in range(k)]
    net = Net()

    def msort(xs):
        if len(xs) <= 1:
            return xs
        half = len(xs) // 2
        return net.merge(msort(xs[:half]), msort(xs[half:]))

    out = msort(rows)
    return net.pruned(out), out


def pair(k):
    a, b = [f"a[{i}]" for i in range(k)], [f"b[{i}]" for i in range(k)]
    net = Net()
    out = net.merge(a, b)
    return net.pruned(out), out


def shared(k):
    lists = [[f"p{j}[{i}]" for i in range(2 * k)] for j in range((k - 1) // 2)]
    net = Net()
    merged = lists[0]
    for lst in lists[1:]:
        merged = net.merge(merged, lst)
    m = k * k // 2
    out = merged[m - k : m + 1]
    return net.pruned(out), out


def select(k):
    s, c = [f"s[{i}]" for i in range(k + 1)], [f"c[{i}]" for i in range(k)]
    net = Net()
    out = [net.merge(s, c)[k]]
    return net.pruned(out), out


def run(net, env):
    ops, out = net
    got = evaluate(ops, env)
    return [got[o] for o in out]


def bind(name, values):
    return {f"{name}[{i}]": v for i, v in enumerate(values)}


def zero_one(length):
    """Every sorted 0-1 list of the given length."""
    return [[0] * (length - ones) + [1] * ones for ones in range(length + 1)]


def bind_pairs(pairs):
    """The inputs of `shared`: merged pair j as p{j}[..]."""
    env = {}
    for j, p in enumerate(pairs):
        env |= bind(f"p{j}", p)
    return env


def check_parts(k, nets):
    """Each network on all its 0-1 inputs (sorted lists where they are sorted)."""
    sort, merge, middle, choose = nets
    cases = 0
    for rows in itertools.product([0, 1], repeat=k):
        assert run(sort, bind("r", rows)) == sorted(rows)
        cases += 1
    col = zero_one(k)
    for a, b in itertools.product(col, repeat=2):
        assert run(merge, bind("a", a) | bind("b", b)) == sorted(a + b)
        cases += 1
    cases += check_shared(k, middle)
    for s, c in itertools.product(zero_one(k + 1), col):
        assert run(choose, bind("s", s) | bind("c", c)) == [sorted(s + c)[k]]
        cases += 1
    return cases


def check_shared(k, middle):
    """`shared` on all its 0-1 inputs (every sorted 0-1 list for each merged
    pair: 23^5 = 6 436 343 cases at k = 11), evaluated bit-parallel: a case is
    one byte of a Python int, so min is `&` and max is `|` on all cases at
    once. One batch per number of ones in pair 0, whose bytes are then all 0
    or all 1; returns the number of cases."""
    ops, out = middle
    lists, length = (k - 1) // 2, 2 * k
    total, m = lists * length, k * k // 2
    # Case c of a batch has v_j ones in pair j >= 1, c = sum of v_j (length + 1)^(j - 1).
    n = (length + 1) ** (lists - 1)
    ones_below = bytes(sum(v) for v in itertools.product(range(length + 1), repeat=lists - 1))
    last = {}
    for i, (_, _, a, b) in enumerate(ops):
        last[a] = last[b] = i

    def batch(mask):
        return int.from_bytes(bytes(mask), "little")

    pattern = {}
    for j in range(1, lists):
        w = (length + 1) ** (j - 1)
        for i in range(length):
            block = b"".join((b"\x01" if v >= length - i else b"\x00") * w for v in range(length + 1))
            pattern[f"p{j}[{i}]"] = batch(block * (n // len(block)))
    all_ones = batch(b"\x01" * n)
    for v0 in range(length + 1):
        env = dict(pattern)
        env |= {f"p0[{i}]": all_ones if v0 >= length - i else 0 for i in range(length)}
        for i, (name, kind, a, b) in enumerate(ops):
            env[name] = env[a] & env[b] if kind == "min" else env[a] | env[b]
            for v in (a, b):
                if last[v] == i and v not in out and not v.startswith("p"):
                    del env[v]
        for q, o in enumerate(out, m - k):
            # Sorted position q is 1 exactly when at least total - q values are.
            want = bytes(int(x + v0 >= total - q) for x in range(256))
            assert env[o] == batch(ones_below.translate(want)), (k, v0, q)
    return (length + 1) ** lists


def check_whole(k, nets, columns):
    """Both medians of two neighbouring windows for each list of k + 1 sorted columns."""
    _, merge, middle, choose = nets
    m = k * k // 2
    for cols in columns:
        pairs = [run(merge, bind("a", cols[i]) | bind("b", cols[i + 1])) for i in range(1, k, 2)]
        candidates = run(middle, bind_pairs(pairs))
        for window, own in ((cols[0:k], cols[0]), (cols[1 : k + 1], cols[k])):
            want = sorted(v for col in window for v in col)[m]
            assert run(choose, bind("s", candidates) | bind("c", own)) == [want], (cols, own)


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
    """`a[3]` (input 3 of list a) as the Rust slice element `a_3[l]`."""
    name, i = v[:-1].split("[")
    return f"{name}_{i}[l]"


METHODS = io.StringIO()


def rust_type(mut):
    return "&mut [u8]" if mut else "&[u8]"


def wrapper(name, doc, groups):
    """A function taking arrays of rows that calls `{name}_rows` with one
    argument per row: separate `&mut` arguments are what tells the compiler
    the rows do not overlap, so it vectorises without run-time overlap checks."""
    params = [f"{g}: &{'mut ' if mut else ''}[&mut [u8]; {count}]" for g, count, mut, _, _ in groups]
    params.append("n: usize")
    # The trait methods are printed after the row loops, in one impl block.
    with contextlib.redirect_stdout(METHODS):
        print("    /// " + doc.replace("\n/// ", "\n    /// "))
        print("    #[inline(always)]")
        print(f"    fn {name}({', '.join(params)}) {{")
        args = ["n"]
        for g, count, mut, _, _ in groups:
            row = [f"{g}_{i}" for i in range(count)]
            print(f"        let [{', '.join(row)}] = {g};")
            args += row
        print(f"        {name}_rows({', '.join(args)});")
        print("    }")
        print()


def span(start, end):
    """The Rust range of indices `start..n + end`."""
    return f"{start or ''}..n{f' + {end}' if end else ''}"


def rows_fn(name, groups, lines, stores, whole):
    """Each group is (name, rows, mut, reads, split): row i of group g is
    read at index l + j for each offset j in `reads`, as `g{j}_i[l]` from a
    slice per offset if `split`, else as `g_i[l + j - reads[0]]` from one.
    If `whole`, the loop's length is cut to a whole number of vectors (the
    driver's lengths are), so that the compiler emits no remainder loop."""
    params = ["n: usize"]
    for g, count, mut, _, _ in groups:
        params += [f"{g}_{i}: {rust_type(mut)}" for i in range(count)]
    # Inlined up to the median's entry point, which is compiled once per
    # instruction set (AVX2 or the baseline) and vectorises it for that set.
    print("#[inline(always)]")
    print("#[allow(clippy::too_many_arguments)]")
    print(f"fn {name}_rows({', '.join(params)}) {{")
    if whole:
        print("    let n = n - n % super::MAX_LANES;")
    for g, count, mut, reads, split in groups:
        for i in range(count):
            if mut:
                print(f"    let {g}_{i} = &mut {g}_{i}[..n];")
            elif split:
                for j in reads:
                    print(f"    let {g}{j}_{i} = &{g}_{i}[{span(j, j)}];")
            else:
                print(f"    let {g}_{i} = &{g}_{i}[{span(reads[0], reads[-1])}];")
    print("    for l in 0..n {")
    print("\n".join(lines))
    print("\n".join(stores))
    print("    }")
    print("}")


def emit_loop(name, doc, groups, net, out, whole):
    """A row loop running `net` with its results stored in rows `out`."""
    ops, results = net
    lines, ref = body(ops, indexed, "t")
    wrapper(name, f"{doc} ({len(ops)} ops each).", groups)
    rows_fn(name, groups, lines, [f"        {out}_{i}[l] = {ref(o)};" for i, o in enumerate(results)], whole)
    print()


def emit(k, nets):
    sort, merge, middle, choose = nets
    h = (k - 1) // 2
    m = 2 * k
    # At k = 11 (AVX2 build only) loops without a remainder took 0.93 times
    # the time and 19 KB less code, at 45.5 instead of 45.0 instructions per
    # pixel. At k = 5 to 9 they ran up to 5.5 % more instructions (AVX2
    # k = 7; NEON k = 5 2.9 %) for 0.98 to 0.99 times the AVX2 time, so
    # those keep theirs: NEON boards run at about their instruction count.
    whole = k == 11
    emit_loop(
        "sort",
        "Sorts the rows `r` column by column into the rank rows `s`, `n` columns",
        [("r", k, False, [0], False), ("s", k, True, None, False)],
        sort,
        "s",
        whole,
    )
    emit_loop(
        "pair",
        "Merges sorted columns `a` at `l` and `b` at `l + 1` into `m` at `l`, for `l < n`",
        [("a", k, False, [0], False), ("b", k, False, [1], False), ("m", m, True, None, False)],
        merge,
        "m",
        whole,
    )
    # medians: merged pair i of window pair l + j is row p_i at l + j, so
    # the H pairs of a window are one row each, read at H offsets. At k = 5
    # each offset is a slice of its own: LLVM then loads both, instead of
    # carrying the vector of offset 1 into the next index's offset 0 (a byte
    # shuffle of two vectors, and registers spilled): 5.6 instead of 6.0
    # AVX2 instructions per pixel, 12.2 instead of 13.4 NEON (release build).
    # At k = 7 and 9 it cost 0.8 to 1.3 % more on x86-64 (SSE2 and AVX2), so
    # there the rows are read at `l + j` from one slice.
    split = h == 2

    def shifted(v):
        name, i = v[:-1].split("[")
        j = int(name[1:])
        if split:
            return f"p{j}_{i}[l]"
        return f"p_{i}[l + {j}]" if j else f"p_{i}[l]"

    shared_lines, shared_ref = body(middle[0], shifted, "s")
    candidates = [shared_ref(o) for o in middle[1]]

    def select(own, prefix):
        def rename(v):
            name, i = v[:-1].split("[")
            return candidates[int(i)] if name == "s" else f"{own}_{i}[l]"

        lines, ref = body(choose[0], rename, prefix)
        return lines, ref(choose[1][0])

    left, left_out = select("e", "x")
    right, right_out = select("o", "y")
    count = len(middle[0]) + 2 * len(choose[0])
    groups = [
        ("p", m, False, list(range(h)), split),
        ("e", k, False, [0], False),
        ("o", k, False, [h], False),
        ("out", 2, True, None, False),
    ]
    wrapper(
        "medians",
        f"Two neighbouring medians at every index `l < n` from the merged pairs `p` at `l`\n"
        f"/// to `l + {h - 1}` ({count} ops): `out[0]` with column `e` at `l`, `out[1]` with\n"
        f"/// column `o` at `l + {h}`.",
        groups,
    )
    rows_fn(
        "medians",
        groups,
        shared_lines + left + right,
        [f"        out_0[l] = {left_out};", f"        out_1[l] = {right_out};"],
        whole,
    )
    print()
    per_two = len(merge[0]) + count
    print(f"/// The {k}×{k} networks for the shared-column median driver.")
    print(f"pub(super) struct Median{k};")
    print()
    print(f"impl Networks<{k}, {m}, {h}> for Median{k} {{")
    print(METHODS.getvalue().rstrip())
    print("}")
    METHODS.seek(0)
    METHODS.truncate()
    return per_two


def main():
    import random

    for k in (5, 7, 9, 11):
        nets = [sorter(k), pair(k), shared(k), select(k)]
        cases = check_parts(k, nets)
        col = zero_one(k)
        if k == 5:
            columns = itertools.product(col, repeat=k + 1)
            whole = f"all {len(col) ** (k + 1)}"
        else:
            rng = random.Random(k)
            columns = [[rng.choice(col) for _ in range(k + 1)] for _ in range(20000)]
            whole = "20 000 random"
        check_whole(k, nets, columns)
        path = f"crates/core/src/median/network{k}.rs"
        with open(path, "w") as out, contextlib.redirect_stdout(out):
            print(f"//! Min/max networks for the {k}×{k} median, generated by")
            print("//! `scripts/median-networks.py` (do not edit; see that script for the method).")
            print(f"//! Each network was checked on all its 0–1 inputs ({cases} cases), and the")
            print(f"//! composition on {whole} 0–1 inputs with sorted columns.")
            print("//! Each function is one loop over whole rows, which the compiler vectorises.")
            print()
            print("use super::network::Networks;")
            print()
            per_two = emit(k, nets)
        print(f"{path}: {per_two} ops per two medians, {cases} part cases, {whole} whole", file=sys.stderr)


if __name__ == "__main__":
    main()
