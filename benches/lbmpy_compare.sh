#!/usr/bin/env bash
# lbmpy's best generated D3Q15/D3Q19 kernels beside `quicksand bench lbm`, in one run on
# this machine (issue 7). Not part of CI: it downloads lbmpy 1.3.7 into a virtual
# environment (needs python3 with venv, pip access and a C compiler for pystencils).
#
#   benches/lbmpy_compare.sh [N] [STEPS] [THREADS] [REPEATS]     (defaults 100 100 2 1)
#
# Prints JSON lines, per lattice and precision: lbmpy's case (without and with
# non-temporal stores), then quicksand's, with the two-grid pull (what runs with grains
# use) and the single-grid AA pattern (periodic fluid-only boxes) — the four runs of one
# case back to back, so that their ratio sees the same minutes of a shared host; the whole
# series REPEATS times.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-100}
STEPS=${2:-100}
THREADS=${3:-2}
REPEATS=${4:-1}
VENV=${LBMPY_VENV:-target/lbmpy-venv}
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q "lbmpy==1.3.7" "pystencils==1.3.7"
fi
cargo build --release -q
for _ in $(seq "$REPEATS"); do
    for lattice in d3q15 d3q19; do
        for precision in f64 f32; do
            dtype=$([ "$precision" = f64 ] && echo float64 || echo float32)
            OMP_NUM_THREADS=$THREADS OMP_PROC_BIND=true "$VENV/bin/python" \
                benches/lbmpy/bench_lbmpy.py --n "$N" --steps "$STEPS" --threads "$THREADS" \
                --lattice "$lattice" --precision "$dtype"
            for pattern in pull aa; do
                RAYON_NUM_THREADS=$THREADS target/release/quicksand bench lbm --json --n "$N" \
                    --steps "$STEPS" --lattice "$lattice" --precision "$precision" \
                    --pattern "$pattern"
                echo
            done
        done
    done
done
