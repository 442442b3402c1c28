"""FAVbot's camera: the 30 x 40, 60 deg view of the star from the robot (pure JAX), its
ground truth, and an opencv twin for parity tests.

* ``params``   -- ``CameraParams`` (traced numbers), ``CameraStatic`` (shapes), ``CameraConfig`` (YAML)
* ``geometry`` -- the per-frame numbers: image lines of the star and card, reachable rows, levels
* ``pixels``   -- the per-pixel pass: ``render(pose, target, params, seed, static) -> uint8 (rows, cols)``
* ``truth``    -- ``bearing``, ``project_centre``, ``true_class``
* ``twin``     -- the numpy/opencv twin ``render_np`` (exact polygon areas)
"""

from favbot_rl.camera.params import PENTAGRAM_RATIO, CameraConfig, CameraParams, CameraStatic, load_camera
from favbot_rl.camera.pixels import render
from favbot_rl.camera.truth import bearing, project_centre, true_class

__all__ = ["PENTAGRAM_RATIO", "CameraConfig", "CameraParams", "CameraStatic", "bearing", "load_camera",
           "project_centre", "render", "true_class"]
