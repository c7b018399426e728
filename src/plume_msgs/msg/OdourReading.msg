# One odour (gas concentration) sample from a chemical sensor.
# Modelled on olfaction_msgs/GasSensor so gas-source-localisation tools can read it.
# Frame: header.frame_id is the sensor's frame (<robot>/odour_sensor or <robot>/base_link).

# Sensor technology, as in olfaction_msgs/GasSensor.
uint8 TECHNOLOGY_UNKNOWN = 0
uint8 TECHNOLOGY_MOX = 1        # metal-oxide (e.g. e2v MiCS-5521 on the DISAL VOC board)
uint8 TECHNOLOGY_PID = 2        # photo-ionisation detector
uint8 TECHNOLOGY_SIMULATED = 3  # ideal concentration from the world simulation
uint8 TECHNOLOGY_SALINITY = 4   # freshness derived from a conductivity probe (24.1)

std_msgs/Header header          # stamp: sample time; frame_id: sensor frame
string robot_id                 # robot that carries the sensor, e.g. "k1"
uint8 technology                # one of TECHNOLOGY_*
string manufacturer             # e.g. "e2v"; empty when simulated
string mpn                      # manufacturer part number, e.g. "MiCS-5521"
string raw_units                # units of raw and raw_air, e.g. "adc_counts", "ppm", "normalised"
float64 raw                     # raw sensor value, raw_units
float64 raw_air                 # baseline (clean-air) value averaged over the start-up window, raw_units
float64 value                   # baseline-subtracted value raw - raw_air, raw_units (>= 0 when clipped)
bool baseline_ready             # false while the start-up baseline window is still being averaged
uint8 pump_state                # pump speed code 0..255 (0 = off, 255 = full); 0 when no pump
