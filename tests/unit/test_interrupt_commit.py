"""A signal turned into an interrupt that a library swallowed still stops the commit: the
outputs of :func:`dualspin.io.atomic_paths` and :func:`dualspin.io.staged_dir` are not
written, and the interrupt is raised again (SIGTERM as Terminated, SIGINT as Ctrl-C)."""

import signal

import pytest

from dualspin import errors, io


@pytest.mark.parametrize("sig, raised", [(signal.SIGTERM, errors.Terminated),
                                         (signal.SIGINT, KeyboardInterrupt)])
def test_swallowed_interrupt_commits_nothing(sig, raised, tmp_path, monkeypatch):
    target, out = tmp_path / "x.csv", tmp_path / "out"
    monkeypatch.setattr(errors, "RECEIVED", [sig])
    with pytest.raises(raised) as info, io.atomic_paths(target) as (tmp,):
        tmp.write_text("rows")
    assert sig == signal.SIGTERM or not isinstance(info.value, errors.Terminated)
    with pytest.raises(raised), io.staged_dir(out, ["a.json"]) as stage:
        (stage / "a.json").write_text("{}")
    assert list(tmp_path.iterdir()) == []


def test_without_a_signal_the_same_blocks_commit(tmp_path, monkeypatch):
    monkeypatch.setattr(errors, "RECEIVED", [])
    with io.atomic_paths(tmp_path / "x.csv") as (tmp,):
        tmp.write_text("rows")
    with io.staged_dir(tmp_path / "out", ["a.json"]) as stage:
        (stage / "a.json").write_text("{}")
    assert (tmp_path / "x.csv").read_text() == "rows"
    assert (tmp_path / "out/a.json").read_text() == "{}"


def test_an_interrupt_the_interpreter_dropped_is_not_printed(monkeypatch, capsys):
    """Python prints an exception raised in a weakref callback (the signal handler can run
    in one during an import) as "Exception ignored": not for the interrupt, which the commit
    raises again; any other exception is still printed."""
    import sys
    import weakref

    def info(exc):
        """The interpreter's record of ``exc`` raised in a weakref callback."""
        caught, hook = [], sys.unraisablehook
        sys.unraisablehook = caught.append
        try:
            obj = type("Obj", (), {})()
            ref = weakref.ref(obj, lambda _: (_ for _ in ()).throw(exc))
            del obj
        finally:
            sys.unraisablehook = hook
        assert ref() is None and len(caught) == 1
        return caught[0]

    monkeypatch.setattr(errors, "RECEIVED", [signal.SIGTERM])
    errors._unraisable(info(errors.Terminated()))
    assert capsys.readouterr().err == ""
    errors._unraisable(info(ValueError("boom")))
    assert "ValueError: boom" in capsys.readouterr().err
    monkeypatch.setattr(errors, "RECEIVED", [])
    errors._unraisable(info(KeyboardInterrupt()))
    assert "KeyboardInterrupt" in capsys.readouterr().err


def test_a_consumed_interrupt_commits(tmp_path, monkeypatch):
    """Serving a recording ends at Ctrl-C by plan: after consume_interrupt the outputs are
    committed."""
    monkeypatch.setattr(errors, "RECEIVED", [signal.SIGINT])
    errors.consume_interrupt()
    with io.atomic_paths(tmp_path / "x.csv") as (tmp,):
        tmp.write_text("rows")
    assert (tmp_path / "x.csv").read_text() == "rows"
