"""Which detector runs: the ``--detector`` / ``--yolo-model`` options, light enough for start-up.

Nothing heavy is imported here (no numpy, OpenCV or models): the CLI builds its parser before its
greeting. :func:`perception.vision.fusion.make_detector` builds what the options name.
"""
from __future__ import annotations

__all__ = ["DETECTOR_CHOICES", "add_detector_arguments"]

DETECTOR_CHOICES = ("centernet", "yolo", "both")


def add_detector_arguments(group) -> None:
    """``--detector`` and ``--yolo-model`` on an argparse parser or group (the CLI, serve, scene, eval)."""
    group.add_argument("--detector", choices=DETECTOR_CHOICES, default=None,
                       help="object detector: centernet (MIT), yolo (YOLO11n, AGPL-3.0 weights) or both fused "
                            "(default: both when scripts/setup.sh installed YOLO11n, else centernet)")
    group.add_argument("--yolo-model", default="yolo11n",
                       help="yolo11n, yolo11n-seg (instance masks) or a path to an Ultralytics ONNX export with NMS")
