"""lbmpy's generated stream-pull-collide kernel on the case of `quicksand bench lbm`.

D3Q15 or D3Q19, TRT (lbmpy's default magic parameter 3/16, as quicksand), structure of
arrays (fzyx), two grids, n^3 interior nodes, AVX-512 (else AVX2) vectorisation with aligned loads,
optionally non-temporal stores, OpenMP threads. Prints one JSON line per case with MLUPS.
The periodic ghost-layer exchange is not timed (quicksand's kernel wraps its periodic
ends itself, which it counts).

Run by ../lbmpy_compare.sh, which installs lbmpy 1.3.7 in a virtual environment.
"""
import argparse
import json
import time

import numpy as np
import pystencils as ps
from lbmpy import LBMConfig, LBMOptimisation, LBStencil, Method, Stencil, create_lb_update_rule


def instruction_set():
    """AVX-512 where the CPU has it, else AVX (pystencils' AVX2 intrinsics): the widest
    vectorisation this machine runs, as quicksand's runtime detection picks."""
    with open("/proc/cpuinfo") as f:
        flags = f.read()
    return "avx512" if " avx512f" in flags else "avx"


def bench(q, dtype, n, steps, threads, nontemporal):
    stencil = LBStencil(Stencil.D3Q15 if q == 15 else Stencil.D3Q19)
    dh = ps.create_data_handling(domain_size=(n, n, n), periodicity=True,
                                 default_target=ps.Target.CPU, default_layout="fzyx")
    src = dh.add_array("src", values_per_cell=stencil.Q, dtype=dtype, alignment=64)
    dst = dh.add_array("dst", values_per_cell=stencil.Q, dtype=dtype, alignment=64)
    lbm_config = LBMConfig(stencil=stencil, method=Method.TRT, relaxation_rate=1.0,
                           compressible=True, streaming_pattern="pull")
    lbm_opt = LBMOptimisation(symbolic_field=src, symbolic_temporary_field=dst,
                              cse_global=True, field_layout="fzyx")
    update = create_lb_update_rule(lbm_config=lbm_config, lbm_optimisation=lbm_opt)
    config = ps.CreateKernelConfig(
        target=ps.Target.CPU, data_type=dtype, cpu_openmp=threads,
        cpu_vectorize_info={"instruction_set": instruction_set(), "assume_aligned": True,
                            "nontemporal": nontemporal, "assume_inner_stride_one": True})
    kernel = ps.create_kernel(update, config=config).compile()
    w = np.array(stencil.weights if hasattr(stencil, "weights") else [1.0 / stencil.Q] * stencil.Q)
    for b in dh.iterate(ghost_layers=True):
        b["src"][...] = 1.0 / stencil.Q
        b["dst"][...] = 1.0 / stencil.Q
    for _ in range(max(steps // 5, 2)):
        dh.run_kernel(kernel)
        dh.swap("src", "dst")
    t = time.perf_counter()
    for _ in range(steps):
        dh.run_kernel(kernel)
        dh.swap("src", "dst")
    dt = time.perf_counter() - t
    return n ** 3 * steps / dt / 1e6


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--n", type=int, default=100)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--lattice", choices=("d3q15", "d3q19"), action="append",
                   help="only these lattices (default both)")
    p.add_argument("--precision", choices=("float64", "float32"), action="append",
                   help="only these precisions (default both)")
    a = p.parse_args()
    for q in (15, 19):
        if a.lattice and f"d3q{q}" not in a.lattice:
            continue
        for dtype in ("float64", "float32"):
            if a.precision and dtype not in a.precision:
                continue
            for nt in (False, True):
                mlups = bench(q, dtype, a.n, a.steps, a.threads, nt)
                print(json.dumps({"code": "lbmpy 1.3.7", "lattice": f"d3q{q}", "precision": dtype,
                                  "nontemporal": nt, "instruction_set": instruction_set(), "n": a.n, "threads": a.threads,
                                  "mlups": round(mlups, 1)}), flush=True)


if __name__ == "__main__":
    main()
