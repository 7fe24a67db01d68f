"""Craig-Bampton reduction of the default gearbox casing: time, peak memory, reduced size, accuracy.

    python benchmarks/bench_reduction.py [--element-size 0.0125] [--element-order 2] [--f-cut 40000] [--n-modes 140]
                                         [--skip-check] [--smoke]

The casing is the default machine's (``unsw_spur_gearbox``, ``cms.casing``). Prints the mesh
(elements, DOFs, non-zeros) and its assembly time; then, each in a fresh process
so that the peak resident memory is its own, the reduction to the 24 hub DOFs (four bearing
centre nodes, six DOFs each) with the seed's 140 fixed-interface modes and with all modes below
``--f-cut`` (about 2 x 20 kHz): wall time, peak memory, boundary + modal size; finally the
eigenfrequencies of the 140-mode superelement (hubs free, casing on its pads) against those of the
full model up to the 100th, and the MAC of each full mode with its best-matching reduced one.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from datagen.fe.casing import casing_model, hub_boundary
from datagen.fe.reduction import mac, reduce
from datagen.machines.load import load_machine
from datagen.sim.cms import casing_geometry


def _reduce_in_child(element_size: float, order: int, n_modes: int | None, f_cut: float | None) -> dict:
    code = (
        "import json, resource, time, sys\n"
        "from datagen.fe.casing import casing_model, hub_boundary\n"
        "from datagen.fe.reduction import reduce\n"
        "from datagen.machines.load import load_machine\n"
        "from datagen.sim.cms import casing_geometry\n"
        f"g = casing_geometry(load_machine()); model = casing_model(g, {element_size}, {order})\n"
        "t = time.perf_counter()\n"
        f"se = reduce(model, hub_boundary(g), 'casing', n_modes={n_modes}, f_cut={f_cut})\n"
        "print(json.dumps({'seconds': time.perf_counter() - t, 'n_boundary': se.n_boundary,"
        " 'n_modal': len(se.frequencies), 'f_last': float(se.frequencies[-1]),"
        " 'peak_gb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6}))\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": os.path.dirname(HERE)})
    return json.loads(out.stdout.strip().splitlines()[-1])


def accuracy(model, se, n_check: int) -> None:
    """Superelement with free hubs vs the full model on its pads: both from shift-invert Lanczos."""
    from scipy.linalg import eigh
    from scipy.sparse.linalg import eigsh

    w_r, Q = eigh(se.K, se.M)
    f_r = np.sqrt(np.abs(w_r)) / (2 * np.pi)
    t = time.perf_counter()
    w_f, V_f = eigsh(model.K.tocsc(), k=n_check, M=model.M.tocsc(), sigma=-1.0)
    f_f = np.sqrt(np.abs(w_f)) / (2 * np.pi)
    err = f_r[:n_check] / f_f - 1
    shapes = mac(V_f, se.basis.T @ Q[:, :n_check + 10]).max(axis=1)  # best match: close modes may swap
    print(f"full model, {n_check} modes up to {f_f[-1]:.0f} Hz: {time.perf_counter() - t:.0f} s")
    print(f"reduced vs full: pads' rigid-body modes {', '.join(f'{f:.1f}' for f in f_f[:6])} Hz; "
          f"largest frequency error {100 * err[6:].max():.3f} % (smallest {100 * err[6:].min():.3f} %), "
          f"modes 7-{n_check}; best-match MAC min {shapes[6:].min():.3f}, median {np.median(shapes[6:]):.4f}")
    for f_max in (5e3, 10e3, f_f[-1]):
        band = slice(6, int(np.searchsorted(f_f, f_max)))
        print(f"  below {f_max / 1e3:.1f} kHz: {band.stop - 6} modes, max error {100 * err[band].max():.3f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--element-size", type=float, default=0.0125)
    ap.add_argument("--element-order", type=int, default=2, choices=(1, 2))
    ap.add_argument("--f-cut", type=float, default=40e3)
    ap.add_argument("--n-modes", type=int, default=140)
    ap.add_argument("--skip-check", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="30 mm trilinear elements, 10 modes or those below 3 kHz, "
                    "10 modes checked: a quick run of every measurement, figures meaningless")
    args = ap.parse_args()
    n_check = 10 if args.smoke else 100
    if args.smoke:
        args.element_size, args.element_order, args.n_modes, args.f_cut = 0.03, 1, 10, 3e3

    g = casing_geometry(load_machine())
    t = time.perf_counter()
    model = casing_model(g, args.element_size, args.element_order)
    print(f"casing {g.width} x {g.height} x {g.depth} m, walls {g.wall} m, element size {args.element_size} m: "
          f"{model.n_dofs} DOF, {model.K.nnz / 1e6:.1f} M non-zeros in K, assembled in {time.perf_counter() - t:.1f} s "
          f"(20-node hexahedra, rigid links, pads)")
    for n_modes, f_cut in ((args.n_modes, None), (None, args.f_cut)):
        r = _reduce_in_child(args.element_size, args.element_order, n_modes, f_cut)
        what = f"{n_modes} modes" if n_modes else f"modes below {f_cut / 1e3:.0f} kHz"
        print(f"Craig-Bampton, {what}: {r['seconds']:.1f} s, peak memory {r['peak_gb']:.2f} GB (assembly included); "
              f"reduced size {r['n_boundary']} boundary + {r['n_modal']} modal = {r['n_boundary'] + r['n_modal']} DOF, "
              f"highest fixed-interface mode {r['f_last']:.0f} Hz")
    print(f"this process: peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:.2f} GB")
    if not args.skip_check:
        se = reduce(model, hub_boundary(g), "casing", n_modes=args.n_modes)
        accuracy(model, se, n_check)


if __name__ == "__main__":
    main()
