# The arm's home pose, shared by every arm module (arm_controller, ft_sensor, battery_balancer,
# arm_sim, ndt_mission). The arm's mounting on the body is part of the vehicle description
# (VEH_ARM_* in lib/vehicle/module.yaml).
module_name: armmod
param_prefix: ARM_
parameters:
  - group: Arm
    definitions:
      ARM_HOME_Q0:
        description:
          short: "Home pose, shoulder yaw"
          long: "Joint angles of MODE_HOME; also the reference pose of the balancer (BAL_*)."
        type: float
        default: 0.0
        min: -3.1
        max: 3.1
        unit: 'rad'
        decimal: 4
      ARM_HOME_Q1:
        description:
          short: "Home pose, shoulder pitch"
          long: "Home pose, shoulder pitch"
        type: float
        default: 0.6
        min: -3.1
        max: 3.1
        unit: 'rad'
        decimal: 4
      ARM_HOME_Q2:
        description:
          short: "Home pose, elbow pitch"
          long: "Home pose, elbow pitch"
        type: float
        default: -1.2
        min: -3.1
        max: 3.1
        unit: 'rad'
        decimal: 4
      ARM_HOME_Q3:
        description:
          short: "Home pose, wrist pitch"
          long: "Home pose, wrist pitch"
        type: float
        default: 0.6
        min: -3.1
        max: 3.1
        unit: 'rad'
        decimal: 4
      ARM_HOME_Q4:
        description:
          short: "Home pose, wrist roll"
          long: "Home pose, wrist roll"
        type: float
        default: 0.0
        min: -3.1
        max: 3.1
        unit: 'rad'
        decimal: 4
