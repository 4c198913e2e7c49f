#!/usr/bin/env bash
# LAMMPS gran/hooke/history beside `quicksand bench dem` on the same bed, in one run on
# this machine (issue 7). Not part of CI: it downloads the LAMMPS wheel (with its GRANULAR
# package) and MPICH from PyPI into a virtual environment (needs python3 with venv and
# pip access).
#
#   benches/lammps_dem_compare.sh [RANKS] [REPEATS]     (defaults 2 2)
#
# Prints one line per code and repeat: particle-steps per second over the timed 1000
# steps (LAMMPS: from its "Loop time"), and the contacts per particle each code counts.
set -euo pipefail
cd "$(dirname "$0")/.."
RANKS=${1:-2}
REPEATS=${2:-2}
VENV=$(realpath -m "${LAMMPS_VENV:-target/lammps-venv}")
if [ ! -x "$VENV/bin/lmp" ]; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q lammps mpich
fi
cargo build --release -q
# MPICH's wheel puts libmpi in the environment's lib/, where the lmp binary looks for it.
export LD_LIBRARY_PATH="$VENV/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
for _ in $(seq "$REPEATS"); do
    "$VENV/bin/mpirun" -np "$RANKS" "$VENV/bin/lmp" -in benches/lammps/in.dem -log none \
        -screen lammps.screen.tmp > /dev/null
    python3 - <<'EOF'
import re
text = open("lammps.screen.tmp").read()
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
t, procs, steps, atoms = loops[-1]
rate = int(atoms) * int(steps) / float(t)
rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s*$", text, re.M)
contacts = float(rows[-1][2]) if rows else float("nan")
print(f"lammps gran/hooke/history, {procs} ranks: {rate / 1e6:.2f} M particle-steps/s, "
      f"{contacts:.2f} particle contacts per particle (contact/atom, walls not counted)")
EOF
    rm -f lammps.screen.tmp
    RAYON_NUM_THREADS=$RANKS target/release/quicksand bench dem --json | python3 -c '
import json, sys
d = json.load(sys.stdin)
m, threads = d["metrics"], d["inputs"]["threads"]
rate, contacts = m["particle_steps_per_s"] / 1e6, m["contacts_per_particle"]
print(f"quicksand bench dem, {threads} threads: {rate:.2f} M particle-steps/s, "
      f"{contacts:.2f} contacts per particle (walls counted)")'
done
