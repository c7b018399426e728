# Centring gain of the Webots-style wind-tunnel replica (scenario wind_tunnel); load after
# tracer_tunnel.yaml. The rule of 17.9 sets k_l of the order of the sensor's dynamic range:
# the replica's readings are on the Webots scale (a tracer's reading averages ~300 over the
# first minute and ~800 over a run, 95th percentile ~2000), not the trials' board counts
# for which 18.2 chose 4000 (those are the wind_tunnel_trial scenario's,
# tracer_tunnel_trial.yaml). Measured and checked by test/test_gain_units.py; docs/fidelity.md.
/**:
  ros__parameters:
    centring_gain: 1000.0          # k_l, replica sensor units (rule of 17.9)
