"""The vision wing: pixels to an image scene graph.

Owns the detector backends (``detector``: CenterNet; ``yolo``: YOLO11n / -seg; ``fusion``: both
fused; ``choice``: the ``--detector`` options), detection proposals and the second look
(``proposals``, ``second_look``), the image scene graph builder (``image_graph``), camera and
image sources (``camera``), the ImageNet region classifier (``classifier``) and the pictures a
person sees (``annotate``).

It may import :mod:`perception.scene`, :mod:`perception.language_graph`, :mod:`perception.loaders`
and the language wing's lexicon (canonical names and colours); never the dialogue or the
assistant. Nothing is imported here: each module loads OpenCV or torch models on use, so import
the module you need (``from perception.vision.detector import CenterNetDetector``).
"""
__all__ = ["annotate", "camera", "choice", "classifier", "detector", "fusion", "image_graph", "proposals", "second_look",
           "yolo"]
