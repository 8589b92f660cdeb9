"""The white dwarf's luminosity law (`spinmodel.radiation.white_dwarf_luminosity`) against a
published cooling track it does not contain, and its form against its source (issue 30).

The track is the Montreal sequence for a 0.6 M_sun carbon-oxygen white dwarf with a
hydrogen atmosphere (docs/studies/yorp_wd_track.csv, with its source): M_bol and age by
T_eff, 1 Myr to 10 Gyr. The law is an analytic fit; what radiation.py and docs/yorp.md
claim of it is agreement within a factor 2 over that range, and that it is the
modified-Mestel form of the BSE code (exponent 1.18, offset 0.1 Myr).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from spinmodel import radiation

TRACK = Path(__file__).resolve().parents[2] / "docs" / "studies" / "yorp_wd_track.csv"


def _track():
    lines = [x for x in TRACK.read_text().splitlines() if x and not x.startswith("#")]
    return [(float(r["age_yr"]) / 1e6, 10.0 ** ((4.74 - float(r["mbol"])) / 2.5))
            for r in csv.DictReader(lines)]  # fmt: skip


def test_the_law_follows_the_published_cooling_track_within_a_factor_two():
    track = _track()
    assert len(track) >= 10 and track[0][0] < 2 and track[-1][0] > 9000
    dex = []
    for age_myr, lum in track:
        ratio = radiation.white_dwarf_luminosity(age_myr, 0.6) / lum
        assert 0.5 < ratio < 2.0, (age_myr, lum, ratio)
        dex.append(math.log10(ratio))
    assert math.sqrt(sum(d * d for d in dex) / len(dex)) < 0.2  # rms within 0.2 dex
    # the inverse: the cooling age of the track's luminosity at ~1.1 Gyr (8000 K) and
    # ~0.4 Gyr (12000 K) within a factor 1.5 of the track's age
    for age_myr, lum in (track[9], track[7]):
        assert 1 / 1.5 < radiation.white_dwarf_cooling_age(lum, 0.6) / age_myr < 1.5


def test_the_law_has_the_bse_modified_mestel_form():
    """BSE (hrdiag.f, "modified-Mestel cooling"): L proportional to M (A (t + 0.1))^-1.18
    with t in Myr below 9000 Myr: the ratio at two ages is the offset power law, and L is
    linear in the mass."""
    for t1, t2 in ((0.0, 1.0), (10.0, 3000.0), (500.0, 8999.0)):
        got = radiation.white_dwarf_luminosity(t1) / radiation.white_dwarf_luminosity(t2)
        assert got == pytest.approx(((t2 + 0.1) / (t1 + 0.1)) ** 1.18, rel=1e-12)
    assert radiation.white_dwarf_luminosity(100.0, 0.9) == pytest.approx(
        1.5 * radiation.white_dwarf_luminosity(100.0, 0.6), rel=1e-12
    )
