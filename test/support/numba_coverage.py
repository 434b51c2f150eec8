"""Which compiled functions a workload calls with types ``make setup`` did not compile.

``python numba_coverage.py`` (a fresh process: numba's dispatchers start with no
signature): run the three compile modules' ``compile_all`` (what ``make setup`` runs for
both copies), note every dispatcher's signatures, then run what the nodes and the
experiments run: one scripted demonstration (lifted or not), hand_sim's session in
position mode (the teleoperated hand's servo) with its state messages (what hand_sim
publishes), an in-process reproduction of every mode. Prints JSON ``{function:
[signature, ...]}`` of the signatures the workload added: each is a compilation the first
process to run it pays (10-30 s on a busy machine).
"""

import importlib
import json
import pkgutil

from numba.core.registry import CPUDispatcher

import graspil_ros


def dispatchers() -> dict:
    """Every numba dispatcher defined in a graspil_ros module, by qualified name."""
    out = {}
    for info in pkgutil.walk_packages(graspil_ros.__path__, 'graspil_ros.'):
        if '.nodes' in info.name or info.name.endswith('compile'):
            continue
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.__module__ == info.name:
                out[f'{info.name}.{name}'] = value
    return out


def workload() -> None:
    """What hand_sim, the scripted operator and the runner call."""
    import numpy as np

    from graspil_ros.reproduction.compile import still_trajectory
    from graspil_ros.reproduction.demonstrate import demonstrate, SimulatedOperator
    from graspil_ros.reproduction.runner import reproduce
    from graspil_ros.ros.messages import SimState
    from graspil_ros.sim.session import SimSession
    from graspil_ros.sim.world import ObjectParams, World

    with World(ObjectParams()) as world:
        # one scripted demonstration, whether or not it lifts the sphere (its code ran)
        demonstrate(SimulatedOperator.random(np.random.default_rng(1), 0.5), world=world)
        session = SimSession(world)
        session.command_targets(['index_mcp', 'thumb_flexion'], [0.3, 0.4], [])
        state = SimState()
        for k in range(300):
            session.step(k * world.dt)
            if k % 30 == 0:
                list(state.build(world, session.clock, 'world'))
        world.fingertip_positions()
        for mode, learned in (('position', 'tension'), ('tension', 'tension'),
                              ('fingertip_forces', 'fingertip_forces')):
            reproduce(still_trajectory(learned, duration=0.3), ObjectParams(), mode, hold=0.1,
                      world=world)


def main() -> None:
    from graspil_ros.learning.compile import compile_all as learning
    from graspil_ros.reproduction.compile import compile_all as reproduction
    from graspil_ros.sim.compile import compile_all as sim
    sim()
    learning()
    reproduction()
    found = dispatchers()
    compiled = {name: set(d.signatures) for name, d in found.items()}
    workload()
    added = {name: sorted(str(s) for s in set(d.signatures) - compiled[name])
             for name, d in found.items()}
    print(json.dumps({name: s for name, s in added.items() if s}))


if __name__ == '__main__':
    main()
