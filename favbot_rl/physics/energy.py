"""Energy of a control cycle (paper Table III): the robot's electrical budget, the piezo's
P = f C V_eff^2 / 2 with the drive voltage through the driver's roll-off, the camera only
while the vision pipeline runs."""

from __future__ import annotations

from favbot_rl.physics.params import RobotParams


def piezo_power_w(freq_khz, p: RobotParams):
    """P = f C V_eff^2 / 2, V_eff the robot's drive voltage through the first-order roll-off."""
    v_eff2 = p.voltage_v ** 2 / (1.0 + (freq_khz / p.rolloff_khz) ** 2)
    return freq_khz * 1e3 * 0.5 * p.power.piezo_nf * 1e-9 * v_eff2


def add_cycle_energy(energy_j, freq_khz, drive_s, vision_s, p: RobotParams):
    """``energy_j`` plus what one cycle draws: ``drive_s`` at ``freq_khz``, then ``vision_s``
    of vision (the robot's base load throughout, the camera during vision, the piezo while
    driving)."""
    pw = p.power
    return (energy_j + pw.base_w * (drive_s + vision_s) + pw.camera_w * vision_s
            + piezo_power_w(freq_khz, p) * drive_s)
