"""Helper for the tests of bad input: the one line a command prints for it."""

from __future__ import annotations


def one_line_error(capsys) -> str:
    """The command's stderr, checked to be one line ``error: ...`` without a traceback."""
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and "Traceback" not in err, err
    return err
