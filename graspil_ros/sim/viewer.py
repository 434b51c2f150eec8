"""The operator's live view: a :class:`~graspil_ros.sim.world.World` in PyBullet's OpenGL viewer.

The world steps in its own PyBullet DIRECT client; the window is PyBullet's GUI client in
a **separate drawing process** (``python -m graspil_ros.sim.viewer --serve``). A GUI
client's calls wait for its window's next frame (measured here: 0.2-500 ms per call with
Mesa's software OpenGL under Xvfb), so drawing in the simulator's process would stall
the 1 kHz physics; across a pipe it cannot. The drawing process runs at nice 10: with
software OpenGL the window renders continuously and would otherwise take the CPU the
physics needs (``bench/live_view_bench.py``, 2 cores at load 15-17: real-time factor
0.32-0.34 with the view at normal priority, 0.99 at nice 10 in one run, 0.995-1.0
without the view).

* :class:`LiveView` (in the simulator's process): at start it describes every visual
  shape of the world - ground, palm, finger links, fingertips, sphere, with the world's
  own shapes and colours (``getVisualShapeData``) - to the drawing process as JSON;
  then :meth:`LiveView.update`, called every step, sends the poses of those shapes, the
  god-object proxies and the contact forces as one float64 frame when a frame is due
  (``rate``, Hz of wall time) *and* the drawing process has acknowledged the previous
  one. It never blocks: a slow window only draws fewer frames.
* :func:`serve` (the drawing process): opens the window (mouse to turn and zoom), makes a
  visual-only copy of each shape, a small red sphere per proxy and an arrow (debug line)
  per contact - the force the finger applies to the sphere, drawn outside it and ending at
  the contact point, 1 N = ``force_scale`` m -
  and applies each frame it reads.

No pickle: the scene is JSON, frames are raw float64 arrays with a length prefix. Needs a
display (``DISPLAY``; on a headless machine ``xvfb-run``); :class:`ViewerError` says so.
``python -m graspil_ros.sim.viewer`` shows the scripted grasp in real time without ROS.
"""

import json
import math
import os
import struct
import subprocess
import sys
import time
from typing import Any, Sequence, TYPE_CHECKING

import numpy as np
import pybullet as pb

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.sim.world import World

#: Camera at start (the operator can turn it with the mouse): metres, degrees.
DEFAULT_CAMERA = {'distance': 0.32, 'yaw': 35.0, 'pitch': -22.0}
PROXY_RGBA = (0.9, 0.1, 0.1, 1.0)
FORCE_RGB = (1.0, 0.75, 0.0)
_CONTACT_WIDTH = 10          # per proxy in a frame: in_contact, proxy (3), point (3), force (3)


class ViewerError(ValueError):
    """The live view cannot be opened or has been closed; the text says why."""


# -- describing the world -------------------------------------------------------------------
def _visual_kwargs(shape):
    """CreateVisualShape arguments (JSON-able) reproducing one ``getVisualShapeData`` entry."""
    geom, dims, mesh = shape[2], shape[3], shape[4]
    kw = {'shapeType': geom, 'rgbaColor': list(shape[7]),
          'visualFramePosition': list(shape[5]), 'visualFrameOrientation': list(shape[6])}
    if geom == pb.GEOM_BOX:
        kw['halfExtents'] = [d / 2 for d in dims]
    elif geom == pb.GEOM_SPHERE:
        kw['radius'] = dims[0]
    elif geom in (pb.GEOM_CYLINDER, pb.GEOM_CAPSULE):
        kw['length'], kw['radius'] = dims[0], dims[1]
    elif geom == pb.GEOM_MESH:
        kw['fileName'], kw['meshScale'] = mesh.decode(), list(dims)
    else:
        return None
    return kw


