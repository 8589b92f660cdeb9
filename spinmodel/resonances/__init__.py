"""The resonance tools by concept (issue 27); `spinmodel.resonance` is their public face.

`common` (constants, `Resonance`: the resonance record, a `portrait.periodic.PeriodicOrbit`),
`points` (periodic points of a CasADi map, the exact step), `fixed` (Newton from a guess,
the paper's update-amplitude criterion), `islands` (half-widths), `scan` (symmetric fixed
points on the symmetry lines), `datasets` and `verify`.

``spinmodel.resonances.Resonance`` is the record's public name; the old names
`FixedPoint` and `PeriodicPoint` stay importable (from here and from `spinmodel.resonance`)
as deprecated aliases for one release.
"""

from .common import FixedPoint, Resonance
from .points import PeriodicPoint

__all__ = ["FixedPoint", "PeriodicPoint", "Resonance"]
