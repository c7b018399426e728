"""ROS-free physics of the simulated world (plume, flow, vehicles, channels, world, runner).

Every model here is plain numpy, seeded through an ``np.random.Generator`` passed in, and takes
time as an input; nothing reads the wall clock. The ROS node (:mod:`plume_sim.world_node`) and
the headless runner (:mod:`plume_sim.core.headless`) both drive :class:`World`.
"""

from plume_sim.core.plume import FilamentPlume, FilamentPlumeParams, concentration_from_filaments

__all__ = ['FilamentPlume', 'FilamentPlumeParams', 'concentration_from_filaments']
