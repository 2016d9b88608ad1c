# The default rig: the services that `ait rig up` starts, and the parameters in which it differs
# from each service's defaults (`ait services` lists them all, with their defaults and units).
#
# Every real-time service reads its own section of the rig config named by $AIT_RIG_CONFIG (this
# file unless told otherwise); `ait rig up --config FILE --set service.key=value` gives them another
# one, and `ait rig config` prints the one they would get, every value written out. `ait study`,
# `ait lockstep` and `ait calibrate` read the same format.

seed: 0                 # each service's random stream derives from it, as in a lockstep rig
objects_from: vision    # OBJECTS from the camera and perception; ground_truth: the sim_objects stand-in
services: [emulator, servo, servo_standby, assist, subject, decoder, trials, monitor]

emulator:
  start_pose: neutral   # where the arm starts, and where the experimenter's resets put it (the paper's)
servo:
  clear_watchdog_faults: true   # a simulated arm is taken back after a watchdog fault (a restarted servo); hardware: the operator's call
servo_standby:
  clear_watchdog_faults: true   # the standby takes the arm before the watchdog faults; if it faulted all the same, as the servo
assist:
  mode: ait             # autonomy infused teleoperation; dc: the user's velocities as they are
decoder:
  # written by calibration: `python scripts/make_decoder.py decoders/subject_1.npz` (`ait rig up`
  # does it when missing, for the simulated subject's profile); for subject 2, also expected_channels: 384 and the subject's profile: subject_2
  decoder_path: decoders/subject_1.npz
trials:
  mode: ait             # the label of its TRIAL_EVENTs: the mode the assist runs in
teleop:
  script_path: teleop/reach_and_grasp.yaml   # for `--profile teleop`; device: keyboard or gamepad
