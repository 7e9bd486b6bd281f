"""The motion base: its MuJoCo model with six EHV jacks (:mod:`~ffstwin.sim.motion.base`), the
jacks' capability (:mod:`~ffstwin.sim.motion.jack_capability`), closed-loop runs
(:mod:`~ffstwin.sim.motion.run`), the twin linearised (:mod:`~ffstwin.sim.motion.linear`) and
the jack servo designed on it (:mod:`~ffstwin.sim.motion.servo_design`); the supply's cost of
holding at neutral (:mod:`~ffstwin.sim.motion.holding`)."""

from ffstwin.sim.motion.run import (
    MotionBaseConfig,
    MotionBaseSimulation,
    MotionProfile,
    MotionRecord,
)

__all__ = ["MotionBaseConfig", "MotionBaseSimulation", "MotionProfile", "MotionRecord"]
