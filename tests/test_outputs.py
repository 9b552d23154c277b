"""Output folders (issue 17, section 3): every name stays inside its folder and reaches no link,
concurrent commands keep each other's manifest entries, a refusing file system names the path."""

from __future__ import annotations

import errno
import hashlib
import json
import multiprocessing
import os
import re
from pathlib import Path

import pytest

from scene_files import write_scene, write_sweep_spec
from validation.cli import EXIT_ENVIRONMENT, main
from validation.support import outputs
from validation.support.faults import EnvironmentFault
from validation.support.outputs import LOCK, MANIFEST, OutputFolder


def _listed(folder: Path) -> dict[str, str]:
    return json.loads((folder / MANIFEST).read_text())["files"]


def _manifest(folder: Path, *names: str) -> Path:
    """A manifest in ``folder`` listing ``names`` (digests that match nothing: a listed name is
    owned whatever its content)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / MANIFEST).write_text(json.dumps({"files": {name: "0" * 64 for name in names}}))
    return folder / MANIFEST


@pytest.fixture
def victim(tmp_path) -> Path:
    """A file outside the output folder ``tmp_path / "out"`` that nothing may touch."""
    path = tmp_path / "elsewhere" / "victim.txt"
    path.parent.mkdir()
    path.write_text("precious")
    return path


@pytest.mark.parametrize("entry, why", [
    ("b06/../../elsewhere/victim.txt", "goes up with '..'"),
    (None, "is an absolute path"),  # the victim's absolute path
    # '..' that stays inside is refused too: a second spelling of a file written now under its
    # plain name would make stale removal delete that file
    ("b06/../b06/sweep.csv", "goes up with '..'"),
    ("b06//sweep.csv", "is not a plain relative path"),
    ("./sweep.csv", "is not a plain relative path"),
    ("", "is not a plain relative path"),
    (LOCK, "is the folder's own bookkeeping"),
], ids=["traversal", "absolute", "dot-dot-inside", "empty-part", "dot", "empty", "lock"])
def test_a_manifest_entry_that_is_not_a_plain_path_inside_is_refused_when_read(tmp_path, victim, entry, why):
    out = tmp_path / "out"
    entry = str(victim) if entry is None else entry
    manifest = _manifest(out, "b06/sweep.csv", entry)
    with pytest.raises(EnvironmentFault) as refused:
        OutputFolder(out)
    message = str(refused.value)
    assert message.startswith(f"{manifest}: entry {entry!r} {why};") and "\n" not in message, message
    assert victim.read_text() == "precious"


def test_a_manifest_poisoned_while_the_command_ran_is_refused_at_finish_and_deletes_nothing(tmp_path, victim):
    out = tmp_path / "out"
    _manifest(out, "b06/old.png")
    (out / "b06" / "old.png").parent.mkdir()
    (out / "b06" / "old.png").write_bytes(b"png")
    folder = OutputFolder(out)
    folder.claim(["b06/sweep.csv"])
    folder.write("b06/sweep.csv", "a,b\n")
    _manifest(out, "b06/old.png", "b06/../../elsewhere/victim.txt")
    with pytest.raises(EnvironmentFault, match=re.escape("'b06/../../elsewhere/victim.txt' goes up with '..'")):
        folder.finish(remove_stale=True, within="b06/")
    assert victim.read_text() == "precious" and (out / "b06" / "old.png").exists()


@pytest.fixture
def linked(tmp_path, victim) -> Path:
    """``out/sub``: a symbolic link to the victim's folder; ``out/link.txt``: one to the victim."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "sub").symlink_to(victim.parent, target_is_directory=True)
    (out / "link.txt").symlink_to(victim)
    return out


@pytest.mark.parametrize("entry, link", [("sub/victim.txt", "sub"), ("link.txt", "link.txt")],
                         ids=["symlinked-subfolder", "symlinked-file"])
def test_a_manifest_entry_through_a_link_is_refused_and_nothing_is_removed(linked, victim, entry, link):
    manifest = _manifest(linked, entry)
    with pytest.raises(EnvironmentFault) as refused:
        OutputFolder(linked)
    assert str(refused.value).startswith(f"{manifest}: entry {entry!r} goes through the symbolic link "
                                         f"{linked / link};")
    assert victim.read_text() == "precious"


@pytest.mark.parametrize("name, link", [("sub/new.csv", "sub"), ("sub/victim.txt", "sub"), ("link.txt", "link.txt")],
                         ids=["new-file-in-symlinked-subfolder", "file-in-symlinked-subfolder", "symlinked-file"])
