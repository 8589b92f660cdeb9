"""Do the surrogate's captures below the period-1 stability limit sit on exact period-2 islands?

    python docs/studies/capture_islands.py --symplectic SYMPLECTIC.nc --band BAND_DIR \
        --islands ISLANDS.txt [--table-band LO HI] [--orbits N] [--control-orbits N]
        [--above N] [--limit W] [--leads N ...] [--max-cases N]

Inputs: the walk datasets of ``docs/studies/band_capture.py SYMPLECTIC.nc BAND_DIR ...``
(BAND_DIR/band_theta-star_bicubic.nc and band_theta-star_linear.nc; SYMPLECTIC.nc only
fixes the band the theta-star store was cut to, so that the chains can be rerun) and the
island table of ``docs/studies/portrait_islands.py SIGMA LO HI K`` (lines ``k=... theta=...
omega=... m=... tr=... R=... elliptic|hyperbolic area=... halfwidth=... pts=[...]``) over
--table-band LO HI (default 900 1100). The table may be partial: that script finds all orbits
of period k in the band, then prints them in order of spin while it measures the islands,
so period k is complete up to the last spin printed for it (everywhere, once period k + 1
has started). Where a capture spin w is not covered, the same search and island
measurement (`islands.symmetric_orbits`, `islands.island_area` with 200 cycles and 6
bisections, finite-difference Jacobians, fast engine tol 1e-12: the settings of
portrait_islands.py) are run here over w +- 0.75 n and appended, in the table's format, to
OUT/islands_local.txt (reused on a rerun); the output says which rows come from where.

For every theta-star capture after the start with spin below --limit (default 963.5 n,
between the restoring roots at 963.0 n (reflection hyperbolic) and 963.5 n (elliptic)), and,
as a control, the first --above (default 3) captures above it of each map:

(a) the surrogate's state at the capture orbit (``spinmodel.capture.state_at``: the chain
    rerun with the detector off) and its final state (N_stuck orbits later, in the walk
    file) against the exact elliptic island of period 1 or 2 nearest the final state (both
    states against that one island): d_omega and d_theta
    (angle difference reduced mod pi to (-pi/2, pi/2]; the map commutes with
    theta -> theta + pi) from the nearest point of the chain, against the island's extent
    around that point;
    With --leads (default 20000 1000), the states that many orbits before the capture
    orbit are tested the same way (where the surrogate chain came from);
(b) the exact verdict: the compiled engine (``spinmodel.fast.iterate``, tol 1e-10, the
    walk's exact default; the islands use the table's 1e-12) from both states for --orbits
    orbits (default 1e5; a run is stopped when the spin leaves +-2 n of the surrogate's
    capture spin), with the orbits until the exact orbit first leaves the island's omega
    extent, the island, and +-2 n.

Island extent (defined here): the point x_p is refined by 2-D Newton on the fast engine;
from the starts (theta_p, omega_p +- hw), hw the table's half-width (the last start its
bisection found trapped for 200 cycles), 200 cycles of Phi^k are iterated. The curves'
points next to each point of the chain give its extent: the angle half-extent
max |d_theta| and the omega half-extent max |d_omega| (larger than hw when the island is
tilted), and the island's boundary as the outer radius along each of 72 rays from the
point in coordinates scaled by those extents (assumed star-shaped, as `island_area`
assumes). "radius" is a state's distance from the point along its ray in units of that
boundary: <= 1 is inside the island. A state counts as "in the half-width" when |d_omega|
is within the omega extent of the chain's point whose island it is nearest.

Control: exact starts at (theta_p, omega_p +- hw/2) of every period-2 chain that is the
nearest island of a capture, --control-orbits orbits (default 1e5): they must stay inside.

With --walk FILE ..., the captures of those walk files (``spinmodel walk --method
theta-star`` on the bundled store, uncut) at spins above --walk-min (default 900 n) are tested
instead of the band datasets.

Prints every case as it goes and writes OUT/capture_islands.nc (one row per case) after
every case; ISLANDS.txt is the log of portrait_islands.py (its OUT/log.txt).
"""

from __future__ import annotations

import math
import re
import time
from pathlib import Path

import _study
import numpy as np
import xarray as xr

