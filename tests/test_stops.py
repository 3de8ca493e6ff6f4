"""How the long commands take a stop: SIGTERM as Ctrl-C, and a second stop held off during clean-up.

The commands themselves are stopped in test_train_cli, test_eval_cli and test_sweep; these check the
two mechanisms by hand, with SIGTERM, whose handler the test sets (a SIGINT may be ignored by the
shell that started the suite)."""

import os
import signal

import pytest

from envs.cli import sigterm_as_interrupt, stops_deferred


def stop_self():
    """SIGTERM to this process, then time enough for it to be delivered, were it not held (the
    handler runs between bytecodes)."""
    os.kill(os.getpid(), signal.SIGTERM)
    for _ in range(10**6):
        pass


def test_sigterm_raises_keyboard_interrupt_inside_the_block_only():
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt):
        with sigterm_as_interrupt():
            stop_self()
    assert signal.getsignal(signal.SIGTERM) is before


def test_a_stop_during_clean_up_waits_until_the_clean_up_is_done():
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with sigterm_as_interrupt():
            with stops_deferred():
                stop_self()
                steps.append("cleaned up")
            steps.append("after the block")  # the held stop arrives as the block ends
    assert steps == ["cleaned up"]


def test_an_ignored_ctrl_c_stays_ignored_and_handlers_come_back():
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with sigterm_as_interrupt():
            handler = signal.getsignal(signal.SIGTERM)
            with stops_deferred():
                assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
                assert signal.getsignal(signal.SIGTERM) is not handler
            assert signal.getsignal(signal.SIGTERM) is handler
    finally:
        signal.signal(signal.SIGINT, before)


def test_a_second_stop_within_the_block_is_delivered_at_once():
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with sigterm_as_interrupt():
            with stops_deferred():
                stop_self()
                steps.append("held")
                stop_self()  # a clean-up that hangs can still be stopped
                steps.append("not reached")
    assert steps == ["held"]


def test_a_process_whose_sigterm_is_the_default_dies_of_it_after_the_block():
    # A spawned pool worker: SIGTERM from its pool must end it, not become an exception that
    # the worker loop catches and outlives.
    import subprocess
    import sys

    code = (
        "import os, signal\n"
        "from envs.cli import stops_deferred\n"
        "with stops_deferred():\n"
        "    os.kill(os.getpid(), signal.SIGTERM)\n"
        "    print('cleaned up', flush=True)\n"
        "print('survived', flush=True)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == -signal.SIGTERM and result.stdout == "cleaned up\n", (result.returncode, result.stdout, result.stderr)
