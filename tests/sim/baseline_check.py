"""Max |difference| of each built-in's signals against saved baselines (not a pytest test).

Usage: ``python tests/sim/baseline_check.py [ENGINE] [NAME ...]`` with the baselines in
``$UVMS_BASELINE`` (default /tmp/baseline), one ``<name>.npz`` per built-in with the keys
``data`` and ``names`` (``Result.data``, ``Result.names`` of a run before a change). Exits 1
when any signal differs by more than 1e-9.
"""

import os
import sys
import time

import numpy as np

from uvms.scenarios import load_scenario
from uvms.sim import simulate

BASE = os.environ.get("UVMS_BASELINE", "/tmp/baseline")
engine = sys.argv[1] if len(sys.argv) > 1 else "auto"
names = sys.argv[2:] or ["line-contact", "line-approach", "circle", "regulation", "tracking"]
worst = 0.0
for name in names:
    b = np.load(f"{BASE}/{name}.npz", allow_pickle=True)
    t0 = time.perf_counter()
    r = simulate(load_scenario(name), engine=engine)
    el = time.perf_counter() - t0
    bn = list(b["names"])
    assert list(r.names) == bn, "names differ"
    d = np.abs(r.data - b["data"]) if r.data.shape == b["data"].shape else None
    if d is None:
        print(name, "SHAPE", r.data.shape, b["data"].shape)
        worst = np.inf
        continue
    both_nan = np.isnan(r.data) & np.isnan(b["data"])
    d[both_nan] = 0.0
    m = float(np.nanmax(d)) if np.isfinite(d).all() else np.inf
    col = bn[int(np.argmax(np.max(np.nan_to_num(d, nan=np.inf), axis=0)))]
    print(f"{name:14s} max|diff| = {m:.3e} (worst column {col}), {el:.2f} s, complete={r.complete}")
    worst = max(worst, m)
print("WORST", worst)
sys.exit(0 if worst <= 1e-9 else 1)
