"""Ground contact: wheel forces, traction and tip-over stability along any motion.

- :mod:`mm_dyn.contact.contacts`: the floor contacts (wheels, casters, support points);
- :mod:`mm_dyn.contact.detection`: support points from the URDF's collision geometry;
- :mod:`mm_dyn.contact.forces`: per-contact normal and tangential forces from the dynamics;
- :mod:`mm_dyn.contact.stability`: support polygon, tip-over margin, force-angle measure.

Use them through :meth:`mm_dyn.MobileManipulator.ground_forces`.
"""

from .contacts import Contact, list_contacts
from .ground_forces import GroundForces
from .mixin import DEFAULT_FRICTION_COEFFICIENT, GroundContactMixin
from .stability import convex_hull, force_angles, signed_margin

__all__ = [
    "DEFAULT_FRICTION_COEFFICIENT",
    "Contact",
    "GroundContactMixin",
    "GroundForces",
    "convex_hull",
    "force_angles",
    "list_contacts",
    "signed_margin",
]