from spinmodel import SpinModel, fast
from spinmodel.bundled import bundled_path
from spinmodel.capture import state_at
from spinmodel.portrait import islands as I
from spinmodel.surrogate import Surrogate, open_store
from spinmodel.symplectic import SymplecticSurrogate, open_symplectic
from spinmodel.walk import spec_from_walk

E, SIGMA = 0.9684, 0.2
#: Engine tolerance of the exact runs (the walk's exact default; the island points and
#: extents use the table's `islands.FAST_TOL` = 1e-12, 2.7 times slower here; the
#: difference, ~1e-9 n per orbit, is far below the islands' 0.01-0.1 n).
TOL = 1e-10
#: Band of the exact runs around the surrogate's capture spin (the detector width), n.
BAND = 2.0
#: Cycles of Phi^k for the island's boundary curve (as the table's area bisection).
CYCLES = 200
LINE = re.compile(
    r"k=(\d+) theta=(\S+) omega=(\S+) m=(-?\d+) tr=(\S+) R=(\S+) (elliptic|hyperbolic"
    r"|parabolic)( refl)? area=(\S+) halfwidth=(\S+)"
)


def wrap_pi(x):
    """Angle difference reduced to (-pi/2, pi/2] (the map commutes with theta -> theta + pi)."""
    return np.pi / 2 - np.mod(np.pi / 2 - np.asarray(x, dtype=float), np.pi)


def read_table(path):
    """Rows of the island table: dicts with k, theta, omega, m, tr, kind, hw."""
    rows = []
    for line in Path(path).read_text().splitlines():
        g = LINE.search(line)
        if g:
            rows.append(
                dict(
                    k=int(g[1]),
                    theta=float(g[2]),
                    omega=float(g[3]),
                    m=int(g[4]),
                    tr=float(g[5]),
                    kind=g[7] + (" refl" if g[8] else ""),
                    area=float(g[9]),
                    hw=float(g[10]),
                )
            )
    return rows


def snap(theta):
    """theta printed to 4 decimals: snap to the symmetry line it lies on."""
    for s in (0.0, math.pi / 2, math.pi):
        if abs(theta - s) < 2e-4:
            return s % math.pi
    return theta


class Island:
    """An elliptic period-k chain of the exact map with its extent around every point."""

    def __init__(self, pm, row):
        self.row = row
        self.k = row["k"]
        x0 = (snap(row["theta"]), row["omega"])
        orb = I.refine_spin_orbit(pm, x0, self.k, winding=row["m"], jacobian="fd", tol=1e-10)
        self.pts = np.array(orb.points, dtype=float)
        self.trace = orb.stability.trace
        hw = row["hw"]
        boxes = np.zeros((self.k, 2))
        curves = [[] for _ in range(self.k)]
        trapped = 0
        for sign in (1.0, -1.0):
            X = np.array([[self.pts[0, 0], self.pts[0, 1] + sign * hw]])
            d = np.empty((CYCLES * self.k, 2))
            ok = True
            for i in range(CYCLES * self.k):
                X = pm.advance(X)
                X[:, 0] = np.mod(X[:, 0], math.pi)  # Phi commutes with theta -> theta + pi
                j = (i + 1) % self.k
                dw = X[0, 1] - self.pts[j, 1]
                dt = float(wrap_pi(X[0, 0] - self.pts[j, 0]))
                if abs(dw) > 0.25 / self.k:
                    ok = False
                    break
                d[i] = (dt, dw)
            if not ok:
                continue
            trapped += 1
            for j in range(self.k):
                sel = d[(np.arange(d.shape[0]) + 1) % self.k == j]
                boxes[j] = np.maximum(boxes[j], np.abs(sel).max(axis=0))
                curves[j].append(sel)
        #: per point: (angle half-extent rad, omega half-extent n) of the boundary curves;
        #: zero if neither start at the half-width was trapped (island not confirmed).
        self.box = boxes
        self.trapped = trapped
        # Radius of the outer boundary curve along each ray from the point, in coordinates
        # scaled by the box (the curve is assumed star-shaped about the point, as in
        # `islands.island_area`): a state is inside the island when its radius along its
        # ray is below the curve's.
        self.rays = []
        for j in range(self.k):
            if not curves[j]:
                self.rays.append(None)
                continue
            c = np.concatenate(curves[j]) / boxes[j]
            phi = np.arctan2(c[:, 1], c[:, 0])
            rho = np.hypot(c[:, 0], c[:, 1])
            nb = 72
            b = ((phi + np.pi) / (2 * np.pi) * nb).astype(int) % nb
            rmax = np.full(nb, np.nan)
            for q in range(nb):
                if np.any(b == q):
                    rmax[q] = rho[b == q].max()
            good = np.isfinite(rmax)
            centres = -np.pi + (np.arange(nb) + 0.5) * 2 * np.pi / nb
            self.rays.append((centres[good], rmax[good]))

    def radius(self, j, dt, dw):
        """Radius of (dt, dw) from point j in units of the boundary curve's along its ray
        (<= 1: inside the island); inf if the island was not confirmed."""
        if self.rays[j] is None:
            return np.full(np.shape(dt), np.inf)
        u = np.asarray(dt) / self.box[j, 0]
        v = np.asarray(dw) / self.box[j, 1]
        phi = np.arctan2(v, u)
        c, r = self.rays[j]
        edge = np.interp(phi, c, r, period=2 * np.pi)
        return np.hypot(u, v) / edge

    def nearest(self, theta, omega):
        """(index of the nearest point, d_theta, d_omega, radius in boundary units)."""
        dt = wrap_pi(theta - self.pts[:, 0])
        dw = omega - self.pts[:, 1]
        D = np.array([float(self.radius(j, dt[j], dw[j])) for j in range(self.k)])
        j = int(np.argmin(D)) if np.isfinite(D).any() else int(np.argmin(np.abs(dw)))
        return j, float(dt[j]), float(dw[j]), float(D[j])

    def label(self):
        p = "/".join(f"{w:.4f}" for w in self.pts[:, 1])
        return f"k={self.k} {self.row['kind']} line {self.pts[0, 0]:.3f} at {p} n"


