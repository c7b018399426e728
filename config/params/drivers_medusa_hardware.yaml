# Serial hardware drivers on a MEDUSA (leader: slave modem; follower: master modem).
/**/gps_compass_driver:
  ros__parameters:
    port: /dev/ttyUSB0
    baud_rate: 9600
/**/salinity_driver:
  ros__parameters:
    port: /dev/ttyUSB1
    baud_rate: 9600
    protocol: nmea
/**/modem_driver:
  ros__parameters:
    port: /dev/ttyUSB2
    baud_rate: 9600            # Micron data mode (docs/sources.md#micron-modem)
    role: slave                # master on the follower
    auto_reply: true
/**/base_driver:
  ros__parameters:
    port: /dev/ttyUSB3
    platform: medusa
