"""Long exact orbit, resumable: chunks of 2e4 orbits, state and running extremes in JSON.

    python docs/studies/portrait_long_orbit.py SIGMA OMEGA0 ORBITS STATE.json [THETA0]

Start (theta = THETA0 rad, default 1.0, OMEGA0 n), fast engine tol 1e-10; rerun the same
command to resume.
"""

import json
import os
import sys
import time

import numpy as np

from spinmodel import fast

sig = float(sys.argv[1])
w0 = float(sys.argv[2])
total = int(float(sys.argv[3]))
out = sys.argv[4]
th0 = float(sys.argv[5]) if len(sys.argv) > 5 else 1.0
st = {
    "sigma": sig,
    "theta0": th0,
    "omega0": w0,
    "theta": th0,
    "omega": w0,
    "done": 0,
    "max": w0,
    "min": w0,
    "argmax": 0,
    "chunks": [],
}
if os.path.exists(out):
    st = json.load(open(out))
CH = 20000
while st["done"] < total:
    t = time.time()
    th, w, s, info = fast.iterate(
        st["theta"], st["omega"], 0.9684, sig, CH, tol=1e-10, record_every=1, full_output=True
    )
    i = int(np.argmax(w))
    if w[i] > st["max"]:
        st["max"] = float(w[i])
        st["argmax"] = st["done"] + i
    st["min"] = min(st["min"], float(w.min()))
    st["chunks"].append([st["done"], float(w.min()), float(w.max()), float(np.median(w))])
    st["theta"] = float(th[-1])
    st["omega"] = float(w[-1])
    st["done"] += CH
    st["status"] = int(s)
    st["sec_per_chunk"] = time.time() - t
    json.dump(st, open(out + ".tmp", "w"))
    os.replace(out + ".tmp", out)