def exact_run(theta, omega, orbits, w_ref, island):
    """Exact orbit from (theta, omega) for up to ``orbits`` orbits.

    The run is stopped once the spin is more than BAND n farther from w_ref (the
    surrogate's capture spin) than the start was (at least BAND n away). Returns a dict:
    orbits run; orbits until the spin first leaves w_ref +- BAND n (0 if the start is
    outside) and orbits within it in all; orbits until the state first leaves the omega
    extent of the island point it is nearest ("half-width") and the island itself
    (radius > 1); orbits in the island in all and the first one; the largest radius and
    |d_omega| from the island point over the run; the engine status.
    """
    reach = max(BAND, abs(omega - w_ref) + BAND)
    th, w, status, info = fast.iterate(
        theta,
        omega,
        E,
        SIGMA,
        orbits,
        TOL,
        1,
        stop_above=w_ref + reach,
        stop_below=max(w_ref - reach, 0.0),
        full_output=True,
        raise_on_fail=False,
    )
    th, w = th[1:], w[1:]
    near = np.abs(w - w_ref) < BAND

    def first_false(x):
        return int(np.argmin(x)) if not x.all() else int(x.size)

    out = dict(
        exact_orbits=int(info["orbits_done"]),
        orbits_in_band=first_false(near),
        orbits_near=int(near.sum()),
        status=int(status),
    )
    if island is None:
        return dict(
            out,
            orbits_in_halfwidth=-1,
            orbits_in_island=-1,
            island_orbits_total=-1,
            first_in_island=-1,
            max_radius=math.nan,
            max_d_omega=math.nan,
        )
    dts = wrap_pi(th[:, None] - island.pts[None, :, 0])
    dws = w[:, None] - island.pts[None, :, 1]
    rad = np.column_stack([island.radius(q, dts[:, q], dws[:, q]) for q in range(island.k)])
    j = np.argmin(rad, axis=1)  # the point of the chain whose island the state is nearest
    r = np.arange(w.size)
    in_w = np.abs(dws[r, j]) <= island.box[j, 1]
    in_box = rad[r, j] <= 1.0
    hits = np.flatnonzero(in_box)
    return dict(
        out,
        orbits_in_halfwidth=first_false(in_w),
        orbits_in_island=first_false(in_box),
        island_orbits_total=int(in_box.sum()),
        first_in_island=int(hits[0]) + 1 if hits.size else -1,
        max_radius=float(rad[r, j].max()),
        max_d_omega=float(np.abs(dws[r, j]).max()),
    )


