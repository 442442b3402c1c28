"""``favbot-rl export``: a trained network as ONE self-contained C99 header for the robot.

``--cnn [PATH]`` exports the star classifier (default: the shipped weights) to
``DIR/favbot_cnn.h`` (float32 and int8 weights; ``favbot_cnn_predict`` and
``favbot_cnn_predict_q8``, compiles alone with ``-std=c99 -lm``) and writes its flash / RAM
footprint against the nRF52840 (1 MB flash, 256 KB RAM) to ``DIR/footprint.json``.
``--policy NAME|PATH`` is reserved for trained policies, which do not exist yet.
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

import favbot_rl

#: the CNN weights shipped with the package (written by ``favbot-rl train-cnn``)
SHIPPED_CNN = Path(favbot_rl.__file__).resolve().parent / "data" / "cnn" / "lenet.safetensors"
#: where shipped policies will live (none yet)
SHIPPED_POLICIES = Path(favbot_rl.__file__).resolve().parent / "data" / "policies"
HEADER_NAME, PREFIX = "favbot_cnn.h", "favbot_cnn"
_SHIPPED = object()   # sentinel: --cnn given without a path


def register(sub) -> None:
    p = sub.add_parser("export", help="export the CNN (or, later, a policy) as a C99 header",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--cnn", nargs="?", const=_SHIPPED, default=None, metavar="PATH",
                      help="CNN weights (.safetensors); no PATH: the shipped weights")
    what.add_argument("--policy", metavar="NAME|PATH",
                      help="a trained policy (not available yet: no policy format exists)")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def _policy(value: str) -> None:
    """No policy can be exported yet: say why, naming the value."""
    path = Path(value)
    shipped = sorted(p.name for p in SHIPPED_POLICIES.iterdir() if p.is_dir()) \
        if SHIPPED_POLICIES.is_dir() else []
    if value in shipped:
        raise ValueError(f"--policy {value!r}: exporting a learned policy as C is not implemented "
                         "yet (only the CNN: --cnn)")
    if path.is_dir():
        raise ValueError(f"--policy {value!r} is not a policy directory: favbot_rl has no "
                         f"trained-policy format yet, so nothing can be exported from it")
    raise ValueError(f"--policy {value!r}: no shipped policy of that name and no such directory; "
                     f"shipped policies: {shipped or 'none yet'}")


def _cnn_path(value) -> Path:
    if value is _SHIPPED:
        if not SHIPPED_CNN.is_file():
            raise ValueError(f"the shipped CNN weights {SHIPPED_CNN} are not there yet: train them "
                             f"(favbot-rl train-cnn --out DIR, then copy DIR/lenet.safetensors "
                             f"there) or give --cnn PATH")
        return SHIPPED_CNN
    path = Path(value)
    if not path.is_file():
        raise ValueError(f"--cnn {value!r}: no such file (expected LeNet weights as .safetensors)")
    return path


def _load_state_dict(path: Path) -> dict:
    from safetensors import SafetensorError
    from safetensors.numpy import load_file
    try:
        return load_file(str(path))
    except (SafetensorError, OSError, ValueError) as exc:
        raise ValueError(f"--cnn {str(path)!r} is not a readable safetensors file: {exc}") from None


def _kib(n: int) -> str:
    return f"{n / 1024:.1f} KiB"


def run(args) -> int:
    from favbot_rl import export_c
    from favbot_rl.io import atomic_write_json

    if args.policy is not None:
        _policy(args.policy)
    path = _cnn_path(args.cnn)
    state = _load_state_dict(path)
    header_path = args.out / HEADER_NAME
    header = export_c.export_cnn(state, header_path, prefix=PREFIX)
    fp = export_c.footprint(header)
    fp = {"header": HEADER_NAME, "weights": str(path),
          "weights_sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
          "entry_points": {"f32": f"{PREFIX}_predict", "q8": f"{PREFIX}_predict_q8"},
          "target": "nRF52840 (1 MB flash, 256 KB RAM)", **fp}
    atomic_write_json(args.out / "footprint.json", fp)
    print(f"exported CNN {path} -> {header_path} ({len(header.encode())} bytes of C)")
    print(f"  footprint vs nRF52840 ({_kib(fp['flash_limit_bytes'])} flash, "
          f"{_kib(fp['ram_limit_bytes'])} RAM):")
    labels = {"f32": f"{PREFIX}_predict (float32)", "q8": f"{PREFIX}_predict_q8 (int8)",
              "both": "both entry points"}
    for key, label in labels.items():
        e = fp[key]
        print(f"    {label:34s} flash {_kib(e['flash_bytes']):>9s} ({100 * e['flash_fraction']:.2f} %)"
              f"  RAM {_kib(e['ram_bytes']):>9s} ({100 * e['ram_fraction']:.2f} %)")
    print("  (flash = weights + estimated code + libm; RAM = static buffers + stack allowance)")
    return 0
