# The rig as containers, one per service, as project ait-rig:
#
#     scripts/containers up
#
# which makes the image first (a local Debian base, BuildKit, the host's CA bundle for pip: see
# docs/containers.md), then runs `docker compose -p ait-rig up` (v2) or `docker-compose -p ait-rig
# up` (Debian's 1.29: this file keeps to what both read, hence no top-level `name:`). Without Docker,
# `ait rig up` runs the same commands with the same environment as local processes.
# Every service uses the host's network: LCM's UDP multicast with ttl=0 does not cross a Docker
# bridge, and the rig's machines have none. A second rig on the same host (or network) takes an id
# of its own, which gives it a bus of its own (port 7667 + id) that no other rig hears:
#
#     AIT_RIG_ID=1 scripts/containers up
#
# To spread the rig over a lab's machines, give every host the same URL with ttl=1:
#
#     LCM_DEFAULT_URL='udpm://239.255.76.67:7667?ttl=1' scripts/containers up
#
# Each service reads its parameters from its section of the rig config, config/rig.yaml unless
# AIT_RIG_CONFIG names another file under config/ (mounted at /rig/config):
#
#     AIT_RIG_CONFIG=config/mine.yaml scripts/containers up

x-environment: &environment
  LCM_DEFAULT_URL: ${LCM_DEFAULT_URL:-}  # empty: the bus of rig AIT_RIG_ID
  AIT_RIG_ID: ${AIT_RIG_ID:-0}
  AIT_RIG_CONFIG: ${AIT_RIG_CONFIG:-config/rig.yaml}
  PYTHONUNBUFFERED: "1"  # lines reach the merged output as they are written

x-service: &service
  build:  # BuildKit only (the CA secret); scripts/containers builds it, with the secret and the base
    context: .
    network: host
  image: ait-rig
  network_mode: host
  # a crashed service comes back; one that exits EXIT_CONFIG (78: a bad file or setting, said in
  # one line) fails alike each time, and stays exited after 5 tries (Docker counts a container's
  # restarts over its life; `ait rig up` does not restart it at all)
  restart: on-failure:5
  environment: *environment
  volumes:
    - ./config:/rig/config:ro

# the 500 Hz loops (the hardware's and the servo's) and the user's commands' hops (decoder, assist)
# ask for SCHED_FIFO; each falls back to nice, and says so in its log and heartbeat, without it. Root in the container with CAP_SYS_NICE needs no
# rtprio limit (and raising one needs CAP_SYS_RESOURCE, which some hosts' root lacks). A kernel with
# cgroup v1 real-time group scheduling also needs real-time time for the containers: dockerd
# --cpu-rt-runtime=950000 and compose.rt.yaml (scripts/containers does both; it has room for the two
# loops only, and the decoder and the assist fall back to nice -10 there)
x-realtime: &realtime
  cap_add: [SYS_NICE]

