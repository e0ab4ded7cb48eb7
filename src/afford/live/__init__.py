"""afford on a live robot: a ROS 2 node on Cyclone DDS, with no ROS install (docs/live.md).

ROS 2's middleware is DDS; Cyclone DDS (``pip install 'afford[live]'``) speaks its wire protocol
from Python, so ``afford live`` reads a robot's sensor topic and publishes its answers as any
ROS 2 node does. The transport and the messages, not what they mean (that is ``afford predict``'s
path for a bag's message, which the command reuses):

- :mod:`afford.live.names`: ROS 2 names on DDS (``/points`` is ``rt/points``), the domain id,
  a loopback-only configuration; plain Python;
- :mod:`afford.live.messages`: the ROS 2 message types as Cyclone ``IdlStruct`` dataclasses;
- :mod:`afford.live.node`: the node (discovery, sensor-data QoS, the answers' writers), and the
  participant a test's or benchmark's publisher uses;
- :mod:`afford.live.samples`: messages from arrays (clouds, depth images, camera intrinsics,
  the behaviours' arrow markers).

Importing :mod:`afford.live`, ``names`` and ``node`` needs no Cyclone DDS; ``messages`` and
``samples`` import it, and :func:`afford.live.node.require_cyclonedds` refuses in one line where
it is missing.
"""
