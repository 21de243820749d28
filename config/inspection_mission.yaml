# Node inspection_executive (snake_inspection): the mission serving snake_msgs/Inspect. Loaded by
# loadExecutiveNodeOptions(), map `mission:`; unknown keys are refused. Units: m, s, degrees where the key says.
mission:
  executive:
    standoff: 0.010              # m off the surface before and after each line (where the servo corrects the start)
    reapproach_standoff: 0.003   # m lifted for a re-approach at an uncoupled point
    coupling_retries: 3          # re-approaches before a point is recorded uncoupled
    reapproach_press: 0.003      # m: each re-approach presses this much further past the planned point, a contact
                                 # search in steps shorter than the end effector's 15 mm travel (+-7.5 mm about the
                                 # probe frame, config/arm.yaml), so the first coupled press never bottoms it out;
                                 # the press that coupled carries on along the line (the arm's open-loop error)
    max_press: 0.009             # m, the deepest press past the planned point: lifts up to 16.5 mm are found
    reconnect_timeout: 10.0      # s waited for the instrument after a drop, per attempt
    reconnect_attempts: 3        # attempts at one point before the mission fails
    arm_recoveries: 2            # arm driver faults recovered per mission (the driver's recover, off the surface,
                                 # the motion again: no point lost or doubled); the next one ends it. 0: none
    navigate: false              # drive the base to `navigation` first (needs sim.launch navigation:=true and a map
                                 # of the scene; the base starts at its work pose in plate_behind_wall and pipe_girth_weld)
    capture: true                # capture the scene (model, surface, scan plan, specimen frame) first
  names:                         # the robot's actions, topics and services (resolved in the node's namespace)
    move_base: move_base
    capture: capture/capture_scene
    scan_plan: capture/scan_plan
    move_tool: arm_motion/move_tool
    acquire: ut_imaging/acquire
    arm_recover: snake_arm_driver/recover
  navigation:                    # base goal in front of the wall (plate_behind_wall: the base starts there)
    frame: odom
    x: 0.0
    y: 0.0
    yaw_deg: 0.0
  motion:
    tip_frame: probe
    # Fractions of the arm's speed limits. Keep-spine moves slide the spine part along the spine (the feed), and the
    # feed motor's 2.4 mm/s bounds them: a 3.7 mm scan step slides it about 10 mm (4.5 s at 1.0, 15 s at 0.3, measured
    # in pipe_girth_weld), while the probe's tip moves under 1 mm/s.
    scan_speed_scale: 1.0        # between the points of a line
    approach_speed_scale: 0.5    # onto the surface
    free_speed_scale: 1.0        # standoffs and lifts
    insertion_speed_scale: 1.0   # insertion through the opening and the retrace out (the feed motor bounds them:
                                 # about 150 s for the 0.35 m into plate_behind_wall at 1.0)
    deploy_distance: 0.10        # m: the insertion ends on the feed axis (mount_frame's x) this far before the first
                                 # standoff, the straight arm's tip; the lines' standoffs are reached from there with
                                 # the spine kept. 0: insert straight to the first standoff (needs it near the axis)
    mount_frame: arm_mount       # the frame the arm feeds along
    action_timeout: 600.0        # s per action before the mission gives up
    plan_timeout: 10.0           # s to wait for the capture node's latched scan plan
    ready_timeout: 60.0          # s a goal waits for the arm (joint_states flowing: the driver enabled) before it starts
  output:
    directory: /tmp/snake_inspection   # one folder per inspection: inspection_YYYYMMDDTHHMMSSZ
    ut_storage_directory: /tmp/snake_ut  # where ut_imaging writes its run files (its storage.directory)
    ut_reference_frame: odom     # the frame ut_imaging stores the probe poses in (its frames.reference)
    # recorded to run.bag in the inspection folder while the mission runs (rosbag record); [] = no bag
    # (lz4-compressed; the result is in mission_log.yaml: the bag closes before it is sent)
    bag_topics: [/tf, /tf_static, /joint_states, /inspection_executive/inspect/feedback, /ut_imaging/image_db,
                 /ut_imaging/info, /arm_motion/spine, /capture/scan_plan, /capture/merged_cloud, /diagnostics]
