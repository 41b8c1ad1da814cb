"""Write assets/springs.csv: a stock-like extension-spring catalogue (run once; output committed).

No vendor table can be fetched here, so the parts are generated the way a stock range is laid
out: standard wire sizes x spring indices x active coils, each part's figures from the textbook
relations (all in app/springs/parts.py, with their sources):

- wire: music wire, diameters from the EN 10270-1 list of nominal sizes, 0.5 to 6 mm;
- index C = D/d from 4 to 14 (EN 13906-2 allows 4 to 20 for cold-coiled springs), D the mean
  coil diameter; the outer diameter D + d is rounded up to 0.1 mm as a catalogue lists it;
- rate k = G d^4 / (8 D^3 n), G = 81.5 GPa (EN 13906-2 value for EN 10270-1 wire);
- length inside the hooks, coils closed: L0 = (n + 1) d + 2 (D - d) (a full loop at each end
  whose inside is one inner diameter from the body: German / machine loops);
- initial tension F0: the middle of the achievable uncorrected stress band
  (27.4 .. 45 ksi) x exp(-0.105 C) (ODOP; Shigley Eq. 10-20), times pi d^3 / (8 D);
- maximum load: the smaller of the body limit (Bergstraesser-corrected shear
  K_B 8 F D / (pi d^3) <= 0.45 R_m) and the hook limit (bending at the loop root, Shigley
  Eq. 10-34, <= 0.75 R_m as ODOP), R_m = 2211 / d^0.145 MPa (Shigley Table 10-4), rounded down;
- maximum extended length L_max = L0 + (F_max - F0) / k.

Usage: python scripts/make_spring_catalogue.py [OUT.csv]   (default assets/springs.csv)
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from app.springs.catalogue import COLUMNS, SPRINGS_PATH, check_part  # noqa: E402
from app.springs.parts import (  # noqa: E402
    HOOK_BENDING_FRACTION,
    MATERIALS,
    SpringPart,
    allowed_shear_mpa,
    bergstrasser,
    hook_bending_stress_mpa,
    initial_tension_band_n,
    rate_n_per_mm,
    tensile_strength_mpa,
)

# EN 10270-1 nominal wire diameters (a subset of its list), mm
WIRE_MM = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.25, 1.4, 1.6, 1.8, 2.0, 2.25, 2.5, 2.8,
           3.2, 3.6, 4.0, 4.5, 5.0, 5.6, 6.0)  # fmt: skip
INDICES = (4, 5, 6, 7, 8, 10, 12, 14)
ACTIVE_COILS = (6, 9, 12, 16, 22, 30)
MAX_OUTER_MM = 60.0  # a stock range for small machines
MAX_FREE_LENGTH_MM = 300.0
MATERIAL = "music wire"


def _sig_floor(x: float, digits: int = 3) -> float:
    """Round down to ``digits`` significant figures (a catalogue's maximum load)."""
    e = math.floor(math.log10(x)) - digits + 1
    return round(math.floor(x / 10**e) * 10**e, max(0, -e))


def _sig(x: float, digits: int = 4) -> float:
    return float(f"{x:.{digits}g}")


def parts() -> list[SpringPart]:
    mat = MATERIALS[MATERIAL]
    out = []
    for d in WIRE_MM:
        for c in INDICES:
            outer = math.ceil(round((c * d + d) * 10, 6)) / 10  # rounded up: index >= C
            if outer > MAX_OUTER_MM:
                continue
            mean = outer - d
            for n in ACTIVE_COILS:
                free = round((n + 1) * d + 2 * (mean - d), 1)
                if free > MAX_FREE_LENGTH_MM:
                    continue
                k = _sig(float(rate_n_per_mm(mat.shear_modulus_mpa, d, mean, n)))
                f0 = _sig(sum(initial_tension_band_n(d, mean)) / 2, 3)
                body = (
                    float(allowed_shear_mpa(mat, d))
                    * math.pi
                    * d**3
                    / (8 * mean * float(bergstrasser(mean / d)))
                )
                hook_limit = HOOK_BENDING_FRACTION * float(tensile_strength_mpa(mat, d))
                hook = hook_limit / float(hook_bending_stress_mpa(1.0, d, mean))
                f_max = _sig_floor(min(body, hook))
                l_max = round(free + (f_max - f0) / k, 1)
                part = SpringPart(
                    f"ES-{d:.2f}-{outer:.1f}-{n}", d, outer, float(n), free, f0, k, f_max,
                    l_max, MATERIAL,
                )  # fmt: skip
                check_part(part, "generated")
                out.append(part)
    return out


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else SPRINGS_PATH
    rows = parts()
    with out.open("w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLUMNS)
        for p in rows:
            w.writerow([getattr(p, col) for col in COLUMNS])
    print(f"wrote {len(rows)} parts to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
