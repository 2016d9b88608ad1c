# Real-time CPU time for the 500 Hz loops' containers, where the kernel has cgroup v1 real-time
# group scheduling (/sys/fs/cgroup/cpu/cpu.rt_runtime_us exists): there a container's cgroup gets
# none by default and SCHED_FIFO is refused. Needs an engine that has some to give out
# (dockerd --cpu-rt-runtime=950000); scripts/containers starts it so and adds this file:
#
#     docker-compose -p ait-rig -f compose.yaml -f compose.rt.yaml up
#
# Each may run at FIFO for this many us of every 1 s period, per CPU; past it, it waits for the next
# period (the kernel logs "RT throttling activated"), so each has room over what it takes: the
# emulator 0.36-0.58 of a core on a busy 2-core machine, the servo 0.18-0.27. Together with the
# probe's 10000 they fit in the engine's 950000, so one such rig at a time per engine.
services:
  emulator:
    cpu_rt_runtime: 550000
  servo:
    cpu_rt_runtime: 380000
