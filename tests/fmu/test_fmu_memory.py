"""200 instantiate / simulate / free cycles of FlexWing.fmu in one process: the resident set
size grows by less than 0.02 MB per cycle after the first 20 (imports and caches warmed).  One
leaked instance holds its tables, model and exponential cache, 1.5 MB or more (75 times the
bound), and a slave class made and kept per instantiation, as when the FMU's script defined the
class, grew it by 0.035 MB per cycle.  What remains (0.007-0.008 MB per cycle on the reference
machine) is outside the slave: pythonfmu 0.7's class lookup keeps a list and strings per
instantiation, fmpy its function pointers (fmu/README.md)."""

import numpy as np
import pytest

from fmu.host import Instance


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2 ** 20


@pytest.mark.slow
def test_200_cycles_show_no_memory_growth(fmu_description, fmu_unzipped):
    rss = []
    for cycle in range(200):
        inst = Instance(fmu_description, fmu_unzipped, f"cycle{cycle}",
                        {"airspeed": 17.0 + 3.0 * (cycle % 2), "initial_pitch_rate": 0.01})
        for k in range(20):
            out = inst.step(0.01, {"elevon": 0.001 * k})
        assert np.all(np.isfinite(out))
        inst.free()
        rss.append(_rss_mb())
    per_cycle = (rss[-1] - rss[19]) / 180
    print(f"RSS after 20 cycles {rss[19]:.1f} MB, after 200 {rss[-1]:.1f} MB: {per_cycle:.3f} MB per cycle")
    assert per_cycle < 0.02


def test_instances_leave_one_resources_path_and_one_slave_class(fmu_description, fmu_unzipped):
    """pythonfmu's binary inserts the resources path at every instantiation and re-executes the
    FMU's script: after five instances the path is on sys.path once and every instance is of
    the one slave class (the script imports it, fmu/flexwing_fmu_entry.py)."""
    import gc
    import sys
    from pathlib import Path

    def slave_classes():
        return sum(isinstance(o, type) and o.__name__ == "FlexWing" for o in gc.get_objects())

    resources = str(Path(fmu_unzipped) / "resources")
    Instance(fmu_description, fmu_unzipped, "first", {"airspeed": 17.0}).free()
    before = slave_classes()
    for k in range(5):
        Instance(fmu_description, fmu_unzipped, f"path{k}", {"airspeed": 17.0}).free()
    gc.collect()
    assert sum(Path(p) == Path(resources) for p in sys.path) == 1
    assert slave_classes() == before
