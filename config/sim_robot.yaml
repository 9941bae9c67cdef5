# The simulated robot (peel_ros.sim.world.WorldConfig, section "world"); node parameters of sim_robot are
# declared in peel_ros/nodes/sim_robot.py (object, camera, real_time_factor, seed, rates).
world:
  control_dt_s: 1.0e-3        # control step; an integer multiple of the sheet substep (config/sim.yaml dt_s)
  position_gain: 1.0          # PyBullet POSITION_CONTROL motor gains (bounded by the URDF efforts)
  velocity_gain: 1.0
  apply_reaction: true        # the sheet's force/torque acts on the plate link (one control step late)
  max_stamp_offset_s: 1.0     # a trajectory stamped further than this from the sim time is refused
  max_phase_window_s: 0.5     # longest "plate cycle" for the sliding/walking/running classification
  failure_check_steps: 10     # sheet failure criteria (slip, turned over) checked every N control steps
  renderer: fast              # camera: fast (OpenCV from the known poses) or tiny (PyBullet ER_TINY_RENDERER)
  off_plate_fraction: 0.25    # object lost ("off_plate") when >= this fraction of its tile centres is off the plate's top
  out_of_view_fraction: 0.1   # object lost ("out_of_view") when >= this fraction of its tile centres is outside the image
