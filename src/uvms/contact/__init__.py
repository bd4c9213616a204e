"""Contact and sensing: surfaces, the compliant tip, the wrist force/torque sensor, pushes
and the reaction wrench on the vehicle (thesis section 5, 6.2, appendix D.3, Eq. 4.51)."""

from uvms.contact.pushes import push_force, push_profile
from uvms.contact.reaction import planar_wrench, wrench_on_vehicle
from uvms.contact.sensor import (
    ForceReading,
    ForceSensorState,
    contact_wrench_in_wrist,
    filter_factor,
    sensor_init,
    sensor_step,
)
from uvms.contact.surfaces import Cylinder, Plane, Surface
from uvms.contact.tip import CompliantTip, Contact, contact

__all__ = [
    "Surface",
    "Plane",
    "Cylinder",
    "CompliantTip",
    "Contact",
    "contact",
    "contact_wrench_in_wrist",
    "filter_factor",
    "ForceSensorState",
    "ForceReading",
    "sensor_init",
    "sensor_step",
    "push_profile",
    "push_force",
    "wrench_on_vehicle",
    "planar_wrench",
]
