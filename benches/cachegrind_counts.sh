#!/usr/bin/env bash
# Per-step instruction and (simulated) branch-mispredict counts of `bench coupled`, by
# function and by source line, from valgrind's cachegrind: a measure that does not move
# with a busy host's noise (session 29). Not part of CI.
#
# usage: benches/cachegrind_counts.sh [STEPS_A] [STEPS_B] [FUNCTION] [LINES]
#   runs `bench coupled --steps STEPS_A` and `--steps STEPS_B` (default 3 and 9) on one
#   thread and prints (B − A) / (STEPS_B − STEPS_A): the set-up's counts cancel. FUNCTION
#   (default psi_pass) selects the function whose source lines are listed (LINES, 30).
#
# valgrind 3.19 has no AVX-512, so the binary is built for another CPU level in its own
# target directory (target/cachegrind-LEVEL); the kernels' run-time detection then picks
# AVX2 under valgrind. LEVEL is CG_CPU, default x86-64-v2 (SSE4.2 outside the kernels):
# an x86-64-v3 build (sessions 29-30's counts) can hold the VEX register form of vmovq,
# which valgrind 3.19 cannot decode ("unhandled instruction bytes: 0xC5 0x79 0xD6",
# session 31's build). Compare counts only between builds of one LEVEL. Needs valgrind
# and python3.
set -euo pipefail
cd "$(dirname "$0")/.."
A=${1:-3}; B=${2:-9}; FN=${3:-psi_pass}; LINES=${4:-30}
CG_CPU=${CG_CPU:-x86-64-v2}
TD=target/cachegrind-${CG_CPU#x86-64-}
CARGO_TARGET_DIR=$TD RUSTFLAGS="-C target-cpu=$CG_CPU" cargo build --release -q -p quicksand
OUT=$(mktemp -d)
for s in "$A" "$B"; do
  # The bench exits non-zero when a check (coupling_fraction <= 0.5) fails; its counts
  # are still what is wanted here.
  RAYON_NUM_THREADS=1 valgrind --tool=cachegrind --branch-sim=yes --cache-sim=no \
    --cachegrind-out-file="$OUT/cg.$s" "$TD/release/quicksand" bench coupled --steps "$s" --json \
    > "$OUT/run.$s.json" 2> "$OUT/valgrind.$s.log" || true
  [ -s "$OUT/cg.$s" ] || { cat "$OUT/valgrind.$s.log" >&2; exit 1; }
done
python3 - "$OUT/cg.$A" "$OUT/cg.$B" "$((B - A))" "$FN" "$LINES" "$OUT/run.$B.json" <<'PY'
import collections, json, sys
def load(path):
    by = collections.defaultdict(lambda: [0] * 5)
    fl = fn = None
    for line in open(path):
        if line.startswith("fl="):
            fl = line[3:].strip().split("/")[-1]
        elif line.startswith("fn="):
            fn = line[3:].strip()
        elif line[:1].isdigit():
            v = list(map(int, line.split()))
            a = by[(fn, fl, v[0])]
            for i, x in enumerate(v[1:]):
                a[i] += x
    return by
a, b, steps = load(sys.argv[1]), load(sys.argv[2]), float(sys.argv[3])
want, lines = sys.argv[4], int(sys.argv[5])
diff = {k: [(b.get(k, [0] * 5)[i] - a.get(k, [0] * 5)[i]) / steps for i in range(5)]
        for k in set(a) | set(b)}
links = json.load(open(sys.argv[6]))["metrics"].get("links", 0)
tot = [sum(d[i] for d in diff.values()) for i in range(5)]
print(f"per step: {tot[0] / 1e6:.1f} M instructions, {tot[2] / 1e3:.0f} k mispredicted branches; {links} links")
fns = collections.defaultdict(lambda: [0.0] * 5)
for (fn, _, _), d in diff.items():
    for i in range(5):
        fns[fn][i] += d[i]
print("\nby function (Ir, share, mispredicts):")
for fn, d in sorted(fns.items(), key=lambda r: -r[1][0])[:15]:
    print(f"{d[0] / 1e6:8.1f} M {100 * d[0] / tot[0]:5.1f} % {d[2] / 1e3:7.0f} k  {fn[:100]}")
print(f"\nsource lines of functions matching '{want}':")
rows = sorted(((d, k) for k, d in diff.items() if k[0] and want in k[0]), key=lambda r: -r[0][0])
for d, (_, fl, ln) in rows[:lines]:
    print(f"{d[0] / 1e6:8.2f} M {d[2] / 1e3:7.0f} k  {fl}:{ln}")
PY
rm -rf "$OUT"
