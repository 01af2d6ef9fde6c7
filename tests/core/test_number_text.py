"""core.number_text: digits that follow the uncertainty, bounds as bounds, ratios in plain words."""

from __future__ import annotations

from vgyro_gui.core.number_text import bound_text, ratio_text, rounded, scientific, sigma_text, with_sigma


def test_a_value_gets_the_digits_of_two_significant_digits_of_its_sigma():
    assert with_sigma(0.35461, 0.00932) == "0.3546 ± 0.0093"
    assert with_sigma(52.3, 11.5) == "52 ± 12"  # ±22 %: two digits, not five
    assert rounded(52.3, 11.5) == "52" and rounded(691.2, 150) == "690" and rounded(12345.0, 2100) == "12300"
    assert rounded(0.0009964, 7.4e-6) == "0.0009964" and sigma_text(6.04e-6) == "0.0000060"
    assert with_sigma(3e-9, 1e-10) == "3.00e-09 ± 1.0e-10"  # past 8 decimals: exponents
    assert with_sigma(1.23456, None) == "1.235" == rounded(1.23456, 0.0)


def test_a_bound_reads_as_a_bound():
    assert bound_text(691.3) == "≤ 691 (2σ bound)"
    assert bound_text(0.001234) == "≤ 0.00123 (2σ bound)" and bound_text(12.0, level=3) == "≤ 12.0 (3σ bound)"


def test_ratios_in_plain_words_never_1x():
    assert ratio_text(1.0101) == "1 % lower" and ratio_text(1.0123) == "1.2 % lower"
    assert ratio_text(1.35) == "1.35× lower" and ratio_text(0.5) == "2× higher"
    assert ratio_text(0.95) == "5.3 % higher" and ratio_text(1.0001) == "equal"
    assert ratio_text(1.0045, 0.29) == "0.45 % lower, within its ±29 % uncertainty"
    assert ratio_text(1.5, 0.05) == "1.5× lower"  # 10 sigma: no hedge
    assert ratio_text(float("nan")) == "not comparable"


def test_a_column_in_exponent_form_keeps_the_digits_its_sigma_gives():
    assert scientific(4.0138e-4, 8.0e-5) == "4.01e-04" and scientific(0.15380, 6.6e-3) == "1.538e-01"
    assert scientific(0.15380, 1e-9) == "1.5380e-01" and scientific(0.15380, None) == "1.5380e-01"
    assert scientific(7.4972e-4, 1.5e-4) == "7.5e-04"
