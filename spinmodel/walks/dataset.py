"""The ensemble Dataset: assembly of the chunks' named arrays with units and provenance,
and the spec read back from a walk file (split from spinmodel.walk, issue 27)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import (
    ParameterError,
)
from ..provenance import cf_units, provenance, set_history
from ..registry import EXACT
from .chains import CHAIN_FIELDS
from .spec import STOP_REASONS, CaptureDetector, WalkSpec
from .stats import capture_note, ensemble_statistics, record_median


def assemble_dataset(spec: WalkSpec, parts: list[dict], surrogate, meta=None) -> xr.Dataset:
    cat = {
        n: np.concatenate([p[n] for p in parts]) for n in (*CHAIN_FIELDS, "rec", "hist", "chains")
    }
    order = np.argsort(cat["chains"])
    cat = {n: v[order] for n, v in cat.items()}
    rec, hist, chain = cat["rec"], cat["hist"], cat["chains"]
    med = record_median(rec)
    captured = cat["captured"].astype(bool)
    n_ = _coordinates(spec, chain)

    def var(dims, data, units, long):
        return (dims, data, {**cf_units(units or "1"), "long_name": long})

    ds = n_.assign(
        omega_start=var("chain", cat["omega_start"], "n", "start spin"),
        theta_start=var("chain", cat["theta_start"], "rad", "start aphelion angle"),
        omega_final=var("chain", cat["omega_final"], "n", "final aphelion spin"),
        theta_final=var(
            "chain",
            cat["theta_final"],
            "rad",
            "final aphelion angle (theta_ap; for the random-theta method the last drawn angle)",
        ),
        omega_min=var("chain", cat["omega_min"], "n", "lowest aphelion spin"),
        omega_max=var("chain", cat["omega_max"], "n", "highest aphelion spin"),
        omega_median=var(
            "chain",
            med,
            "n",
            "median of the recorded aphelion spins (every record_every-th orbit; exact "
            "order statistic)",
        ),
        orbits_run=var("chain", cat["orbits_run"], "", "orbits run"),
        first_above=var(
            "chain",
            cat["first_above"],
            "",
            f"first orbit with omega > {spec.threshold:g} n (-1: never)",
        ),
        captured=var("chain", captured, "", "captured in resonance (authors' detector)"),
        capture_orbit=var(
            "chain",
            cat["capture_orbit"],
            "",
            "orbit where the captured stretch began (-1: not captured)",
        ),
        fission_orbit=var(
            "chain",
            cat["fission_orbit"],
            "",
            "first orbit with |omega| above the fission spin (-1: none)",
        ),
        stop_reason=var("chain", cat["stop_reason"].astype(np.int8), "", "why the chain stopped"),
        omega=var(("chain", "orbit"), rec, "n", "aphelion spin, every record_every-th orbit"),
        omega_hist=var(
            "omega_bin", hist[:, 1:-1].sum(axis=0), "", "aphelion states per bin, all chains"
        ),
        omega_hist_below=var(
            (),
            int(hist[:, 0].sum()),
            "",
            f"aphelion states below the histogram's range (omega < {spec.hist_min:g} n)",
        ),
        omega_hist_above=var(
            (),
            int(hist[:, -1].sum()),
            "",
            f"aphelion states above the histogram's range (omega >= {spec.hist_max:g} n)",
        ),
    )
    ds["stop_reason"].attrs["units"] = "1"
    ds["stop_reason"].attrs["flag_values"] = np.arange(len(STOP_REASONS), dtype=np.int8)
    ds["stop_reason"].attrs["flag_meanings"] = " ".join(r.replace(" ", "_") for r in STOP_REASONS)
    ds["captured"] = ds.captured.astype(np.int8)
    ds["captured"].attrs = {
        "long_name": "captured in resonance (authors' detector)",
        "units": "1",
        "flag_values": np.array([0, 1], np.int8),
        "flag_meanings": "free captured",
    }
    if not spec.capture_active:
        ds["captured"].attrs["comment"] = capture_note(spec)
    stats = ensemble_statistics(ds, spec)
    attrs = _walk_attrs(spec, surrogate, meta)
    ds.attrs = attrs
    for k, v in stats.items():
        ds[k] = (
            (),
            v[0],
            {"long_name": v[2], **cf_units(v[3]), "ci95_low": v[1][0], "ci95_high": v[1][1]},
        )
    return ds


def _coordinates(spec: WalkSpec, chain: np.ndarray) -> xr.Dataset:
    """The walk dataset's coordinates: chain, recorded orbit, histogram bin."""
    orbit = np.arange(spec.n_records) * spec.record_every
    return xr.Dataset(
        coords={
            "chain": (
                "chain",
                chain,
                {"units": "1", "long_name": "chain index (its random stream)"},
            ),
            "orbit": (
                "orbit",
                orbit,
                {
                    "units": "1",
                    "long_name": "orbit number of the recorded "
                    "aphelion (one record every record_every orbits)",
                },
            ),
            "omega_bin": (
                "omega_bin",
                spec.hist_min + spec.hist_bin * (np.arange(spec.n_bins) + 0.5),
                {
                    "units": "1",
                    "spinmodel_units": "n",
                    "long_name": "centre of omega histogram bin",
                },
            ),
        }
    )


