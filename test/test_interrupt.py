"""mass_sim.interrupt in this process: the first SIGINT/SIGTERM stops, repeats are ignored."""

import os
import signal
import time

import pytest

from mass_sim.interrupt import EXIT_INTERRUPTED, STOP_SIGNALS, interruptible


@pytest.fixture(autouse=True)
def own_handlers():
    """Put pytest's handlers back whatever a test left (SIG_IGN after a signal)."""
    saved = {signum: signal.getsignal(signum) for signum in STOP_SIGNALS}
    yield
    for signum, handler in saved.items():
        signal.signal(signum, handler)


def signal_self(signum: int) -> None:
    """Deliver ``signum`` to this process and give the handler a moment to run."""
    os.kill(os.getpid(), signum)
    time.sleep(0.05)


def test_a_sigint_in_main_returns_130_and_says_so_on_one_line(capsys):
    @interruptible("prog")
    def main(argv=None):
        signal_self(signal.SIGINT)
        return 0

    assert main() == EXIT_INTERRUPTED == 130
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.strip() == "prog: interrupted"


def test_a_second_signal_during_teardown_is_ignored(capsys):
    finished = []

    @interruptible("prog")
    def main(argv=None):
        try:
            signal_self(signal.SIGINT)
        finally:  # the teardown the first signal started: a second one must not cut it
            signal_self(signal.SIGINT)
            signal_self(signal.SIGTERM)
            finished.append(True)
        return 0

    assert main() == 130 and finished == [True]
    assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN  # until the process exits
    assert capsys.readouterr().err.count("interrupted") == 1


def test_sigterm_has_its_own_exit_code_when_asked(capsys):
    @interruptible("replay", sigterm_code=0)
    def main(argv=None):
        signal_self(signal.SIGTERM)
        return 1

    assert main() == 0


def test_without_a_signal_the_previous_handlers_come_back():
    before = signal.getsignal(signal.SIGINT)

    @interruptible("prog")
    def main(argv=None):
        assert signal.getsignal(signal.SIGINT) != before
        return 3

    assert main() == 3 and signal.getsignal(signal.SIGINT) == before