def describe(world: 'World') -> tuple[list, dict]:
    """Return (scene shapes [(body, link, createVisualShape kwargs)], link reads per body)."""
    src = world.client
    world.sync_bodies()
    shapes = []
    for i in range(pb.getNumBodies(physicsClientId=src)):
        body = pb.getBodyUniqueId(i, physicsClientId=src)
        for shape in pb.getVisualShapeData(body, physicsClientId=src):
            kw = _visual_kwargs(shape)
            if kw is not None:
                shapes.append((body, shape[1], kw))
    reads = {}
    for body, link, _ in shapes:
        reads.setdefault(body, []).append(link)
    return shapes, reads


def frame(world: 'World', shapes: list, reads: list) -> np.ndarray:
    """Return the current frame of ``world``: float64 (7 * shapes + 10 * proxies,)."""
    src = world.client
    world.sync_bodies()
    poses = {}
    for body, links in reads.items():
        if -1 in links:
            poses[(body, -1)] = pb.getBasePositionAndOrientation(body, physicsClientId=src)
        movable = [k for k in links if k >= 0]
        if movable:
            states = pb.getLinkStates(body, movable, computeForwardKinematics=1,
                                      physicsClientId=src)
            for k, s in zip(movable, states):
                poses[(body, k)] = (s[4], s[5])
    out = [v for body, link, _ in shapes for part in poses[(body, link)] for v in part]
    for c in world.contacts():
        out += [1.0 if c.in_contact else 0.0, *c.proxy, *c.point, *c.force]
    return np.asarray(out, dtype=np.float64)


# -- the simulator's side --------------------------------------------------------------------
class LiveView:
    """A live OpenGL window onto ``world`` drawn by another process; see the module docstring.

    ``rate``: frames per second of wall time (> 0); ``width``/``height``: window pixels;
    ``camera``: {distance, yaw, pitch} at start, aimed at the sphere; ``force_scale``: m
    of arrow per N of contact force.
    """

    def __init__(self, world: 'World', rate: float = 30.0, width: int = 1024, height: int = 768,
                 camera: dict | None = None, force_scale: float = 0.02) -> None:
        if not rate > 0:
            raise ValueError(f'the view rate must be > 0 Hz (got {rate})')
        if not os.environ.get('DISPLAY'):
            raise ViewerError('gui: no display (DISPLAY is not set); run on a desktop, '
                              'with X forwarding, or under xvfb-run')
        self.period = 1.0 / rate
        cam = dict(DEFAULT_CAMERA, **(camera or {}))
        cam['target'] = (np.asarray(world.object_pose()[0]) + [0.0, 0.0, 0.03]).tolist()
        self._window = {'width': int(width), 'height': int(height), 'camera': cam,
                        'force_scale': float(force_scale)}
        ack_r, ack_w = os.pipe()
        try:
            self._proc = subprocess.Popen(
                [sys.executable, '-m', 'graspil_ros.sim.viewer', '--serve', str(ack_w)],
                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, pass_fds=(ack_w,))
        finally:
            os.close(ack_w)
        try:     # the window yields the CPU to the physics where they compete
            os.setpriority(os.PRIO_PROCESS, self._proc.pid, 10)
        except OSError:
            pass
        self._ack = ack_r
        os.set_blocking(ack_r, False)
        self._shapes = None          # the scene the drawing process holds
        self._ready = True           # the drawing process has taken the last message
        self._due = -math.inf
        self.sent = 0                # frames handed to the window
        self.closed_reason = ''
        self._send_scene(world)

    @property
    def open(self) -> bool:
        """True while the drawing process (and so the window) is alive."""
        return self._proc is not None and self._proc.poll() is None

    def _poll_acks(self):
        try:
            data = os.read(self._ack, 4096)
        except BlockingIOError:
            return
        if not data:                        # the drawing process has gone
            self._stop('the viewer window was closed')
            return
        self._ready = True

    def _send(self, kind, payload):
        try:
            self._proc.stdin.write(kind + struct.pack('<I', len(payload)) + payload)
            self._proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._stop('the viewer window was closed')
            return False
        self._ready = False
        return True

    def _send_scene(self, world):
        """Describe the world's shapes to the drawing process (at start, after set_object)."""
        self._shapes, self._reads = describe(world)
        scene = {'shapes': [kw for _, _, kw in self._shapes], 'proxies': len(world.proxies),
                 **self._window}
        self._send(b'S', json.dumps(scene).encode())

    def update(self, world: 'World', now: float | None = None) -> bool:
        """Send ``world``'s current frame if one is due at ``now`` (monotonic s); never blocks.

        A changed scene (a new sphere) is sent first. Return True if a frame was sent.
        """
        if self._proc is None:
            return False
        now = time.monotonic() if now is None else now
        if now < self._due:
            return False
        self._poll_acks()
        if not self._ready or self._proc is None:
            return False
        if [kw for _, _, kw in describe(world)[0]] != [kw for _, _, kw in self._shapes]:
            self._send_scene(world)
            return False
        if not self._send(b'F', frame(world, self._shapes, self._reads).tobytes()):
            return False
        self._due = max(self._due + self.period, now)
        self.sent += 1
        return True

    def _stop(self, reason):
        self.closed_reason = self.closed_reason or reason
        self.close()

    def close(self) -> None:
        """Close the window and end the drawing process (idempotent)."""
        proc, self._proc = getattr(self, '_proc', None), None
        if proc is None:
            return
        try:
            proc.stdin.close()
        except OSError:
            pass
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        os.close(self._ack)


