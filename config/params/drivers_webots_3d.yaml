# Webots 3D evaluation (20.2, Table 20.1): odour and wind sampled every 32 ms, the Webots basic
# step, so that the tracer's max filter of N = 50 samples spans 1.6 s as in the thesis; the IR
# boards stay at the drivers_sim.yaml rate. Load after drivers_sim.yaml.
/**/odour_driver:
  ros__parameters:
    rate: 31.25                # Hz, 1 / 0.032 s
/**/wind_driver:
  ros__parameters:
    rate: 31.25                # Hz, 1 / 0.032 s
