"""Numbers for people: the one formatter behind every report, table and figure title the tools write.

Fixed point at everyday magnitudes, a power of ten written out (4.20 × 10⁻⁶) where fixed point would need more
than five leading zeros or six integer digits, rounding that says how well a value is known; never a Python
repr or e-notation.
"""
from __future__ import annotations

import math

_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _exponent(v: float) -> int:
    return int(math.floor(math.log10(abs(v))))


def _power_of_ten(v: float, sig: int) -> str:
    ex = _exponent(v)
    return f"{v / 10 ** ex:.{max(1, sig) - 1}f} × 10{str(ex).translate(_SUPERSCRIPT)}"


def _extreme(ex: int) -> bool:
    return ex < -5 or ex >= 6


def sig(v: float | None, n: int = 3) -> str:
    """v with n significant figures, trailing zeros kept ("0.100"); "n/a" for None or a non-finite value."""
    if v is None or not math.isfinite(v):
        return "n/a"
    if v == 0:
        return "0"
    ex = _exponent(v)
    if _extreme(ex):
        return _power_of_ten(v, n)
    return f"{v:.{max(0, n - 1 - ex)}f}"


def num(v: float, decimals: int | None = None) -> str:
    """v with ``decimals`` decimals, or, without them, four significant figures and no trailing zeros."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else "n/a"
    ex = _exponent(v)
    if _extreme(ex):
        return _power_of_ten(v, 3 if decimals is None else min(6, decimals + ex + 1))
    if decimals is None:
        t = f"{v:.{max(0, 3 - ex)}f}"
        return t.rstrip("0").rstrip(".") if "." in t else t
    return f"{v:.{max(0, decimals)}f}"


def with_uncertainty(value: float | None, unc: float | None = None, unit: str = "") -> str:
    """'20.4 ± 0.8 ms': the value rounded to its uncertainty's first significant figure (two when that starts
    with 1); without an uncertainty, three significant figures; None: "not identifiable"."""
    if value is None:
        return "not identifiable"
    u = f" {unit}" if unit and unit != "1" else ""
    if unc is not None and math.isfinite(unc) and unc > 0:
        ex = _exponent(unc)
        d = max(0, -ex + (1 if unc / 10 ** ex < 2 else 0))
        if d > 3:   # below a thousandth of the unit (a delay fitted to zero): no 16-digit zeros
            return f"{0.0 if abs(value) < 5e-4 else value:.3f}{u} (± < 0.001{u})"
        return f"{value:.{d}f} ± {unc:.{d}f}{u}"
    return f"{sig(value)}{u}"


def with_interval(x: float, lo: float, hi: float, unit: str = "") -> tuple[str, str]:
    """('0.0027199 N mm/deg', '0.0027105 to 0.0027294 N mm/deg'): the value and its interval rounded to two
    significant figures of the interval's half-width."""
    u = f" {unit}" if unit else ""
    h = abs(hi - lo) / 2
    d = (1 - _exponent(h)) if h > 0 else None
    return f"{num(x, d)}{u}", f"{num(lo, d)} to {num(hi, d)}{u}"
