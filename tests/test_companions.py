"""Companions computed first on free cores (validation/pipeline/runner.py, ``Runner._prefetch``)."""

from __future__ import annotations

import os
from dataclasses import replace

from validation import load_scene
from validation.pipeline.execution import Execution
from validation.pipeline.plan import plans
from validation.pipeline.runner import Runner, result_content
from validation.pipeline.store import MemoryStore, content_key


def _scene():
    scene = load_scene("fig4-wf1")
    return replace(scene, run=replace(scene.run, end_time=2.0))


def test_companions_on_free_cores_give_the_sequential_verification(monkeypatch):
    scene = _scene()
    sequential = Runner(MemoryStore(), Execution(workers=1)).scenes([scene], ["chain"])[0]["chain"]
    monkeypatch.setattr(os, "getloadavg", lambda: (0.0, 0.0, 0.0))  # an idle machine: cores are free
    store = MemoryStore()
    parallel = Runner(store, Execution(workers=2)).scenes([scene], ["chain"])[0]["chain"]
    assert not parallel.cached and parallel.verification["companions"] == sequential.verification["companions"]
    assert parallel.estimated_error == sequential.estimated_error and parallel.verified == sequential.verified
    assert len(parallel.verification["companions"]) == 4
    stored = {key for key, _, _ in store.added}
    assert content_key(result_content(scene, parallel.configuration)) in stored and len(stored) == 5


def test_no_companion_is_prefetched_on_a_loaded_machine(monkeypatch):
    monkeypatch.setattr(os, "getloadavg", lambda: (64.0, 64.0, 64.0))
    runner = Runner(MemoryStore(), Execution(workers=2))
    assert runner._prefetch(list(plans(_scene(), ["chain"]).values()), None) == frozenset()
