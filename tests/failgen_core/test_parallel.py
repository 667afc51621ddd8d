"""The process-pool mapper: results, raised items and dying workers (segfault / kill)."""

from __future__ import annotations

from failgen_core.parallel import map_unordered

# ``eval`` is picklable by reference, so spawned workers can run these string items.
CRASH = "__import__('os').kill(__import__('os').getpid(), 9)"


def test_results_and_errors_in_process() -> None:
    out = {item: (res, err) for item, res, err in map_unordered(eval, ["1+1", "1/0"], workers=1)}
    assert out["1+1"] == (2, None)
    res, err = out["1/0"]
    assert res is None and err is not None and err.exception.startswith("ZeroDivisionError")


def test_a_dying_worker_is_reported_and_the_others_complete() -> None:
    items = ["2*3", CRASH, "7+1", "'ok'", "10-4"]
    out = {item: (res, err) for item, res, err in map_unordered(eval, items, workers=2)}
    assert set(out) == set(items)
    assert out["2*3"][0] == 6 and out["7+1"][0] == 8 and out["'ok'"][0] == "ok" and out["10-4"][0] == 6
    res, err = out[CRASH]
    assert res is None and err is not None and "died" in err.exception