# -- the drawing process ---------------------------------------------------------------------
def _read_exact(stream, n):
    data = b''
    while len(data) < n:
        chunk = stream.read(n - len(data))
        if not chunk:
            return None
        data += chunk
    return data


class Mirror:
    """The drawing side's copy of a world in PyBullet client ``client`` (GUI or DIRECT)."""

    def __init__(self, client: int, scene: dict) -> None:
        c = self.client = client
        self.copies = []
        for kw in scene['shapes']:
            vis = pb.createVisualShape(physicsClientId=c, **kw)
            self.copies.append(pb.createMultiBody(0, -1, vis, [0, 0, -1], physicsClientId=c))
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=0.004, rgbaColor=list(PROXY_RGBA),
                                   physicsClientId=c)
        self.proxies = [pb.createMultiBody(0, -1, vis, [0, 0, -1], physicsClientId=c)
                        for _ in range(scene['proxies'])]
        # the first addUserDebugLine waits for the window; replacing one later does not
        self.arrows = [pb.addUserDebugLine([0, 0, -1], [0, 0, -1], FORCE_RGB, 4.0,
                                           physicsClientId=c) for _ in self.proxies]
        self.scale = scene['force_scale']
        self.size = 7 * len(self.copies) + _CONTACT_WIDTH * len(self.proxies)

    def apply(self, values: np.ndarray) -> None:
        """Put every copy, proxy and force arrow where frame ``values`` (float64) says."""
        c = self.client
        if len(values) != self.size:
            raise ViewerError(f'gui: a frame of {len(values)} values, expected {self.size}')
        poses = values[:7 * len(self.copies)].reshape(-1, 7)
        for copy, pose in zip(self.copies, poses):
            pb.resetBasePositionAndOrientation(copy, pose[:3].tolist(), pose[3:].tolist(),
                                               physicsClientId=c)
        rows = values[7 * len(self.copies):].reshape(-1, _CONTACT_WIDTH)
        for marker, arrow, row in zip(self.proxies, self.arrows, rows):
            on, proxy, point, force = row[0] > 0.5, row[1:4], row[4:7], row[7:10]
            # the arrow pushes on the sphere from outside and ends at the contact
            end = point if on else np.array([0.0, 0.0, -1.0])
            start = point + self.scale * force if on else end
            pb.resetBasePositionAndOrientation(marker, (proxy if on else start).tolist(),
                                               [0, 0, 0, 1], physicsClientId=c)
            pb.addUserDebugLine(start.tolist(), end.tolist(), FORCE_RGB, 4.0,
                                replaceItemUniqueId=arrow, physicsClientId=c)


