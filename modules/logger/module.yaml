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
      LOG_MAX_MB:
        description:
          short: Largest log file
          long: >-
            When the file being written reaches this size, the logger closes it and goes on in
            the next file of the session (logNNN+1.ulg, with its own definitions), so that no
            file grows without bound. 0: no limit.
        type: int32
        default: 1024
        min: 0
        max: 65535
        unit: MiB
      LOG_MIN_FREE_MB:
        description:
          short: Free-space floor of the log disk
          long: >-
            The logger does not start a file with less free space than this on the log disk,
            and closes the file it writes (with a last message saying why, and an error on the
            console) when free space falls under it while writing (checked every second and
            after every failed write). 0: no floor (a full disk then only drops data, marked by
            dropouts, until writes succeed again).
        type: int32
        default: 50
        min: 0
        max: 10000000
        unit: MiB
