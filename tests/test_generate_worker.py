"""What a worker process keeps between units (graspsim.generate.worker): the latest objects."""

from __future__ import annotations

from graspsim.assets.objects import get_object
from graspsim.generate.worker import RecentCache


def test_record_cache_loads_once_and_keeps_only_the_latest():
    loads: list[str] = []

    def loader(name):
        def load():
            loads.append(name)
            return get_object(name)

        return load

    cache = RecentCache(size=2)
    assert cache.get("coke_can", loader("coke_can")).name == "coke_can"
    cache.get("coke_can", loader("coke_can"))
    cache.get("mug_classic", loader("mug_classic"))
    cache.get("coke_can", loader("coke_can"))  # the latest again: mug_classic is now the oldest
    cache.get("glass_tumbler", loader("glass_tumbler"))
    assert len(cache) == 2
    assert loads == ["coke_can", "mug_classic", "glass_tumbler"]
    cache.get("mug_classic", loader("mug_classic"))  # evicted, so loaded again
    assert loads[-1] == "mug_classic" and len(cache) == 2
