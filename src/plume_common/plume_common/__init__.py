"""Helpers shared by every package of the workspace (the bottom of the layering).

=================  ====================================================================
module             what
=================  ====================================================================
``angles``         :func:`~plume_common.angles.wrap_angle`, yaw <-> quaternion
``stamps``         ``builtin_interfaces/Time`` <-> seconds
``qos``            the QoS profiles of the topic contracts
``node_main``      :func:`~plume_common.node_main.run_node`, the standard Jazzy ``main``
``payload``        the 4-byte acoustic ranging payload codec (11.2.3, 24.1, 26.1-26.2)
``geodesy``        local tangent-plane ENU <-> latitude/longitude, compass <-> ENU yaw
``filters``        :class:`~plume_common.filters.SlidingMaxFilter` (17.1.1, 24.1)
``seeding``        the seeded random streams of the world, the drivers and the robots
``yaml_io``        :func:`~plume_common.yaml_io.safe_load` with libyaml's parser
=================  ====================================================================

``angles``, ``geodesy``, ``filters``, ``payload``, ``seeding`` and ``yaml_io`` are ROS-free
(``seeding`` needs numpy, ``yaml_io`` PyYAML); ``stamps``, ``qos`` and ``node_main`` import
rclpy or its message types. Nothing is imported here, so a ROS-free core importing
``plume_common.angles`` does not load rclpy.
"""
