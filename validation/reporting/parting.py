"""The report's section on where the beam formulations part (``validation.studies.parting``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict

import numpy as np
import pandas as pd

from models import rotating_continuum, scales
from validation.pipeline.scene import Scene
from validation.reporting.render import Section, file_link, significant
from validation.studies.parting import ASSUMES, SHEAR_STIFF, Parting

#: The section's data file.
PARTING_FILE = "parting.csv"


def parting_frame(rows: Sequence[Parting], omega_s: float) -> pd.DataFrame:
    """The rows as a table: the ``Parting`` fields (rad/s) and ``rate_omega_s``, the rate in omega_s."""
    frame = pd.DataFrame([asdict(row) for row in rows])
    frame.insert(2, "rate_omega_s", frame["rate"] / omega_s)
    return frame


def _verdict(row: Parting) -> str:
    if row.frequency is None:
        return "unstable" if not row.note else f"no frequency ({row.note})"
    if row.parts is None:
        return f"not verified ({row.note})" if row.note else "not verified"
    return "parts" if row.parts else "within its error"


def _relative(value: float | None, reference: float) -> float:
    return np.nan if value is None else value / reference - 1.0


def _difference(rows: Sequence[Parting], model: str, rate: float) -> float | None:
    found = [r for r in rows if r.model == model and r.rate == rate and r.frequency is not None]
    return found[0].frequency / found[0].continuum - 1.0 if found else None


def _decomposition(rows: Sequence[Parting], rate: float, omega_s: float) -> str:
    """Sentences that split beam2d's difference into shear, rotary inertia and the rest, where
    the rows have what it takes."""
    beam2d, stiff, ancf = (_difference(rows, m, rate) for m in ("beam2d", SHEAR_STIFF, "ancf"))
    if None in (beam2d, stiff, ancf):
        return ""
    return (f" At {rate / omega_s:.3g} ω_s beam2d sits {beam2d:+.2%} from the continuum; with its shear made 50 "
            f"times stiffer {stiff:+.2%}, so shear accounts for {beam2d - stiff:+.2%}; what remains differs from "
            f"ANCF ({ancf:+.2%}, which has no shear and no rotary inertia) by {stiff - ancf:+.2%}, the rotary "
            "inertia ρI.")


def parting_section(scene: Scene, rows: Sequence[Parting]) -> tuple[list[Section], dict[str, str]]:
    """The section and its CSV file from the study's ``rows`` on ``scene``'s beam."""
    beam = scene.beam
    omega_s = scales.omega_s(beam)
    rates = sorted({row.rate for row in rows})
    strain = ", ".join(f"{float(rotating_continuum.tension_per_rate_squared(beam, 0.0)) * w**2 / beam.axial_stiffness:.1e}"
                       for w in rates)
    axial = np.pi / 2 * np.sqrt(beam.youngs_modulus / beam.density) / beam.length
    table = pd.DataFrame([{
        "model": row.model, "θ̇ / ω_s": row.rate / omega_s,
        "ω_1 / ω_s": np.nan if row.frequency is None else row.frequency / omega_s,
        "numerical error / ω_1": (np.nan if row.error is None or row.frequency is None else row.error / row.frequency),
        "− continuum": _relative(row.frequency, row.continuum),
        "− inextensible": _relative(row.frequency, row.inextensible),
        "against the continuum": _verdict(row),
    } for row in rows])
    models = list(dict.fromkeys(row.model for row in rows))
    assumptions = pd.DataFrame({"model": models, "what it assumes": [ASSUMES.get(m, "") for m in models]})
    high = max(rates)
    parts = sorted({row.model for row in rows if row.parts and row.rate == high})
    text = (
        f"Scene `{scene.name}` ({scene.description}). Every model's lowest in-plane bending frequency ω_1 at "
        f"constant hub rates of {', '.join(f'{w / omega_s:.3g}' for w in rates)} ω_s (ω_s = {omega_s:.5g} rad/s), "
        "taken as the Campbell diagram takes it, at the scene's discretisation. Its **numerical error** is the "
        "step study of the identified free vibration plus a spatial study (the model's segments, elements or "
        "modes doubled and doubled again; three-level estimate as in the verification of every run).\n\nThe "
        "**references** are the continuum beam with its axial motion and the Coriolis coupling of axial and "
        "chordwise motion (checked against Chung and Yoo's published table of this slenderness in "
        "`tests/test_campbell.py`) and, beside it, the inextensible continuum. A model **parts** from the "
        "continuum where the difference exceeds its numerical error plus the reference's: that difference is "
        "model form, what the formulation assumes, not discretisation. "
        f"The steady strain at the root, P(0)/EA, is {strain} at these rates; the continuum drops terms of that "
        f"order (the stretched geometry and the material law), and shear and rotary inertia; the first axial "
        f"frequency at rest is {axial / omega_s:.4g} ω_s, against which the Coriolis coupling grows as "
        f"(θ̇/ω_axial)².\n\nAt {high / omega_s:.3g} ω_s "
        + (f"these part from the continuum: {', '.join(parts)}." if parts else "no model parts from the continuum.")
        + _decomposition(rows, high, omega_s)
        + f" Data: {file_link(PARTING_FILE)}."
    )
    return ([Section("Where the formulations part: a stocky beam", text, significant(table, 4)),
             Section("", "What each formulation keeps of the physics a stocky beam brings out:", assumptions)],
            {PARTING_FILE: parting_frame(rows, omega_s).to_csv(index=False)})
