"""The driver's one resume check (:func:`cutting.driver.check_belongs`) on the stand-in engine of
``test_driver``: the method is checked before the engine is built, and a checkpoint written
before the method and resolution were recorded still resumes (its scene hash still checked)."""

import numpy as np
import pytest

from cutting import driver
from tests.unit.test_driver import LinearLoads, _scene


class OtherMethod(LinearLoads):
    method = "fem"
    built = 0

    def __init__(self, scene):
        OtherMethod.built += 1
        super().__init__(scene)


def test_other_method_refused_before_the_engine_is_built(tmp_path):
    driver.drive(_scene(), tmp_path, LinearLoads, progress=False, max_steps=200)
    with pytest.raises(driver.ResumeError, match="of a sph run, this run is fem"):
        driver.drive(_scene(), tmp_path, OtherMethod, progress=False, resume=True)
    assert OtherMethod.built == 0


def test_checkpoint_without_method_and_resolution_still_resumes(tmp_path):
    scene = _scene()
    ref = driver.drive(scene, tmp_path / "ref", LinearLoads, progress=False)
    driver.drive(scene, tmp_path / "old", LinearLoads, progress=False, max_steps=200)
    ck = tmp_path / "old" / driver.CHECKPOINT
    with np.load(ck) as d:
        kept = {k: d[k] for k in d.files if k not in ("driver.method", "driver.resolution")}
    np.savez(ck, **kept)
    res = driver.drive(scene, tmp_path / "old", LinearLoads, progress=False, resume=True)
    assert res["steps"] == ref["steps"] and res["time"] == ref["time"]
    np.savez(ck, **kept)  # the same old checkpoint, now for another scene: still refused
    with pytest.raises(driver.ResumeError, match="another scene"):
        driver.drive(_scene(**{"process.friction": 0.3}), tmp_path / "old", LinearLoads,
                     progress=False, resume=True)
