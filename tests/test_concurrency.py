"""One Arm shared by threads gives the answers it gives in one thread."""

from __future__ import annotations

import threading

import numpy as np

import cukekin as ck


def test_threads_hammering_fk_jacobian_ik() -> None:
    arm = ck.CucumberArm()
    rng = np.random.default_rng(0)
    q = rng.uniform(arm.dh.lower, arm.dh.upper, (64, 4))
    q[:, 3] = -(q[:, 1] + q[:, 2])
    targets = arm.tool_position(q)
    big = np.tile(targets, (2000, 1))  # large enough for the thread pool too
    expected_fk = np.array([arm.fk(row) for row in q])
    expected_jac = np.array([arm.jacobian(row) for row in q])
    expected_ik = np.array([arm.ik(t).q for t in targets])
    expected_big = arm.ik(big).q
    failures: list[str] = []

    def work(seed: int) -> None:
        order = np.random.default_rng(seed).permutation(64)
        for _ in range(5):
            for i in order:
                if not np.array_equal(arm.fk(q[i]), expected_fk[i]):
                    failures.append(f"fk {i}")
                if not np.array_equal(arm.jacobian(q[i]), expected_jac[i]):
                    failures.append(f"jacobian {i}")
                if not np.array_equal(arm.ik(targets[i]).q, expected_ik[i]):
                    failures.append(f"ik {i}")
            if not np.array_equal(arm.ik(big).q, expected_big):
                failures.append("batch ik")
            if not np.allclose(arm.fk(np.tile(q, (2000, 1)))[:64], expected_fk, atol=1e-13):
                failures.append("batch fk")

    threads = [threading.Thread(target=work, args=(k,)) for k in range(6)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert not any(thread.is_alive() for thread in threads), "a thread hung"
    assert not failures, failures[:5]
