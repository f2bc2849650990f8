# Parameters for a sea trial: controller + vessel_bridge + reference against a real vessel
# (docs/vessel-bridge.md). Copy and edit: addresses, the vessel's frame convention and its
# thruster limits. The scenario names the vessel's nominal model (its plant section) and the
# trajectory; the law's gains come from config/laws/<law>.yaml with the scenario's
# overrides unless given here. Write a scenario file of your own for your vessel.
#   ros2 run mass_control controller --ros-args -p law:=ast_tde --params-file vessel.yaml
controller:
  ros__parameters:
    scenario: paper             # preset name or path to your scenario YAML
    use_sim_time: false
    autostart: false            # activate deliberately, once the bridge reports "link up"
    odom_timeout: 0.5           # [s] without valid odometry -> fault, zero wrench
    max_force_x: 500.0          # [N] surge saturation (the paper's 25.8 kg ship: set yours)
    max_force_y: 500.0          # [N] sway
    max_torque_z: 100.0         # [N m] yaw
    max_force_rate_x: 0.0       # [N/s], 0: no rate limit
    max_force_rate_y: 0.0
    max_torque_rate_z: 0.0
    frame_id: world_ned
    child_frame_id: base_link_frd
vessel_bridge:
  ros__parameters:
    bind_address: 127.0.0.1     # the vessel LAN's interface on a ship
    bind_port: 47110
    vessel_address: 127.0.0.1
    vessel_port: 47111
    vessel_frames: ned_frd      # or enu_flu (REP 103), converted by the bridge
    link_timeout: 0.5           # [s], at least two heartbeat periods
    heartbeat_period: 0.2       # [s]
    key_file: ""                # REQUIRED: the link's key file (mode 0600), the vessel's copy
                                # of the same; make one: python -m mass_control.bridge.keys new
    allow_unauthenticated: false  # true only on a bench: unsigned protocol v1, warned
reference:
  ros__parameters:
    use_sim_time: false
    scenario: paper             # the same scenario as the controller's: its trajectory
    start_time: 0.0             # ROS time [s] of the trajectory's t = 0: set to the trial's