def report(x):
    """One line of an exact run's result."""
    return (
        f"exact {x['exact_orbits']} orbits: in half-width {x['orbits_in_halfwidth']}, in "
        f"island {x['orbits_in_island']} (in all {x['island_orbits_total']}, first at "
        f"{x['first_in_island']}; max radius {x['max_radius']:.2f}, max |d_omega| "
        f"{x['max_d_omega']:.4f} n), within {BAND:g} n {x['orbits_in_band']} (in all "
        f"{x['orbits_near']})"
    )


def covered(rows, k, lo, hi):
    """Spin range over which period k of a (partial) portrait_islands.py table is complete."""
    if any(r["k"] > k for r in rows):
        return lo, hi
    w = [r["omega"] for r in rows if r["k"] == k]
    return (lo, max(w)) if w else (lo, lo)


def local_rows(pm, cache, w, kmax=2, margin=0.75):
    """Orbits of periods 1..kmax within w +- margin n, as portrait_islands.py computes
    them, appended to (and reused from) the text file ``cache``."""
    done = []
    if cache.exists():
        for line in cache.read_text().splitlines():
            if line.startswith("# band"):
                _, _, k, lo, hi = line.split()
                done.append((int(k), float(lo), float(hi)))
    for k in range(1, kmax + 1):
        if any(kk == k and lo <= w - margin and w + margin <= hi for kk, lo, hi in done):
            continue
        lo, hi = round(w - margin, 3), round(w + margin, 3)
        t = time.perf_counter()
        lines = [f"# band {k} {lo} {hi}"]
        for o in I.symmetric_orbits(pm, lo, hi, k):
            a = hw = math.nan
            if o.stability.kind == "elliptic":
                a, hw = I.island_area(pm, o, cycles=200, bisections=6)
            lines.append(
                f"k={k} theta={o.points[0][0]:.4f} omega={o.points[0][1]:.5f} m={o.winding} "
                f"tr={o.stability.trace:+.4f} R={o.residue:+.4f} {o.stability.kind}"
                f"{' refl' if o.stability.reflection else ''} area={a:.4g} halfwidth={hw:.4g} "
                f"pts={[round(p[1], 4) for p in o.points]}"
            )
        with cache.open("a") as f:
            f.write("\n".join(lines) + "\n")
        print(
            f"  computed here: period {k} in {lo}..{hi} n, {len(lines) - 1} orbits "
            f"[{time.perf_counter() - t:.0f} s]",
            flush=True,
        )


def save(cases, path, attrs):
    out = xr.Dataset({key: ("case", np.array([c[key] for c in cases])) for key in cases[0]})
    for v, u in (("omega", "n"), ("theta", "rad"), ("d_omega", "n"), ("d_theta", "rad")):
        out[v].attrs["units"] = u
    out.attrs.update(attrs)
    tmp = path.with_suffix(".nc.tmp")
    out.to_netcdf(tmp)
    tmp.replace(path)


def main(argv=None):
    ap = _study.parser(
        "capture_islands", __doc__, quick="2 cases, 2000 orbits, 1 control above, no leads"
    )
    ap.add_argument("--symplectic", type=Path, default=None, help="symplectic store netCDF")
    ap.add_argument("--band", dest="band_dir", type=Path, required=True, help="band_capture out")
    ap.add_argument("--islands", type=Path, required=True, help="portrait_islands.py log")
    ap.add_argument("--max-cases", type=_study.positive(), default=None, help="stop after N")
    ap.add_argument("--table-band", nargs=2, type=float, default=(900.0, 1100.0))
    ap.add_argument("--orbits", type=_study.positive(), default=100_000)
    ap.add_argument("--control-orbits", type=_study.positive(), default=100_000)
    ap.add_argument("--above", type=int, default=3)
    ap.add_argument("--limit", type=float, default=963.5)
    ap.add_argument(
        "--walk",
        nargs="*",
        default=[],
        help="test the captures of these walk files (spinmodel walk on the bundled store) "
        "instead of BAND_DIR's band datasets; SYMPLECTIC.nc is then not read",
    )
    ap.add_argument(
        "--walk-min", type=float, default=900.0, help="only captures at spins above this (n)"
    )
    ap.add_argument(
        "--leads",
        type=int,
        nargs="*",
        default=[20_000, 1000],
        help="also test the surrogate states this many orbits before the capture orbit",
    )
    args = _study.parse(ap, argv)
    if args.quick:
        args.orbits, args.control_orbits, args.above, args.leads = 2000, 2000, 1, []
        args.max_cases = min(args.max_cases or 2, 2)
    _study.need(args.islands, "docs/studies/portrait_islands.py (workflow rule islands_900)")
    if not args.walk:
        if args.symplectic is None:
            _study.fail("--symplectic is needed unless --walk is given")
        _study.need(args.symplectic, "spinmodel grid --kind symplectic (rule symplectic_store)")
    with _study.Record("capture_islands", args) as rec:
        cases = study(args)
        rec.value("cases", cases)
        rec.value("summary", summarise(cases, int(args.orbits), int(args.control_orbits)))


