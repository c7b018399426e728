"""ROS-free cores of the sensor drivers: simulated sensor models, framing, parsers, estimators.

Everything here is plain Python + numpy, seeded through an explicit ``np.random.Generator`` and
driven by an explicit time argument (s), so the same objects run inside the sim driver nodes
and in the headless Monte Carlo runners of the other packages.
"""

from sensor_drivers.core.sim_models import (BaselineSubtractor, GpsCompassModel,
                                            OdourSensorModel, RangeBearingModel,
                                            SalinityProbeModel, WindSensorModel,
                                            driver_generator, wrap_angle)

__all__ = ['BaselineSubtractor', 'GpsCompassModel', 'OdourSensorModel', 'RangeBearingModel',
           'SalinityProbeModel', 'WindSensorModel', 'driver_generator',
           'wrap_angle']
