module_name: system
param_prefix: SYS_
parameters:
  - group: System
    definitions:
      SYS_AUTOSTART:
        description:
          short: Airframe to boot
          long: >-
            Number of the airframe file in ROMFS/init.d/airframes/ (the file named
            <number>_<name>) that rcS loads at boot. 0 uses the board's default airframe.
        type: int32
        default: 0
        min: 0
        max: 9999999
        reboot_required: true
      SYS_AUTOCONFIG:
        description:
          short: Reset parameters to the airframe defaults at next boot
          long: >-
            When set, the next boot resets every parameter to its default before the airframe
            file applies its own, then clears this flag.
        type: bool
        default: false
        reboot_required: true
