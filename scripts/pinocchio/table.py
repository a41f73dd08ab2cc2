"""Check and table for scripts/pinocchio/run.sh.

  table.py check <check.tsv> <tolerance>
  table.py table <check.tsv> <time.tsv> <counts.tsv> <rounds> <batches>
"""

import statistics
import sys

MODELS = ["Puma560", "SpatialChain6", "Chain10", "Chain20", "Chain30"]
# Our quantity labels, what each side runs, and the generated functions whose operation counts
# apply (forward dynamics runs two of them, then a Cholesky solve).
QUANTITIES = [
    ("M", "mass_matrix", "crba (+ lower triangle)", ["mass_matrix"]),
    ("nle", "nonlinear_effects (C q̇ + G)", "nonLinearEffects", ["nonlinear_effects"]),
    ("C", "coriolis_matrix", "computeCoriolisMatrix", ["coriolis_matrix"]),
    ("G", "gravity", "computeGeneralizedGravity", ["gravity"]),
    ("cv", "coriolis_vector (C q̇)", "nonLinearEffects, g = 0", ["coriolis_vector"]),
    ("fd", "forward_dynamics (articulated-body recursion, or M, C q̇ + G and a sparse LᵀDL)", "aba", ["forward_dynamics"]),
]
LABELS = {"M": "M", "C": "C", "G": "G", "nle": "C q̇ + G", "cv": "C q̇", "fd": "q̈ (FD)"}


def read(path):
    with open(path, encoding="utf-8") as f:
        return [line.rstrip("\n").split("\t") for line in f if line.strip()]


def check(path, tolerance):
    rows = read(path)
    worst = max(float(r[3]) for r in rows)
    print(f"equality: {len(rows)} model × quantity pairs, worst relative difference {worst:.2e}")
    bad = [r for r in rows if not float(r[3]) <= tolerance]
    for r in rows:
        flag = "  FAIL" if r in bad else ""
        print(f"  {r[1]:<14} {LABELS[r[2]]:<9} {float(r[3]):.2e} over {r[4]} states{flag}")
    if bad:
        sys.exit(f"Pinocchio and wip differ by more than {tolerance}: not timing")


def table(check_path, time_path, counts_path, rounds, batches):
    agreement = {(r[1], r[2]): float(r[3]) for r in read(check_path)}
    medians = {}  # (side, model, quantity) -> per-round medians
    iqr = {}  # (side, model, quantity) -> per-round (q3 − q1) / median
    for r in read(time_path):
        _, _, side, model, quantity, med, q1, q3 = r
        key = (side, model, quantity)
        medians.setdefault(key, []).append(float(med))
        iqr.setdefault(key, []).append((float(q3) - float(q1)) / float(med))
    counts = {}
    for r in read(counts_path):
        counts[(r[1], r[2])] = [int(x) for x in r[3:7]]

    def cell(side, model, quantity):
        xs = medians[(side, model, quantity)]
        return statistics.median(xs), min(xs), max(xs), max(iqr[(side, model, quantity)])

    print()
    print(
        f"ns per call: median over {rounds} rounds of each round's median over {batches} batches "
        "of 1000 states; [min–max of the round medians]; IQR = largest within-round "
        "interquartile range / median"
    )
    print()
    print(
        "| model | quantity | wip ns [rounds] | IQR | Pinocchio ns [rounds] | IQR | wip / Pinocchio "
        "[rounds] | agree |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for model in MODELS:
        for quantity, _, _, _ in QUANTITIES:
            w, wlo, whi, wiqr = cell("wip", model, quantity)
            p, plo, phi, piqr = cell("pinocchio", model, quantity)
            ratios = [
                a / b
                for a, b in zip(
                    medians[("wip", model, quantity)], medians[("pinocchio", model, quantity)]
                )
            ]
            print(
                f"| {model} | {LABELS[quantity]} | {w:.0f} [{wlo:.0f}–{whi:.0f}] | {wiqr:.0%} "
                f"| {p:.0f} [{plo:.0f}–{phi:.0f}] | {piqr:.0%} | **{w / p:.2f}** "
                f"[{min(ratios):.2f}–{max(ratios):.2f}] | {agreement[(model, quantity)]:.0e} |"
            )
    if ("wip", MODELS[0], "chol") in medians:
        print()
        print("where our q̈ goes (ns, medians as above): the generated M and C q̇ + G with nalgebra's")
        print("dense Cholesky (q̈ dense), and the generated forward_dynamics (q̈ generated: the")
        print("articulated-body recursion or a sparse LᵀDL, as planned)")
        print()
        print("| model | M | C q̇ + G | dense Cholesky solve | q̈ dense | q̈ generated | Pinocchio aba |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for model in MODELS:
            m, n, c, d, f = (
                cell("wip", model, q)[0] for q in ("M", "nle", "chol", "fd_dense", "fd")
            )
            a = cell("pinocchio", model, "fd")[0]
            print(f"| {model} | {m:.0f} | {n:.0f} | {c:.0f} | {d:.0f} | {f:.0f} | {a:.0f} |")
    print()
    print("what each row runs:")
    for quantity, ours, theirs, _ in QUANTITIES:
        print(f"  {LABELS[quantity]:<9} wip: {ours}; Pinocchio: {theirs}")
    print()
    print("operation counts of the generated functions (mul / add / div / sin_cos per call):")
    print()
    functions = [
        "mass_matrix",
        "nonlinear_effects",
        "coriolis_matrix",
        "gravity",
        "coriolis_vector",
        "christoffel",
        "constants",
    ]
    print("| model | " + " | ".join(functions) + " |")
    print("|---|" + "---:|" * len(functions))
    for model in MODELS:
        cells = []
        for f in functions:
            c = counts.get((model, f))
            cells.append("/".join(str(x) for x in c) if c else "–")
        print(f"| {model} | " + " | ".join(cells) + " |")


def main():
    if sys.argv[1] == "check":
        check(sys.argv[2], float(sys.argv[3]))
    elif sys.argv[1] == "table":
        table(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6])
    else:
        sys.exit(__doc__)


main()
