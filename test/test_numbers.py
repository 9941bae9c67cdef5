"""The one formatter for numbers people read (reports, tables, figure titles, the CLI's text)."""
from __future__ import annotations

import math
import re

from peel_ros.core.report import numbers as N
from peel_ros.core.studies import plots


def test_significant_figures_keep_fixed_point_at_everyday_magnitudes_and_write_powers_of_ten_beyond():
    assert N.sig(0.1) == "0.100" and N.sig(27.6985, 3) == "27.7" and N.sig(4.87296, 2) == "4.9"
    assert N.sig(-0.0123456) == "-0.0123" and N.sig(123456.0) == "123456"
    assert N.sig(8.98e-12) == "8.98 × 10⁻¹²" and N.sig(3.2e7, 2) == "3.2 × 10⁷"
    assert N.sig(None) == "n/a" and N.sig(math.nan) == "n/a" and N.sig(0.0) == "0"


def test_num_rounds_to_its_decimals_or_four_figures_without_trailing_zeros():
    assert N.num(0.1234567) == "0.1235" and N.num(2.5) == "2.5" and N.num(12345.6) == "12346"
    assert N.num(0.0027199, 7) == "0.0027199" and N.num(4.1978e-06) == "4.20 × 10⁻⁶"
    assert N.num(4.1978e-06, 9) == "4.198 × 10⁻⁶" and N.num(math.inf) == "n/a" and N.num(0) == "0"


def test_a_value_is_rounded_to_its_uncertainty_or_its_interval():
    assert N.with_uncertainty(20.43, 0.8, "ms") == "20.4 ± 0.8 ms"
    assert N.with_uncertainty(5.951, 0.128, "ms") == "5.95 ± 0.13 ms"
    assert N.with_uncertainty(0.1, None, "1") == "0.100"          # a dimensionless unit is not written
    assert N.with_uncertainty(3.3e-19, 3.7e-13, "ms") == "0.000 ms (± < 0.001 ms)"
    assert N.with_uncertainty(None) == "not identifiable"
    assert N.with_interval(0.00271994, 0.00271051, 0.00272937, "N mm/deg") == \
        ("0.0027199 N mm/deg", "0.0027105 to 0.0027294 N mm/deg")


def test_no_formatter_writes_e_notation_or_a_repr_at_any_magnitude():
    for ex in range(-14, 10):
        for v in (1.234 * 10 ** ex, -7.5 * 10 ** ex):
            for txt in (N.sig(v), N.num(v), N.num(v, 3), N.with_uncertainty(v, abs(v) / 10, "m"),
                        plots.fmt_value(v), *N.with_interval(v, v * 0.9, v * 1.1)):
                assert not re.search(r"\de[+-]?\d", txt), (v, txt)
                assert "inf" not in txt and "nan" not in txt, (v, txt)
