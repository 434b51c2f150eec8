"""Headless pictures of the world with PyBullet's tiny (software) renderer.

:func:`snapshot` returns an RGB image (H, W, 3 uint8) of a :class:`~graspil_ros.sim.world.World`
with the proxies drawn as small red spheres; :func:`save_png` writes it (matplotlib, Agg);
:class:`FrameRecorder` is a per-step callback that writes a numbered PNG sequence every
``every`` steps (``frame_00000.png`` ...), e.g. to make a video with ffmpeg. No display or
OpenGL is needed. ``python -m graspil_ros.sim.render OUT_DIR`` renders the scripted grasp.
"""

from pathlib import Path
from typing import Any, Sequence, TYPE_CHECKING

import numpy as np
import pybullet as pb

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.sim.world import World

#: Camera defaults; the target defaults to the sphere's centre.
DEFAULT_CAMERA = {'distance': 0.42, 'yaw': 35.0, 'pitch': -25.0, 'target': None}


class _ProxyMarkers:
    """Visual-only spheres that show the proxies (created on first use, per world)."""

    def __init__(self, world, radius=0.004):
        c = world.client
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=radius, rgbaColor=[0.9, 0.1, 0.1, 1],
                                   physicsClientId=c)
        self.bodies = [pb.createMultiBody(0, -1, vis, [0, 0, -1], physicsClientId=c)
                       for _ in world.proxies]

    def place(self, world):
        c = world.client
        for body, proxy in zip(self.bodies, world.proxies):
            pos = proxy.proxy if proxy.in_contact else (0.0, 0.0, -1.0)
            pb.resetBasePositionAndOrientation(body, pos, [0, 0, 0, 1], physicsClientId=c)


def snapshot(world: 'World', width: int = 640, height: int = 480, camera: dict | None = None,
             show_proxies: bool = True) -> np.ndarray:
    """Render the world; return an (height, width, 3) uint8 RGB array."""
    cam = dict(DEFAULT_CAMERA, **(camera or {}))
    if cam['target'] is None:
        cam['target'] = tuple(world.object_pose()[0] + np.array([0.0, 0.0, 0.03]))
    c = world.client
    world.sync_bodies()         # the finger bodies' bases onto the palm
    if show_proxies:
        markers = getattr(world, '_render_markers', None)
        if markers is None:
            markers = _ProxyMarkers(world)
            world._render_markers = markers
        markers.place(world)
    view = pb.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(cam['target']), distance=cam['distance'], yaw=cam['yaw'],
        pitch=cam['pitch'], roll=0.0, upAxisIndex=2, physicsClientId=c)
    proj = pb.computeProjectionMatrixFOV(fov=50.0, aspect=width / height, nearVal=0.01,
                                         farVal=5.0, physicsClientId=c)
    _, _, rgba, _, _ = pb.getCameraImage(width, height, view, proj,
                                         renderer=pb.ER_TINY_RENDERER, physicsClientId=c)
    img = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
    return img[:, :, :3].copy()


def save_png(image: np.ndarray, path: Path | str) -> Path:
    """Write an RGB array as a PNG file; return the path."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.image as mpimg
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mpimg.imsave(str(path), image)
    return path


def save_snapshot(world: 'World', path: Path | str, **kwargs: Any) -> Path:
    """Render the world and write it to ``path`` (PNG)."""
    return save_png(snapshot(world, **kwargs), path)


class FrameRecorder:
    """Write ``frame_NNNNN.png`` into ``directory`` every ``every`` calls (one per step)."""

    def __init__(self, directory: Path | str, every: int = 40, width: int = 320, height: int = 240,
                 camera: dict | None = None) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.every = int(every)
        self.size = (int(width), int(height))
        self.camera = camera
        self.paths = []
        self._n = 0

    def __call__(self, world: 'World') -> None:
        """Record a frame if it is due (call once per step)."""
        if self._n % self.every == 0:
            path = self.directory / f'frame_{len(self.paths):05d}.png'
            save_png(snapshot(world, *self.size, camera=self.camera), path)
            self.paths.append(path)
        self._n += 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run the scripted grasp and write a frame sequence plus a final snapshot."""
    import argparse

    from graspil_ros.sim.scripted import run_scripted_grasp
    from graspil_ros.sim.world import ObjectParams, World

    parser = argparse.ArgumentParser(
        prog='python -m graspil_ros.sim.render',
        description='Render the scripted thumb-index grasp to PNG frames (headless).')
    parser.add_argument('out', help='output directory')
    parser.add_argument('--every', type=int, default=40, help='steps between frames')
    parser.add_argument('--size', type=int, nargs=2, default=(480, 360), metavar=('W', 'H'))
    parser.add_argument('--radius', type=float, default=0.04)
    parser.add_argument('--mass', type=float, default=0.40)
    parser.add_argument('--friction', type=float, default=1.0)
    args = parser.parse_args(argv)
    world = World(ObjectParams(radius=args.radius, mass=args.mass, friction=args.friction))
    rec = FrameRecorder(Path(args.out) / 'frames', every=args.every, width=args.size[0],
                        height=args.size[1])
    original = world.step

    def step(torques=None):
        original(torques)
        rec(world)
        if len(rec.paths) and rec._n % (args.every * 25) == 0:
            print(f't = {world.time:.2f} s, {len(rec.paths)} frames', flush=True)

    world.step = step
    result = run_scripted_grasp(world)
    final = save_snapshot(world, Path(args.out) / 'final.png', width=args.size[0],
                          height=args.size[1])
    print(f'held={result.held} lift={result.lift:.3f} m; {len(rec.paths)} frames in '
          f'{rec.directory}, final snapshot {final}')
    world.close()
    return 0


if __name__ == '__main__':
    import sys
    sys.exit(main())
