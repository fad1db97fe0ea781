module_name: logger
param_prefix: LOG_
parameters:
  - group: Logging
    definitions:
      LOG_MODE:
        description:
          short: When the logger writes a file
          long: >-
            0: one file from boot until the logger stops (the SITL default). 1: one file per
            flight, from arming to disarming (vehicle_status.arming_state); without a
            vehicle_status topic in the image the logger falls back to mode 0. -1: disabled.
        type: int32
        default: 0
        min: -1
        max: 1
        reboot_required: true
      LOG_RATE_HZ:
        description:
          short: Logger poll rate
          long: >-
            How often the logger copies new samples from the bus into its buffer. Topics
            published faster than this are logged in full only if queued (ORB_QUEUE_LENGTH).
        type: int32
        default: 200
        min: 10
        max: 1000
        unit: Hz
        reboot_required: true
      LOG_BUF_KB:
        description:
          short: Logger buffer size
          long: >-
            Size of the ring between the logging work item and the writer thread. When the disk
            stalls longer than the buffer lasts, samples are dropped and a dropout is logged.
        type: int32
        default: 512
        min: 16
        max: 65536
        unit: KiB
        reboot_required: true
