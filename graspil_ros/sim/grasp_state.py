"""The thumb-index grasp of a World: contacts, forces on the object, virtual linkage.

:func:`thumb_index` reads thumb and index from the World's proxies, with their contact
points and forces, and applies section IV's two-contact linkage
(:func:`graspil_ros.grasp.virtual_linkage_floats`, the same function
:mod:`graspil_ros.sim.kernels` compiles for ``World.sigma`` and ``World.virtual_link``,
which give the linkage alone, as the scripted grasp reads it); the in-process runner builds
the controller's state from it and ``hand_sim`` its GraspTension message
(:func:`tension_report`, with the grasp description matrix E^+ when more fingers touch).
"""

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from graspil_ros.grasp import decompose, two_contact_tension
from graspil_ros.hand.layout import FINGERS, GRASP_FINGERS

if TYPE_CHECKING:     # for the hints only
    from graspil_ros.sim.world import World

_FI = [FINGERS.index(f) for f in GRASP_FINGERS]
_ZERO = (0.0, 0.0, 0.0)


@dataclass
class ThumbIndex:
    """Thumb and index now (world frame, SI; forces are those the fingers apply to the object)."""

    touching: tuple            # (thumb, index) on the sphere
    points: tuple              # two 3-tuples: contact points, or the fingertips off contact
    forces: tuple              # two 3-tuples, N, on the object (0 off contact)
    sigma: float               # N, thumb-index tension (0 unless both touch)
    e12: tuple                 # unit vector thumb -> index between ``points``
    internal_forces: np.ndarray   # (2, 3) N, +sigma e12 and -sigma e12


def thumb_index(world: 'World') -> 'ThumbIndex':
    """Return the :class:`ThumbIndex` of ``world`` from its proxies."""
    a, b = world.proxies[_FI[0]], world.proxies[_FI[1]]
    touching = (bool(a.in_contact), bool(b.in_contact))
    if touching[0] and touching[1]:
        pa, pb = tuple(a.point), tuple(b.point)
    else:
        pa = tuple(a.point) if touching[0] else tuple(world.fingertip_position(_FI[0]))
        pb = tuple(b.point) if touching[1] else tuple(world.fingertip_position(_FI[1]))
    # the proxies hold the forces on the fingertips; the object gets their negatives
    fa = tuple(-v for v in a.force) if touching[0] else _ZERO
    fb = tuple(-v for v in b.force) if touching[1] else _ZERO
    f_int, sigma, e12 = two_contact_tension(pa, pb, fa, fb)
    return ThumbIndex(touching, (pa, pb), (fa, fb), sigma, tuple(e12.tolist()), f_int)


@dataclass
class TensionReport:
    """The fields of graspil_interfaces/GraspTension (thumb-index link first)."""

    link_a: list
    link_b: list
    sigma: list                # N per link
    e12: list                  # 3-tuples per link
    finger_names: list
    internal_forces: list      # 3-tuples per finger in ``finger_names``
    external_force: tuple      # N, resultant of the fingers' forces on the object


def tension_report(world: 'World') -> 'TensionReport':
    """Return the :class:`TensionReport` of ``world``.

    Thumb and index alone (the precision grasp): the two-contact linkage of
    :func:`thumb_index`. Any other finger on the sphere: the thumb-index link of the same,
    then the other links of the touching fingers from the grasp description matrix E^+
    (:func:`graspil_ros.grasp.decompose`), whose internal forces are reported.
    """
    ti = thumb_index(world)
    report = TensionReport(['thumb'], ['index'], [float(ti.sigma)], [ti.e12],
                           list(GRASP_FINGERS), [tuple(f) for f in ti.internal_forces.tolist()],
                           tuple(float(x + y) for x, y in zip(*ti.forces)))
    if not any(p.in_contact for k, p in enumerate(world.proxies) if k not in _FI):
        return report
    touching = [c for c in world.contacts() if c.in_contact]
    names = [c.finger for c in touching]
    forces = [-c.force for c in touching]
    report.external_force = tuple(np.sum(forces, axis=0).tolist()) if touching else _ZERO
    if len(touching) >= 3:
        n = decompose([c.point for c in touching], forces)
        for (a, b), e, s in zip(n.links, n.e12, n.sigma):
            if {names[a], names[b]} != set(GRASP_FINGERS):
                report.link_a.append(names[a])
                report.link_b.append(names[b])
                report.sigma.append(float(s))
                report.e12.append(tuple(e.tolist()))
        report.finger_names = names
        report.internal_forces = [tuple(f) for f in n.internal_forces.tolist()]
    return report