def test_a_name_through_a_link_is_refused_by_claim(linked, victim, name, link):
    expected = f"--out {linked}: {name} goes through the symbolic link {linked / link}, which this suite did not write"
    with pytest.raises(ValueError, match="^" + re.escape(expected)):
        OutputFolder(linked).claim([name])
    assert victim.read_text() == "precious" and sorted(p.name for p in victim.parent.iterdir()) == ["victim.txt"]


def test_a_link_that_appears_after_the_claim_is_refused_by_write(tmp_path, victim):
    out = tmp_path / "out"
    folder = OutputFolder(out)
    folder.claim(["sub/new.csv"])
    out.mkdir()
    (out / "sub").symlink_to(victim.parent, target_is_directory=True)
    with pytest.raises(ValueError, match=re.escape(f"{out / 'sub'}, which this suite did not write")):
        folder.write("sub/new.csv", "ours")
    assert sorted(p.name for p in victim.parent.iterdir()) == ["victim.txt"] and folder.written == {}


def test_a_symlinked_manifest_is_refused(tmp_path, victim):
    out = tmp_path / "out"
    out.mkdir()
    (out / MANIFEST).symlink_to(victim)
    with pytest.raises(EnvironmentFault, match="^" + re.escape(f"{out / MANIFEST}: a symbolic link")):
        OutputFolder(out)


@pytest.mark.parametrize("name, why", [("../x.csv", "goes up with '..'"), ("/tmp/x.csv", "is an absolute path"),
                                       ("a/../x.csv", "goes up with '..'"),
                                       (MANIFEST, "is the folder's own bookkeeping")])
def test_a_name_that_is_not_plain_is_refused_by_claim(tmp_path, name, why):
    expected = f"file name '{name}' {why}; this suite writes only files inside the folder"
    with pytest.raises(ValueError, match=re.escape(expected)):
        OutputFolder(tmp_path / "out").claim([name])
    assert not (tmp_path / "out").exists()


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def test_stale_removal_takes_only_what_this_command_owned_and_others_left_unchanged(tmp_path):
    """Two commands on one folder, interleaved: each keeps the other's entries, and removes only
    the stale files its own manifest listed that the other did not remove or rewrite since."""
    out = tmp_path / "out"
    first = OutputFolder(out)
    for name in ("g/keep.csv", "g/stale.png", "g/rewritten.png", "g/gone.png"):
        first.write(name, name)
    first.finish()
    mine, theirs = OutputFolder(out), OutputFolder(out)  # both start from the same manifest
    for name, text in (("g/keep.csv", "g/keep.csv"), ("g/stale.png", "g/stale.png"),
                       ("g/rewritten.png", "rewritten"), ("g/new.png", "theirs")):
        theirs.write(name, text)
    theirs.finish(remove_stale=True, within="g/")  # removes g/gone.png
    assert not (out / "g" / "gone.png").exists()
    mine.write("g/keep.csv", "g/keep.csv")
    mine.finish(remove_stale=True, within="g/")
    assert _listed(out) == {"g/keep.csv": _digest("g/keep.csv"), "g/new.png": _digest("theirs"),
                            "g/rewritten.png": _digest("rewritten")}
    assert sorted(p.name for p in (out / "g").iterdir()) == ["keep.csv", "new.png", "rewritten.png"]


def test_a_volatile_file_is_listed_without_its_digest_and_still_owned(tmp_path):
    """Wall times change while results do not: the manifest lists such a file as VOLATILE, so
    two builds that differ only in it leave the same manifest; it stays owned and removable."""
    out = tmp_path / "out"
    manifests = []
    for wall in ("1.0", "2.5"):
        folder = OutputFolder(out, volatile=["timings.csv"])
        folder.claim(["result.csv", "timings.csv"])
        folder.write("result.csv", "same")
        folder.write("timings.csv", wall)
        folder.finish()
        manifests.append((out / MANIFEST).read_bytes())
    assert manifests[0] == manifests[1]
    assert _listed(out) == {"result.csv": _digest("same"), "timings.csv": outputs.VOLATILE}
    later = OutputFolder(out)  # a build that writes no timings any more removes the stale file
    later.write("result.csv", "same")
    later.finish(remove_stale=True)
    assert not (out / "timings.csv").exists() and "timings.csv" not in _listed(out)


def concurrent_writer(out: str, tag: str, rounds: int, barrier) -> None:
    """One command per round: claim, write ``<tag>/<k>.txt`` and finish, starting each round
    together with the other writer (spawned processes import this by name)."""
    for k in range(rounds):
        barrier.wait(timeout=120)  # a hang guard only: ends the test if the other writer died
        folder = OutputFolder(out)
        folder.claim([f"{tag}/{k}.txt"])
        folder.write(f"{tag}/{k}.txt", f"{tag} {k}")
        folder.finish()


