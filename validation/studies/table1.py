"""Table 1 of the paper: critical hub rate against tip mass, beside the continuum value."""

from __future__ import annotations

from dataclasses import dataclass, replace

from models import BeamParameters
from models import continuum, rsm_linear
from models._checks import MAX_MAGNITUDE, MIN_MAGNITUDE
from validation.studies.paper import PAPER_SEGMENTS, TABLE_1

#: Heaviest tip mass of a row, in beam masses rho A L. The continuum reference solves its
#: frequency equation for lam_1 = b_1 L in [1e-3, 2] (``models.continuum.first_eigenvalue``),
#: and a heavy tip gives lam_1^4 = 3 rho A L / m_T (the tip on the cantilever's static
#: stiffness 3 EI / L^3), so the bracket holds up to m_T = 3e12 rho A L; beyond, both columns
#: are that spring-mass rate sqrt(3 EI / (L^3 m_T)) to twelve digits.
MAX_TIP_RATIO = 1e12


@dataclass(frozen=True)
class CriticalRow:
    """One row of the critical-rate table; rates in rad/s, mass in kg."""

    tip_mass: float
    n: int
    critical_rate: float
    paper: float | None
    continuum: float


def check_tip_mass(tip_mass: float, beam: BeamParameters | None = None) -> float:
    """``tip_mass`` (kg) if a row can take it on ``beam`` (default the paper's): what
    ``BeamParameters`` allows, at most ``MAX_TIP_RATIO`` beam masses; else ValueError
    'tip_mass = <value>: must be ...'."""
    base = beam if beam is not None else BeamParameters()
    heaviest = min(MAX_TIP_RATIO * base.beam_mass, MAX_MAGNITUDE)
    try:
        mass = replace(base, tip_mass=tip_mass).tip_mass
    except ValueError:
        mass = None
    if mass is None or mass > heaviest:
        raise ValueError(
            f"tip_mass = {tip_mass!r}: must be 0 or in [{MIN_MAGNITUDE:g}, {heaviest:.3g}] kg: at most "
            f"{MAX_TIP_RATIO:g} times the beam's mass ({base.beam_mass:.4g} kg), the heaviest tip whose lam_1 the "
            "continuum reference's root finder brackets (models/continuum.py)"
        )
    return mass


def critical_table(
    tip_masses: list[float] | None = None,
    n: int = PAPER_SEGMENTS,
    beam: BeamParameters | None = None,
) -> list[CriticalRow]:
    """theta'_cr of the linear RSM with n segments for each tip mass m_T (kg).

    Parameters
    ----------
    tip_masses : list of float, optional
        m_T values in kg (``check_tip_mass``); default the seven of Table 1.
    n : int
        Number of segments of the linear model.
    beam : BeamParameters, optional
        Beam whose other parameters are used; default the paper's.
    """
    base = beam if beam is not None else BeamParameters()
    masses = list(TABLE_1) if tip_masses is None else [check_tip_mass(m, base) for m in tip_masses]
    rows = []
    for m_tip in masses:
        b = replace(base, tip_mass=m_tip)
        rows.append(
            CriticalRow(
                tip_mass=b.tip_mass,
                n=n,
                critical_rate=rsm_linear.critical_rate(b, n),
                paper=TABLE_1.get(b.tip_mass),
                continuum=continuum.critical_rate(b),
            )
        )
    return rows


def format_table(rows: list[CriticalRow]) -> str:
    """Plain-text table: paper, this suite, continuum and differences, rad/s."""
    lines = [
        "Critical hub rate theta'_cr [rad/s] of the linear rigid segment model (paper Table 1)",
        f"{'m_T [kg]':>9} {'n':>5} {'paper':>7} {'suite':>9} {'continuum':>10} "
        f"{'suite-paper':>12} {'suite-cont.':>12}",
    ]
    for row in rows:
        paper = f"{row.paper:7.2f}" if row.paper is not None else f"{'-':>7}"
        diff = f"{row.critical_rate - row.paper:+12.4f}" if row.paper is not None else f"{'-':>12}"
        lines.append(
            f"{row.tip_mass:9.3g} {row.n:5d} {paper} {row.critical_rate:9.4f} "
            f"{row.continuum:10.4f} {diff} {row.critical_rate - row.continuum:+12.4f}"
        )
    return "\n".join(lines)
