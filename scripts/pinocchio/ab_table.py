"""The table of scripts/pinocchio/ab.sh: per model and quantity, each binary's median over rounds
(ns per call) and the median of the per-round ratios B / A with their range."""
import collections
import statistics
import sys


def main():
    path, a, b = sys.argv[1], sys.argv[2], sys.argv[3]
    # Lines: round, binary, then the comparison program's `time` line
    # (time, side, model, quantity, median, lower and upper quartile).
    rounds = collections.defaultdict(dict)
    for line in open(path):
        f = line.rstrip("\n").split("\t")
        r, who, model, quantity, median = f[0], f[1], f[4], f[5], float(f[6])
        rounds[(model, quantity)].setdefault(r, {})[who] = median
    print(f"{'model':<14} {'quantity':<9} {a:>14} {b:>14}  B / A [min-max over rounds]")
    for (model, quantity), by_round in rounds.items():
        both = [v for v in by_round.values() if a in v and b in v]
        if not both:
            continue
        ratios = [v[b] / v[a] for v in both]
        ma = statistics.median(v[a] for v in both)
        mb = statistics.median(v[b] for v in both)
        print(
            f"{model:<14} {quantity:<9} {ma:>14.0f} {mb:>14.0f}  "
            f"{statistics.median(ratios):.2f} [{min(ratios):.2f}-{max(ratios):.2f}]"
        )


main()
