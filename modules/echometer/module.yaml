module_name: echometer
param_prefix: ECHO_
parameters:
  - group: Thickness gauge
    definitions:
      ECHO_VEL:
        description:
          short: "Material sound velocity"
          long: "Longitudinal sound velocity of the material under test. The gauge reads at its reference velocity (Cygnus: 6400 m/s); thickness = reading * ECHO_VEL / reference. Steel 5920, aluminium 6320, stainless 5740."
        type: float
        default: 5920.0
        min: 1000.0
        max: 12000.0
        unit: 'm/s'
        decimal: 1
      ECHO_BAUD:
        description:
          short: "Serial baud rate"
          long: "Line speed of the gauge's serial port (Cygnus 2400, Tritex 19200). One of 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200; `echometer start -b` overrides it. A change applies to the open port at once."
        type: int32
        default: 2400
        min: 1200
        max: 115200
      ECHO_POLL_MS:
        description:
          short: "Serial poll period"
          long: "How often the driver drains the non-blocking port. Bounds the latency of timestamp_sample (the read time) and must stay below ECHO_GAP_MS."
        type: int32
        default: 10
        min: 1
        max: 100
        unit: 'ms'
      ECHO_RETRY_MS:
        description:
          short: "Reopen period"
          long: "After the device is missing, fails or hangs up, the driver tries to open it again this often."
        type: int32
        default: 1000
        min: 100
        max: 60000
        unit: 'ms'
      ECHO_GAP_MS:
        description:
          short: "Partial frame timeout"
          long: "A frame left incomplete for longer is dropped (and counted) instead of being completed by later bytes, which could glue two frames into a wrong value. 0 disables the check."
        type: int32
        default: 100
        min: 0
        max: 10000
        unit: 'ms'
