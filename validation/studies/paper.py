"""Numbers published in the paper (Nikolic & Salinic), used as regression targets."""

from __future__ import annotations

#: Table 1: critical hub rate theta'_cr in rad/s (two decimals) at n = 20, by tip mass m_T in kg.
TABLE_1: dict[float, float] = {
    0.0: 2.91,
    0.1: 2.61,
    0.3: 2.20,
    0.5: 1.94,
    0.7: 1.75,
    0.9: 1.61,
    1.0: 1.55,
}

#: Number of elastic segments the paper uses throughout Section 4.
PAPER_SEGMENTS = 20