def summarise(cases: list[dict], orbits: int, control_orbits: int) -> dict:
    """The cases grouped ``SIDE.STATE`` (``below.final``, ``below.capture_orbit``,
    ``below.lead_1000``, ``above.final``, ...; ``control``), over both maps (``all``) and per
    map (``theta-star_bicubic``, ...): count, how many are inside the island (radius <= 1), the
    ranges of radius, |d_omega|, |d_theta|, and of the exact runs: how many stay inside the
    island's omega extent and the island for every orbit run, and the ranges of the orbits
    run, in the island (first exit and in all) and the largest radius and |d_omega|."""

    def stats(group, full):
        fin = [c for c in group if math.isfinite(c["radius"])]
        d = {"count": len(group), "inside": sum(c["radius"] <= 1.0 for c in fin)}
        d["outside"] = len(fin) - d["inside"]
        for key, f in (
            ("radius", lambda c: c["radius"]),
            ("abs_d_omega", lambda c: abs(c["d_omega"])),
            ("abs_d_theta", lambda c: abs(c["d_theta"])),
            ("exact_orbits", lambda c: c["exact_orbits"]),
            ("orbits_in_island", lambda c: c["orbits_in_island"]),
            ("island_orbits_total", lambda c: c["island_orbits_total"]),
            ("max_radius", lambda c: c["max_radius"]),
            ("max_d_omega", lambda c: c["max_d_omega"]),
        ):
            vals = [f(c) for c in fin if math.isfinite(f(c))]
            if vals:
                d[f"{key}_min"], d[f"{key}_max"] = min(vals), max(vals)
        d["stay_in_halfwidth"] = sum(c["orbits_in_halfwidth"] >= full for c in fin)
        d["stay_in_island"] = sum(c["orbits_in_island"] >= full for c in fin)
        return d

    groups: dict = {}
    for c in cases:
        key = "control" if c["side"] == "control" else f"{c['side']}.{c['state'].replace(' ', '_')}"
        groups.setdefault(key, {}).setdefault("all", []).append(c)
        if c["side"] != "control":
            groups[key].setdefault(c["map"].replace(" ", "_"), []).append(c)
    out: dict = {}
    for key, maps in groups.items():
        full = control_orbits if key == "control" else orbits
        for m, group in maps.items():
            node = out
            for part in key.split("."):
                node = node.setdefault(part, {})
            node[m] = stats(group, full)
    return out


