"""The simulator's compiled per-step parts, against independent references.

``hand/chain.py`` (finger kinematics) against the numpy kinematics of ``hand/kinematics.py``
and finite differences; ``sim/sphere.py`` (the free sphere) against PyBullet integrating
the same body under the same forces; the compiled world against the same source run by the
interpreter (``NUMBA_DISABLE_JIT=1``) in another process.
"""

from dataclasses import replace
import json
import os
import subprocess
import sys

import numpy as np
import pybullet as pb
import pytest

from graspil_ros.hand import kinematics
from graspil_ros.hand.chain import FingerChain, palm_columns
from graspil_ros.hand.layout import FINGERS
from graspil_ros.sim.sphere import SphereBody


@pytest.fixture(scope='module')
def kin():
    return kinematics.load()


def _rotation(quat):
    return np.array(pb.getMatrixFromQuaternion(list(quat))).reshape(3, 3)


def _check_chains(kin, seed):
    rng = np.random.default_rng(seed)
    chains = [FingerChain(kin, f) for f in FINGERS]
    for _ in range(20):
        q, qd = rng.uniform(-1.2, 1.2, 20), rng.uniform(-2.0, 2.0, 20)
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        pos = rng.normal(size=3)
        R = _rotation(quat)
        np.testing.assert_allclose(np.array(palm_columns(tuple(quat))).T, R, atol=1e-12)
        tips = kin.fingertips(q, pos, R)
        for f, chain in enumerate(chains):
            base = chain.base(tuple(pos), palm_columns(tuple(quat)))
            tip, vel, cols, origins = chain.evaluate(q[chain.rows].tolist(),
                                                     qd[chain.rows].tolist(), base)
            np.testing.assert_allclose(tip, tips[f], atol=1e-12)
            J = np.zeros((3, 4))
            for k, i in enumerate(chain.rows):
                d = np.zeros(20)
                d[i] = 1e-6
                J[:, k] = (kin.fingertips(q + d, pos, R)[f]
                           - kin.fingertips(q - d, pos, R)[f]) / 2e-6
            np.testing.assert_allclose(np.array(cols).T, J, atol=1e-8)
            np.testing.assert_allclose(vel, J @ qd[chain.rows], atol=1e-7)
            assert len(origins) == 4


def test_finger_chains_match_the_numpy_kinematics_and_finite_differences(kin):
    _check_chains(kin, 11)


def test_skewed_joint_axes_take_the_general_path_and_stay_exact(kin):
    # a thumb rotation axis off the principal directions and an index tail about +z
    joints = list(kin.joints)
    joints[0] = replace(joints[0], axis=(0.6, 0.0, 0.8))
    for i in (5, 6, 7):
        joints[i] = replace(joints[i], axis=(0.0, 0.0, 1.0))
    skewed = replace(kin, joints=tuple(joints))
    assert FingerChain(skewed, 'thumb').joints[0][0] == -1       # Rodrigues
    assert FingerChain(skewed, 'index').tail_axis == 2
    _check_chains(skewed, 12)


def test_sphere_body_integrates_like_pybullet():
    c = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        pb.setTimeStep(1e-3, physicsClientId=c)
        r, m = 0.05, 0.32
        col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r, physicsClientId=c)
        body = pb.createMultiBody(m, col, -1, [0, 0, 0.1], physicsClientId=c)
        pb.setCollisionFilterGroupMask(body, -1, 0, 0, physicsClientId=c)
        pb.changeDynamics(body, -1, localInertiaDiagonal=[0.4 * m * r * r] * 3,
                          physicsClientId=c)
        pb.changeDynamics(body, -1, linearDamping=0.0, physicsClientId=c)
        pb.changeDynamics(body, -1, angularDamping=0.0, physicsClientId=c)
        pb.changeDynamics(body, -1, activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
                          physicsClientId=c)
        ball = SphereBody(m, r)
        ball.reset((0, 0, 0.1))
        rng = np.random.default_rng(5)
        for k in range(3000):
            force = tuple(rng.normal(0.0, 3.0, 3))
            # spin it up past Bullet's angular motion cap now and then
            torque = tuple(rng.normal(0.0, 0.5 if k % 500 == 0 else 0.01, 3))
            pos, _ = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            pb.applyExternalForce(body, -1, force, pos, pb.WORLD_FRAME, physicsClientId=c)
            pb.applyExternalTorque(body, -1, torque, pb.WORLD_FRAME, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
            ball.step(force, torque, 1e-3)
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        lin, ang = pb.getBaseVelocity(body, physicsClientId=c)
        np.testing.assert_allclose(ball.position, pos, atol=1e-9)
        assert abs(float(np.dot(ball.orientation, orn))) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(ball.velocity, lin, atol=1e-9)
        np.testing.assert_allclose(ball.angular_velocity, ang, atol=1e-9)
        assert np.linalg.norm(ang) > 1.0          # it did spin
    finally:
        pb.disconnect(c)


def test_sphere_body_refuses_bad_parameters():
    with pytest.raises(ValueError, match='mass'):
        SphereBody(0.0, 0.04)
    ball = SphereBody(0.4, 0.04)
    with pytest.raises(ValueError, match='quaternion'):
        ball.reset((0, 0, 0), orientation=(0, 0, 0, 0))


_GRASP_TRACE = """
import json
from graspil_ros.sim import ObjectParams, World
from graspil_ros.sim.scripted import run_scripted_grasp
world = World(ObjectParams(radius=0.04, mass=0.40, friction=1.0))
r = run_scripted_grasp(world, sigma_d=3.2, lift_height=0.10, hold_time=0.3, every=10)
print(json.dumps({'sigma': r.sigma.tolist(), 'z': r.object_z.tolist(), 'steps': r.steps,
                  'q': world.joint_positions().tolist(),
                  'tips': world.fingertip_positions().tolist(), 'held': r.held}))
"""


def _grasp_trace(jit):
    env = dict(os.environ)
    if not jit:
        env['NUMBA_DISABLE_JIT'] = '1'
    out = subprocess.run([sys.executable, '-c', _GRASP_TRACE], env=env, check=True,
                         capture_output=True, text=True, timeout=300).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_the_compiled_world_computes_what_its_python_source_says():
    compiled, interpreted = _grasp_trace(True), _grasp_trace(False)
    assert compiled['held'] and interpreted['held']
    assert compiled['steps'] == interpreted['steps']
    for key in ('sigma', 'z', 'q', 'tips'):
        np.testing.assert_allclose(compiled[key], interpreted[key], rtol=0, atol=1e-9,
                                   err_msg=key)
