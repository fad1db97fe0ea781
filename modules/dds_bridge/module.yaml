module_name: dds_bridge
param_prefix: DDS_
parameters:
  - group: DDS bridge
    definitions:
      DDS_DOM_ID:
        description:
          short: DDS domain id
          long: >-
            Domain of the bridge's participant (ROS_DOMAIN_ID of the ROS 2 nodes that talk to the
            vehicle). `dds_bridge start -d <id>` overrides it.
        type: int32
        default: 0
        min: 0
        max: 232
        reboot_required: true
      DDS_NS_IDX:
        description:
          short: Vehicle namespace index
          long: >-
            -1: no namespace (topics rt/fmu/out/...). 0 or more: namespace uav_<index>, topics
            rt/uav_<index>/fmu/out/..., so several vehicles share one domain (as PX4's
            UXRCE_DDS_NS_IDX). `dds_bridge start -n <namespace>` sets any namespace.
        type: int32
        default: -1
        min: -1
        max: 9999
        reboot_required: true
      DDS_SYS_ID:
        description:
          short: System id of this vehicle
          long: >-
            MAVLink system id: vehicle_command samples for another target_system (not 0, not this
            one) are refused; vehicle_status carries it as system_id.
        type: int32
        default: 1
        min: 1
        max: 255
      DDS_NET_PROF:
        description:
          short: Use the network profile
          long: >-
            false: the participant is loopback-only (127.0.0.1 and shared memory, the default).
            true: it is created from ROMFS/dds/network_profile.xml (profile omnindt_network), to
            reach companions on a real network; edit the profile for your interfaces and peers.
            `dds_bridge start -x <file> -P <profile>` uses another file.
        type: bool
        default: false
        reboot_required: true
      DDS_IN_STALE:
        description:
          short: Oldest inbound sample accepted
          long: >-
            Inbound samples whose converted timestamp (visual odometry: timestamp_sample) is older
            than this are refused (stale).
        type: float
        default: 0.5
        min: 0.02
        max: 5.0
        unit: s
        decimal: 2
      DDS_IN_FUTURE:
        description:
          short: Largest inbound timestamp lead
          long: Inbound samples stamped more than this in the future (after time conversion) are refused.
        type: float
        default: 0.1
        min: 0.0
        max: 2.0
        unit: s
        decimal: 2
      DDS_SP_POS_MAX:
        description:
          short: Largest inbound position
          long: >-
            Offboard trajectory setpoints and visual odometry with a position component (NED,
            from the origin) beyond this are refused.
        type: float
        default: 100.0
        min: 1.0
        max: 10000.0
        unit: m
        decimal: 1
      DDS_SP_VEL_MAX:
        description:
          short: Largest inbound velocity
          long: Offboard trajectory setpoints and visual odometry with a velocity component beyond this are refused.
        type: float
        default: 10.0
        min: 0.1
        max: 50.0
        unit: m/s
        decimal: 1
      DDS_SP_ACC_MAX:
        description:
          short: Largest inbound acceleration
          long: Offboard trajectory setpoints with an acceleration component beyond this are refused.
        type: float
        default: 10.0
        min: 0.1
        max: 50.0
        unit: m/s^2
        decimal: 1
      DDS_RATE_HZ:
        description:
          short: Bridge tick rate
          long: >-
            The bridge runs on every publication of a topic it sends and every sample a companion
            sends; this tick also sends the newest sample of a rate-limited topic that was held
            back and not replaced by a newer one (rare: the limit is a token bucket with a burst of
            2), and the 1 Hz status.
        type: int32
        default: 10
        min: 5
        max: 1000
        unit: Hz
        reboot_required: true
