# Real-time CPU time for the 500 Hz loops' containers, where the kernel has cgroup v1 real-time
# group scheduling (/sys/fs/cgroup/cpu/cpu.rt_runtime_us exists): there a container's cgroup gets
# none by default and SCHED_FIFO is refused. Needs an engine that has some to give out
# (dockerd --cpu-rt-runtime=950000); scripts/containers starts it so and adds this file:
#
#     docker-compose -p ait-rig -f compose.yaml -f compose.rt.yaml up
#
# Each may run at FIFO for this many us of every 1 s period, per CPU (the rest goes to the others).
services:
  emulator:
    cpu_rt_runtime: 450000
  servo:
    cpu_rt_runtime: 450000
