"""FAVbot's vision: the paper's star classifier (Sec. IV).

* ``synth``   -- seeded opencv generator of the 30x40 synthetic training set
  (``generate(n, seed) -> (uint8 (n, 30, 40), int64 (n,))``; labels 0/1/2 = star centre in
  the left/middle/right third of the columns, 3 = no star centre in the frame).
* ``cnn``     -- the LeNet-like network in torch (``LeNet``), ``train``, safetensors
  ``save_weights`` / ``load_weights`` / ``load_shipped``.
* ``cnn_jax`` -- its pure-JAX twin for jitted, vmapped environments (``params_from_torch``,
  ``load_shipped_params``, ``logits``, ``predict_class``) and the accuracy on frames
  rendered by ``favbot_rl.camera``.

Submodules are imported on demand (torch and JAX are heavy): ``from favbot_rl.vision import
cnn_jax``.
"""

__all__ = ["synth", "cnn", "cnn_jax"]
