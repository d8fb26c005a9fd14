"""The compile lock serialises kernel compiles between processes (here: two threads, which
flock treats as two holders because each opens the lock file itself)."""

import threading
import time

from dualspin.jit import compile_lock


def test_a_second_holder_waits_for_the_first():
    held, order = threading.Event(), []

    def first():
        with compile_lock():
            held.set()
            time.sleep(0.3)
            order.append("first released")

    thread = threading.Thread(target=first)
    thread.start()
    held.wait(5)
    with compile_lock():
        order.append("second entered")
    thread.join()
    assert order == ["first released", "second entered"]
