"""The quality function of §3.3 fed the paper's Table 2 gives its Table 3."""

import pytest

from fcgrasp.paper_example import TABLE_2, U_OB_P
from fcgrasp.quality import QualityMeasures, quality_from_measures

# Table 3: q1, q2, q3, Q.
TABLE_3 = {
    (1, 2, 4): (0.7095, 0.5172, 0.6000, 0.2202),
    (1, 2, 5): (0.4029, 0.5323, 0.7159, 0.1535),
    (1, 3, 4): (0.7581, 0.8261, 0.5875, 0.3679),
    (1, 3, 5): (0.9446, 0.9688, 0.8148, 0.7456),
    (1, 3, 7): (0.1488, 0.4426, 0.8400, 0.0552),
    (1, 4, 5): (0.6088, 0.8089, 0.7231, 0.3561),
    (1, 4, 6): (0.9558, 0.8906, 0.8182, 0.6965),
    (1, 4, 7): (0.6471, 0.4285, 0.5632, 0.1562),
    (2, 3, 7): (0.5217, 0.5554, 0.5579, 0.1617),
    (2, 4, 7): (0.9166, 0.6172, 0.5600, 0.3168),
    (3, 6, 7): (0.8776, 0.1798, 0.5467, 0.0863),
}

KIND = {(1, 4, 6): "double-opposite-parallel", (1, 2, 5): "non-parallel"}


def quality_of(row):
    d1s, d1p, d2s, d2p, d3, d4, area_p, area_f, area_uob_s = TABLE_2[row]
    measures = QualityMeasures(
        d1_s=d1s,
        d1_p=d1p,
        d2_s=d2s,
        d2_p=d2p,
        d3_p=d3,
        d4_p=d4,
        area_p=area_p,
        area_f_s=area_f,
        area_u_ob_s=area_uob_s,
        area_u_ob_p=U_OB_P,
    )
    return quality_from_measures(measures, KIND.get(row, "simple-opposite-parallel"))


@pytest.mark.parametrize("row", sorted(TABLE_3))
def test_table_2_gives_table_3(row):
    quality = quality_of(row)
    q1, q2, q3, total = TABLE_3[row]
    assert quality.q1 == pytest.approx(q1, abs=1e-3)
    assert quality.q2 == pytest.approx(q2, abs=1e-3)
    assert quality.q3 == pytest.approx(q3, abs=1e-3)
    assert quality.total == pytest.approx(total, abs=1e-3)


def test_row_1_2_7_the_paper_typo():
    # c_m lies outside F^s ("-" in Table 2): q1 = 0 and Q = 0, as Table 3 says. Its q2 prints
    # 0.3304, but its Table 2 row gives (4.8/16.8 + 10/32)/2 = 0.2991; area(P^p) = 12 instead
    # of 10 would give 0.3304, so one of the paper's two numbers is a typo. q3 = (3.8 - 1.5)/3.8.
    quality = quality_of((1, 2, 7))
    assert quality.q1 == 0.0
    assert quality.q2 == pytest.approx(0.5 * (4.8 / 16.8 + 10 / 32), abs=1e-12)
    assert quality.q2 == pytest.approx(0.2991, abs=1e-4)
    assert quality.q3 == pytest.approx(0.6053, abs=1e-4)
    assert quality.total == 0.0


def test_double_set_with_c_ua_outside_p_has_q3_zero():
    base = quality_of((1, 4, 6)).measures
    outside = QualityMeasures(**{**base.__dict__, "c_ua_in_p": False})
    assert quality_from_measures(outside, "double-opposite-parallel").q3 == 0.0
    assert quality_from_measures(outside, "non-parallel").q3 == pytest.approx(0.8182, abs=1e-3)


def test_best_set_of_table_3_is_1_3_5_then_1_4_6():
    ranking = sorted(TABLE_2, key=lambda row: -quality_of(row).total)
    assert ranking[:2] == [(1, 3, 5), (1, 4, 6)]
