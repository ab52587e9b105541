#!/usr/bin/env python3
"""Largest deviation of each chain per sequence, from what `wallimpact-dem repeat-compare`
printed (docs/repeated-impacts.md): signed, + keeps more API than the DEM's tumbling mean.

  wallimpact-dem repeat-compare ... > out.md && scripts/repeat-deviations.py out.md
"""
import re, sys


def num(cell):
    return float(re.match(r"\s*([-+0-9.]+)", cell).group(1))


def main(path):
    title, rows, out = None, [], []

    def flush():
        if title and rows:
            best = []
            for col in (3, 4, 5):  # history table, coverage-aware, full-load slice
                d = [(r[col] - r[1], r[0]) for r in rows if r[0] >= 1]
                m = max(d, key=lambda x: abs(x[0]))
                best.append("%+.3f (k = %d)" % m)
            out.append("| %s | %s |" % (title, " | ".join(best)))

    for line in open(path):
        m = re.match(r"\*\*(.+?)\*\* — remaining fraction", line)
        if m:
            flush()
            title, rows = m.group(1), []
            continue
        if title and re.match(r"\| \d+ \|", line):
            cells = [c for c in line.strip().strip("|").split("|")]
            rows.append([int(cells[0])] + [num(c) for c in cells[1:]])
    flush()
    print("| sequence | history table: largest \\|Δ\\| (at k) | coverage-aware | full-load slice |")
    print("|---|---|---|---|")
    print("\n".join(out))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