# each healthcheck is an `ait health` process in the container (about 0.2 s of CPU: it loads the bus
# and the heartbeat only), every 30 s; the ten come in bursts, which took the camera's frames when
# each loaded the whole of ait (0.5 s)
services:
  logger:
    <<: *service
    # a relative folder: /rig/logs in the container (WORKDIR /rig), ./logs under `ait rig up`
    command: ["ait", "record", "--dir", "logs", "--", "--quiet"]
    volumes:  # (a service's own volumes replace the shared ones)
      - ./config:/rig/config:ro
      - ./logs:/rig/logs

  emulator:
    <<: [*service, *realtime]
    # the hardware stand-in; a WAM / BarrettHand driver serving the same channels replaces it
    command: ["ait", "run", "emulator"]
    healthcheck:
      test: ["CMD", "ait", "health", "emulator", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 10s
      retries: 3

  servo:
    <<: [*service, *realtime]
    # SERVO_TARGET to WAM torques at 500 Hz and hand commands at 50 Hz, within the safety limits
    command: ["ait", "run", "servo"]
    healthcheck:
      test: ["CMD", "ait", "health", "servo", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 10s
      retries: 3

  servo_standby:
    <<: [*service, *realtime]
    # the same servo, listening: it takes the arm, as it moves, when the servo's commands stop
    # reaching it (a crash), well within the arm's watchdog; the restarted servo then stands by
    command: ["ait", "run", "servo_standby"]
    healthcheck:
      test: ["CMD", "ait", "health", "servo_standby", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 10s
      retries: 3

  assist:
    <<: [*service, *realtime]
    # USER_COMMAND to SERVO_TARGET, once per command, with autonomy infused teleoperation
    # (the rig config's assist.mode: ait; dc for direct control, the user's velocities as they are)
    command: ["ait", "run", "assist"]
    healthcheck:
      test: ["CMD", "ait", "health", "assist", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 5s
      retries: 3

  camera:
    <<: *service
    # renders the scene the emulator reports; a camera driver serving CAMERA_RGBD replaces it
    command: ["ait", "run", "camera"]
    healthcheck:
      test: ["CMD", "ait", "health", "camera", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 10s
      retries: 3

  perception:
    <<: *service
    # CAMERA_RGBD (and the arm's joints) to OBJECTS: table, self-filter, segmentation, templates, ICP,
    # tracking; the first start builds the template cache (~/.cache), later ones read it
    command: ["ait", "run", "perception"]
    healthcheck:
      test: ["CMD", "ait", "health", "perception", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 30s
      retries: 3

  monitor:
    <<: *service
    command: ["ait", "run", "monitor"]
    healthcheck:
      test: ["CMD", "ait", "health", "monitor", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 5s
      retries: 3

  decoder:
    <<: [*service, *realtime]
    # NEURAL_BINS to USER_COMMAND. It refuses to start without its decoder file, which calibration
    # writes (the rig config's decoder.decoder_path): `python scripts/make_decoder.py
    # decoders/subject_1.npz` (/rig/decoders in the container, ./decoders under `ait rig up`, which
    # makes it when it is missing and the rig's subject is simulated)
    command: ["ait", "run", "decoder"]
    volumes:  # (a service's own volumes replace the shared ones)
      - ./config:/rig/config:ro
      - ./decoders:/rig/decoders:ro
    healthcheck:
      test: ["CMD", "ait", "health", "decoder", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 10s
      retries: 3

  subject:
    <<: *service
    # the simulated BCI user: TASK and its delayed view of the rig to NEURAL_BINS (subject 1: 192
    # channels, 33 Hz); for subject 2, subject.profile: subject_2 and decoder.expected_channels: 384
    # in the rig config. session_seed=0 is the day `make_decoder.py` calibrates on by default
    command: ["ait", "run", "subject"]
    healthcheck:
      test: ["CMD", "ait", "health", "subject", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 10s
      retries: 3

  teleop:
    <<: *service
    # scripted USER_COMMAND instead of the BCI (teleop.device: keyboard or gamepad for an operator):
    #   docker compose --profile teleop up --scale subject=0 --scale decoder=0
    #   ait rig up --profile teleop --except subject,decoder
    profiles: [teleop]
    command: ["ait", "run", "teleop"]
    volumes:  # (a service's own volumes replace the shared ones)
      - ./config:/rig/config:ro
      - ./teleop:/rig/teleop:ro
    healthcheck:
      test: ["CMD", "ait", "health", "teleop", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 5s
      retries: 3

  sim_objects:
    <<: *service
    # SIMULATION ONLY: OBJECTS from the emulator's ground truth, for fast batch runs without the
    # camera and perception:
    #   docker compose --profile sim up --scale camera=0 --scale perception=0
    #   ait rig up --profile sim --except camera,perception
    profiles: [sim]
    command: ["ait", "run", "sim_objects"]
    healthcheck:
      test: ["CMD", "ait", "health", "sim_objects", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 5s
      retries: 3

  trials:
    <<: *service
    # the experimenter (the rig config's trials section): ARAT (object: cube_25mm, cube_50mm,
    # cube_75mm, cube_100mm or ball_75mm), protocol: box_and_blocks or multi_object; mode: ait|dc only
    # labels TRIAL_EVENT. Its resets put the arm at the emulator's start pose: the paper starts from
    # neutral (emulator.start_pose: neutral). On hardware: marks: true, with stdin_open: true
    command: ["ait", "run", "trials"]
    healthcheck:
      test: ["CMD", "ait", "health", "trials", "--timeout-s", "3"]
      interval: 30s
      timeout: 10s
      start_period: 5s
      retries: 3
