"""Command-line tools around the rig: message generation, logs, lcm-spy, health checks."""