def _walk_attrs(spec: WalkSpec, surrogate, meta) -> dict:
    """The walk dataset's global attributes (provenance, the spec, the surrogate, the torque)."""
    attrs = provenance(
        kind="walk",
        method=spec.method,
        body=spec.body or None,
        e=spec.e,
        sigma=spec.sigma,
        chains=spec.chains,
        orbits=spec.orbits,
        seed=spec.seed,
        record_every=spec.record_every,
        interpolation=spec.interpolation if spec.method != EXACT else None,
        tol=spec.tol if spec.method == EXACT else None,
        capture=spec.capture,
        capture_detector="on" if spec.capture_active else capture_note(spec),
        capture_width=spec.detector.width,
        capture_delta=spec.detector.delta,
        n_stuck=spec.detector.n_stuck,
        fission_omega=spec.fission_omega,
        threshold=spec.threshold,
        omega0_min=spec.omega0_min,
        omega0_max=spec.omega0_max,
        surrogate=surrogate.ds.attrs.get("source_path") if surrogate is not None else None,
        surrogate_checksum=surrogate.ds.attrs.get("checksum") if surrogate is not None else None,
        surrogate_grid=surrogate.ds.attrs.get("grid_spec") if surrogate is not None else None,
        # the torque (WalkSpec.yorp), only when on: walks without it keep their attributes
        yorp_y_n2=spec.yorp if spec.yorp != 0.0 else None,
        yorp_averaging=_yorp_averaging(spec),
        **_yorp_increment(spec, surrogate),
    )
    if meta is not None:
        set_history(attrs, meta)
    return attrs


def _yorp_averaging(spec: WalkSpec) -> str | None:
    """How the walk applies the torque (None without one)."""
    if spec.yorp == 0.0:
        return None
    how = (
        "the exact map with the torque"
        if spec.method == EXACT
        else "the torque's share of each orbit added before and after the surrogate's "
        "zero-torque step (spinmodel.walks.torque)"
    )
    return (
        f"{how}; the rotation-averaged torque applied at every spin, also below the orbital "
        "rate at pericentre where the average does not hold (as the exact walks of "
        "spinmodel.breakup.yorp_fission)"
    )


def _yorp_increment(spec: WalkSpec, surrogate) -> dict:
    """A surrogate walk's per-orbit increment (rad, n) as attributes (none otherwise)."""
    if spec.yorp == 0.0 or spec.method == EXACT or surrogate is None:
        return {}
    from .torque import kernel_increment

    inc = kernel_increment(spec.yorp, spec.e, bool(getattr(surrogate, "redraws_angle", False)))
    names = ("pre_theta_rad", "pre_omega_n", "post_theta_rad", "post_omega_n")
    return {f"yorp_increment_{n}": v for n, v in zip(names, inc, strict=True)}


def spec_from_walk(ds: xr.Dataset) -> WalkSpec:
    """The WalkSpec that reproduces a walk dataset's chains (explicit starts from the file)."""
    a = ds.attrs
    if a.get("kind") != "walk":
        raise ParameterError(f"not a walk dataset (kind={a.get('kind')!r})")
    starts = tuple(zip(ds.theta_start.values.tolist(), ds.omega_start.values.tolist(), strict=True))
    return WalkSpec(
        method=a["method"],
        e=float(a["e"]),
        sigma=float(a["sigma"]),
        chains=int(a["chains"]),
        orbits=int(a["orbits"]),
        seed=int(a["seed"]),
        record_every=int(a["record_every"]),
        omega0_min=float(a["omega0_min"]),
        omega0_max=float(a["omega0_max"]),
        threshold=float(a["threshold"]),
        fission_omega=float(a["fission_omega"]),
        detector=CaptureDetector(
            width=float(a["capture_width"]),
            delta=float(a["capture_delta"]),
            n_stuck=int(a["n_stuck"]),
        ),
        interpolation=str(a.get("interpolation", "bicubic")),
        body=str(a.get("body", "")),
        tol=float(a.get("tol", 1e-10)),
        starts=starts,
        # files written before the setting existed ran the detector on every method
        capture=str(a.get("capture", "on")),
        yorp=float(a.get("yorp_y_n2", 0.0)),
    )
