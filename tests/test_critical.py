"""Table 1 as a regression, and convergence of the critical rate to the continuum."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from models import rsm_matrices
from models import BeamParameters, continuum, rsm_linear
from validation.cli import main
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.scene import load_scene
from validation.studies.table1 import critical_table
from validation.studies.paper import TABLE_1


def test_table_1_reproduced_at_n20_to_printed_decimals():
    rows = critical_table()
    assert [row.tip_mass for row in rows] == list(TABLE_1)
    for row in rows:
        assert row.n == 20
        assert abs(row.critical_rate - TABLE_1[row.tip_mass]) < 0.005, row


def test_cli_json_keys_and_values(capsys):
    assert main(["critical", "--json", "--tip-mass", "0.5", "--tip-mass", "0.2", "--n", "10"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [set(r) for r in rows] == [{"tip_mass", "n", "critical_rate", "critical_speed", "paper", "continuum"}] * 2
    assert rows[0]["paper"] == 1.94 and rows[1]["paper"] is None
    assert rows[0]["n"] == 10 and all(r["critical_speed"] == r["critical_rate"] for r in rows)
    assert rows[0]["critical_rate"] == pytest.approx(
        rsm_linear.critical_rate(BeamParameters(tip_mass=0.5), 10), rel=1e-12
    )


def test_cli_table_lists_all_seven(capsys):
    assert main(["critical"]) == 0
    out = capsys.readouterr().out
    assert "2.91" in out and len(out.strip().splitlines()) == 2 + len(TABLE_1)


def test_continuum_eigenvalues_match_published_constants():
    # beta_1 L of the clamped-free beam: 1.87510 (no tip mass), 1.24792 for m_T/(rho A L) = 1
    assert continuum.first_eigenvalue(0.0) == pytest.approx(1.8751040687, abs=1e-9)
    assert continuum.first_eigenvalue(1.0) == pytest.approx(1.24792, abs=1e-5)


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_critical_rate_converges_to_continuum_at_second_order(tip_mass):
    exact = continuum.critical_rate(BeamParameters(tip_mass=tip_mass))
    ns = [10, 20, 40, 80, 160]
    errors = np.array(
        [rsm_linear.critical_rate(BeamParameters(tip_mass=tip_mass), n) - exact for n in ns]
    )
    assert np.all(errors > 0)  # the discrete chain is stiffer
    assert np.all(np.diff(errors) < 0)
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.1), orders
    assert errors[-1] / exact < 2e-5


def test_critical_rate_independent_of_hub_radius():
    a = rsm_linear.critical_rate(BeamParameters(hub_radius=0.0), 20)
    b = rsm_linear.critical_rate(BeamParameters(hub_radius=3.0), 20)
    assert a == pytest.approx(b, rel=1e-10)


def test_large_n_is_practical():
    """n = 1000: K stays banded (nonzeros linear in n) and the eigenproblem solves."""
    small = rsm_matrices.assemble(BeamParameters(), 100).stiffness.nnz
    large = rsm_matrices.assemble(BeamParameters(), 1000).stiffness.nnz
    assert large < 10.1 * small
    assert rsm_linear.critical_rate(BeamParameters(), 1000) == pytest.approx(
        continuum.critical_rate(BeamParameters()), rel=1e-6
    )


def test_critical_rate_of_a_scene_uses_the_terms_each_model_keeps():
    scene = load_scene("fig4-wf2")
    rate = critical_rate(scene, "rsm")
    assert rate == rsm_linear.critical_rate(scene.beam, scene.discretisation.segments)
    assert abs(rate - TABLE_1[scene.beam.tip_mass]) < 0.005  # n = 20, no tip mass: Table 1
    # rsm-stiffened keeps the stiffening by default (no critical rate); the Exudyn models have none
    assert [critical_rate(scene, m) for m in ("rsm-stiffened", "chain", "ancf")] == [None, None, None]
    softening = dataclasses.replace(scene, run=dataclasses.replace(scene.run, terms=("softening", "coriolis")))
    assert critical_rate(softening, "rsm-stiffened") == rate
    stiffened = dataclasses.replace(scene, run=dataclasses.replace(scene.run, terms=("softening", "stiffening")))
    assert critical_rate(stiffened, "rsm") is None
