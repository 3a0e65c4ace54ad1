"""P_s(t) from a paper-scale log: ``state_fractions`` on 500 runs x 400 samples x 30 robots (6 M rows).

Run: ``python benchmarks/bench_fractions.py [--repeat 3]``. Prints the best of ``--repeat`` timings (CPU
seconds of one call, after a warm-up on 1000 rows) and its ratio to the 1 s target. Model 1's training and
every evaluation read their P_s(t) through this function. (It was a timed unit test; a timing belongs here,
where a noisy shared host gives a figure to compare, not a failed build.)
"""

from __future__ import annotations

import argparse
import time

TARGET_S = 1.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    import numpy as np
    import pandas as pd

    from swarmkit.data.samples import state_fractions

    rng = np.random.default_rng(0)
    R, S, M = 500, 400, 30
    n = R * S * M
    log = pd.DataFrame(
        {
            "run_id": np.repeat(np.arange(R, dtype=np.int32), S * M),
            "time": np.tile(np.repeat((0.5 * np.arange(1, S + 1)).astype(np.float32), M), R),
            "state": rng.integers(-1, 8, n).astype(np.int8),
            "fitness": np.repeat(rng.random(R * S), M),
        }
    )
    state_fractions(log.head(1000), 8)  # warm up
    best = float("inf")
    for _ in range(args.repeat):
        t0 = time.process_time()
        out = state_fractions(log, 8)
        best = min(best, time.process_time() - t0)
    assert len(out) == R and out[0].P_s.shape == (S, 8)
    print(
        f"state_fractions {R}x{S}x{M}: {best * 1e3:.0f} ms CPU (target <= {TARGET_S * 1e3:.0f} ms, "
        f"ratio {best / TARGET_S:.2f})"
    )


if __name__ == "__main__":
    main()