def _configure(c, rendering):
    flags = [pb.COV_ENABLE_GUI, pb.COV_ENABLE_RGB_BUFFER_PREVIEW,
             pb.COV_ENABLE_DEPTH_BUFFER_PREVIEW, pb.COV_ENABLE_SEGMENTATION_MARK_PREVIEW]
    for flag in flags:
        pb.configureDebugVisualizer(flag, 0, physicsClientId=c)
    pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, int(rendering), physicsClientId=c)


def serve(ack_fd: int, stream: Any = None) -> int:
    """Run the drawing process: read scenes and frames from ``stream`` (stdin) and draw them.

    Messages: a kind byte (``S`` scene JSON, ``F`` frame float64), a uint32 length, the
    payload; each is acknowledged with one byte on ``ack_fd`` once applied.
    """
    stream = stream or sys.stdin.buffer
    c, mirror = None, None
    while c is None or pb.isConnected(c):
        head = _read_exact(stream, 5)
        payload = head and _read_exact(stream, struct.unpack('<I', head[1:])[0])
        if not payload:
            break                                           # the simulator has gone
        kind = head[:1]
        if kind == b'S':
            scene = json.loads(payload)
            if c is None:
                c = pb.connect(pb.GUI, options=f'--width={scene["width"]} '
                                               f'--height={scene["height"]}')
                if c < 0:
                    print('gui: PyBullet could not open its OpenGL window on display '
                          f'{os.environ.get("DISPLAY")}', file=sys.stderr)
                    return 2
                _configure(c, False)               # building is much faster without
                cam = scene['camera']
                pb.resetDebugVisualizerCamera(cam['distance'], cam['yaw'], cam['pitch'],
                                              cam['target'], physicsClientId=c)
            else:
                _configure(c, False)
                pb.removeAllUserDebugItems(physicsClientId=c)
                pb.resetSimulation(physicsClientId=c)
            mirror = Mirror(c, scene)
            _configure(c, True)
        elif kind == b'F' and mirror is not None:
            try:
                mirror.apply(np.frombuffer(payload, dtype=np.float64))
            except ViewerError as err:
                print(err, file=sys.stderr)
                return 2
        try:
            os.write(ack_fd, b'R')
        except BrokenPipeError:
            break
    if c is not None and pb.isConnected(c):
        pb.disconnect(c)
    return 0


# -- without ROS -----------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    """Show the scripted grasp in real time in the live view (no ROS)."""
    import argparse

    parser = argparse.ArgumentParser(prog='python -m graspil_ros.sim.viewer',
                                     description=main.__doc__)
    parser.add_argument('--rate', type=float, default=30.0, help='frames per second')
    parser.add_argument('--hold', type=float, default=5.0,
                        help='seconds to keep the window open after the grasp')
    parser.add_argument('--serve', type=int, metavar='ACK_FD', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve is not None:
        return serve(args.serve)

    from graspil_ros.sim.scripted import plan_grasp, ScriptedGrasp
    from graspil_ros.sim.world import World
    world = World()
    plan = plan_grasp(world.kin, world.obj.radius)
    world.reset(palm_position=plan.palm_position, q_act=plan.q_open)
    grasp = ScriptedGrasp(plan)
    try:
        view = LiveView(world, rate=args.rate)
    except ViewerError as err:
        print(err)
        return 2
    try:
        start = time.monotonic()
        end = math.inf
        while time.monotonic() < end:
            if not grasp.done:
                world.step(grasp(world))
            elif end == math.inf:
                end = time.monotonic() + args.hold
            ahead = start + world.time - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)                 # real time
            view.update(world)
            if view.closed_reason:
                break
    finally:
        view.close()
        world.close()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
