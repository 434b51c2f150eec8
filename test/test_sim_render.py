"""Headless PNG snapshots and frame sequences with PyBullet's tiny renderer."""

import matplotlib.image as mpimg
import numpy as np

from graspil_ros.sim import World
from graspil_ros.sim.render import FrameRecorder, save_snapshot, snapshot


def test_snapshot_shows_the_sphere_and_png_is_written(tmp_path):
    world = World()
    try:
        img = snapshot(world, 160, 120)
        assert img.shape == (120, 160, 3) and img.dtype == np.uint8
        blue = (img[:, :, 2] > 150) & (img[:, :, 0] < 100)
        assert blue.sum() > 50                       # the sphere is in view
        path = save_snapshot(world, tmp_path / 'scene.png', width=160, height=120)
        back = mpimg.imread(str(path))
        assert back.shape[:2] == (120, 160)
        rec = FrameRecorder(tmp_path / 'frames', every=5, width=80, height=60)
        world.run(12, lambda w: rec(w))
        assert [p.name for p in rec.paths] == ['frame_00000.png', 'frame_00001.png',
                                               'frame_00002.png']
        assert all(p.stat().st_size > 0 for p in rec.paths)
    finally:
        world.close()
