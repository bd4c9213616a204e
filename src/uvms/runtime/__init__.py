"""Networked runtime: the arm, the vehicle and the plant as separate processes (thesis 6.5).

Nodes (:mod:`uvms.runtime.plant_node`, :mod:`~uvms.runtime.arm_node`,
:mod:`~uvms.runtime.vehicle_node`) exchange ROS-shaped messages (:mod:`~uvms.runtime.messages`)
over Zenoh or UDP (:mod:`~uvms.runtime.transport`), with watchdogs
(:mod:`~uvms.runtime.watchdog`). ``uvms up`` runs all three locally
(:mod:`~uvms.runtime.supervisor`).
See docs/runtime.md.
"""
