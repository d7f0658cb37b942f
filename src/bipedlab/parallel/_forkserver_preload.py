"""Imported by the fork server of a local pool at its start: the fork server dies with its driver.

The driver names this module in ``set_forkserver_preload`` and passes its pid and start time in
the environment variable :data:`bipedlab.parallel._lifeline.DRIVER_ENV`. The fork server arms
the parent-death signal (the kernel kills it when the driver dies, whatever the driver was
doing), then exits at once if the driver is already gone. Its workers in turn have the
parent-death signal on the fork server, so a worker stuck in compiled code (which no Python
watchdog thread can stop) still dies with the driver.
"""

from __future__ import annotations

from bipedlab.parallel._lifeline import arm_from_environment

arm_from_environment()