def study(args) -> list[dict]:
    """Every case of the docstring for the parsed options ``args``; returns the cases (the
    rows of OUT/capture_islands.nc)."""
    orbits, c_orbits = int(args.orbits), int(args.control_orbits)
    leads = sorted(set(args.leads), reverse=True)
    out_nc = args.out / "capture_islands.nc"
    band_dir = args.band_dir
    table = read_table(args.islands)
    t_lo, t_hi = args.table_band
    cov = {k: covered(table, k, t_lo, t_hi) for k in (1, 2)}
    for k in (1, 2):
        print(
            f"island table {args.islands}, period {k}: "
            f"{sum(1 for r in table if r['k'] == k)} orbits, complete over "
            f"{cov[k][0]:.2f}..{cov[k][1]:.2f} n",
            flush=True,
        )
    local = args.out / "islands_local.txt"
    store = open_store(bundled_path("2006 HY51", SIGMA, "theta-star"))
    if args.walk:
        # walks on the whole bundled store (spinmodel walk): high-spin captures only
        sources = [(Path(w).stem, xr.open_dataset(w).load(), store) for w in args.walk]
    else:
        sym = SymplecticSurrogate(open_symplectic(args.symplectic))
        lo, hi = sym.omega_min, sym.omega_max
        band = store.isel(omega=(store.omega.values >= lo) & (store.omega.values <= hi))
        sources = [
            (label, xr.open_dataset(band_dir / f"band_{label.replace(' ', '_')}.nc").load(), band)
            for label in ("theta-star bicubic", "theta-star linear")
        ]
    pm = I.spin_map(SpinModel(E, SIGMA), jacobian="fd")
    cache: dict[tuple, Island] = {}
    attrs = dict(
        kind="capture-islands",
        command="python docs/studies/capture_islands.py "
        + " ".join(str(a) for a in (args.symplectic, band_dir, args.islands))
        + f" --table-band {t_lo:g} {t_hi:g} --orbits {orbits} --control-orbits {c_orbits}"
        f" --above {args.above} --limit {args.limit:g} --leads "
        + " ".join(str(x) for x in leads)
        + (" --walk " + " ".join(args.walk) if args.walk else "")
        + f" --walk-min {args.walk_min:g} --out {args.out}",
        e=E,
        sigma=SIGMA,
        tol=TOL,
        orbits=orbits,
        band=BAND,
    )

    def rows_near(w):
        """Period-1 and -2 rows for spin w: the table where it is complete, else local."""
        need = any(not (cov[k][0] <= w - 0.75 and w + 0.75 <= cov[k][1]) for k in (1, 2))
        if need:
            local_rows(pm, local, w)
        loc = read_table(local) if local.exists() else []
        out = []
        for k in (1, 2):
            if cov[k][0] <= w - 0.75 and w + 0.75 <= cov[k][1]:
                out += [dict(r, src="table") for r in table if r["k"] == k]
            else:
                out += [dict(r, src="local") for r in loc if r["k"] == k]
        # an orbit found by two overlapping searches (possibly from its other point) is
        # kept once, as first found: same period, half-turns, symmetry line and class
        seen, uniq = set(), []
        for r in out:
            key = (r["k"], r["m"], round(r["theta"], 3), r["kind"])
            if abs(r["omega"] - w) < 1.5 and key not in seen:
                seen.add(key)
                uniq.append(r)
        return uniq

    def island_of(r):
        key = (r["k"], round(r["theta"], 3), round(r["omega"], 4))
        if key not in cache:
            cache[key] = Island(pm, r)
            isl = cache[key]
            print(
                f"  island {isl.label()} ({r['src']}): tr {isl.trace:+.4f}, half-width "
                f"{r['hw']:.4g} n, area {r['area']:.4g} rad n; boundary starts trapped "
                f"{isl.trapped}/2; extent per point (rad, n) {np.round(isl.box, 4).tolist()}",
                flush=True,
            )
        return cache[key]

    def nearest_island(theta, omega, rows):
        """Nearest elliptic period-1/2 island by radius (then |d_omega|)."""
        best = None
        for r in rows:
            if r["kind"] != "elliptic" or not r["hw"] > 0:
                continue
            isl = island_of(r)
            j, dt, dw, D = isl.nearest(theta, omega)
            key = (D, abs(dw))
            if best is None or key < best[0]:
                best = (key, isl, j, dt, dw, D)
        return best

    cases = []
    t0 = time.perf_counter()
    todo = []
    for label, ds, st in sources:
        spec = spec_from_walk(ds)
        sur = Surrogate(st, method=spec.interpolation, outside="nan")
        cap = ds.captured.values.astype(bool) & (ds.capture_orbit.values > 0)
        cap &= ds.omega_final.values >= args.walk_min
        idx = np.flatnonzero(cap)
        below = [c for c in idx if ds.omega_final.values[c] < args.limit]
        above = [c for c in idx if ds.omega_final.values[c] >= args.limit][: args.above]
        spins = np.round(np.sort(ds.omega_final.values[below]), 2).tolist()
        print(
            f"{label}: {idx.size} captures after the start, {len(below)} below "
            f"{args.limit:g} n (spins {spins}),"
            f" controls above: {len(above)}",
            flush=True,
        )
        todo += [(label, ds, spec, sur, c, "below") for c in below]
        todo += [(label, ds, spec, sur, c, "above") for c in above]
    # below-limit captures first, then the controls above the limit
    todo.sort(key=lambda t: t[5] != "below")
    if args.max_cases:
        todo = todo[: args.max_cases]
    for label, ds, spec, sur, c, side in todo:
        chain = int(ds.chain.values[c])
        corb = int(ds.capture_orbit.values[c])
        w_res = float(ds.omega_final.values[c])
        print(
            f"\n{label} chain {chain} ({side}), capture orbit {corb}, capture spin {w_res:.4f} n",
            flush=True,
        )
        rows = rows_near(w_res)
        p1 = [r for r in rows if r["k"] == 1]
        if p1:
            r = min(p1, key=lambda r: abs(r["omega"] - w_res))
            print(
                f"  nearest period-1 point {r['omega']:.5f} n on theta {r['theta']:.4f} "
                f"({r['kind']}, tr {r['tr']:+.4f}, {r['src']})",
                flush=True,
            )
        states = {f"lead {lead}": state_at(spec, sur, chain, max(0, corb - lead)) for lead in leads}
        states["capture orbit"] = state_at(spec, sur, chain, corb)
        states["final"] = (float(ds.theta_final.values[c]), w_res)
        # both runs are judged against the island the surrogate's final state is nearest
        fin = nearest_island(*states["final"], rows)
        for which, (th, om) in states.items():
            isl = None if fin is None else fin[1]
            b = None if isl is None else (None, isl, *isl.nearest(th, om))
            tt = time.perf_counter()
            x = exact_run(th, om, orbits, w_res, isl)
            row = dict(
                map=label,
                chain=chain,
                side=side,
                state=which,
                capture_orbit=corb,
                omega_capture=w_res,
                theta=th,
                omega=om,
                island=isl.label() if isl else "none",
                island_period=isl.k if isl else -1,
                island_omega=float(isl.pts[b[2], 1]) if isl else math.nan,
                island_halfwidth=float(isl.row["hw"]) if isl else math.nan,
                d_theta=b[3] if isl else math.nan,
                d_omega=b[4] if isl else math.nan,
                ext_theta=float(isl.box[b[2], 0]) if isl else math.nan,
                ext_omega=float(isl.box[b[2], 1]) if isl else math.nan,
                radius=b[5] if isl else math.nan,
                **x,
            )
            cases.append(row)
            print(
                f"  {which:<13} theta {th:.4f} omega {om:.4f}: nearest {row['island']}, "
                f"d_theta {row['d_theta']:+.4f} rad (extent {row['ext_theta']:.4f}), d_omega "
                f"{row['d_omega']:+.4f} n (extent {row['ext_omega']:.4f}, half-width "
                f"{row['island_halfwidth']:.4f}), radius {row['radius']:.2f}; {report(x)} "
                f"[{time.perf_counter() - tt:.0f} s]",
                flush=True,
            )
            save(cases, out_nc, attrs)
    print("\ncontrols: exact starts at omega_p +- hw/2 of the period-2 islands used above")
    used = {r["island"] for r in cases}
    for isl in cache.values():
        if isl.k != 2 or isl.label() not in used:
            continue
        hw = float(isl.row["hw"])
        for sign in (1.0, -1.0):
            th = float(isl.pts[0, 0])
            om = float(isl.pts[0, 1] + sign * hw / 2)
            tt = time.perf_counter()
            x = exact_run(th, om, c_orbits, float(isl.pts[0, 1]), isl)
            j, dt, dw, D = isl.nearest(th, om)
            cases.append(
                dict(
                    map="control",
                    chain=-1,
                    side="control",
                    state=f"omega_p {'+' if sign > 0 else '-'} hw/2",
                    capture_orbit=-1,
                    omega_capture=float(isl.pts[0, 1]),
                    theta=th,
                    omega=om,
                    island=isl.label(),
                    island_period=2,
                    island_omega=float(isl.pts[0, 1]),
                    island_halfwidth=hw,
                    d_theta=dt,
                    d_omega=dw,
                    ext_theta=float(isl.box[0, 0]),
                    ext_omega=float(isl.box[0, 1]),
                    radius=D,
                    **x,
                )
            )
            print(
                f"  {isl.label()}, start omega {om:.5f} (radius {D:.2f}): {report(x)} "
                f"[{time.perf_counter() - tt:.0f} s]",
                flush=True,
            )
            save(cases, out_nc, attrs)
    print(f"\n{len(cases)} cases in {time.perf_counter() - t0:.0f} s")
    return cases


if __name__ == "__main__":
    main()