def test_two_processes_writing_one_folder_at_once_keep_every_entry(tmp_path):
    """Two processes finish into one folder round after round; whatever the interleaving, the
    manifest lists every file both wrote, and the next run may overwrite all of them."""
    out, rounds = tmp_path / "out", 40
    context = multiprocessing.get_context("spawn")
    barrier = context.Barrier(2)
    writers = [context.Process(target=concurrent_writer, args=(str(out), tag, rounds, barrier)) for tag in "ab"]
    for writer in writers:
        writer.start()
    for writer in writers:
        writer.join()
    assert [writer.exitcode for writer in writers] == [0, 0]
    names = [f"{tag}/{k}.txt" for tag in "ab" for k in range(rounds)]
    assert _listed(out) == {name: _digest(f"{name[0]} {name[2:-4]}") for name in sorted(names)}
    OutputFolder(out).claim(names)  # none is refused as foreign
    assert sorted(p.name for p in out.iterdir()) == sorted([MANIFEST, LOCK, "a", "b"])  # no stray temporary file


@pytest.mark.parametrize("code, hint", [(errno.ENOSPC, "the disk is full"),
                                        (errno.EROFS, "the file system is read-only"),
                                        (errno.EACCES, "permission denied")])
def test_a_refused_write_names_the_file(tmp_path, monkeypatch, code, hint):
    out = tmp_path / "out"
    monkeypatch.setattr(outputs, "atomic_write", lambda path, data: _refuse(code))
    folder = OutputFolder(out)
    with pytest.raises(EnvironmentFault, match=re.escape(f"--out file {out / 'g' / 'a.csv'}: {hint}") + "$"):
        folder.write("g/a.csv", "a\n")
    assert folder.written == {}
    with pytest.raises(EnvironmentFault, match=re.escape(f"--out file {out / MANIFEST}: {hint}") + "$"):
        folder.finish()


def _refuse(code: int):
    # as a file object's write() raises it: no file name
    raise OSError(code, os.strerror(code))


def test_a_full_disk_under_out_ends_the_sweep_with_one_line_naming_the_file(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(outputs, "atomic_write", lambda path, data: _refuse(errno.ENOSPC))
    spec = write_sweep_spec(tmp_path, "full", {"hub.final_rate": [1.0]})
    out = tmp_path / "out"
    code = main(["sweep", str(spec), "--workers", "1", "--store", str(tmp_path / "store"), "--out", str(out)])
    assert (code, capsys.readouterr().err) == (EXIT_ENVIRONMENT, f"error: --out file {out / 'full' / 'sweep.csv'}: "
                                                                 f"the disk is full\n")


def test_a_poisoned_manifest_stops_the_sweep_before_it_computes_and_deletes_nothing(tmp_path, victim, capsys):
    """The issue's probe: a sweep named b06 whose manifest lists a file outside --out (exit 0
    and the file deleted before)."""
    spec = write_sweep_spec(tmp_path, "b06", {"hub.final_rate": [1.0, 2.0]})
    out = tmp_path / "out"
    manifest = _manifest(out, "b06/sweep.csv", "b06/../../elsewhere/victim.txt")
    code = main(["sweep", str(spec), "--workers", "1", "--store", str(tmp_path / "store"), "--out", str(out)])
    message = capsys.readouterr().err
    assert code == EXIT_ENVIRONMENT and message.count("\n") == 1, message
    assert message.startswith(f"error: {manifest}: entry 'b06/../../elsewhere/victim.txt' goes up with '..';")
    assert victim.read_text() == "precious"
    assert not (tmp_path / "store").exists() and not (out / "b06").exists()  # refused before anything ran


def test_a_poisoned_manifest_stops_the_report_and_deletes_nothing(tmp_path, victim, capsys):
    scene = write_scene(tmp_path)
    out = tmp_path / "report"
    manifest = _manifest(out, "README.md", str(victim))
    assert main(["report", "--out", str(out), "--store", str(tmp_path / "store"), str(scene)]) == EXIT_ENVIRONMENT
    message = capsys.readouterr().err
    assert message == (f"error: {manifest}: entry {str(victim)!r} is an absolute path; a manifest lists only plain "
                       f"paths inside its folder, through no link: remove that entry or use another --out\n")
    assert victim.read_text() == "precious" and sorted(p.name for p in out.iterdir()) == [MANIFEST]
