"""The compiled engine's kernel cache is dropped whenever any source of the package changes
(numba alone checks only each kernel's own file, while the loop inlines all of them)."""

from uvms.sim.compiled import _drop_stale_cache


def _kernels(cache):
    return sorted(p.name for p in cache.iterdir() if p.suffix in (".nbi", ".nbc"))


def test_cache_is_kept_while_sources_stay_and_dropped_when_one_changes(tmp_path):
    (tmp_path / "loop.py").write_text("x = 1\n")
    (tmp_path / "control.py").write_text("y = 2\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    (cache / "loop.run-1.py311.nbi").write_text("old")
    _drop_stale_cache(tmp_path)  # no stamp yet: whatever is there may be stale
    assert _kernels(cache) == []
    (cache / "loop.run-1.py311.nbi").write_text("new")
    (cache / "loop.run-1.py311.1.nbc").write_text("new")
    _drop_stale_cache(tmp_path)  # same sources: kept
    assert _kernels(cache) == ["loop.run-1.py311.1.nbc", "loop.run-1.py311.nbi"]
    (tmp_path / "control.py").write_text("y = 3\n")  # another module than the kernel's own
    _drop_stale_cache(tmp_path)
    assert _kernels(cache) == []
